"""Grid kernel implementations (``impl=``) against the pure-Python reference, and the
bitwise independence of every sample from tiling, run start and work-group decomposition.

Tolerances are :mod:`pyperlin_cl.accuracy`'s, as in the kernel tests.
"""

import pickle

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import reference as R
from pyperlin_cl.accuracy import agreement, max_error, tolerance
from pyperlin_cl.engine import GRID_IMPLS, Engine
from pyperlin_cl.engine import groups
from pyperlin_cl.engine import runs as runs_engine
from pyperlin_cl.engine import runs_tables as runs
from pyperlin_cl.variants import ALL_VARIANTS

DTYPES = ["float32", "float64"]
OCTAVES = {
    "single": dict(octaves=1),
    "fbm3": dict(octaves=3, lacunarity=2.0, gain=0.5, fractal="fbm"),
    "turbulence3": dict(octaves=3, lacunarity=1.9, gain=0.6, fractal="turbulence"),
}
# x steps give about 4 samples a cell at octave 0 (walked as runs) and under 2 from octave
# 2 on (the row's plane table), so both paths of the runs kernels are checked.
GRIDS = {
    1: dict(shape=(150,), origin=(-3.3,), step=(0.23,)),
    2: dict(shape=(4, 30), origin=(1.6, -0.45), step=(0.27, 0.61)),
    3: dict(shape=(2, 3, 21), origin=(0.3, -1.7, 2.2), step=(0.21, 0.53, 0.77)),
}


def make(queue, variant, dtype, impl, octaves="single", **kwargs) -> pn.Noise:
    if dtype == "float64" and not pn.describe(queue.device).fp64:
        pytest.fail("this device has no fp64; select one with PYOPENCL_CTX")
    return pn.Noise(variant, dtype=dtype, impl=impl, device=queue, **OCTAVES[octaves], **kwargs)


def reference_grid(noise: pn.Noise, shape, origin, step, period=None) -> np.ndarray:
    values = R.grid(shape, origin, step, noise.variant, noise.tables, octaves=noise.octaves,
                    lacunarity=noise.lacunarity, gain=noise.gain, mode=noise.fractal, period=period)
    return np.array(values).reshape(shape)


@pytest.mark.parametrize("octaves", sorted(OCTAVES))
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_grid_matches_reference(queue, impl, variant, dim, dtype, octaves):
    noise = make(queue, variant, dtype, impl, octaves)
    grid = GRIDS[dim]
    got = noise.grid(grid["shape"], origin=grid["origin"], step=grid["step"])
    expected = reference_grid(noise, grid["shape"], grid["origin"], grid["step"])
    assert got.dtype == np.dtype(dtype) and got.shape == grid["shape"]
    error = max_error(got, expected)
    assert error <= tolerance(dtype, R.bound(noise.variant, noise.tables, dim)), error


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_periodic_seeded_grid_matches_reference(queue, impl, variant, dim):
    period = (5, 3, 4)
    noise = make(queue, variant, "float32", impl, "fbm3", period=period, seed=7)
    grid = GRIDS[dim]
    got = noise.grid(grid["shape"], origin=grid["origin"], step=grid["step"])
    expected = reference_grid(noise, grid["shape"], grid["origin"], grid["step"], period=period[:dim])
    assert max_error(got, expected) <= tolerance("float32", R.bound(noise.variant, noise.tables, dim))


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("variant", ["improved", "original"])
@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_points_match_reference_and_grid_bitwise(queue, impl, variant, dim):
    """``at`` uses the arithmetic of the Noise's grid kernels: same bits as ``grid`` there."""
    noise = make(queue, variant, "float32", impl, "fbm3")
    points = np.random.default_rng(3).uniform(-20, 20, size=(40, dim))
    expected = [R.fractal(p, noise.variant, noise.tables, octaves=3) for p in points.tolist()]
    assert max_error(noise.at(points), expected) <= tolerance("float32", R.bound(noise.variant, noise.tables, dim))
    grid = GRIDS[dim]
    values = noise.grid(**grid)
    axes = [o + s * np.arange(n) for o, s, n in zip(grid["origin"], grid["step"], reversed(grid["shape"]))]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")  # [z][y][x]
    at_grid = np.stack([m.ravel() for m in reversed(mesh)], axis=1)
    assert np.array_equal(noise.at(at_grid).view(np.uint32), values.ravel().view(np.uint32))


