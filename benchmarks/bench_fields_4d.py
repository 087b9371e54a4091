"""4D fields: value vs value + gradient vs value + gradient + Hessian, (nw, nz, ny, nx) float32
grids, both implementations, measured side by side in one run.

For each implementation and octave count the three orders are timed in interleaved rounds
(a busy spell of a shared machine falls on all alike), kernel-only (OpenCL profiling events,
through ``Noise.record_events()``, into reused device arrays) and end-to-end (``grid`` into a
reused host array). It prints the medians in Msamples/s and the ratios of each order's time
to the value's.

    python benchmarks/bench_fields_4d.py                          # (8, 16, 64, 128), 1 and 4 octaves
    python benchmarks/bench_fields_4d.py --shape 4 16 64 128 --repeats 5 --octaves 1
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import sys

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array

import pyperlin_cl as pn
from pyperlin_cl.bench.measuring import interleaved, profiling_queue, wall
from pyperlin_cl.engine import GRID_IMPLS

ORDERS = {"value": 0, "value+gradient": 1, "value+gradient+Hessian": 2}
COMPONENTS = {0: 1, 1: 5, 2: 15}


def kernel_seconds(noise: pn.Noise, call) -> float:
    """Seconds of the kernels ``call()`` launches on ``noise`` (profiling events)."""
    with noise.record_events() as events:
        call()
    cl.wait_for_events(events)
    return sum((e.profile.end - e.profile.start) * 1e-9 for e in events)


def measure(queue, impl: str, octaves: int, shape, repeats: int) -> dict:
    origin, step = (0.173, -2.31, 5.07, 0.41), (0.0713, 0.0689, 0.0741, 0.0667)
    noise = pn.Noise("improved", octaves=octaves, impl=impl, device=queue)
    device = {k: cl_array.empty(queue, (COMPONENTS[k], *shape), np.float32) for k in ORDERS.values()}
    host = {k: np.empty((COMPONENTS[k], *shape), np.float32) for k in ORDERS.values()}

    def kernel(k):
        out = device[k][0] if k == 0 else device[k]
        return lambda: kernel_seconds(noise, lambda: noise.grid(shape, origin, step, out=out, derivatives=k))

    def end_to_end(k):
        out = host[k][0] if k == 0 else host[k]
        return lambda: wall(lambda: noise.grid(shape, origin, step, out=out, derivatives=k))

    with contextlib.redirect_stdout(sys.stderr):
        kernels = interleaved({name: kernel(k) for name, k in ORDERS.items()}, repeats)
        e2e = interleaved({name: end_to_end(k) for name, k in ORDERS.items()}, repeats)
    return {"kernel": {n: statistics.median(v) for n, v in kernels.items()},
            "e2e": {n: statistics.median(v) for n, v in e2e.items()}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shape", type=int, nargs=4, default=[8, 16, 64, 128], metavar=("NW", "NZ", "NY", "NX"))
    parser.add_argument("--octaves", type=int, nargs="+", default=[1, 4])
    parser.add_argument("--repeats", type=int, default=5, help="interleaved rounds (medians taken)")
    parser.add_argument("--impls", nargs="+", default=list(GRID_IMPLS), choices=GRID_IMPLS)
    parser.add_argument("--device", default=None)
    args = parser.parse_args(argv)
    queue = profiling_queue(args.device)
    shape = tuple(args.shape)
    samples = int(np.prod(shape))
    print(f"device: {queue.device.name.strip()}; float32 improved, 4D {shape}; medians of {args.repeats} "
          "interleaved rounds")
    print("| impl | octaves | order | kernel Ms/s | kernel time / value | end-to-end Ms/s | end-to-end / value |")
    print("|---|---|---|---|---|---|---|")
    for impl in args.impls:
        for octaves in args.octaves:
            result = measure(queue, impl, octaves, shape, args.repeats)
            for name in ORDERS:
                k, e = result["kernel"][name], result["e2e"][name]
                print(f"| {impl} | {octaves} | {name} | {samples / k / 1e6:.1f} | {k / result['kernel']['value']:.2f} "
                      f"| {samples / e / 1e6:.1f} | {e / result['e2e']['value']:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
