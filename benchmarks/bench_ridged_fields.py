"""The ridged multifractal's derivatives beside fBm's and turbulence's, 3D float32, side by side.

For each implementation and octave count, nine grids are timed in interleaved rounds (a busy
spell of a shared machine falls on all alike), kernel-only (OpenCL profiling events through
``Noise.record_events()``, into reused device arrays): fBm, turbulence and ridged at
derivatives 0, 1 and 2. It prints Msamples/s, each ridged grid's time over fBm's and over
turbulence's at the same order (turbulence shares the sign(n) factor of the ridged chain; the
rest is the chain rule and the previous signal's derivatives carried per sample), and each
order's time over the ridged value's.

    python benchmarks/bench_ridged_fields.py                   # 64^3, 4 octaves, both implementations
    python benchmarks/bench_ridged_fields.py --size 96 --octaves 1 4 --repeats 7 --device gpu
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
from pyperlin_cl.bench.measuring import interleaved, profiling_queue
from pyperlin_cl.engine import GRID_IMPLS

COMPONENTS = {0: 1, 1: 4, 2: 10}


def kernel_seconds(noise: pn.Noise, call) -> float:
    """Seconds of the kernels ``call()`` launches on ``noise`` (profiling events)."""
    with contextlib.ExitStack() as stack:
        events = stack.enter_context(noise.record_events())
        call()
    cl.wait_for_events(events)
    return sum((e.profile.end - e.profile.start) * 1e-9 for e in events)


def measure(queue, impl: str, octaves: int, shape, repeats: int) -> dict[str, float]:
    """Median kernel seconds per (fractal, order)."""
    origin, step = (0.173, -2.31, 5.07), (0.0713, 0.0689, 0.0741)
    noises = {fractal: pn.Noise("improved", octaves=octaves, fractal=fractal, impl=impl, device=queue)
              for fractal in ("fbm", "turbulence", "ridged")}
    outs = {k: cl_array.empty(queue, (c, *shape), np.float32) for k, c in COMPONENTS.items()}

    def timer(fractal, order):
        noise, out = noises[fractal], outs[order][0] if order == 0 else outs[order]
        return lambda: kernel_seconds(noise, lambda: noise.grid(shape, origin, step, out=out, derivatives=order))
    runs = {(f, k): timer(f, k) for k in COMPONENTS for f in noises}
    times = interleaved({f"{f} {k}": run for (f, k), run in runs.items()}, repeats)
    return {name: statistics.median(values) for name, values in times.items()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=64, help="grid side (default 64)")
    parser.add_argument("--octaves", type=int, nargs="+", default=[4])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--device", default=None, help="as Noise(device=...), e.g. 'gpu' or 'pocl'")
    args = parser.parse_args(argv)
    queue = profiling_queue(args.device)
    shape = (args.size,) * 3
    samples = int(np.prod(shape))
    print(f"device: {queue.device.name.strip()} ({queue.device.platform.name.strip()}); {'x'.join(map(str, shape))} "
          f"float32, kernel-only medians of {args.repeats} interleaved rounds")
    for octaves in args.octaves:
        for impl in GRID_IMPLS:
            times = measure(queue, impl, octaves, shape, args.repeats)
            print(f"\n{impl}, {octaves} octave(s)")
            print(f"  {'order':>5s} {'fBm Ms/s':>10s} {'turb. Ms/s':>11s} {'ridged Ms/s':>12s} {'ridged/fBm':>11s} "
                  f"{'ridged/turb.':>13s} {'ridged/value':>13s}   (time ratios)")
            for k in COMPONENTS:
                fbm, turbulence, ridged = (times[f"{f} {k}"] for f in ("fbm", "turbulence", "ridged"))
                print(f"  {k:5d} {samples / fbm / 1e6:10.1f} {samples / turbulence / 1e6:11.1f} "
                      f"{samples / ridged / 1e6:12.1f} {ridged / fbm:11.2f} {ridged / turbulence:13.2f} "
                      f"{ridged / times['ridged 0']:13.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