TILE_GRID = dict(shape=(3, 5, 37), origin=(-0.4, 1.3, 7.9), step=(0.11, 0.37, 0.29))
# max_tile_bytes per float32 sample count: 1-sample tiles, odd runs inside a row, part rows,
# odd numbers of whole rows.
TILE_SAMPLES = [1, 7, 23, 37 * 3, 37 * 5 * 2 + 11]


@pytest.mark.parametrize("variant", ["improved", "original"])
@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_tiles_bitwise_equal(queue, impl, variant):
    whole = make(queue, variant, "float32", impl, "fbm3").grid(**TILE_GRID)
    on_device = make(queue, variant, "float32", impl, "fbm3").grid(**TILE_GRID, on_device=True).get()
    assert np.array_equal(whole, on_device)
    strided = np.zeros(TILE_GRID["shape"][:2] + (2 * TILE_GRID["shape"][2],), dtype=np.float32)
    make(queue, variant, "float32", impl, "fbm3").grid(**TILE_GRID, out=strided[:, :, ::2])  # staged copies
    assert np.array_equal(strided[:, :, ::2], whole) and not strided[:, :, 1::2].any()
    for samples in TILE_SAMPLES:
        tiled = make(queue, variant, "float32", impl, "fbm3", max_tile_bytes=4 * samples).grid(**TILE_GRID)
        assert np.array_equal(tiled.view(np.uint32), whole.view(np.uint32)), samples


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_tiles_bitwise_equal_float64_runs(queue, monkeypatch, dim):
    host_split_1d(monkeypatch, dim)
    grid = GRIDS[dim]
    whole = make(queue, "improved", "float64", "runs", "fbm3").grid(**grid)
    for samples in (1, 13):
        tiled = make(queue, "improved", "float64", "runs", "fbm3", max_tile_bytes=8 * samples).grid(**grid)
        assert np.array_equal(tiled.view(np.uint64), whole.view(np.uint64)), samples


RUNS_PATHS = {  # (COHERENT_SAMPLES_PER_CELL, LONG_RUN_SAMPLES_PER_CELL): 0 sets every octave's bit
    "long segments": (0.0, 0.0),
    "two passes": (0.0, 1e30),
    "row table": (1e30, 1e30),
}


def host_split_1d(monkeypatch, dim: int) -> None:
    """1D grids from the host's per-sample tables (the grid1 kernels), not grid1_split."""
    if dim == 1:
        monkeypatch.setattr(Engine, "splits_in_kernel", lambda self, *args: False)


@pytest.mark.parametrize("period", [None, (5, 3, 4)], ids=["aperiodic", "periodic"])
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("variant", ["improved", "original"])
def test_runs_paths_bitwise_equal(queue, monkeypatch, variant, dim, period):
    """Walking long segments, two passes per chunk and the row's plane table give the same bits;
    with a period, its wrap rows (own octave loop, corners looked up one by one) too."""
    host_split_1d(monkeypatch, dim)
    noise = make(queue, variant, "float32", "runs", "fbm3", period=period)
    grid = GRIDS[dim]
    results = {}
    for name, (coherent, long_runs) in RUNS_PATHS.items():
        monkeypatch.setattr(runs, "COHERENT_SAMPLES_PER_CELL", coherent)
        monkeypatch.setattr(runs, "LONG_RUN_SAMPLES_PER_CELL", long_runs)
        results[name] = noise.grid(**grid).view(np.uint32)
    for name, bits in results.items():
        assert np.array_equal(bits, results["row table"]), name
    if period is not None:  # the wrap rows' values are those of the point kernel's lookups
        axes = [o + np.arange(n, dtype=np.float64) * step
                for o, step, n in zip(grid["origin"], grid["step"], reversed(grid["shape"]))]
        mesh = np.meshgrid(*reversed(axes), indexing="ij")  # [z, y, x]: the grid's C order
        points = np.stack([m.ravel() for m in reversed(mesh)], axis=1)
        assert np.array_equal(noise.at(points).view(np.uint32), results["row table"].ravel())


