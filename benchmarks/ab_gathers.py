"""Interleaved A/B rounds of the per-sample table lookups, each idea against the code without it,
in one process (the program of each side is built with its own ``-D`` options).

Ideas (``--ideas``):

- ``paired``: the runs point kernels' ``POINTS_PAIRED`` (3D edges: one cube-table load per
  plane instead of two perm and four code loads), on ``Noise.at`` of random points, kernels only;
- ``pairs``: the direct kernels' ``PERM_PAIRS`` (the 64 KiB table PP[x][y] = P[P[x] + y]
  instead of the first two dependent lookups), on the ``direct`` grid kernel and ``at`` through
  the direct engine, kernels only.

Points are uniform in [-100, 100)^d, improved noise, float32; every round times each case once
(A then B, alternating which goes first), and the report gives each side's median rate in Ms/s
and the median over rounds of the ratio B/A.

    python benchmarks/ab_gathers.py --points 4194304 --dims 2 3 --octaves 1 4 --rounds 5
"""

from __future__ import annotations

import argparse
import contextlib
import statistics

import numpy as np

from pyperlin_cl import Noise
from pyperlin_cl.bench.measuring import profiling_queue
from pyperlin_cl.bench.points import grid_shape
from pyperlin_cl.engine.direct import DirectEngine
from pyperlin_cl.engine.runs import RunsEngine


def kernel_seconds(noise: Noise, call) -> float:
    with noise.record_events() as events:
        call()
    noise.queue.finish()
    return sum(e.profile.end - e.profile.start for e in events) * 1e-9


@contextlib.contextmanager
def patched(owner, name: str, value):
    """``owner.name`` set to ``value`` while a Noise is built (its program's options follow it)."""
    saved = getattr(owner, name)
    setattr(owner, name, value)
    try:
        yield
    finally:
        setattr(owner, name, saved)


def paired_cases(queue, dim, octaves, points, way: int, variant: str):
    """(A, B) timers of the two-pass ``at`` kernels without POINTS_PAIRED and with it at ``way``."""
    out = np.empty(len(points), np.float32)
    with patched(RunsEngine, "points_paired", lambda self: False):
        old = Noise(variant, octaves=octaves, impl="runs", device=queue)
    with patched(RunsEngine, "PAIRED_POINTS", way):
        new = Noise(variant, octaves=octaves, impl="runs", device=queue)
    return [lambda n=n: kernel_seconds(n, lambda: n.at(points, out=out)) for n in (old, new)]


def pairs_cases(queue, dim, octaves, points, grid: bool):
    """(A, B) timers of the direct engine without and with PERM_PAIRS: its grid kernel over
    as many samples as points, or ``at`` of the points."""
    noises = []
    for flag in (False, True):
        with patched(DirectEngine, "PAIR_TABLE", flag):
            noises.append(Noise("improved", octaves=octaves, impl="direct", device=queue))
    if grid:
        shape = grid_shape(dim, len(points))
        step = tuple(32.0 / (n - 1) for n in shape)
        outs = [n.grid(shape, 0.0, step, on_device=True) for n in noises]
        return [lambda n=n, o=o: kernel_seconds(n, lambda: n.grid(shape, 0.0, step, out=o))
                for n, o in zip(noises, outs)], int(np.prod(shape))
    out = np.empty(len(points), np.float32)
    return [lambda n=n: kernel_seconds(n, lambda: n.at(points, out=out)) for n in noises], len(points)


def measure(label: str, timers, samples: int, rounds: int) -> None:
    for t in timers:  # warm-up: first launches, page faults
        t()
    rates: list[list[float]] = [[], []]
    for r in range(rounds):
        order = (0, 1) if r % 2 == 0 else (1, 0)
        for side in order:
            rates[side].append(samples / timers[side]() / 1e6)
    ratio = statistics.median(b / a for a, b in zip(*rates))
    print(f"{label:44s} A {statistics.median(rates[0]):8.1f}  B {statistics.median(rates[1]):8.1f}  "
          f"B/A {ratio:5.2f}x", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=1 << 22)
    parser.add_argument("--dims", type=int, nargs="+", default=[3])
    parser.add_argument("--octaves", type=int, nargs="+", default=[1, 4])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--variants", nargs="+", default=["improved"], help="for the paired idea")
    parser.add_argument("--ideas", nargs="+", default=["paired", "pairs"], choices=["paired", "pairs"])
    args = parser.parse_args()
    queue = profiling_queue(None)
    print(f"{queue.device.name.strip()}: A without, B with; Ms/s (medians of {args.rounds} interleaved rounds)")
    rng = np.random.default_rng(0)
    for dim in args.dims:
        points = rng.uniform(-100.0, 100.0, size=(args.points, dim)).astype(np.float32)
        for octaves in args.octaves:
            tag = f"{dim}D {octaves} oct"
            if "paired" in args.ideas and dim > 1:
                for variant in args.variants:
                    for way in (1, 2) if dim == 3 and "edges" in Noise(variant).variant.gradients else (2,):
                        measure(f"paired={way}: runs at() kernels, {variant} {tag}",
                                paired_cases(queue, dim, octaves, points, way, variant), len(points), args.rounds)
            if "pairs" in args.ideas:
                for grid in (True, False):
                    timers, samples = pairs_cases(queue, dim, octaves, points, grid)
                    what = "grid kernel" if grid else "at() kernels"
                    measure(f"pairs: direct {what}, {tag}", timers, samples, args.rounds)


if __name__ == "__main__":
    main()
