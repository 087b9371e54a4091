"""Kernel-only speed of the runs engine's fields: value, value + gradient, value + gradient + Hessian.

Run: ``python benchmarks/bench_runs_fields.py [--shape 256] [--rounds 5] [--variant improved]``.

3D float32 grids (step 1/32 cells, as ``ab_trees.py``), 1 and 4 octaves, the CPU's default
implementation (``impl="runs"``). Each case is timed by the OpenCL profiling events of its
grid launch (kernel only: the host's per-axis tables are not counted), the orders taking
turns round by round so that a busy spell of a shared machine falls on all alike; medians
are printed. Beside each, the time of a plain store of the same output (``store_only`` of
``kernels/limits.cl``, one constant per element, components x samples elements): how close
the kernel is to writing its output at the device's store rate. The target is value +
gradient within 2x the value's time.
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np
import pyopencl as cl

import pyperlin_cl as pn
from pyperlin_cl.engine.program import kernel_source_dir, program_source
from pyperlin_cl.regions import Region

ORDERS = {0: "value", 1: "value+gradient", 2: "value+gradient+Hessian"}
COMPONENTS_3D = {0: 1, 1: 4, 2: 10}


def store_kernel(queue: cl.CommandQueue, dtype: np.dtype) -> cl.Kernel:
    """``store_only`` of kernels/limits.cl, built for ``dtype``."""
    source, include = program_source(kernel_source_dir(), "limits.cl")
    program = cl.Program(queue.context, source).build(
        options=[f"-DREAL_DOUBLE={int(dtype == np.float64)}", "-DFMA_STEPS=1", *include])
    kernel = cl.Kernel(program, "store_only")
    kernel.set_scalar_arg_dtypes([None, dtype.type])
    return kernel


def event_seconds(event: cl.Event) -> float:
    event.wait()
    return (event.profile.end - event.profile.start) * 1e-9


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shape", type=int, default=256, help="grid edge (samples per axis; default 256)")
    parser.add_argument("--rounds", type=int, default=5, help="timed rounds per case (default 5)")
    parser.add_argument("--variant", default="improved")
    parser.add_argument("--octaves", type=int, nargs="+", default=[1, 4])
    args = parser.parse_args()

    shape = (args.shape,) * 3
    samples = int(np.prod(shape))
    dtype = np.dtype(np.float32)
    step = (1 / 32,) * 3
    origin = (0.0, 0.0, 0.0)
    region = Region((0, 0, 0), shape)
    queue = pn.resolve_queue(None)
    print(f"device: {queue.device.name.strip()} ({queue.device.platform.name.strip()}); grid {shape} float32, "
          f"step 1/32, variant {args.variant}, impl runs; medians of {args.rounds} rounds, kernel only")

    store = store_kernel(queue, dtype)
    buffers = {order: cl.Buffer(queue.context, cl.mem_flags.READ_WRITE, COMPONENTS_3D[order] * samples * dtype.itemsize)
               for order in ORDERS}
    store_times = {order: [] for order in ORDERS}
    for order in ORDERS:  # first touch of every buffer
        event_seconds(store(queue, (COMPONENTS_3D[order] * samples,), None, buffers[order], dtype.type(0.5)))

    print(f"{'octaves':>7} {'fields':<24} {'ms':>9} {'Msamples/s':>11} {'x value':>8} "
          f"{'store ms':>9} {'x store':>8}")
    for octaves in args.octaves:
        noise = pn.Noise(args.variant, octaves=octaves, dtype="float32", impl="runs", device=queue)
        engines = {order: noise.engine.at_order(order) for order in ORDERS}  # each order's program and group
        times = {order: [] for order in ORDERS}
        for order in ORDERS:  # builds, first launches
            event_seconds(engines[order].launch_grid(buffers[order], region, origin, step))
        for _ in range(args.rounds):
            for order in ORDERS:
                times[order].append(event_seconds(engines[order].launch_grid(buffers[order], region, origin, step)))
                store_times[order].append(event_seconds(
                    store(queue, (COMPONENTS_3D[order] * samples,), None, buffers[order], dtype.type(0.5))))
        value_s = statistics.median(times[0])
        for order, name in ORDERS.items():
            seconds = statistics.median(times[order])
            store_s = statistics.median(store_times[order])
            print(f"{octaves:>7} {name:<24} {seconds * 1e3:>9.2f} {samples / seconds / 1e6:>11.1f} "
                  f"{seconds / value_s:>8.2f} {store_s * 1e3:>9.2f} {seconds / store_s:>8.2f}")
    print("x value: time over the value-only kernel's (target for value+gradient: <= 2); "
          "x store: time over a plain store of the same output")


if __name__ == "__main__":
    main()
