"""Host-side split of coordinates into lattice cells and fractions, in float64.

The kernels receive, per axis and octave, a packed cell ``x0 | (x1 << 8)`` (the table
indices of the cell's two corners, period and 256-wrap applied) and the fraction in the
cell. Doing this on the host in float64 keeps float32 kernels exact to float32 rounding of
the fraction, whatever the size of the coordinate: no large float32 value is ever formed.
The arithmetic follows :mod:`pyperlin_cl.reference` operation for operation.

Far from the origin. Every finite coordinate is accepted, and the result is always the
reference noise at that float64 coordinate: finite and inside the documented bound. What
shrinks with distance is the resolution of the fraction, 2**-52 * |c| for an octave's scaled
coordinate c = frequency * x: samples are as precise as float32 arithmetic allows for
|c| < 2**28 (the precise range) and lose one bit of their fraction per doubling beyond.
From |c| >= 2**52 every float64 lies on the lattice or half-way between, and from 2**53 on
every one is a lattice point, where the noise is exactly 0 (+-0.0). A coordinate whose
top-octave product overflows float64 is refused with a ValueError.
"""

from __future__ import annotations

import numpy as np

from ..reference import octave_period
from ..tables import TABLE_SIZE


def split(coordinates: np.ndarray, period: int | None, dtype) -> tuple[np.ndarray, np.ndarray]:
    """Packed corner indices (int32) and fractions (``dtype``) of float64 ``coordinates``.

    The modulo is taken on the float cell (exact for integer-valued floats), so coordinates
    of any finite size are handled without integer overflow.
    """
    cell = np.floor(coordinates)
    fraction = coordinates - cell
    modulus = TABLE_SIZE if period is None else period
    x0 = np.mod(cell, modulus)
    x1 = np.mod(x0 + 1, modulus)
    if period is not None:
        x0 = np.mod(x0, TABLE_SIZE)
        x1 = np.mod(x1, TABLE_SIZE)
    packed = x0.astype(np.int32) | (x1.astype(np.int32) << 8)
    return packed, fraction.astype(dtype)


def axis_tables(origin: float, step: float, start: int, count: int, octaves: int, lacunarity: float,
                period: int | None, dtype) -> tuple[np.ndarray, np.ndarray]:
    """Cells and fractions of grid samples start..start+count-1 on one axis, octave-major.

    Sample i sits at origin + i * step; octave o at lacunarity**o times that.
    """
    index = np.arange(start, start + count, dtype=np.float64)
    base = origin + index * step
    cells = np.empty((octaves, count), dtype=np.int32)
    fractions = np.empty((octaves, count), dtype=dtype)
    for octave in range(octaves):
        coordinates = base if octave == 0 else (lacunarity**octave) * base
        cells[octave], fractions[octave] = split(coordinates, octave_period(period, lacunarity, octave), dtype)
    return cells.ravel(), fractions.ravel()


def point_tables(points: np.ndarray, octaves: int, lacunarity: float, periods, dtype
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Cells and fractions of an (N, d) float64 point set, laid out [octave][axis][point]."""
    n, dim = points.shape
    cells = np.empty((octaves, dim, n), dtype=np.int32)
    fractions = np.empty((octaves, dim, n), dtype=dtype)
    for octave in range(octaves):
        frequency = lacunarity**octave
        for axis in range(dim):
            coordinates = points[:, axis] if octave == 0 else frequency * points[:, axis]
            period = octave_period(periods[axis], lacunarity, octave)
            cells[octave, axis], fractions[octave, axis] = split(coordinates, period, dtype)
    return cells.ravel(), fractions.ravel()


def split_macro(spec) -> tuple[str, int]:
    """The ``SPLIT_MOD256`` build option of a :class:`~pyperlin_cl.engine.base.NoiseSpec`'s programs."""
    return "SPLIT_MOD256", int(wraps_at_table_size(spec.period, spec.lacunarity, spec.octaves))


def split_float32_macro(spec) -> tuple[str, int]:
    """The ``SPLIT_FLOAT32`` build option: float32 points split in float32 (kernels/points_split.cl),
    for float32 output where every axis wraps at 256 and every octave's frequency is a power of
    two (1, or a lacunarity of 2, 4, 8, ...), so that frequency times a float32 coordinate is
    exact in float32 and the split gives the float64 split's cells and fractions."""
    exact = spec.octaves == 1 or is_power_of_two(spec.lacunarity)
    return "SPLIT_FLOAT32", int(np.dtype(spec.dtype) == np.float32 and exact
                                and wraps_at_table_size(spec.period, spec.lacunarity, spec.octaves))


def is_power_of_two(value: float) -> bool:
    """Whether ``value`` is 2**k for an integer k >= 1."""
    mantissa, exponent = np.frexp(value)
    return bool(mantissa == 0.5 and exponent >= 2)


def wraps_at_table_size(period, lacunarity: float, octaves: int) -> bool:
    """Whether the cells of every axis wrap at 256 (the table size) in every octave: no period,
    or one that is 256 at every octave. The kernels' split then takes the modulus as known
    (``-D SPLIT_MOD256=1``: kernels/split.cl)."""
    periods = [] if period is None else list(period)
    return all((octave_period(p, lacunarity, o) or TABLE_SIZE) == TABLE_SIZE
               for p in periods for o in range(octaves))
