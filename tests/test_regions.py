"""Regions of a C-ordered grid: tiles, chunks and slabs cover a shape exactly once, in order."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pyperlin_cl import regions
from pyperlin_cl.regions import MAX_AXIS_LENGTH, Region

SHAPES = [(1,), (7,), (5, 9), (3, 4, 11), (2, 3, 5, 7)]


def coverage(shape, parts) -> np.ndarray:
    """How many of ``parts`` cover each sample of ``shape``."""
    count = np.zeros(shape, dtype=np.int32)
    for part in parts:
        assert all(n > 0 for n in part.shape), part
        count[part.slices] += 1
    return count


def in_c_order(parts) -> bool:
    starts = [part.start for part in parts]
    return starts == sorted(starts)


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("max_samples", [1, 2, 3, 6, 10, 64, 10**9])
def test_tiles_cover_the_shape_exactly_once(shape, max_samples):
    tiles = list(regions.tiles(Region.whole(shape), max_samples))
    assert (coverage(shape, tiles) == 1).all()
    assert in_c_order(tiles)
    assert all(tile.size <= max_samples for tile in tiles)


def test_tiles_of_an_offset_region_stay_inside_it():
    outer = Region((2, 5, 1), (3, 4, 9))
    tiles = list(regions.tiles(outer, 10))
    grid = coverage((6, 10, 11), tiles)
    assert (grid[outer.slices] == 1).all() and grid.sum() == outer.size
    assert tiles[0].start == outer.start
    # a tile indexes the outer region's own array through within()
    block = np.arange(outer.size).reshape(outer.shape)
    pieces = sorted(int(v) for tile in tiles for v in block[tile.within(outer)].ravel())
    assert pieces == list(range(outer.size))


@pytest.mark.parametrize("shape, max_samples, expected", [
    ((4, 6, 8), 10**6, (4, 6, 8)),     # all fits: one block
    ((4, 6, 8), 48, (1, 6, 8)),        # whole rows and planes first
    ((4, 6, 8), 100, (2, 6, 8)),
    ((4, 6, 8), 20, (1, 2, 8)),
    ((4, 6, 8), 5, (1, 1, 5)),         # x cut only when one row does not fit
    ((4, 6, 8), 0, (1, 1, 1)),         # at least one sample
    ((3,), 2, (2,)),
])
def test_block_shape_keeps_fast_axes_whole(shape, max_samples, expected):
    assert regions.block_shape(shape, max_samples) == expected


def test_block_shape_limits_every_axis_to_32_bit_indices():
    block = regions.block_shape((3, 2**33), 2**40)
    assert block == (1, MAX_AXIS_LENGTH)
    assert regions.block_shape((2**32,), 2**40) == (MAX_AXIS_LENGTH,)


@pytest.mark.parametrize("shape, chunk", [((10,), (3,)), ((5, 9), (2, 4)), ((3, 4, 11), (3, 4, 11)),
                                          ((3, 4, 11), (2, 3, 5)), ((4, 4), (8, 8))])
def test_chunks_and_chunk_region_agree_and_clip_at_edges(shape, chunk):
    chunks = list(regions.chunks(shape, chunk))
    assert (coverage(shape, chunks) == 1).all() and in_c_order(chunks)
    counts = [-(-n // c) for n, c in zip(shape, chunk)]
    by_coords = [regions.chunk_region(coords, shape, chunk) for coords in itertools.product(*map(range, counts))]
    assert by_coords == chunks
    last = regions.chunk_region([c - 1 for c in counts], shape, chunk)
    assert last.stop == tuple(shape)
    assert all(s == min(c, n - (k - 1) * c) for s, c, n, k in zip(last.shape, chunk, shape, counts))


def test_chunk_region_of_an_inner_chunk_is_a_full_chunk():
    region = regions.chunk_region((1, 2), (10, 10), (4, 3))
    assert region == Region((4, 6), (4, 3)) and region.slices == (slice(4, 8), slice(6, 9))


@pytest.mark.parametrize("shape", [(5,), (4, 7), (3, 4, 5)])
@pytest.mark.parametrize("thickness", [1, 2, 3, 10])
def test_slabs_cover_each_axis_in_order(shape, thickness):
    for axis in range(len(shape)):
        slabs = list(regions.slabs(shape, axis, thickness))
        assert (coverage(shape, slabs) == 1).all()
        assert [s.start[axis] for s in slabs] == list(range(0, shape[axis], thickness))
        for s in slabs:
            assert all(s.shape[a] == shape[a] for a in range(len(shape)) if a != axis)
        assert slabs[-1].stop[axis] == shape[axis]


def test_slab_and_region_helpers():
    slab = regions.slab((4, 5, 6), 1, 3, thickness=4)
    assert slab == Region((0, 3, 0), (4, 2, 6))  # clipped at the axis end
    assert slab.ndim == 3 and slab.size == 48 and slab.stop == (4, 5, 6)
    assert Region.from_slices(slab.slices) == slab
    assert slab.offset((1, 0, 2)) == Region((1, 3, 2), (4, 2, 6))
    assert Region.whole((2, 3)).size == 6 and Region.whole(()).size == 1
