"""4D noise beside 3D, measured side by side in one run: the speed target of 4D grids.

Every case is a float32 grid of 2**22 samples spanning 32 lattice cells on every axis
(step 32 / (n - 1), as ``pyperlin-cl bench``): 3D (128, 128, 256) and 4D (8, 16, 128, 256),
one octave, for each implementation and variant. The rate counts samples per second of
``Noise.grid`` into a preallocated array (host tables and launch included), best of
``--repeat`` runs taken in turn (3D, 4D, 3D, ...), so both see the same machine load. The
target: 4D at least 0.4 of the 3D rate on the CPU's default implementation (``runs``).

``--fastnoise2 PATH/libFastNoise.so`` adds FastNoise2's 4D Perlin (``fnGenUniformGrid4D``,
one thread, Feature Scale 1 so that a unit is one lattice cell) on the same 4D grid, and its
3D Perlin beside ours; its hash is not Perlin's, so only its speed is comparable.

    python benchmarks/bench_4d.py [--repeat 25] [--device pocl] [--fastnoise2 /path/libFastNoise.so]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

import pyperlin_cl as pn
from pyperlin_cl.bench.peers import FastNoise2

SHAPES = {3: (128, 128, 256), 4: (8, 16, 128, 256)}
TARGET = 0.4


def spacing(shape: tuple[int, ...]) -> tuple[float, ...]:
    """The step (x first) that spans 32 cells on every axis."""
    return tuple(32.0 / (n - 1) for n in reversed(shape))


def grid_runner(noise: pn.Noise, shape: tuple[int, ...]):
    out = np.empty(shape, dtype=np.float32)
    step = spacing(shape)
    return lambda: noise.grid(shape, 0.0, step, out=out)


def fastnoise2_runners(path: str):
    """FastNoise2 Perlin's 3D and 4D uniform grids on our grids' spacing, on one thread (the
    optional FastNoise2 peer of ``pyperlin-cl bench``, :class:`pyperlin_cl.bench.peers.FastNoise2`)."""
    peer = FastNoise2(path, octaves=1, threads=1)
    return peer.grid_call(SHAPES[3]), peer.grid_call(SHAPES[4])


def best_rates(runners: dict[str, object], repeats: int) -> dict[str, float]:
    """Ms/s of each runner: best of ``repeats`` timed calls, the runners taken in turn."""
    for run in runners.values():
        run()  # warm-up: program build, first-touch of the output
    best = {name: float("inf") for name in runners}
    for _ in range(repeats):
        for name, run in runners.items():
            start = time.perf_counter()
            run()
            best[name] = min(best[name], time.perf_counter() - start)
    samples = {name: int(np.prod(SHAPES[int(name.split("D")[0][-1])])) for name in runners}
    return {name: samples[name] / best[name] / 1e6 for name in runners}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=25, help="timed runs per case (best taken)")
    parser.add_argument("--device", default=None, help="OpenCL device (default: the package's)")
    parser.add_argument("--variants", nargs="+", default=["improved", "original"])
    parser.add_argument("--fastnoise2", metavar="PATH", default=None, help="libFastNoise.so (FastNoise2) to compare")
    args = parser.parse_args(argv)
    print(f"device: {pn.Noise(device=args.device).device.name.strip()}; float32, 1 octave; "
          f"3D {SHAPES[3]}, 4D {SHAPES[4]}; best of {args.repeat}")
    failed = False
    for variant in args.variants:
        runners = {}
        for impl in ("runs", "direct"):
            noise = pn.Noise(variant, impl=impl, device=args.device)
            runners[f"{impl} 3D"] = grid_runner(noise, SHAPES[3])
            runners[f"{impl} 4D"] = grid_runner(noise, SHAPES[4])
        rates = best_rates(runners, args.repeat)
        for impl in ("runs", "direct"):
            ratio = rates[f"{impl} 4D"] / rates[f"{impl} 3D"]
            verdict = ""
            if impl == "runs":
                verdict = f"  (target >= {TARGET}: {'met' if ratio >= TARGET else 'NOT met'})"
                failed |= ratio < TARGET
            print(f"{variant:9s} {impl:6s}  3D {rates[f'{impl} 3D']:8.1f} Ms/s   4D {rates[f'{impl} 4D']:8.1f} Ms/s"
                  f"   4D/3D {ratio:.2f}{verdict}", flush=True)
    if args.fastnoise2:
        run3, run4 = fastnoise2_runners(args.fastnoise2)
        rates = best_rates({"fastnoise2 3D": run3, "fastnoise2 4D": run4}, args.repeat)
        print(f"FastNoise2 Perlin (1 thread)  3D {rates['fastnoise2 3D']:8.1f} Ms/s   "
              f"4D {rates['fastnoise2 4D']:8.1f} Ms/s   4D/3D {rates['fastnoise2 4D'] / rates['fastnoise2 3D']:.2f}")
    else:
        print("FastNoise2: skipped (pass --fastnoise2 PATH/libFastNoise.so)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
