"""Point-set cases of the benchmark: ``Noise.at`` on random points, beside the direct grid kernel
of as many samples, pyfastnoiselite's ``gen_from_coords`` and, optionally, FastNoise2.

Points are uniform in [-100, 100)^d (improved noise, float32 output), given as float32 and as
float64 (N, d) arrays. ``at`` is timed end to end (host points in, host values out) and kernel
only (the events of its launches). FastNoise2 (``--fastnoise2 PATH/libFastNoise.so``, its
Perlin node with "Feature Scale" 1, i.e. lattice units, under its FBm node for several
octaves; :class:`.peers.FastNoise2`) hashes differently: speed only. Rates in millions of
samples a second (Ms/s), medians of interleaved rounds, with verdicts per sample.
"""

from __future__ import annotations

import sys
from typing import Callable

import numpy as np

from ..noise import Noise
from .measuring import Timing, wall
from .peers import FastNoise2, fastnoiselite_perlin
from .verdicts import Verdict, interleaved_until, paired_ratio, ratios_converged
from .presets import FULL_POINTS, QUICK_POINTS  # re-exported here

POINT_OCTAVES = (1, 4)
PYFASTNOISELITE_LIMIT = 1 << 20


def kernel_seconds(noise: Noise, call) -> float:
    """Seconds the kernels launched by ``call`` ran (the queue profiles)."""
    with noise.record_events() as events:
        call()
    noise.queue.finish()
    return sum(e.profile.end - e.profile.start for e in events) * 1e-9


def grid_shape(dim: int, samples: int) -> tuple[int, ...]:
    side = max(2, round(samples ** (1.0 / dim)))
    return (side,) * dim


def grid_kernel_timer(queue, dim: int, octaves: int, samples: int) -> tuple[Callable[[], float], int]:
    """The direct grid kernel over a grid of about ``samples`` samples: a kernel-time timer
    (device output) and its sample count."""
    noise = Noise("improved", octaves=octaves, impl="direct", device=queue)
    shape = grid_shape(dim, samples)
    step = tuple(32.0 / (n - 1) for n in shape)
    out = noise.grid(shape, 0.0, step, on_device=True)
    return (lambda: kernel_seconds(noise, lambda: noise.grid(shape, 0.0, step, out=out))), int(np.prod(shape))


def pyfastnoiselite_timer(points: np.ndarray, octaves: int) -> tuple[Callable[[], float], int] | None:
    """``gen_from_coords`` (one thread) on the leading points, float32 (d, N): a timer and its count."""
    if points.shape[1] == 1:
        return None  # FastNoise Lite has 2D and 3D noise only
    generator = fastnoiselite_perlin(octaves)
    if generator is None:
        return None
    coords = np.ascontiguousarray(points[:PYFASTNOISELITE_LIMIT].T.astype(np.float32))
    return (lambda: wall(lambda: generator.gen_from_coords(coords))), coords.shape[1]


def _per_sample(rounds, name: str, samples: int, other: str, other_samples: int) -> dict:
    """The verdict of ``name``'s time per sample against ``other``'s, from the same rounds."""
    v = paired_ratio(rounds.seconds[name], rounds.seconds[other])
    scale = other_samples / samples
    return Verdict(v.ratio * scale, v.low * scale, v.high * scale, v.rounds, v.coverage).as_dict()


