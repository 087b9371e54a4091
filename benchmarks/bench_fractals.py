"""The fractal sums side by side: fBm, turbulence and ridged, per implementation, in one run.

Run: ``python benchmarks/bench_fractals.py [--shape 128 128 128] [--octaves 4 8] [--repeat 7]``.
Kernel-only times (OpenCL profiling events), taken in interleaved rounds (each case in turn,
so a busy spell of a shared machine falls on all alike); prints each case's median Ms/s and
its ratio to fBm of the same implementation and octave count. Ridged does five more
operations a sample and octave than fBm and, in the runs kernels, reads and writes each
sample's previous signal (a fifth chunk array).
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np

import pyperlin_cl as pn
from pyperlin_cl.bench.cases import grid_spacing
from pyperlin_cl.bench.measuring import interleaved, kernel_timers, profiling_queue
from pyperlin_cl.engine import GRID_IMPLS
from pyperlin_cl.noise import FRACTALS


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shape", type=int, nargs="+", default=[128, 128, 128], metavar="N")
    parser.add_argument("--octaves", type=int, nargs="+", default=[4, 8])
    parser.add_argument("--dtype", default="float32", choices=("float32", "float64"))
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--device", help="gpu, cpu, pocl, or a platform/device name substring")
    args = parser.parse_args(argv)
    queue = profiling_queue(args.device)
    shape = tuple(args.shape)
    origin, step = grid_spacing(shape)
    samples = int(np.prod(shape))
    print(f"{'x'.join(map(str, shape))} {args.dtype} on {queue.device.name.strip()}, kernel only, "
          f"median of {args.repeat} interleaved rounds")
    for impl in GRID_IMPLS:
        for octaves in args.octaves:
            timers = {}
            for fractal in FRACTALS:
                noise = pn.Noise(octaves=octaves, fractal=fractal, dtype=args.dtype, impl=impl, device=queue)
                timers[fractal] = kernel_timers(noise, shape, origin, step, cpu=False)["kernel"]
            seconds = interleaved(timers, args.repeat)
            rates = {name: samples / statistics.median(times) / 1e6 for name, times in seconds.items()}
            print(f"  {impl:6} {octaves} octaves: " + ", ".join(
                f"{name} {rate:.1f} Ms/s ({rate / rates['fbm']:.2f}x fbm)" for name, rate in rates.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
