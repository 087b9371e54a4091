"""The fused curl kernels (one launch per tile, -D CURL=1) against the potentials' own
gradients combined as the field's definition says: bit for bit, on both implementations, in
2D and 3D, both dtypes, fBm, turbulence and the ridged sum, periodic or not, on every output path;
and at 2D and 3D points, where the curl build's split point kernels do the same in one launch per chunk."""

from __future__ import annotations

import contextlib

import numpy as np
import pyopencl.array as cl_array
import pytest

import pyperlin_cl as pn

IMPLS = ["direct", "runs"]
# settings of test_curl.py (their derivative programs are shared in a session)
SETTINGS = {
    "improved-fbm3-periodic": ("improved", dict(octaves=3, period=8)),
    "original-turbulence3": ("original", dict(octaves=3, fractal="turbulence", lacunarity=2.2)),
    "improved-ridged3": ("improved", dict(octaves=3, fractal="ridged", offset=0.9, ridge_gain=1.6)),
}
# more than one runs chunk (256 samples) per row; steps that take the segment and row-table paths
SHAPES = {2: (5, 300), 3: (3, 4, 300)}
STEPS = (0.05, 0.7)


def combined_gradients(curl: pn.CurlNoise, shape, origin, step) -> np.ndarray:
    """v written out from the potentials' grid(..., derivatives=1): 3D (d3/dy - d2/dz,
    d1/dz - d3/dx, d2/dx - d1/dy), 2D (dpsi/dy, -dpsi/dx), each one float operation."""
    if len(shape) == 2:
        _, dx, dy = curl.potentials[-1].grid(shape, origin, step, derivatives=1)
        return np.stack([dy, -dx])
    g1, g2, g3 = (p.grid(shape, origin, step, derivatives=1) for p in curl.potentials)
    return np.stack([g3[2] - g2[3], g1[3] - g3[1], g2[1] - g1[2]])


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("impl", IMPLS)
def test_one_launch_gives_the_bits_of_the_potentials_gradients(queue, impl, setting, dtype):
    variant, params = SETTINGS[setting]
    curl = pn.CurlNoise(variant, seed=7, dtype=dtype, impl=impl, device=queue, **params)
    assert curl.fused
    for dim, shape in SHAPES.items():
        for step in STEPS:
            origin = (-3.3, 0.45, 7.9)[:dim]
            expected = combined_gradients(curl, shape, origin, step)
            got = curl.grid(shape, origin, step)
            assert got.shape == (dim, *shape) and got.dtype == np.dtype(dtype)
            assert np.array_equal(got, expected), (dim, step)


def combined_point_gradients(curl: pn.CurlNoise, points) -> np.ndarray:
    """v at points from the potentials' at(..., derivatives=1), as combined_gradients."""
    if points.shape[1] == 2:
        _, dx, dy = curl.potentials[-1].at(points, derivatives=1)
        return np.stack([dy, -dx])
    g1, g2, g3 = (p.at(points, derivatives=1) for p in curl.potentials)   # 4D: (value, dx, dy, dz, dw)
    return np.stack([g3[2] - g2[3], g1[3] - g3[1], g2[1] - g1[2]])


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("impl", IMPLS)
def test_points_in_one_launch_give_the_bits_of_the_potentials_gradients(queue, impl, setting, dtype):
    variant, params = SETTINGS[setting]
    curl = pn.CurlNoise(variant, seed=7, dtype=dtype, impl=impl, device=queue, **params)
    fused = curl._fused()
    rng = np.random.default_rng(11)
    for dim in (2, 3):
        # float32 and float64 points, C- and Fortran-ordered, a last partial block of the kernels'
        for points in (rng.uniform(-40, 40, (1000 + 3, dim)), rng.uniform(-40, 40, (dim, 517)).astype(np.float32).T):
            with contextlib.ExitStack() as stack:
                recorded = [stack.enter_context(engine.record_events())
                            for engine in (fused, *(p.engine for p in curl.potentials))]
                got = curl.at(points)
            assert len({id(event) for events in recorded for event in events}) == 1, "one launch, the curl kernel's"
            assert got.shape == (dim, len(points)) and got.dtype == np.dtype(dtype)
            assert np.array_equal(got, combined_point_gradients(curl, points)), (dim, points.dtype)


