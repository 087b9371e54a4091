"""Grid layout, output targets, tiling invariance and periodicity."""

import numpy as np
import pyopencl.array as cl_array
import pytest

import pyperlin_cl as pn
from pyperlin_cl.variants import ALL_VARIANTS

SHAPES = {1: (50,), 2: (9, 11), 3: (5, 6, 7)}
DTYPES = ["float32", "float64"]


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("dtype", DTYPES)
def test_layout_is_z_y_x_with_x_fastest(queue, dim, dtype):
    """grid[k, j, i] is the noise at (x0 + i dx, y0 + j dy, z0 + k dz): compare with ``at``."""
    noise = pn.Noise("improved", dtype=dtype, octaves=2, device=queue)
    shape = SHAPES[dim]
    origin, step = (1.5, -2.25, 3.0)[:dim], (0.3, 0.45, -0.2)[:dim]
    grid = noise.grid(shape, origin=origin, step=step)
    assert grid.flags.c_contiguous
    axes = [origin[a] + np.arange(n) * step[a] for a, n in enumerate(reversed(shape))]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")  # [z, y, x] order
    points = np.stack([m.ravel() for m in reversed(mesh)], axis=1)  # columns x, y, z
    assert np.array_equal(grid.ravel(), noise.at(points))  # same host split: bitwise equal


def test_scalar_origin_and_step_apply_to_every_axis(queue):
    noise = pn.Noise(device=queue)
    assert np.array_equal(noise.grid((4, 5, 6), origin=0.5, step=0.25),
                          noise.grid((4, 5, 6), origin=(0.5, 0.5, 0.5), step=(0.25, 0.25, 0.25)))


@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("tile_samples", [1, 7, 64])
def test_tiling_never_changes_a_value(queue, variant, dim, dtype, tile_samples):
    shape = SHAPES[dim]
    kwargs = dict(dtype=dtype, octaves=3, period=(6, 4, 5), device=queue)
    whole = pn.Noise(variant, **kwargs).grid(shape, origin=-3.7, step=0.31)
    itemsize = np.dtype(dtype).itemsize
    tiled = pn.Noise(variant, max_tile_bytes=tile_samples * itemsize, **kwargs).grid(shape, origin=-3.7, step=0.31)
    assert np.array_equal(whole, tiled)


@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("dtype", DTYPES)
def test_period_repeats_exactly_including_negative_coordinates(queue, variant, dim, dtype):
    period = (6, 10, 4)
    noise = pn.Noise(variant, dtype=dtype, period=period, octaves=3, lacunarity=2.0, device=queue)
    shape = SHAPES[dim]
    step = 1 / 8  # dyadic: origin + period stays exact in float64
    base = noise.grid(shape, origin=-5.125, step=step)
    for axis in range(dim):
        origin = [-5.125] * dim
        for shift in (period[axis], -2 * period[axis]):
            origin_shifted = list(origin)
            origin_shifted[axis] += shift
            assert np.array_equal(base, noise.grid(shape, origin=tuple(origin_shifted), step=step))


def test_period_per_axis_and_scalar(queue):
    scalar = pn.Noise(period=8, device=queue)
    explicit = pn.Noise(period=(8, 8, 8), device=queue)
    assert np.array_equal(scalar.grid((4, 4, 4), step=0.7), explicit.grid((4, 4, 4), step=0.7))
    tile = scalar.grid((16, 16), step=0.5)  # 8 cells wide: a seamless 16 x 16 texture
    assert np.array_equal(tile, scalar.grid((16, 16), origin=(8.0, -8.0), step=0.5))


def test_out_numpy_and_memmap(queue, tmp_path):
    noise = pn.Noise(device=queue)
    expected = noise.grid((6, 7, 8), step=0.3)
    out = np.empty((6, 7, 8), dtype=np.float32)
    assert noise.grid((6, 7, 8), step=0.3, out=out) is out
    assert np.array_equal(out, expected)
    mapped = np.lib.format.open_memmap(tmp_path / "v.npy", mode="w+", dtype=np.float32, shape=(6, 7, 8))
    noise.grid((6, 7, 8), step=0.3, out=mapped)
    mapped.flush()
    assert np.array_equal(np.load(tmp_path / "v.npy"), expected)


def test_out_with_non_contiguous_tiles(queue):
    """Tiles narrower than a row copy through a staging buffer into the right place."""
    noise = pn.Noise(device=queue, max_tile_bytes=4 * 5)
    assert np.array_equal(noise.grid((3, 4, 13), step=0.4), pn.Noise(device=queue).grid((3, 4, 13), step=0.4))


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_device_resident_output(queue, dim):
    noise = pn.Noise(device=queue, octaves=2)
    shape = SHAPES[dim]
    on_device = noise.grid(shape, step=0.3, on_device=True)
    assert isinstance(on_device, cl_array.Array)
    assert np.array_equal(on_device.get(), noise.grid(shape, step=0.3))
    target = cl_array.zeros(queue, shape, np.float32)
    assert noise.grid(shape, step=0.3, out=target) is target
    assert np.array_equal(target.get(), noise.grid(shape, step=0.3))


def test_empty_grids_and_point_sets(queue):
    noise = pn.Noise(device=queue)
    assert noise.grid((0, 4, 4)).shape == (0, 4, 4)
    assert noise.at(np.empty((0, 3))).shape == (0,)


@pytest.mark.parametrize("dtype", DTYPES)
def test_lattice_points_are_exactly_zero(queue, dtype):
    for variant in ALL_VARIANTS:
        for dim in (1, 2, 3):
            values = pn.Noise(variant, dtype=dtype, octaves=4, device=queue).grid(SHAPES[dim], origin=-17.0, step=1.0)
            assert np.all(values == 0.0)


@pytest.mark.slow
def test_grid_of_more_than_2_to_31_cells(queue, tmp_path):
    """2**31 + 64 samples through a memory map: 64-bit host indexing across tiles."""
    n = 2**31 + 64
    noise = pn.Noise("improved", device=queue, max_tile_bytes=2**30)
    out = np.memmap(tmp_path / "big.f32", dtype=np.float32, mode="w+", shape=(n,))
    noise.grid((n,), origin=-1000.0, step=1 / 64, out=out)
    tail = np.arange(n - 64, n)
    expected = noise.at((-1000.0 + tail * (1 / 64))[:, None])
    assert np.array_equal(out[-64:], expected)
    assert np.array_equal(out[:64], noise.at((-1000.0 + np.arange(64) * (1 / 64))[:, None]))
