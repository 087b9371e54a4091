"""Point-set cases of the benchmark: ``Noise.at`` on random points, beside the direct grid kernel
of as many samples, pyfastnoiselite's ``gen_from_coords`` and, optionally, FastNoise2.

Points are uniform in [-100, 100)^d (improved noise, float32 output), given as float32 and as
float64 (N, d) arrays. ``at`` is timed end to end (host points in, host values out) and kernel
only (the events of its launches). FastNoise2 (``--fastnoise2 PATH/libFastNoise.so``, its
Perlin node with "Feature Scale" 1, i.e. lattice units, under its FBm node for several
octaves; :class:`.peers.FastNoise2`) hashes differently: speed only. Rates in millions of samples a second (Ms/s), medians of the runs.
"""

from __future__ import annotations

import sys

import numpy as np

from ..noise import Noise
from .measuring import Timing, repeat, wall
from .peers import FastNoise2, fastnoiselite_perlin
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


def measure_grid_kernel(queue, dim: int, octaves: int, samples: int, repeats: int) -> dict:
    """The direct grid kernel over a grid of about ``samples`` samples, kernel time (device output)."""
    noise = Noise("improved", octaves=octaves, impl="direct", device=queue)
    shape = grid_shape(dim, samples)
    step = tuple(32.0 / (n - 1) for n in shape)
    out = noise.grid(shape, 0.0, step, on_device=True)
    run = lambda: kernel_seconds(noise, lambda: noise.grid(shape, 0.0, step, out=out))  # noqa: E731
    return Timing(repeat(run, repeats), int(np.prod(shape))).rates()


def pyfastnoiselite_rate(points: np.ndarray, octaves: int, repeats: int) -> dict | None:
    """``gen_from_coords`` (one thread) on the leading points, float32 (d, N)."""
    if points.shape[1] == 1:
        return None  # FastNoise Lite has 2D and 3D noise only
    generator = fastnoiselite_perlin(octaves)
    if generator is None:
        return None
    coords = np.ascontiguousarray(points[:PYFASTNOISELITE_LIMIT].T.astype(np.float32))
    return Timing(repeat(lambda: wall(lambda: generator.gen_from_coords(coords)), repeats), coords.shape[1]).rates()


def measure_points(queue, dims, octave_counts, count: int, repeats: int, fastnoise2: str | None,
                   peers: bool = True) -> list[dict]:
    """Every point case: (dim, octaves, input dtype) with ours and the peers' rates (pyfastnoiselite
    where ``peers`` and installed, FastNoise2 where its library is given)."""
    rng = np.random.default_rng(0)
    results = []
    for dim in dims:
        points64 = rng.uniform(-100.0, 100.0, size=(count, dim))
        for octaves in octave_counts:
            noise = Noise("improved", octaves=octaves, device=queue)
            grid = measure_grid_kernel(queue, dim, octaves, count, repeats)
            peer = pyfastnoiselite_rate(points64, octaves, repeats) if peers else None
            fn2 = FastNoise2(fastnoise2, octaves) if fastnoise2 else None
            fn2_points = fn2.points(points64, repeats) if fn2 else None
            fn2_grid = fn2.grid3(count, repeats) if fn2 and dim == 3 else None
            for points in (points64.astype(np.float32), points64):
                out = np.empty(count, np.float32)
                noise.at(points[:1000])
                e2e = Timing(repeat(lambda: wall(lambda: noise.at(points, out=out)), repeats), count).rates()
                kernel = Timing(repeat(lambda: kernel_seconds(noise, lambda: noise.at(points, out=out)), repeats),
                                count).rates()
                row = {"dim": dim, "octaves": octaves, "input": points.dtype.name, "points": count,
                       "impl": noise.impl, "at": e2e, "at_kernel": kernel, "direct_grid_kernel": grid,
                       "pyfastnoiselite": peer, "fastnoise2_points": fn2_points, "fastnoise2_grid": fn2_grid}
                results.append(row)
                print(f"points {dim}D {octaves}oct {points.dtype.name}: at {e2e['median']:.1f} Ms/s, kernel "
                      f"{kernel['median']:.1f}, direct grid kernel {grid['median']:.1f}", file=sys.stderr, flush=True)
    return results


def points_markdown(results: list[dict]) -> str:
    """The point cases as a markdown table."""
    def rate(value) -> str:
        return "-" if value is None else f"{value['median']:.1f}"

    lines = ["", f"## Point sets (Noise.at, {results[0]['points'] if results else 0} random points in "
             "[-100, 100)^d, improved, float32 output; Ms/s)", "",
             "| case | at() end-to-end | at() kernel | direct grid kernel | at / grid | pyfastnoiselite "
             "gen_from_coords | at / pyfastnoiselite | FastNoise2 points | FastNoise2 grid |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        at = r["at"]["median"]
        grid = r["direct_grid_kernel"]["median"]
        peer = r["pyfastnoiselite"]
        ratio = "-" if peer is None else f"{at / peer['median']:.1f}x"
        lines.append(f"| {r['dim']}D {r['octaves']}oct {r['input']} in ({r['impl']}) | {at:.1f} | {rate(r['at_kernel'])} "
                     f"| {grid:.1f} | {at / grid:.2f} | {rate(peer)} | "
                     f"{ratio} | {rate(r['fastnoise2_points'])} | "
                     f"{rate(r['fastnoise2_grid'])} |")
    return "\n".join(lines)

