"""4D noise (x, y, z, w): grids and points of both implementations against the 4D reference,
lattice zeros, exact periods on all four axes, at() == grid() bitwise, tiling, regions,
Dask/Zarr, user tables and bad input."""

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import accuracy
from pyperlin_cl.variants import ALL_VARIANTS
from reference_values import reference_grid, reference_points

DTYPES = ["float32", "float64"]
IMPLS = ["direct", "runs"]
SHAPE = (3, 4, 5, 23)  # (nw, nz, ny, nx): 1380 samples
ORIGIN = (-3.7, 1.15, -0.4, 2.3)  # x, y, z, w
STEP = (0.31, 0.47, 0.59, 0.43)
PERIOD = (5, 6, 7, 3)
variants = pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
dtypes = pytest.mark.parametrize("dtype", DTYPES)
impls = pytest.mark.parametrize("impl", IMPLS)


def _mesh_points(shape, origin, step):
    """Columns x, y, z, w of every sample of a 4D grid, in the grid's C order."""
    axes = [origin[a] + np.arange(n) * step[a] for a, n in enumerate(reversed(shape))]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")
    return np.stack([m.ravel() for m in reversed(mesh)], axis=1)


def _check_close(noise, got, expected):
    error = accuracy.max_error(got, expected)
    assert error <= accuracy.noise_tolerance(noise, 4)
    if noise.dtype == np.float64:
        assert error <= 1e-12


@variants
@impls
@pytest.mark.parametrize("dtype, fractal, period", [("float32", "fbm", PERIOD), ("float64", "fbm", PERIOD),
                                                    ("float64", "turbulence", None)])
def test_grid_4d_matches_reference(queue, variant, dtype, impl, fractal, period):
    noise = pn.Noise(variant, dtype=dtype, impl=impl, octaves=3, lacunarity=2.0, gain=0.5, fractal=fractal,
                     period=period, device=queue)
    grid = noise.grid(SHAPE, ORIGIN, STEP)
    assert grid.shape == SHAPE and grid.dtype == np.dtype(dtype)
    _check_close(noise, grid, reference_grid(noise, SHAPE, ORIGIN, STEP))


@variants
@dtypes
@impls
@pytest.mark.parametrize("tables", ["default", "seed"])
def test_points_4d_match_reference(queue, variant, dtype, impl, tables):
    seed = 12345 if tables == "seed" else None
    noise = pn.Noise(variant, seed=seed, dtype=dtype, impl=impl, octaves=3, device=queue)
    points = np.random.default_rng(7).uniform(-300, 300, size=(1000, 4))
    _check_close(noise, noise.at(points), reference_points(noise, points))


@impls
@dtypes
def test_user_4d_gradients(queue, impl, dtype):
    g4 = np.random.default_rng(2).normal(size=(256, 4))
    noise = pn.Noise("original", perm=np.random.default_rng(3).permutation(256), gradients={4: g4},
                     dtype=dtype, impl=impl, octaves=3, device=queue)
    assert np.array_equal(np.array(noise.tables.g4), g4)
    points = np.random.default_rng(4).uniform(-40, 40, size=(500, 4))
    _check_close(noise, noise.at(points), reference_points(noise, points))
    params = noise.parameters()
    assert np.array_equal(pn.Noise.from_parameters(params, device=queue).at(points), noise.at(points))


@variants
@dtypes
@impls
def test_at_equals_grid_bitwise_4d(queue, variant, dtype, impl):
    noise = pn.Noise(variant, dtype=dtype, impl=impl, octaves=3, period=PERIOD, device=queue)
    grid = noise.grid(SHAPE, ORIGIN, STEP)
    points = _mesh_points(SHAPE, ORIGIN, STEP)
    assert np.array_equal(grid.ravel(), noise.at(points))  # split in the kernel where the device has fp64
    assert np.array_equal(grid.ravel(), noise.at(np.asfortranarray(points)))  # strided input
    split_in_kernel = noise.engine.point_sets.in_kernel
    noise.engine.point_sets.in_kernel = False  # the host split
    try:
        # every device: the host split pads its launch to whole work-groups (groups.whole_groups)
        assert np.array_equal(grid.ravel(), noise.at(points))
    finally:
        noise.engine.point_sets.in_kernel = split_in_kernel
    # float32 points: the grid of the same float32 coordinates
    coarse = noise.grid((2, 2, 3, 8), origin=(0.5, -1.25, 2.0, 0.75), step=0.375)
    points32 = _mesh_points((2, 2, 3, 8), (0.5, -1.25, 2.0, 0.75), (0.375,) * 4).astype(np.float32)
    assert np.array_equal(coarse.ravel(), noise.at(points32))


