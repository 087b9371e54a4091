"""Peer libraries on the benchmark's grid spacing: ``noise``, ``pyfastnoiselite``, ``vnoise``;
and FastNoise2 through its C API, for grids (3D and 4D: ``fnGenUniformGrid3D``/``4D``) and point sets.

Each is optional (the ``bench`` extra installs the first three; FastNoise2 is a library the
caller points to); a missing one is skipped, with one line saying how to get it
(:func:`missing_peers`). Peers are timed in rounds with our kernels (:mod:`.against_peers`);
the Python ones run on the leading part of a case's grid, at most their sample limit, with
the same spacing, FastNoise2 on the whole grid.
"""

from __future__ import annotations

import ctypes
import os
import threading
from typing import Callable

import numpy as np

from .cases import grid_spacing
from .measuring import wall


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


def peer_noise(dim: int, octaves: int, shape, limit: int) -> tuple[Callable[[], float], int] | None:
    """``noise`` (Perlin's improved noise in C, called per sample from Python): a timer and its samples."""
    try:
        import noise
    except ImportError:
        return None
    if dim not in (1, 2, 3):
        return None  # noise has 1D to 3D Perlin noise
    axes, samples = peer_coordinates(shape, limit)
    function = {1: noise.pnoise1, 2: noise.pnoise2, 3: noise.pnoise3}[dim]
    if dim == 1:
        points = [(x,) for x in axes[0].tolist()]
    elif dim == 2:
        points = [(x, y) for y in axes[1].tolist() for x in axes[0].tolist()]
    else:
        points = [(x, y, z) for z in axes[2].tolist() for y in axes[1].tolist() for x in axes[0].tolist()]
    return (lambda: wall(lambda: np.array([function(*p, octaves=octaves) for p in points], dtype=np.float32)),
            samples)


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


class FastNoise2:
    """FastNoise2's C API through ctypes: its Perlin node in lattice units ("Feature Scale" 1; 100
    by default), under its FBm node (lacunarity 2, gain 0.5) for several octaves. Calls are
    split over ``threads`` threads (ctypes releases the GIL; FastNoise2 itself runs on one)."""

    def __init__(self, path: str, octaves: int = 1, threads: int | None = None) -> None:
        lib = self.lib = ctypes.CDLL(path)
        self.threads = threads or os.cpu_count() or 1
        f, i, p = ctypes.c_float, ctypes.c_int, ctypes.c_void_p
        lib.fnGetMetadataName.restype = ctypes.c_char_p
        lib.fnNewFromMetadata.restype = p
        lib.fnNewFromMetadata.argtypes = [i, ctypes.c_uint]
        lib.fnSetVariableFloat.argtypes = [p, i, f]
        lib.fnSetVariableIntEnum.argtypes = [p, i, i]
        lib.fnSetHybridFloat.argtypes = [p, i, f]
        lib.fnSetNodeLookup.argtypes = [p, i, p]
        names = {lib.fnGetMetadataName(k).decode(): k for k in range(lib.fnGetMetadataCount())}
        self.perlin = lib.fnNewFromMetadata(names["Perlin"], 0xFFFFFFFF)
        if not lib.fnSetVariableFloat(self.perlin, 0, 1.0):  # "Feature Scale"
            raise RuntimeError(f"{path}: cannot set the Perlin node's feature scale")
        self.node = self.perlin
        if octaves > 1:
            self.node = lib.fnNewFromMetadata(names["FractalFBm"], 0xFFFFFFFF)
            # variables 0 "Octaves" and 1 "Lacunarity", hybrid 0 "Gain", lookup 0 "Source"
            if not (lib.fnSetVariableIntEnum(self.node, 0, octaves) and lib.fnSetVariableFloat(self.node, 1, 2.0)
                    and lib.fnSetHybridFloat(self.node, 0, 0.5) and lib.fnSetNodeLookup(self.node, 0, self.perlin)):
                raise RuntimeError(f"{path}: cannot set up the FractalFBm node")
        lib.fnGenPositionArray3D.argtypes = [p, p, i, p, p, p, f, f, f, i, p]
        lib.fnGenPositionArray2D.argtypes = [p, p, i, p, p, f, f, i, p]
        lib.fnGenUniformGrid3D.argtypes = [p, p, f, f, f, i, i, i, f, f, f, i, p]
        lib.fnGenUniformGrid4D.argtypes = [p, p, f, f, f, f, i, i, i, i, f, f, f, f, i, p]

    def in_threads(self, calls: list[Callable[[], object]]) -> None:
        """Run ``calls`` on as many threads, and wait for them all."""
        workers = [threading.Thread(target=c) for c in calls]
        for worker in workers:
            worker.start()
        for worker in workers:
            worker.join()

    def points_call(self, points: np.ndarray) -> Callable[[], None] | None:
        """A call that evaluates (N, 2) or (N, 3) ``points`` (as float32 columns); None in 1D."""
        dim = points.shape[1]
        if dim == 1:
            return None
        columns = [np.ascontiguousarray(points[:, a], dtype=np.float32) for a in range(dim)]
        out = np.empty(len(points), np.float32)
        bounds = np.linspace(0, len(out), self.threads + 1).astype(int)

        def part(start: int, stop: int) -> Callable[[], None]:
            at = [c[start:].ctypes.data for c in columns]
            target = out[start:].ctypes.data
            if dim == 3:
                return lambda: self.lib.fnGenPositionArray3D(self.node, target, stop - start, *at, 0.0, 0.0, 0.0,
                                                             1337, None)
            return lambda: self.lib.fnGenPositionArray2D(self.node, target, stop - start, *at, 0.0, 0.0, 1337, None)
        calls = [part(a, b) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]

        def call() -> None:
            self.in_threads(calls)
            call.arrays = (columns, out)  # the memory the calls point into lives as long as the call
        call.arrays = (columns, out)
        return call

    def grid_call(self, shape: tuple[int, ...]) -> Callable[[], None]:
        """A call that fills a 3D (nz, ny, nx) or 4D (nw, nz, ny, nx) grid on the benchmark's spacing
        (:func:`~.cases.grid_spacing`, from 0), its slowest axis split over the threads."""
        if len(shape) not in (3, 4):
            raise ValueError(f"FastNoise2 uniform grids here are 3D or 4D, got shape {shape}")
        out = np.empty(shape, np.float32)
        _, step = grid_spacing(shape)
        sizes = tuple(reversed(shape))                     # x, y, z[, w]
        bounds = np.linspace(0, shape[0], self.threads + 1).astype(int)

        def part(start: int, stop: int) -> Callable[[], None]:
            target = out[start:].ctypes.data
            if len(shape) == 3:
                return lambda: self.lib.fnGenUniformGrid3D(self.node, target, 0, 0, start * step[2], *sizes[:2],
                                                           stop - start, *step, 1337, None)
            return lambda: self.lib.fnGenUniformGrid4D(self.node, target, 0, 0, 0, start * step[3], *sizes[:3],
                                                       stop - start, *step, 1337, None)
        calls = [part(a, b) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]

        def call() -> None:
            self.in_threads(calls)
        call.out = out  # the memory the calls write lives as long as the call
        return call