def test_long_rows_cross_chunks(queue):
    """Rows longer than a run chunk: chunk edges cut segments without changing a value."""
    shape, origin, step = (2, 2 * runs.RUN_CHUNK + 37), (0.1, 0.6), (0.013, 0.4)
    direct_noise = make(queue, "improved", "float64", "direct")
    direct = direct_noise.grid(shape, origin=origin, step=step)
    walked = make(queue, "improved", "float64", "runs").grid(shape, origin=origin, step=step)
    assert max_error(direct, walked) <= agreement("float64", R.bound(direct_noise.variant, direct_noise.tables, 2))
    sub = make(queue, "improved", "float64", "runs", max_tile_bytes=8 * 301).grid(shape, origin=origin, step=step)
    assert np.array_equal(sub, walked)


def test_segments_layout():
    cells = np.array([[0, 0, 0, 1, 1, 2, 2, 2, 2, 3, 3],
                      [5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]], dtype=np.int32)
    chunk_first, seg_start, seg_of = runs.segments(cells, 11, 2, chunk=4)
    nchunks = runs.chunk_count(11, 4)
    assert nchunks == 3
    for octave in range(2):
        firsts = chunk_first[octave * (nchunks + 1):(octave + 1) * (nchunks + 1)]
        covered = []
        for c in range(nchunks):
            for s in range(firsts[c], firsts[c + 1]):
                samples = list(range(seg_start[s], seg_start[s + 1]))
                assert samples and len(set(cells[octave, samples])) == 1
                assert all(c * 4 <= i < (c + 1) * 4 for i in samples)
                assert all(seg_of[octave * 11 + i] == s - firsts[c] for i in samples)
                covered += samples
        assert covered == list(range(11))
    # octave 0: cuts at cell changes (3, 5, 9) and chunk edges (4, 8)
    assert seg_start[:7].tolist() == [0, 3, 4, 5, 8, 9, 11]
    assert chunk_first[:4].tolist() == [0, 2, 4, 6]


def test_local_group_fits_the_device():
    per_item = 4 * runs.RUN_CHUNK
    assert runs.local_group(2 * 2**20, 4) == runs.RUN_GROUP  # PoCL's CPU device: 2 MiB
    assert runs.local_group(32768, 4) == 8 and runs.local_group(32768, 8) == 4  # Oclgrind: 32 KiB
    assert runs.local_group(48 * 1024, 4) == 8
    assert runs.local_group(per_item * 4 - 1, 4) == 0
    for local_mem in (2**14, 2**15, 3 * 2**16, 2**21):
        group = runs.local_group(local_mem, 8)
        assert group * per_item * 8 <= local_mem and (group == runs.RUN_GROUP or 2 * group * per_item * 8 > local_mem)
    assert runs.chunk_arrays("edges") == 4 and runs.chunk_arrays("random") == 6
    assert runs.local_group(32768, 4, runs.chunk_arrays("random")) == 4


@pytest.mark.parametrize("dim", [2, 3])
def test_local_and_private_chunk_arrays_bitwise_equal(queue, monkeypatch, dim):
    """Chunk arrays in local memory (the default where they fit) or in private memory."""
    grid = GRIDS[dim]
    local = make(queue, "improved", "float32", "runs", "fbm3")
    monkeypatch.setattr(runs_engine, "local_group", lambda *args: 0)
    private = make(queue, "improved", "float32", "runs", "fbm3")
    assert private.engine.local_group == 0 and ("RUN_LOCAL_GROUP", 0) in private.program.options.macros
    assert np.array_equal(local.grid(**grid).view(np.uint32), private.grid(**grid).view(np.uint32))


@pytest.mark.parametrize("fixed", [False, True], ids=["fitted", "fixed"])
def test_launch_sizes(fixed):
    fixed_shapes = set()
    for work in [(4, 256, 256), (64, 4096), (262144,), (1, 3, 2), (3,), (5, 7, 1), (2, 1, 300)]:
        global_size, local_size = runs.launch_sizes(work, fixed=fixed)
        assert int(np.prod(local_size)) <= runs.RUN_GROUP
        assert int(np.prod(runs.launch_sizes(work, 8, fixed)[1])) <= 8
        assert all(g % l == 0 and g >= n for g, l, n in zip(global_size, local_size, work))
        assert all(g - n < l for g, l, n in zip(global_size, local_size, work))
        fixed_shapes.add(local_size)
    if fixed:  # one work-group shape per launch dimension, whatever the grid (one compile on PoCL)
        assert fixed_shapes == {(runs.RUN_GROUP,), (1, runs.RUN_GROUP), (1, runs.RUN_GROUP, 1)}


