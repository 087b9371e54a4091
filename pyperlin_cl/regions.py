"""Regions of a C-ordered grid: the one type every tiling, chunking and slicing uses.

A :class:`Region` is a box of sample indices of a grid of ``shape`` ([nw,] [nz,] [ny,] nx),
given in array (C) order: ``start`` and ``shape`` per axis. The engine splits a grid into
device-sized tiles with :func:`tiles`, chunked writers (Dask, Zarr) walk :func:`chunks`,
and slice writers (EXR frames, ``.npy`` slabs) walk :func:`slabs`. A region computed alone
(:meth:`pyperlin_cl.Noise.grid_region`) is bitwise equal to the same box of the whole grid.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Iterator, Sequence

#: Kernel indices along one axis are 32-bit; flat indices are 64-bit.
MAX_AXIS_LENGTH = 2**31 - 1


@dataclass(frozen=True)
class Region:
    """The box ``start[a] <= index[a] < start[a] + shape[a]`` of a grid, axes in C order."""

    start: tuple[int, ...]
    shape: tuple[int, ...]

    @classmethod
    def whole(cls, shape: Sequence[int]) -> "Region":
        """The region covering a grid of ``shape``."""
        return cls((0,) * len(shape), tuple(int(n) for n in shape))

    @classmethod
    def from_slices(cls, slices: Sequence[slice]) -> "Region":
        """The region of a tuple of ``slice(start, stop)`` (step 1, bounds given)."""
        return cls(tuple(int(s.start) for s in slices), tuple(int(s.stop) - int(s.start) for s in slices))

    @property
    def ndim(self) -> int:
        return len(self.shape)

    @property
    def stop(self) -> tuple[int, ...]:
        return tuple(a + n for a, n in zip(self.start, self.shape))

    @property
    def size(self) -> int:
        """Samples in the region (a Python int: no overflow for huge grids)."""
        return math.prod(self.shape)

    @property
    def slices(self) -> tuple[slice, ...]:
        """The region as a tuple of slices, to index the whole grid's array."""
        return tuple(slice(a, b) for a, b in zip(self.start, self.stop))

    def within(self, outer: "Region") -> tuple[slice, ...]:
        """Slices that index this region inside an array holding ``outer``."""
        return tuple(slice(a - o, b - o) for a, b, o in zip(self.start, self.stop, outer.start))

    def offset(self, by: Sequence[int]) -> "Region":
        """The same box moved by ``by`` samples per axis."""
        return Region(tuple(a + b for a, b in zip(self.start, by)), self.shape)

    def split(self, block: Sequence[int]) -> Iterator["Region"]:
        """The blocks of at most ``block`` covering this region, in C order."""
        ranges = [range(a, a + n, b) for a, n, b in zip(self.start, self.shape, block)]
        for starts in itertools.product(*ranges):
            yield Region(tuple(starts),
                         tuple(min(b, a + n - s) for s, b, a, n in zip(starts, block, self.start, self.shape)))


def block_shape(shape: Sequence[int], max_samples: int) -> tuple[int, ...]:
    """The largest C-ordered block of at most ``max_samples`` samples (at least one sample).

    The fastest axis (x) is kept whole when it fits, then y, then z, so most blocks are
    contiguous slabs of the grid's array.
    """
    remaining = max(1, max_samples)
    block = []
    for n in reversed(shape):
        t = max(1, min(n, remaining, MAX_AXIS_LENGTH))
        block.append(t)
        remaining = remaining // t if t == n else 1
    return tuple(reversed(block))


def tiles(region: Region, max_samples: int) -> Iterator[Region]:
    """``region`` split into C-ordered tiles of at most ``max_samples`` samples each."""
    return region.split(block_shape(region.shape, max_samples))


def chunks(shape: Sequence[int], chunk: Sequence[int]) -> Iterator[Region]:
    """The regular chunks of ``chunk`` samples per axis covering ``shape`` (edges clipped), in C order."""
    return Region.whole(shape).split(chunk)


def chunk_region(coords: Sequence[int], shape: Sequence[int], chunk: Sequence[int]) -> Region:
    """The region chunk ``coords`` (chunk indices per axis) covers; edge chunks are clipped."""
    return Region(tuple(i * c for i, c in zip(coords, chunk)),
                  tuple(min(c, n - i * c) for i, c, n in zip(coords, chunk, shape)))


def slab(shape: Sequence[int], axis: int, index: int, thickness: int = 1) -> Region:
    """The region of ``thickness`` samples from ``index`` along array axis ``axis``, whole elsewhere."""
    start = [0] * len(shape)
    size = list(shape)
    start[axis] = index
    size[axis] = min(thickness, shape[axis] - index)
    return Region(tuple(start), tuple(size))


def slabs(shape: Sequence[int], axis: int = 0, thickness: int = 1) -> Iterator[Region]:
    """The slabs of ``thickness`` samples covering ``shape`` along array axis ``axis``, in order."""
    for index in range(0, shape[axis], thickness):
        yield slab(shape, axis, index, thickness)


def chunk_counts(shape: Sequence[int], chunk: Sequence[int]) -> tuple[int, ...]:
    """How many chunks of ``chunk`` samples cover ``shape`` along each axis (0 for an empty axis)."""
    return tuple(-(-int(n) // int(c)) for n, c in zip(shape, chunk))
