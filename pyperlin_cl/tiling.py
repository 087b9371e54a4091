"""Splitting a grid into tiles that fit a device allocation.

Tiles are C-ordered blocks: the fastest axis (x) is kept whole when it fits, then y, then z,
so most tiles are contiguous slabs of the output and copy straight into it.
"""

from __future__ import annotations

import itertools
from typing import Iterator

#: Kernel indices along one axis are 32-bit; flat indices are 64-bit.
MAX_AXIS_LENGTH = 2**31 - 1


def tile_shape(shape: tuple[int, ...], max_elements: int) -> tuple[int, ...]:
    """The largest C-ordered block of at most ``max_elements`` samples (at least one sample)."""
    remaining = max(1, max_elements)
    tile = []
    for n in reversed(shape):
        t = max(1, min(n, remaining, MAX_AXIS_LENGTH))
        tile.append(t)
        remaining = remaining // t if t == n else 1
    return tuple(reversed(tile))


def tiles(shape: tuple[int, ...], tile: tuple[int, ...]) -> Iterator[tuple[slice, ...]]:
    """The blocks of ``tile`` covering ``shape``, in C order, as tuples of slices."""
    ranges = [range(0, n, t) for n, t in zip(shape, tile)]
    for starts in itertools.product(*ranges):
        yield tuple(slice(s, min(s + t, n)) for s, t, n in zip(starts, tile, shape))