def measure_points(queue, dims, octave_counts, count: int, settings, fastnoise2: str | None,
                   peers: bool = True) -> list[dict]:
    """Every point case: (dim, octaves, input dtype) with ours and the peers' rates (pyfastnoiselite
    where ``peers`` and installed, FastNoise2 where its library is given), all of one (dim,
    octaves) in interleaved rounds (``settings``: :class:`~.grouped.RoundSettings`), and the
    verdicts of ``at`` against each of the others, per sample."""
    rng = np.random.default_rng(0)
    results = []
    for dim in dims:
        points64 = rng.uniform(-100.0, 100.0, size=(count, dim))
        inputs = {"float32": points64.astype(np.float32), "float64": points64}
        for octaves in octave_counts:
            noise = Noise("improved", octaves=octaves, device=queue)
            timers: dict[str, tuple[Callable[[], float], int]] = {}
            for name, points in inputs.items():
                out = np.empty(count, np.float32)
                noise.at(points[:1000])
                timers[f"at {name}"] = (lambda p=points, o=out: wall(lambda: noise.at(p, out=o))), count
                timers[f"at kernel {name}"] = (lambda p=points, o=out: kernel_seconds(noise, lambda: noise.at(p, out=o))
                                               ), count
            timers["grid"] = grid_kernel_timer(queue, dim, octaves, count)
            peer = pyfastnoiselite_timer(points64, octaves) if peers else None
            if peer is not None:
                timers["pyfastnoiselite"] = peer
            fn2 = FastNoise2(fastnoise2, octaves) if fastnoise2 else None
            fn2_call = fn2.points_call(points64) if fn2 else None
            if fn2_call is not None:
                timers["fastnoise2_points"] = (lambda: wall(fn2_call)), count
            if fn2 and dim == 3:
                grid_call = fn2.grid_call(grid_shape(3, count))
                timers["fastnoise2_grid"] = (lambda: wall(grid_call)), int(grid_call.out.size)
            pairs = [(f"at {n}", other) for n in inputs for other in ("pyfastnoiselite", "fastnoise2_points")
                     if other in timers] + [(f"at kernel {n}", "grid") for n in inputs]
            rounds = interleaved_until({name: t for name, (t, _) in timers.items()},
                                       ratios_converged(pairs, settings.precision), settings.min_rounds,
                                       settings.budget_s)

            def rate(name: str) -> dict | None:
                return Timing(rounds.seconds[name], timers[name][1]).rates() if name in timers else None

            for name in inputs:
                versus = {other: _per_sample(rounds, at, count, other, timers[other][1])
                          for at, other in pairs if at in (f"at {name}", f"at kernel {name}")}
                row = {"dim": dim, "octaves": octaves, "input": name, "points": count, "impl": noise.impl,
                       "at": rate(f"at {name}"), "at_kernel": rate(f"at kernel {name}"),
                       "direct_grid_kernel": rate("grid"), "pyfastnoiselite": rate("pyfastnoiselite"),
                       "fastnoise2_points": rate("fastnoise2_points"), "fastnoise2_grid": rate("fastnoise2_grid"),
                       "versus": versus, "rounds": rounds.count, "budget_ran_out": rounds.budget_ran_out}
                results.append(row)
                print(f"points {dim}D {octaves}oct {name}: at {row['at']['median']:.1f} Ms/s, kernel "
                      f"{row['at_kernel']['median']:.1f}, direct grid kernel {row['direct_grid_kernel']['median']:.1f}"
                      f", {rounds.count} rounds" + (" (budget ran out)" if rounds.budget_ran_out else ""),
                      file=sys.stderr, flush=True)
    return results


def points_markdown(results: list[dict]) -> str:
    """The point cases as a markdown table, with the verdicts of ``at`` against the others."""
    def rate(value) -> str:
        return "-" if value is None else f"{value['median']:.1f}"

    def verdict(row: dict, other: str) -> str:
        found = row.get("versus", {}).get(other)
        return "-" if found is None else found["words"]

    lines = ["", f"## Point sets (Noise.at, {results[0]['points'] if results else 0} random points in "
             "[-100, 100)^d, improved, float32 output; Ms/s; verdicts per sample, from the same rounds)", "",
             "| case | at() end-to-end | at() kernel | direct grid kernel | at() kernel against the grid kernel | "
             "pyfastnoiselite gen_from_coords | at() against it | FastNoise2 points | at() against it | "
             "FastNoise2 grid | rounds |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        lines.append(f"| {r['dim']}D {r['octaves']}oct {r['input']} in ({r['impl']}) | {rate(r['at'])} | "
                     f"{rate(r['at_kernel'])} | {rate(r['direct_grid_kernel'])} | {verdict(r, 'grid')} | "
                     f"{rate(r['pyfastnoiselite'])} | {verdict(r, 'pyfastnoiselite')} | "
                     f"{rate(r['fastnoise2_points'])} | {verdict(r, 'fastnoise2_points')} | "
                     f"{rate(r['fastnoise2_grid'])} | {r.get('rounds', '')} |")
    return "\n".join(lines)
