"""Slices of a grid along one named axis, computed one at a time with the bits of the full grid.

Slice ``index`` along ``axis`` of a grid of ``shape`` ([nz,] [ny,] nx) is the one-sample
slab :func:`pyperlin_cl.regions.slab` of that grid, computed by
:meth:`Noise.grid_region`, which places samples by their global index: every slice equals
the matching slice of the full grid bit for bit. :func:`slice_origin` gives the origin of
a one-slice grid holding the same samples (``origin + index * step`` on the slice axis,
the float64 sum the full grid forms for sample ``index``), recorded in EXR headers.
Image layout: a z slice has rows y and columns x; a y slice rows z, columns x; an x slice
rows z, columns y.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..regions import Region, slab
from .formats import AXES  # re-exported here


def array_axis(axis: str, dim: int) -> int:
    """The numpy axis of ``axis`` ("x", "y" or "z") in a C-ordered ([z,] [y,] x) grid of ``dim`` axes."""
    if axis not in AXES[:dim]:
        raise ValueError(f"slice axis must be one of {AXES[:dim]} for a {dim}D grid, got {axis!r}")
    return dim - 1 - AXES.index(axis)


def slice_count(shape: Sequence[int], axis: str) -> int:
    """How many slices ``shape`` has along ``axis``."""
    return shape[array_axis(axis, len(shape))]


def slice_coordinate(origin: Sequence[float], step: Sequence[float], axis: str, index: int) -> float:
    """The world coordinate (lattice units) of slice ``index`` along ``axis``."""
    a = AXES.index(axis)
    return origin[a] + index * step[a]


def slice_origin(origin: Sequence[float], step: Sequence[float], axis: str, index: int) -> tuple[float, ...]:
    """The grid origin (x, y, z order) of the one-sample-thick grid holding slice ``index``."""
    moved = list(origin)
    moved[AXES.index(axis)] = slice_coordinate(origin, step, axis, index)
    return tuple(moved)


def slice_region(shape: Sequence[int], axis: str, index: int) -> Region:
    """The region of slice ``index`` along ``axis`` (an IndexError outside the grid)."""
    numpy_axis = array_axis(axis, len(shape))
    if not 0 <= index < shape[numpy_axis]:
        raise IndexError(f"slice {index} is outside 0..{shape[numpy_axis] - 1} along {axis}")
    return slab(shape, numpy_axis, index)


def slice_grid(noise, shape: Sequence[int], origin: Sequence[float], step: Sequence[float], axis: str,
               index: int) -> np.ndarray:
    """Slice ``index`` along ``axis`` of ``noise.grid(shape, origin, step)`` as a 2D (or 1D) array."""
    region = slice_region(shape, axis, index)
    values = noise.grid_region(tuple(shape), region.slices, tuple(origin), tuple(step))
    return np.take(values, 0, axis=array_axis(axis, len(shape)))
