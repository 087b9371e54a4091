"""Interleaved A/B rounds of the per-sample split and table lookups, each idea against the code
without it, in one process (the program of each side is built with its own ``-D`` options).

Ideas (``--ideas``):

- ``mod256``: the split's ``SPLIT_MOD256`` (the cell modulo 256 as two integer operations; in
  the runs engine's point functions also every row paired, a 3D plane's edge codes one load of
  the cube table), on ``Noise.at`` of random points through the CPU default: A has a period of
  4096 on every axis (the general split, rows read corner by corner; the same values), B none;
  the kernel and the call end to end;
- ``pairs``: the direct kernels' ``PERM_PAIRS`` (the 64 KiB table PP[x][y] = P[P[x] + y]
  instead of the first two dependent lookups), on the ``direct`` grid kernel and ``at`` through
  the direct engine, kernels only.

Points are uniform in [-100, 100)^d (``--dtypes``), improved noise, float32 output; every round times each case once
(A then B, alternating which goes first), and the report gives each side's median rate in Ms/s
and the median over rounds of the ratio B/A.

    python benchmarks/ab_gathers.py --points 4194304 --dims 2 3 --octaves 1 4 --rounds 5
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import statistics
import time

import numpy as np

from pyperlin_cl import Noise
from pyperlin_cl.bench.measuring import profiling_queue
from pyperlin_cl.bench.points import grid_shape
from pyperlin_cl.engine.direct import DirectEngine


def kernel_seconds(noise: Noise, call) -> float:
    """Seconds of the kernels ``call`` launches."""
    with noise.record_events() as events:
        call()
    noise.queue.finish()
    return sum(e.profile.end - e.profile.start for e in events) * 1e-9


def wall_seconds(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def mod256_cases(queue, dim, octaves, points, what: str):
    """(A, B) timers of ``at`` with the general split (period 4096) and with SPLIT_MOD256 (for the
    runs engine also every row paired: points.cl): of its kernel or its call (``what``)."""
    out = np.empty(len(points), np.float32)
    noises = [Noise("improved", octaves=octaves, device=queue, period=(4096,) * dim),
              Noise("improved", octaves=octaves, device=queue)]
    assert [dict(n.engine.macros())["SPLIT_MOD256"] for n in noises] == [0, 1]
    assert np.array_equal(noises[0].at(points), noises[1].at(points))
    if what == "end to end":
        return [lambda n=n: wall_seconds(lambda: n.at(points, out=out)) for n in noises]
    return [lambda n=n: kernel_seconds(n, lambda: n.at(points, out=out)) for n in noises]


@contextlib.contextmanager
def patched(owner, name: str, value):
    """``owner.name`` set to ``value`` while a Noise is built (its program's options follow it)."""
    saved = getattr(owner, name)
    setattr(owner, name, value)
    try:
        yield
    finally:
        setattr(owner, name, saved)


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
    parser.add_argument("--ideas", nargs="+", default=["mod256", "pairs"], choices=["mod256", "pairs"])
    parser.add_argument("--dtypes", nargs="+", default=["float32"], help="of the points")
    args = parser.parse_args()
    queue = profiling_queue(None)
    print(f"{queue.device.name.strip()}: A without, B with; Ms/s (medians of {args.rounds} interleaved rounds)")
    rng = np.random.default_rng(0)
    for dim in args.dims:
        for dtype, octaves in itertools.product(args.dtypes, args.octaves):
            points = rng.uniform(-100.0, 100.0, size=(args.points, dim)).astype(dtype)
            tag = f"{dim}D {octaves} oct"
            if "mod256" in args.ideas:
                for what in ("kernel", "end to end"):
                    measure(f"mod256: at() {what}, {points.dtype} {tag}",
                            mod256_cases(queue, dim, octaves, points, what), len(points), args.rounds)
            if "pairs" in args.ideas:
                for grid in (True, False):
                    timers, samples = pairs_cases(queue, dim, octaves, points, grid)
                    what = "grid kernel" if grid else "at() kernels"
                    measure(f"pairs: direct {what}, {tag}", timers, samples, args.rounds)


if __name__ == "__main__":
    main()
