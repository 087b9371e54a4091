"""Cutting the x axis of a grid tile into runs of samples that share a lattice cell.

The ``runs`` grid kernels give one work-item a chunk of a row (``RUN_CHUNK`` samples along
x) and walk it segment by segment: a segment is a maximal run of consecutive samples in the
same lattice cell, also cut at chunk boundaries. Per segment the kernel hashes the cell's
corners once; per sample it does only arithmetic.

Layout (per octave, concatenated over octaves, int32):

* ``seg_start``: the first sample of every segment, then ``nx`` (so segment ``s`` covers
  ``seg_start[s] .. seg_start[s + 1] - 1``);
* ``chunk_first[o * (nchunks + 1) + c]``: the index in ``seg_start`` of chunk ``c``'s first
  segment in octave ``o`` (entry ``nchunks`` points at that octave's closing ``nx``).
"""

from __future__ import annotations

import numpy as np

from ..tables import EDGE_GRADIENTS
from .groups import rounded_up

#: Samples along x that one work-item of a ``runs`` kernel walks.
RUN_CHUNK = 256


#: Work-items per work-group of the runs kernels (at most). Each holds four or six arrays of
#: RUN_CHUNK cell constants (:func:`chunk_arrays`): in local memory where the device has room
#: for a group's (:func:`local_group`), else in private memory, which PoCL keeps per work-item
#: of a group on a worker thread's stack: small groups keep that far below the stack size.
RUN_GROUP = 64


def chunk_arrays(gradients: str, derivatives: int = 0) -> int:
    """Chunk arrays per work-item of the runs kernels: four, and two more for the random
    gradient set's 3D row tables (as the kernels declare them: kernels/runs.cl; the ridged
    sum's array of previous signals is always private); with derivatives, those of the 3D kernel
    (kernels/runs_derivatives.cl: CHUNK_ARRAYS): two per field for its plane tables (fields value,
    y, z and for the Hessian yy, zz, yz; four per field at order 1, where the same arrays hold
    the segments' cell constants) and one accumulator per component (4, or 10 with the Hessian)."""
    if derivatives:  # order 1: four per field, the segments' cell constants (the plane tables share them)
        return 4 * 3 + 4 if derivatives == 1 else 2 * 6 + 10
    return 4 if gradients == "edges" else 6


#: Chunk arrays the 3D curl kernel holds besides the derivative kernel's (kernels/runs.cl:
#: RUN_HELD, the partials kept from one potential to the next).
CURL_HELD_ARRAYS = 2


def local_group(local_mem_bytes: int, itemsize: int, arrays: int = 4) -> int:
    """Work-items per group whose chunk arrays fit the device's local memory: the largest
    power of two up to RUN_GROUP, or 0 when not even one fits (the arrays stay private).

    Local arrays are the faster on PoCL's CPU device: the kernels' gathers take 32-bit offsets
    from one base (figures: docs/benchmarks.md, Engine notes)."""
    per_item = arrays * RUN_CHUNK * itemsize
    group = RUN_GROUP
    while group and group * per_item > local_mem_bytes:
        group //= 2
    return group


def launch_sizes(work: tuple[int, ...], group: int = RUN_GROUP, fixed: bool = False
                 ) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """(global, local) sizes for ``work`` = (chunks, [ny, [nz]]), global sizes rounded up (the
    kernels skip the excess). ``fixed`` (CPU devices, :mod:`.groups`): one shape whatever the
    grid's, ``group`` work-items along the first axis of rows (along the chunks in 1D). Otherwise
    groups of at most ``group`` work-items fitted to the grid (x chunks first, then rows)."""
    if fixed:
        local = (group,) if len(work) == 1 else (1, group) + (1,) * (len(work) - 2)
        return rounded_up(work, local), local
    local, budget = [], group
    for n in work:
        size = 1
        while size * 2 <= min(n, budget):
            size *= 2
        local.append(size)
        budget //= size
    return rounded_up(work, tuple(local)), tuple(local)