@pytest.mark.parametrize("impl", IMPLS)
def test_4d_points_in_one_launch_give_the_bits_of_the_potentials_gradients(queue, impl):
    """4D points (time as w): the 3D velocity from the potentials' 4D gradients, one launch (one
    setting: each 4D curl program is a build of its own)."""
    curl = pn.CurlNoise("improved", seed=7, octaves=3, period=8, impl=impl, device=queue)
    rng = np.random.default_rng(12)
    points = np.column_stack([rng.uniform(-40, 40, (1003, 3)), rng.uniform(0, 8, 1003)])
    with contextlib.ExitStack() as stack:
        recorded = [stack.enter_context(engine.record_events())
                    for engine in (curl._fused(), *(p.engine for p in curl.potentials))]
        got = curl.at(points)
    assert len({id(event) for events in recorded for event in events}) == 1, "one launch, the curl kernel's"
    assert got.shape == (3, 1003)
    assert np.array_equal(got, combined_point_gradients(curl, points))


def test_points_the_split_kernels_cannot_take_go_to_the_potentials(queue):
    """A coordinate past 2**51 (times the top frequency) flags the kernel's split; the field is then
    the potentials' (their host split), with the same bits, and non-finite points are refused."""
    curl = pn.CurlNoise("improved", seed=7, octaves=3, period=8, impl="runs", device=queue)
    points = np.random.default_rng(5).uniform(-40, 40, (70, 3))
    points[33, 1] = 2.0**52 + 3.0
    assert np.array_equal(curl.at(points), combined_point_gradients(curl, points))
    points[33, 1] = np.nan
    with pytest.raises(ValueError, match="points"):
        curl.at(points)


@pytest.mark.parametrize("impl", IMPLS)
def test_points_out_and_device_arrays_keep_the_bits(queue, impl):
    curl = pn.CurlNoise("improved", seed=2, octaves=3, period=8, impl=impl, device=queue)
    host = np.random.default_rng(3).uniform(-9, 9, (3, 2000)).astype(np.float32)
    expected = combined_point_gradients(curl, host.T)
    out = np.full((3, 2000), np.nan, dtype=np.float32)
    assert curl.at(host.T, out=out) is out and np.array_equal(out, expected)
    device = cl_array.to_device(queue, host)
    on_device = curl.at(device.T)
    assert isinstance(on_device, cl_array.Array) and np.array_equal(on_device.get(), expected)
    device_out = cl_array.empty(queue, (3, 2000), np.float32)
    assert curl.at(device.T, out=device_out) is device_out and np.array_equal(device_out.get(), expected)


@pytest.mark.parametrize("impl", IMPLS)
def test_tiles_regions_out_and_device_arrays_keep_the_bits(queue, impl):
    settings = dict(octaves=3, period=8, impl=impl, device=queue)
    curl = pn.CurlNoise("improved", seed=2, **settings)
    tiled = pn.CurlNoise("improved", seed=2, max_tile_bytes=3 * 300 * 4 * 5, **settings)  # a few rows a tile
    assert curl.fused and tiled.fused
    shape, origin, step = (4, 7, 300), (0.5, -1.25, 2.0), 0.05
    expected = combined_gradients(curl, shape, origin, step)
    assert np.array_equal(tiled.grid(shape, origin, step), expected)
    out = np.full((3, *shape), np.nan, dtype=np.float32)
    assert curl.grid(shape, origin, step, out=out) is out and np.array_equal(out, expected)
    on_device = curl.grid(shape, origin, step, on_device=True)
    assert isinstance(on_device, cl_array.Array) and np.array_equal(on_device.get(), expected)
    device_out = cl_array.empty(queue, (3, *shape), np.float32)
    assert curl.grid(shape, origin, step, out=device_out) is device_out
    assert np.array_equal(device_out.get(), expected)
    block = (slice(1, 3), slice(2, 6), slice(100, 290))
    assert np.array_equal(curl.grid_region(shape, block, origin, step), expected[(slice(None), *block)])
    # a strided host out: the tiles go through a staging copy
    wide = np.zeros((3, *shape[:2], 2 * shape[2]), dtype=np.float32)
    curl.grid(shape, origin, step, out=wide[..., ::2])
    assert np.array_equal(wide[..., ::2], expected)


def test_potentials_differing_in_more_than_tables_take_their_gradients(queue):
    a, b, c = (pn.Noise("improved", seed=s, octaves=o, impl="runs", device=queue) for s, o in ((1, 2), (2, 2), (3, 1)))
    mixed = pn.CurlNoise(potentials=(a, b, c))
    assert not mixed.fused
    shape, step = (3, 4, 270), 0.1
    assert np.array_equal(mixed.grid(shape, step=step), combined_gradients(mixed, shape, 0.0, step))
    same = pn.CurlNoise(potentials=(a, b, pn.Noise("improved", seed=3, octaves=2, impl="runs", device=queue)))
    assert same.fused
    assert np.array_equal(same.grid(shape, step=step), combined_gradients(same, shape, 0.0, step))
