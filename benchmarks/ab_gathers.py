"""Interleaved A/B rounds of the per-sample split and table lookups, each idea against the code
without it, in one process (the program of each side is built with its own ``-D`` options).

Ideas (``--ideas``):

- ``mod256``: the split's ``SPLIT_MOD256`` (the cell modulo 256 as two integer operations),
  on ``Noise.at`` of random points through the CPU default (two passes): A has a period of 4096
  on every axis (the general split; the same values), B none; the axis passes, all kernels,
  and the call end to end;
- ``pairs``: the direct kernels' ``PERM_PAIRS`` (the 64 KiB table PP[x][y] = P[P[x] + y]
  instead of the first two dependent lookups), on the ``direct`` grid kernel and ``at`` through
  the direct engine, kernels only (``--noise-pass``: at()'s noise pass only).

``--profile`` prints instead the milliseconds of each launch kind of at()'s two-pass split.

Points are uniform in [-100, 100)^d (``--dtypes``), improved noise, float32 output; every round times each case once
(A then B, alternating which goes first), and the report gives each side's median rate in Ms/s
and the median over rounds of the ratio B/A.

    python benchmarks/ab_gathers.py --points 4194304 --dims 2 3 --octaves 1 4 --rounds 5
    python benchmarks/ab_gathers.py --profile --octaves 1 --dtypes float32 float64 --rounds 5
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
from pyperlin_cl.engine.points import TWO_PASS_DIMS


def kernel_seconds(noise: Noise, call, every: int = 1, but_last: bool = False) -> float:
    """Seconds of the kernels ``call`` launches (``every`` > 1: of every every-th launch only, the
    last of each group: the two-pass split's noise pass among its axis passes; ``but_last``: of
    the others, its axis passes)."""
    with noise.record_events() as events:
        call()
    noise.queue.finish()
    chosen = [e for i, e in enumerate(events) if (i % every == every - 1) != but_last]
    return sum(e.profile.end - e.profile.start for e in chosen) * 1e-9


def wall_seconds(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def mod256_cases(queue, dim, octaves, points, what: str):
    """(A, B) timers of ``at`` with the general split (period 4096) and with SPLIT_MOD256: of its
    axis passes, its kernels or its call (``what``)."""
    out = np.empty(len(points), np.float32)
    noises = [Noise("improved", octaves=octaves, device=queue, period=(4096,) * dim),
              Noise("improved", octaves=octaves, device=queue)]
    assert [dict(n.engine.macros())["SPLIT_MOD256"] for n in noises] == [0, 1]
    assert np.array_equal(noises[0].at(points), noises[1].at(points))
    every = dim + 1 if dim in TWO_PASS_DIMS and what == "axis passes" else 1
    if what == "end to end":
        return [lambda n=n: wall_seconds(lambda: n.at(points, out=out)) for n in noises]
    return [lambda n=n: kernel_seconds(n, lambda: n.at(points, out=out), every, what == "axis passes")
            for n in noises]


@contextlib.contextmanager
def patched(owner, name: str, value):
    """``owner.name`` set to ``value`` while a Noise is built (its program's options follow it)."""
    saved = getattr(owner, name)
    setattr(owner, name, value)
    try:
        yield
    finally:
        setattr(owner, name, saved)


#: time only the noise pass of the two-pass split (``--noise-pass``)
NOISE_PASS_ONLY = False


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
    every = dim + 1 if NOISE_PASS_ONLY and dim > 1 else 1
    return [lambda n=n: kernel_seconds(n, lambda: n.at(points, out=out), every) for n in noises], len(points)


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


def profile(queue, dim: int, octaves: int, points: np.ndarray, rounds: int) -> None:
    """Median milliseconds of each launch of the two-pass split (axis passes, noise pass), their
    event span and the call's wall time, for ``Noise.at(points, out=out)``."""
    noise = Noise("improved", octaves=octaves, device=queue)
    out = np.empty(len(points), np.float32)
    noise.at(points, out=out)
    kinds = dim + 1
    times: dict[str, list[float]] = {}
    for _ in range(rounds):
        start = time.perf_counter()
        with noise.record_events() as events:
            noise.at(points, out=out)
        queue.finish()
        wall = time.perf_counter() - start
        passes = [0.0] * kinds
        for i, event in enumerate(events):
            passes[i % kinds] += (event.profile.end - event.profile.start) * 1e-9
        names = [f"axis {a}" for a in range(dim)] + ["noise"]
        span = (events[-1].profile.end - events[0].profile.start) * 1e-9
        for name, seconds in zip(names + ["span", "wall"], passes + [span, wall]):
            times.setdefault(name, []).append(seconds * 1e3)
    print(f"profile {dim}D {octaves} oct {points.dtype} points: " +
          ", ".join(f"{name} {statistics.median(ms):.1f} ms" for name, ms in times.items()), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=1 << 22)
    parser.add_argument("--dims", type=int, nargs="+", default=[3])
    parser.add_argument("--octaves", type=int, nargs="+", default=[1, 4])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--ideas", nargs="+", default=["mod256", "pairs"], choices=["mod256", "pairs"])
    parser.add_argument("--dtypes", nargs="+", default=["float32"], help="of the points")
    parser.add_argument("--profile", action="store_true",
                        help="instead: the two-pass split's launches of at(), in milliseconds")
    parser.add_argument("--noise-pass", action="store_true",
                        help="at(): time the two-pass split's noise pass only (not its axis passes)")
    args = parser.parse_args()
    global NOISE_PASS_ONLY
    NOISE_PASS_ONLY = args.noise_pass
    queue = profiling_queue(None)
    print(f"{queue.device.name.strip()}: A without, B with; Ms/s (medians of {args.rounds} interleaved rounds)")
    rng = np.random.default_rng(0)
    for dim in args.dims:
        for dtype, octaves in itertools.product(args.dtypes, args.octaves):
            points = rng.uniform(-100.0, 100.0, size=(args.points, dim)).astype(dtype)
            tag = f"{dim}D {octaves} oct"
            if args.profile:
                if dim in TWO_PASS_DIMS:
                    profile(queue, dim, octaves, points, args.rounds)
                continue
            if "mod256" in args.ideas:
                for what in ("axis passes", "kernels", "end to end")[0 if dim in TWO_PASS_DIMS else 1:]:
                    measure(f"mod256: at() {what}, {points.dtype} {tag}",
                            mod256_cases(queue, dim, octaves, points, what), len(points), args.rounds)
            if "pairs" in args.ideas:
                for grid in (True, False):
                    timers, samples = pairs_cases(queue, dim, octaves, points, grid)
                    what = "grid kernel" if grid else "at() kernels"
                    measure(f"pairs: direct {what}, {tag}", timers, samples, args.rounds)


if __name__ == "__main__":
    main()