def chunk_count(nx: int, chunk: int = RUN_CHUNK) -> int:
    """How many chunks (work-items along x) cover ``nx`` samples."""
    return -(-nx // chunk)


def segments(cells: np.ndarray, nx: int, octaves: int, chunk: int = RUN_CHUNK
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(chunk_first, seg_start, seg_of)`` for octave-major packed cells of ``nx`` samples per octave.

    ``seg_of[o * nx + i]`` is the index of sample i's segment among its chunk's segments.
    """
    cells = np.asarray(cells).reshape(octaves, nx)
    nchunks = chunk_count(nx, chunk)
    boundaries = np.arange(nchunks + 1, dtype=np.int64) * chunk
    boundaries[-1] = nx
    starts, firsts = [], []
    seg_of = np.empty((octaves, nx), dtype=np.int32)
    offset = 0
    for octave in range(octaves):
        row = cells[octave]
        cut = np.empty(nx, dtype=bool)
        cut[0] = True
        np.not_equal(row[1:], row[:-1], out=cut[1:])
        cut[::chunk] = True
        first_samples = np.flatnonzero(cut)
        chunk_firsts = np.searchsorted(first_samples, boundaries)
        segment = np.cumsum(cut) - 1
        seg_of[octave] = segment - np.repeat(chunk_firsts[:-1], np.diff(boundaries))
        firsts.append(chunk_firsts + offset)
        starts.append(first_samples)
        starts.append(np.array([nx]))
        offset += first_samples.size + 1
    return (np.concatenate(firsts).astype(np.int32), np.concatenate(starts).astype(np.int32), seg_of.ravel())


def hashed_cells(cells: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """Packed cells ``x0 | x1 << 8`` with the first hash done: ``P[x0] | P[x1] << 8``.

    The 2D and 3D ``runs`` kernels read x cells in this form (one dependent table lookup
    fewer per cell). P is a permutation, so distinct cells stay distinct.
    """
    cells = np.asarray(cells, dtype=np.int32)
    p = np.asarray(perm, dtype=np.int32)[:256]
    return p[cells & 255] | (p[cells >> 8] << 8)


def paired_perm(perm: np.ndarray) -> np.ndarray:
    """``P[i] | P[i + 1] << 16`` for the doubled permutation (index taken mod 512, int32)."""
    p = np.asarray(perm, dtype=np.int64)
    return (p | (np.roll(p, -1) << 16)).astype(np.int32)


def folded_gradients(perm: np.ndarray, gradients: str, dim: int, table: np.ndarray, dtype) -> np.ndarray:
    """Gradient per partial hash, with the last permutation lookups folded in (512 entries).

    The ``runs`` kernels read one entry per lattice corner, indexed by what the reference
    hashes last: 3D ``P[P[X]+Y]+Z``, 2D ``P[X]+Y``, 1D ``X`` (all in 0..511, the doubled
    range, where the tables repeat every 256).

    * ``random``: the table's own values (``dtype``), 3D rows padded to 4 components; nothing
      is rounded differently from the reference.
    * ``edges``: the edge vector (components -1, 0, 1, exact in any float type) as a code
      ``gx | gy << 2 | gz << 4`` of 2-bit two's complement fields, stored with the next entry's code as
      ``code[i] | code[i + 1] << 8`` (int32), so two corners cost one load.

    ``perm`` is the doubled permutation (512 entries), ``table`` the doubled random-gradient
    table (512 x dim); edge vectors are :data:`pyperlin_cl.tables.EDGE_GRADIENTS`.
    """
    index = np.arange(2 * 256)
    p = np.asarray(perm, dtype=np.int64)
    if gradients == "edges":
        codes = edge_codes(perm, dim)
        return (codes | (np.roll(codes, -1) << 8)).astype(np.int32)
    rows = np.asarray(table, dtype=np.float64).reshape(2 * 256, dim)
    vectors = {3: rows[index], 2: rows[p[index]], 1: rows[p[index]]}[dim]
    width = 4 if dim == 3 else dim
    folded = np.zeros((2 * 256, width), dtype=dtype)
    folded[:, :dim] = vectors
    return folded.ravel()


def edge_codes(perm: np.ndarray, dim: int) -> np.ndarray:
    """The 6-bit code ``gx | gy << 2 | gz << 4`` (2-bit two's complement) of the edge gradient
    at every partial hash 0..511 (3D ``P[P[X]+Y]+Z``, 2D ``P[X]+Y``, 1D ``X``; int64)."""
    index = np.arange(2 * 256)
    p = np.asarray(perm, dtype=np.int64)
    hashed = {3: p[index], 2: p[p[index]], 1: p[p[p[index]]]}[dim]
    vectors = np.asarray(EDGE_GRADIENTS, dtype=np.int64)[hashed & 15] & 3
    return vectors[:, 0] | (vectors[:, 1] << 2) | (vectors[:, 2] << 4)


def cube_codes(perm: np.ndarray, gradients: str) -> np.ndarray:
    """The codes of the four corners (y0/y1 x z0/z1) of a lattice plane, in one int32 each.

    Entry ``z0 * 512 + i`` (``i = P[X] + y0`` in 0..511) holds, for b0 = P[i] and
    b1 = P[i + 1], the codes (:func:`edge_codes`, 3D) at b0 + z0, b0 + z0 + 1, b1 + z0 and
    b1 + z0 + 1 in bits 0, 8, 16 and 24: on rows with y1 = y0 + 1 and z1 = z0 + 1 (all rows
    but a period's wrap rows), the 3D ``runs`` kernels read a plane's four gradients with
    one load (512 KiB, the cache-friendly way round: one row reads one 2 KiB slice). The
    random-gradient set does not use it (one placeholder entry).
    """
    if gradients != "edges":
        return np.zeros(1, dtype=np.int32)
    codes = edge_codes(perm, 3)
    p = np.asarray(perm, dtype=np.int64)
    i = np.arange(2 * 256)
    b0, b1 = p[i], p[(i + 1) % (2 * 256)]
    z0 = np.arange(256)[:, None]
    cube = codes[b0 + z0] | (codes[b0 + z0 + 1] << 8) | (codes[b1 + z0] << 16) | (codes[b1 + z0 + 1] << 24)
    return cube.astype(np.int32).ravel()


#: An octave is computed segment by segment when its cells hold at least this many samples
#: along x (``coherent``); sparser octaves build the row's table of all 256 planes (rows
#: whose y and z corners are not neighbours: the cell constants per sample).
COHERENT_SAMPLES_PER_CELL = 3.0
#: From this many samples a cell on, segments are walked one by one (``long_runs``): each
#: is long enough for a vectorised loop of its own.
LONG_RUN_SAMPLES_PER_CELL = 16.0
#: The same for the derivative kernels (their sparser segmented octaves take one flat loop
#: over the chunk). Lower than for the values since their segment loops run whole vectors with
#: a masked remainder on CPUs (``-D SEGMENT_LOOP_HINTS``, kernels/runs_derivatives.cl), so a
#: short segment costs little more than its samples (figures: docs/benchmarks.md, Engine notes).
FIELD_LONG_RUN_SAMPLES_PER_CELL = 4.0


def octave_mask(step_x: float, lacunarity: float, octaves: int, samples_per_cell: float) -> int:
    """Bit o set when octave o has at least ``samples_per_cell`` samples a cell along x.

    Depends only on the grid's step and the fractal settings, never on the tile, so every
    tile of a grid takes the same path (and all paths give the same values anyway).
    """
    mask = 0
    for octave in range(octaves):
        cells_per_sample = abs(step_x) * lacunarity**octave
        if cells_per_sample * samples_per_cell <= 1.0:
            mask |= 1 << octave
    return mask


def coherent_octaves(step_x: float, lacunarity: float, octaves: int) -> int:
    """The octaves with at least ``COHERENT_SAMPLES_PER_CELL`` samples a cell (bit mask)."""
    return octave_mask(step_x, lacunarity, octaves, COHERENT_SAMPLES_PER_CELL)


def field_segment_octaves(step_x: float, lacunarity: float, octaves: int) -> int:
    """The octaves the derivative kernels take by segments (bit mask): those with at
    least one sample a cell. A row table costs 256 planes per field per chunk, however short
    the row; segments two per cell spanned, so at most as many from one sample a cell on and
    fewer on rows shorter than a chunk (docs/benchmarks.md, Engine notes)."""
    return octave_mask(step_x, lacunarity, octaves, 1.0)


def field_long_run_octaves(step_x: float, lacunarity: float, octaves: int) -> int:
    """The octaves the derivative kernels walk one segment at a time (bit mask; the other
    segmented octaves take two passes, kernels/runs_derivatives.cl: per_segment_fields):
    those with at least ``FIELD_LONG_RUN_SAMPLES_PER_CELL`` samples a cell."""
    return octave_mask(step_x, lacunarity, octaves, FIELD_LONG_RUN_SAMPLES_PER_CELL)


def long_run_octaves(step_x: float, lacunarity: float, octaves: int) -> int:
    """The octaves with at least ``LONG_RUN_SAMPLES_PER_CELL`` samples a cell (bit mask)."""
    return octave_mask(step_x, lacunarity, octaves, LONG_RUN_SAMPLES_PER_CELL)