@variants
@dtypes
@impls
def test_lattice_points_give_zero_4d(queue, variant, dtype, impl):
    noise = pn.Noise(variant, dtype=dtype, impl=impl, seed=9, octaves=3, device=queue)
    grid = noise.grid((3, 4, 5, 40), origin=(-7, 3, -2, 11), step=1.0)  # every octave on the lattice too
    assert np.all(grid == 0.0)


@variants
@dtypes
@impls
def test_period_repeats_exactly_on_all_four_axes(queue, variant, dtype, impl):
    noise = pn.Noise(variant, dtype=dtype, impl=impl, period=PERIOD, octaves=3, device=queue)
    step = (0.375, 0.625, 0.5, 0.25)  # dyadic: origin + period stays exact in float64
    origin = (-5.125, 2.25, -1.5, 0.875)
    base = noise.grid((4, 3, 5, 17), origin, step)
    for axis in range(4):
        for shift in (PERIOD[axis], -2 * PERIOD[axis]):
            shifted = list(origin)
            shifted[axis] += shift
            assert np.array_equal(base, noise.grid((4, 3, 5, 17), tuple(shifted), step))
    # a scalar period applies to w as well
    scalar = pn.Noise(variant, dtype=dtype, impl=impl, period=4, octaves=3, device=queue)
    assert scalar.period == (4, 4, 4, 4)
    assert np.array_equal(scalar.grid((3, 2, 2, 9), origin, step),
                          scalar.grid((3, 2, 2, 9), origin[:3] + (origin[3] + 8,), step))


@variants
@impls
@pytest.mark.parametrize("tile_samples", [1, 7, 300])
def test_tiling_never_changes_a_value_4d(queue, variant, impl, tile_samples):
    kwargs = dict(dtype="float32", impl=impl, octaves=3, period=PERIOD, device=queue)
    whole = pn.Noise(variant, **kwargs).grid(SHAPE, ORIGIN, STEP)
    tiled = pn.Noise(variant, max_tile_bytes=tile_samples * 4, **kwargs).grid(SHAPE, ORIGIN, STEP)
    assert np.array_equal(whole, tiled)


@impls
def test_grid_region_and_device_output_4d(queue, impl):
    noise = pn.Noise(impl=impl, octaves=3, device=queue)
    whole = noise.grid(SHAPE, ORIGIN, STEP)
    region = (slice(1, 3), slice(0, 3), slice(2, 5), slice(5, 20))
    assert np.array_equal(noise.grid_region(SHAPE, region, ORIGIN, STEP), whole[region])
    assert np.array_equal(noise.grid(SHAPE, ORIGIN, STEP, on_device=True).get(), whole)


def test_dask_and_zarr_4d(queue, tmp_path):
    zarr = pytest.importorskip("zarr")
    pytest.importorskip("dask")
    from pyperlin_cl.io.zarr_layout import open_noise_array
    noise = pn.Noise(octaves=3, device=queue)
    whole = noise.grid(SHAPE, ORIGIN, STEP)
    lazy = noise.to_dask(SHAPE, ORIGIN, STEP, chunks=(2, 3, 2, 8))
    assert lazy.shape == SHAPE
    assert np.array_equal(lazy.compute(scheduler="sync"), whole)
    noise.to_zarr(tmp_path / "v.zarr", SHAPE, ORIGIN, STEP, chunks=(1, 2, 3, 10), progress=False)
    array = open_noise_array(tmp_path / "v.zarr")
    assert array.metadata.dimension_names == ("w", "z", "y", "x")
    assert np.array_equal(array[...], whole)
    group = zarr.open_group(tmp_path / "v.zarr", mode="r")
    assert np.array_equal(group["w"][...], ORIGIN[3] + np.arange(SHAPE[0]) * STEP[3])
    ome_axes = group.attrs["ome"]["multiscales"][0]["axes"]
    assert [(a["name"], a["type"]) for a in ome_axes] == [("w", "time"), ("z", "space"), ("y", "space"), ("x", "space")]


