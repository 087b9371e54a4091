"""Peer libraries on the benchmark's grid spacing: ``noise``, ``pyfastnoiselite``, ``vnoise``.

Each is optional (the ``bench`` extra installs them); a missing one is skipped. Peers run
on the leading part of a case's grid, at most their sample limit, with the same spacing.
"""

from __future__ import annotations

import sys
import time
from typing import Callable

import numpy as np

from .cases import Case, grid_spacing
from .measuring import Timing, repeat, wall


def peer_coordinates(shape: tuple[int, ...], limit: int) -> tuple[list[np.ndarray], int]:
    """Per-axis coordinates (x, y, z order) of the leading part of the grid, at most ``limit`` samples."""
    _, step = grid_spacing(shape)
    sizes_xyz = list(reversed(shape))
    while int(np.prod(sizes_xyz)) > limit and len(sizes_xyz) > 1 and sizes_xyz[-1] > 1:
        sizes_xyz[-1] = max(1, sizes_xyz[-1] // 2)
    if int(np.prod(sizes_xyz)) > limit:
        sizes_xyz[0] = limit
    axes = [np.arange(n) * s for n, s in zip(sizes_xyz, step)]
    return axes, int(np.prod(sizes_xyz))


def peer_noise(dim: int, octaves: int, shape, limit: int, repeats: int) -> dict | None:
    """``noise`` (Perlin's improved noise in C, called per sample from Python)."""
    try:
        import noise
    except ImportError:
        return None
    axes, samples = peer_coordinates(shape, limit)
    function = {1: noise.pnoise1, 2: noise.pnoise2, 3: noise.pnoise3}[dim]
    if dim == 1:
        points = [(x,) for x in axes[0].tolist()]
    elif dim == 2:
        points = [(x, y) for y in axes[1].tolist() for x in axes[0].tolist()]
    else:
        points = [(x, y, z) for z in axes[2].tolist() for y in axes[1].tolist() for x in axes[0].tolist()]

    def run() -> float:
        start = time.perf_counter()
        np.array([function(*p, octaves=octaves) for p in points], dtype=np.float32)
        return time.perf_counter() - start

    return {"samples": samples, **Timing(repeat(run, repeats), samples).rates()}


def fastnoiselite_perlin(octaves: int):
    """A FastNoise Lite Perlin generator in lattice units (frequency 1; fBm at lacunarity 2 and
    gain 0.5 over ``octaves``), or None where ``pyfastnoiselite`` is not installed."""
    try:
        from pyfastnoiselite.pyfastnoiselite import FastNoiseLite, FractalType, NoiseType
    except ImportError:
        return None
    generator = FastNoiseLite()
    generator.noise_type = NoiseType.NoiseType_Perlin
    generator.frequency = 1.0
    if octaves > 1:
        generator.fractal_type = FractalType.FractalType_FBm
        generator.fractal_octaves = octaves
        generator.fractal_lacunarity = 2.0
        generator.fractal_gain = 0.5
    return generator


def peer_pyfastnoiselite(dim: int, octaves: int, shape, limit: int, repeats: int) -> dict | None:
    """``pyfastnoiselite`` Perlin (one thread), bulk ``gen_from_coords`` over the same spacing."""
    if dim == 1:
        return None  # FastNoise Lite has 2D and 3D noise only
    generator = fastnoiselite_perlin(octaves)
    if generator is None:
        return None
    axes, samples = peer_coordinates(shape, limit)
    mesh = np.meshgrid(*reversed(axes), indexing="ij")  # C order [z][y]x
    coords = np.ascontiguousarray(np.stack([m.ravel() for m in reversed(mesh)]).astype(np.float32))
    return {"samples": samples, **Timing(repeat(lambda: wall(lambda: generator.gen_from_coords(coords)), repeats),
                                         samples).rates()}


def peer_vnoise(dim: int, octaves: int, shape, limit: int, repeats: int) -> dict | None:
    """``vnoise`` (vectorised numpy improved noise) on a subgrid (``grid_mode``)."""
    try:
        import vnoise
    except ImportError:
        return None
    axes, samples = peer_coordinates(shape, limit)
    generator = vnoise.Noise()
    if dim == 1:
        run = lambda: generator.noise1(axes[0], octaves=octaves)  # noqa: E731
    elif dim == 2:
        run = lambda: generator.noise2(axes[0], axes[1], octaves=octaves, grid_mode=True)  # noqa: E731
    else:
        run = lambda: generator.noise3(axes[0], axes[1], axes[2], octaves=octaves, grid_mode=True)  # noqa: E731
    return {"samples": samples, **Timing(repeat(lambda: wall(run), repeats), samples).rates()}


#: Each peer's measuring function and its sample limit, in the order of the report's columns.
PEERS: dict[str, tuple[Callable[..., dict | None], int]] = {
    "noise": (peer_noise, 20_000), "pyfastnoiselite": (peer_pyfastnoiselite, 1 << 20),
    "vnoise": (peer_vnoise, 1 << 19),
}


def measure_peers(cases: list[Case], repeats: int) -> dict[str, dict]:
    """Every installed peer for each (dimension, octave count) of ``cases``, keyed ``"3D 4oct"``."""
    peers: dict[str, dict] = {}
    for dim, octaves in sorted({(c.dim, c.octaves) for c in cases}):
        shape = next(c.shape for c in cases if c.dim == dim)
        key = f"{dim}D {octaves}oct"
        peers[key] = {}
        for name, (function, limit) in PEERS.items():
            result = function(dim, octaves, shape, limit, repeats)
            if result is not None:
                peers[key][name] = result
        print(f"peers {key}: " + ", ".join(f"{n} {r['median']:.1f} Ms/s" for n, r in peers[key].items()),
              file=sys.stderr, flush=True)
    return peers