@pytest.mark.parametrize("work", [(37,), (64,), (200, 3), (5, 11, 67), (130, 1, 2), (63, 4, 4), (0, 5), (7, 2)])
def test_column_launches_cover_the_grid_once_in_fixed_group_sizes(queue, work):
    """On CPU devices the direct kernels' launches: every work-item of ``work`` exactly once, in
    groups of the COLUMN_GROUPS widths, one launch each at most; elsewhere one launch left to
    the runtime."""
    launches = groups.column_launches(queue.device, work)
    if not groups.fixed_groups(queue.device):
        assert launches == [(work, None, None)]
        return
    covered = np.zeros(work, dtype=np.int32)
    for global_size, local_size, offset in launches:
        assert local_size in {(width, *(1,) * (len(work) - 1)) for width in groups.COLUMN_GROUPS}
        assert all(g % l == 0 for g, l in zip(global_size, local_size))
        start = offset or (0,) * len(work)
        covered[tuple(slice(s, s + g) for s, g in zip(start, global_size))] += 1
    assert np.all(covered == 1) and len({local for _, local, _ in launches}) == len(launches)


def test_octave_masks():
    assert runs.coherent_octaves(0.1, 2.0, 4) == 0b0011  # 10, 5 samples a cell; then 2.5, 1.25
    assert runs.coherent_octaves(-0.25, 2.0, 2) == 0b01  # 4, then 2
    assert runs.coherent_octaves(1.0, 2.0, 3) == 0
    assert runs.long_run_octaves(0.01, 2.0, 4) == 0b0111  # 100, 50, 25 samples a cell; then 12.5
    assert runs.long_run_octaves(1 / 32, 2.0, 4) == 0b0011  # 32, 16; then 8, 4


def test_impl_choice_and_errors(queue):
    assert pn.Noise(device=queue).impl == ("runs" if pn.describe(queue.device).kind == "cpu" else "direct")
    assert pn.Noise(device=queue, impl="direct").impl == "direct"
    with pytest.raises(ValueError, match="impl must be one of"):
        pn.Noise(device=queue, impl="fast")


@pytest.mark.parametrize("impl", ["auto", *GRID_IMPLS])
def test_impl_survives_parameters_and_pickle(queue, impl):
    noise = pn.Noise("original", impl=impl, device=queue)
    assert noise.parameters()["impl"] == impl
    again = pickle.loads(pickle.dumps(noise))
    assert again.impl_requested == impl and again.impl == noise.impl
    assert pn.Noise.from_parameters(noise.parameters(), device=queue).impl == noise.impl


def _decode(code: int) -> tuple[int, int, int]:
    """A 6-bit gradient code (gx | gy << 2 | gz << 4, 2-bit two's complement) as a vector."""
    return tuple(((code >> shift) & 3) - 4 * (((code >> shift) & 2) == 2) for shift in (0, 2, 4))


@pytest.mark.parametrize("seed", [0, 7])
def test_cube_table_holds_each_planes_four_reference_gradients(seed):
    """Entry z0 * 512 + P[X] + y0 holds the reference gradients of the corners
    (X, y0 / y0 + 1, z0 / z0 + 1), in the bit positions the 3D runs kernel reads."""
    tables = pn.Tables.from_seed(seed)
    perm = np.array(tables.perm + tables.perm)
    cube = runs.cube_codes(perm, "edges")
    rng = np.random.default_rng(seed)
    for X, y0, z0 in rng.integers(0, 256, size=(200, 3)):
        entry = int(cube[z0 * 512 + tables.perm[X] + y0])
        corners = {0: (y0, z0), 8: (y0, z0 + 1), 16: (y0 + 1, z0), 24: (y0 + 1, z0 + 1)}
        for bit, (y, z) in corners.items():
            expected = R.edge_gradient(tables, (int(X), int(y) % 256, int(z) % 256))
            assert _decode((entry >> bit) & 63) == tuple(int(c) for c in expected), (X, y0, z0, bit)


def test_hashed_cells_do_the_first_lookup():
    tables = pn.Tables.from_seed(3)
    cells = np.array([0 | 1 << 8, 254 | 255 << 8, 255 | 0 << 8, 17 | 5 << 8], dtype=np.int32)
    hashed = runs.hashed_cells(cells, np.array(tables.perm + tables.perm))
    for cell, h in zip(cells, hashed):
        assert h & 255 == tables.perm[cell & 255] and h >> 8 == tables.perm[cell >> 8]