@pytest.mark.parametrize("kwargs, match", [
    (dict(shape=(2, 2, 2, 2, 2)), r"shape must have 1 to 4 entries"),
    (dict(shape=(2, 2, 2, 2), origin=(0, 0, 0)), r"origin must have 4 values"),
    (dict(shape=(2, 2, 2, 2), step=(1, 1, 1, 1, 1)), r"step must have 4 values"),
])
def test_bad_4d_grid_arguments(queue, kwargs, match):
    with pytest.raises(ValueError, match=match):
        pn.Noise(device=queue).grid(**kwargs)


def test_bad_4d_points_and_period(queue):
    noise = pn.Noise(device=queue)
    with pytest.raises(ValueError, match=r"points must have shape \(N, d\) with d in 1..4"):
        noise.at(np.zeros((3, 5)))
    with pytest.raises(ValueError, match=r"period must have 1 to 4 values"):
        pn.Noise(period=(2, 3, 4, 5, 6), device=queue)
    with pytest.raises(ValueError, match=r"gradients keys must be dimensions 1, 2, 3 or 4"):
        pn.Noise("original", gradients={5: np.zeros((256, 5))}, device=queue)


@variants
@pytest.mark.parametrize("step_x", [1 / 32, 0.31, -0.23, 0.7, 2.3],
                         ids=["long-runs", "segments", "descending", "row-table", "sparse"])
def test_runs_4d_paths_match_reference(queue, variant, step_x):
    """Every path of the 4D runs kernel (long runs, segments with shared planes or not, the
    row table), on paired rows and a period's wrap rows, against the reference."""
    noise = pn.Noise(variant, dtype="float64", impl="runs", octaves=3, period=(7, 3, 2, 3), device=queue)
    shape = (2, 3, 3, 70)
    origin, step = (-1.3, 0.45, 1.2, -0.8), (step_x, 0.8, 0.7, 0.9)
    _check_close(noise, noise.grid(shape, origin, step), reference_grid(noise, shape, origin, step))


@impls
@pytest.mark.parametrize("variant", ["improved", "original"])
def test_4d_program_kernels_and_signatures(queue, impl, variant):
    """The 4D program has the 1D-3D kernels and the 4D ones, each declared with the names and
    address spaces its kernel takes (checked against a build with argument info)."""
    import pyopencl as cl

    from pyperlin_cl.engine.device import supports_fp64
    from pyperlin_cl.engine.program import kernel_source_dir, program_source

    noise = pn.Noise(variant, impl=impl, octaves=3, device=queue)
    program = noise.engine.program4()
    fp64 = supports_fp64(queue.device)
    four = {"grid4" + ("_runs" if impl == "runs" else ""), "points4"} | (
        {"points4_split_f32", "points4_split_f64"} if fp64 else set())
    assert set(program.kernel_names) == set(noise.program.kernel_names) | four
    assert not four & set(noise.program.kernel_names)  # the 1D-3D program builds no 4D kernel
    source, includes = program_source(kernel_source_dir())
    built = cl.Program(noise.context, source).build(options=program.options.defines() + includes
                                                    + ["-cl-kernel-arg-info"])
    for name in four:
        kernel, signature = cl.Kernel(built, name), program.signatures[name]
        try:
            names = [kernel.get_arg_info(i, cl.kernel_arg_info.NAME) for i in range(kernel.num_args)]
        except cl.Error:
            pytest.skip("this device keeps no kernel argument info")
        assert [n.removeprefix("_cl_") for n in names] == list(signature.names), name
        for index, arg in enumerate(signature.args):
            qualifier = kernel.get_arg_info(index, cl.kernel_arg_info.ADDRESS_QUALIFIER)
            expected = cl.kernel_arg_address_qualifier.GLOBAL if arg.is_buffer else \
                cl.kernel_arg_address_qualifier.PRIVATE
            assert qualifier == expected, (name, arg)