def peer_pyfastnoiselite(dim: int, octaves: int, shape, limit: int) -> tuple[Callable[[], float], int] | None:
    """``pyfastnoiselite`` Perlin (one thread), bulk ``gen_from_coords`` over the same spacing."""
    if dim not in (2, 3):
        return None  # FastNoise Lite has 2D and 3D noise only
    generator = fastnoiselite_perlin(octaves)
    if generator is None:
        return None
    axes, samples = peer_coordinates(shape, limit)
    mesh = np.meshgrid(*reversed(axes), indexing="ij")  # C order [z][y]x
    coords = np.ascontiguousarray(np.stack([m.ravel() for m in reversed(mesh)]).astype(np.float32))
    return lambda: wall(lambda: generator.gen_from_coords(coords)), samples


def peer_vnoise(dim: int, octaves: int, shape, limit: int) -> tuple[Callable[[], float], int] | None:
    """``vnoise`` (vectorised numpy improved noise) on a subgrid (``grid_mode``)."""
    if dim not in (1, 2, 3):
        return None  # vnoise has 1D to 3D noise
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
    return lambda: wall(run), samples


#: Each Python peer's timer maker, its sample limit, its module, and the dimensions it has.
PEERS: dict[str, tuple[Callable[..., tuple[Callable[[], float], int] | None], int, str, tuple[int, ...]]] = {
    "noise": (peer_noise, 20_000, "noise", (1, 2, 3)),
    "pyfastnoiselite": (peer_pyfastnoiselite, 1 << 20, "pyfastnoiselite", (2, 3)),
    "vnoise": (peer_vnoise, 1 << 19, "vnoise", (1, 2, 3)),
}
#: FastNoise2's thread counts in the grid table, and the dimensions of its uniform grids.
FASTNOISE2_THREADS = (1, 2)
FASTNOISE2_DIMS = (3, 4)


def fastnoise2_name(threads: int) -> str:
    return f"FastNoise2 {threads} thread{'s' if threads > 1 else ''}"


#: The report's peer columns: :data:`PEERS`, then FastNoise2 at each thread count.
PEER_COLUMNS = (*PEERS, *(fastnoise2_name(t) for t in FASTNOISE2_THREADS))


def missing_peers(fastnoise2: str | None) -> dict[str, str]:
    """One line per peer that cannot be measured here, saying how to get it."""
    import importlib
    import importlib.util
    lines = {}
    for name, (_, _, module, _) in PEERS.items():
        if importlib.util.find_spec(module) is None:
            lines[name] = (f"{name}: not installed (pip install {name}, or all peers: "
                           "pip install 'pyperlin-cl[bench]')")
            continue
        try:
            importlib.import_module(module)
        except ImportError as error:  # installed, but something it imports is not
            lines[name] = f"{name}: installed but does not import ({error}): install what it names"
    if fastnoise2 is None:
        lines["FastNoise2"] = ("FastNoise2: not measured (build libFastNoise.so from FastNoise2 v1.1.1, see "
                               "docs/benchmarks.md, and give --fastnoise2 PATH/libFastNoise.so)")
    return lines


def peer_timers(dim: int, octaves: int, shape: tuple[int, ...], fastnoise2: str | None,
                python_peers: bool = True) -> dict[str, tuple[Callable[[], float], int]]:
    """Each available peer's timer on the grid ``shape`` (Python peers on a part of it, at most
    their sample limit; FastNoise2 on the whole grid, 3D and 4D) and its samples."""
    timers = {}
    if python_peers:
        for name, (make, limit, _, dims) in PEERS.items():
            made = make(dim, octaves, shape, limit) if dim in dims else None
            if made is not None:
                timers[name] = made
    if fastnoise2 and dim in FASTNOISE2_DIMS:
        for threads in FASTNOISE2_THREADS:
            call = FastNoise2(fastnoise2, octaves, threads=threads).grid_call(shape)
            timers[fastnoise2_name(threads)] = (lambda c=call: wall(c)), int(np.prod(shape))
    return timers
