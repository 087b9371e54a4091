"""Interleaved A/B of the field kernels between copies of ``kernels/``: value, value +
gradient, value + Hessian and curl noise, 3D float32, runs engine (the CPU default), in one process.

    cp -r kernels /tmp/before        # (or: git archive HEAD~1 kernels | tar -x -C /tmp/old)
    ... edit kernels/ ...
    python benchmarks/ab_fields_kernels.py /tmp/before kernels --octaves 1 4

Each folder's programs are built in turn (the program cache is cleared between them; the host
code is this tree's for both), then every case of every folder is timed in interleaved rounds.
``--clock cpu`` (default) times the process's CPU time around each blocking call (PoCL's CPU
device computes in this process; a busy machine's time slicing does not inflate it; host work
is included), ``--clock kernel`` the kernels' profiling events. Prints the least (``--stat
min``, default) or median of the rounds and each case's ratio to its folder's value; checks
that the folders give the same bits.
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import sys
from pathlib import Path

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array

import pyperlin_cl as pn
from pyperlin_cl.bench.measuring import interleaved, process_cpu_seconds, profiling_queue
from pyperlin_cl.engine import program

ORIGIN, STEP = (0.173, -2.31, 5.07), (0.0713, 0.0689, 0.0741)


def timer(queue, clock: str, noises):
    def cpu(call) -> float:
        start = process_cpu_seconds()
        call()
        queue.finish()
        return process_cpu_seconds() - start

    def kernel(call) -> float:
        with contextlib.ExitStack() as stack:
            lists = [stack.enter_context(n.record_events()) for n in noises]
            call()
        events = [e for events in lists for e in events]
        cl.wait_for_events(events)
        return sum((e.profile.end - e.profile.start) * 1e-9 for e in events)

    return cpu if clock == "cpu" else kernel


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folders", nargs="+", type=Path, help="copies of kernels/ (the first is the baseline)")
    parser.add_argument("--octaves", type=int, nargs="+", default=[1, 4])
    parser.add_argument("--size", type=int, default=96)
    parser.add_argument("--step", type=float, default=None,
                        help="one step on every axis (default: about 0.07, 14 samples a cell)")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--clock", choices=("cpu", "kernel"), default="cpu")
    parser.add_argument("--stat", choices=("min", "median"), default="min")
    args = parser.parse_args(argv)
    queue = profiling_queue(None)
    shape = (args.size,) * 3
    step = STEP if args.step is None else (args.step,) * 3
    pick = min if args.stat == "min" else statistics.median
    for octaves in args.octaves:
        runs, outputs = {}, {}
        for folder in args.folders:
            program.kernel_source_dir = lambda folder=folder: folder.resolve()
            program.clear_program_cache()
            noise = pn.Noise("improved", octaves=octaves, impl="runs", device=queue)
            curl = pn.CurlNoise("improved", seed=1, octaves=octaves, impl="runs", device=queue)
            value = cl_array.empty(queue, shape, np.float32)
            gradient = cl_array.empty(queue, (4, *shape), np.float32)
            hessian = cl_array.empty(queue, (10, *shape), np.float32)
            velocity = cl_array.empty(queue, (3, *shape), np.float32)
            time_noise = timer(queue, args.clock, [noise])
            time_curl = timer(queue, args.clock, curl.potentials)
            calls = {"value": lambda n=noise, o=value: n.grid(shape, ORIGIN, step, out=o),
                     "value+gradient": lambda n=noise, o=gradient: n.grid(shape, ORIGIN, step, out=o, derivatives=1),
                     "value+hessian": lambda n=noise, o=hessian: n.grid(shape, ORIGIN, step, out=o, derivatives=2),
                     "curl": lambda c=curl, o=velocity: c.grid(shape, ORIGIN, step, out=o)}
            for name, call in calls.items():
                call()  # builds the programs of this folder now
                runs[(folder, name)] = lambda call=call, t=(time_curl if name == "curl" else time_noise): t(call)
            outputs[folder] = (gradient.get(), hessian.get(), velocity.get())
        base = outputs[args.folders[0]]
        for folder in args.folders[1:]:
            same = all(np.array_equal(a, b) for a, b in zip(base, outputs[folder]))
            print(f"{folder}: {'the same bits as' if same else 'BITS DIFFER from'} {args.folders[0]}")
        seconds = {key: pick(times) for key, times in interleaved(runs, args.rounds).items()}
        print(f"{octaves} octave(s), {args.size}^3 float32, step {step[0]:g}, {args.clock} time, {args.stat} of {args.rounds}:")
        for folder in args.folders:
            value = seconds[(folder, "value")]
            print(f"  {str(folder):32s} " + "  ".join(f"{name} {seconds[(folder, name)] * 1e3:7.2f} ms "
                                                    f"({seconds[(folder, name)] / value:.2f}x)"
                                                    for name in ("value", "value+gradient", "value+hessian", "curl")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
