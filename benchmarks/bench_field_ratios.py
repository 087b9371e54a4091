"""What a field costs beside the value: value, value + gradient and curl, 3D and 4D, on grids
and at points, measured side by side in one run.

Improved noise, float32 output, 3 octaves (``--octaves``), the default implementation of the
device (``runs`` on CPUs). Per dimension:

- points: ``Noise.at(points, out=...)`` (value), ``Noise.at(points, derivatives=1, out=...)``
  (value + gradient) and ``CurlNoise.at(points, out=...)`` (the velocity) at ``--points``
  random points in [-100, 100)^d, float32 and float64 inputs;
- grids: ``Noise.grid(shape, out=...)``, ``grid(..., derivatives=1)`` and ``CurlNoise.grid``
  over a 3D grid of ``--shape3`` and a 4D one of ``--shape4``, at 1/32 cell steps.

Every case runs in interleaved rounds (each round calls every case once, so a busy spell of a
shared machine falls on all of them alike), timed by the process's CPU time around the
blocking call (PoCL's CPU device computes in this process, so time slicing by other jobs does
not inflate it; ``--clock wall`` for wall time). Printed: each case's median over rounds and
the median over rounds of its ratio to the value of the same round.

    python benchmarks/bench_field_ratios.py
    python benchmarks/bench_field_ratios.py --points 1000000 --rounds 9 --octaves 1 3
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Callable

import numpy as np

import pyperlin_cl as pn
from pyperlin_cl.bench.measuring import interleaved, process_cpu_seconds

FIELDS = ("value", "value + gradient", "curl")


def timed(call: Callable[[], object], clock: str) -> Callable[[], float]:
    read = process_cpu_seconds if clock == "cpu" else time.perf_counter

    def run() -> float:
        start = read()
        call()
        return read() - start
    return run


def point_cases(noise: pn.Noise, curl: pn.CurlNoise, points: np.ndarray) -> dict[str, Callable[[], object]]:
    n, dim = points.shape
    value = np.empty(n, dtype=noise.dtype)
    jet = np.empty((1 + dim, n), dtype=noise.dtype)
    velocity = np.empty((len(curl.components(dim)), n), dtype=noise.dtype)
    return {"value": lambda: noise.at(points, out=value),
            "value + gradient": lambda: noise.at(points, out=jet, derivatives=1),
            "curl": lambda: curl.at(points, out=velocity)}


def grid_cases(noise: pn.Noise, curl: pn.CurlNoise, shape: tuple[int, ...]) -> dict[str, Callable[[], object]]:
    value = np.empty(shape, dtype=noise.dtype)
    jet = np.empty((1 + len(shape),) + shape, dtype=noise.dtype)
    velocity = np.empty((len(curl.components(len(shape))),) + shape, dtype=noise.dtype)
    origin = (0.173, -2.31, 5.07, 1.5)[:len(shape)]
    return {"value": lambda: noise.grid(shape, origin=origin, out=value),
            "value + gradient": lambda: noise.grid(shape, origin=origin, out=jet, derivatives=1),
            "curl": lambda: curl.grid(shape, origin=origin, step=pn.DEFAULT_STEP, out=velocity)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1_000_000, help="random points per point case")
    parser.add_argument("--shape3", type=int, nargs=3, default=(64, 128, 128), metavar=("NZ", "NY", "NX"))
    parser.add_argument("--shape4", type=int, nargs=4, default=(8, 32, 64, 128), metavar=("NW", "NZ", "NY", "NX"))
    parser.add_argument("--octaves", type=int, nargs="+", default=[3])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--clock", choices=("cpu", "wall"), default="cpu")
    parser.add_argument("--device", default=None, help="device name (default: the default device)")
    args = parser.parse_args(argv)

    rng = np.random.default_rng(2002)
    print(f"improved, float32 output, {args.rounds} interleaved rounds, {args.clock} time; "
          f"ratios: median over rounds of case / value of the same round")
    for octaves in args.octaves:
        noise = pn.Noise("improved", octaves=octaves, device=args.device)
        curl = pn.CurlNoise("improved", octaves=octaves, device=args.device)
        print(f"\n{octaves} octave(s) on {noise.device.name.strip()} (impl={noise.impl}; curl fused: {curl.fused})")
        groups: dict[str, dict[str, Callable[[], object]]] = {}
        for dim in (3, 4):
            for in_dtype in ("float32", "float64"):
                points = rng.uniform(-100.0, 100.0, size=(args.points, dim)).astype(in_dtype)
                groups[f"{dim}D points ({in_dtype} in), {args.points:,}"] = point_cases(noise, curl, points)
            shape = tuple(args.shape3 if dim == 3 else args.shape4)
            groups[f"{dim}D grid {'x'.join(map(str, shape))}"] = grid_cases(noise, curl, shape)
        runs = {(group, field): timed(call, args.clock) for group, cases in groups.items()
                for field, call in cases.items()}
        seconds = interleaved(runs, args.rounds)
        print(f"  {'case':<36}" + "".join(f"{field:>26}" for field in FIELDS))
        for group, cases in groups.items():
            count = int(np.prod(_samples(group, args)))
            cells = []
            for field in FIELDS:
                times = seconds[(group, field)]
                ratio = statistics.median(t / v for t, v in zip(times, seconds[(group, "value")]))
                rate = count / statistics.median(times) / 1e6
                cells.append(f"{statistics.median(times) * 1e3:8.1f} ms {rate:6.0f} Ms/s {ratio:4.1f}x")
            print(f"  {group:<36}" + "".join(f"{cell:>26}" for cell in cells))
    return 0


def _samples(group: str, args) -> tuple[int, ...]:
    """Samples of a group's cases (points, or the grid's cells)."""
    if "points" in group:
        return (args.points,)
    return tuple(args.shape3 if group.startswith("3D") else args.shape4)


if __name__ == "__main__":
    raise SystemExit(main())
