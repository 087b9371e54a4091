"""The API's defaults and conveniences: the default step, tileable grids, period warnings, remapping."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.remap import remap_tolerance, unmap

SHAPES = {1: (96,), 2: (64, 96), 3: (32, 64, 96)}
DIMS = (1, 2, 3)


@pytest.mark.parametrize("dim", DIMS)
def test_default_step_shows_the_noise(queue, dim):
    """The default step is 1/32 cell in every grid method: a grid of whole-cell steps would be
    all lattice points, where Perlin noise is zero."""
    assert pn.DEFAULT_STEP == 1 / 32
    noise = pn.Noise("improved", octaves=4, device=queue)
    shape = SHAPES[dim]
    values = noise.grid(shape)
    np.testing.assert_array_equal(values, noise.grid(shape, step=1 / 32))
    assert np.mean(np.abs(values) < 1e-7) < 0.1                   # lattice points are few (3 in 96 in 1D)
    assert float(np.std(values)) > 0.05
    region = tuple(slice(1, n - 1) for n in shape)
    np.testing.assert_array_equal(noise.grid_region(shape, region), values[region])
    assert noise.check_grid(shape)[2] == (1 / 32,) * dim
    lattice = noise.grid(shape, step=1.0)                          # what the old default gave
    np.testing.assert_array_equal(lattice, np.zeros(shape, np.float32))


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("variant", ["improved", "original"])
def test_tileable_grid_continues_into_itself(queue, dim, variant):
    """grid(tileable=True) has period = shape × step per axis: the grid twice as large under
    that period holds the tile again, bit for bit, on every axis."""
    noise = pn.Noise(variant, octaves=3, device=queue)
    shape = SHAPES[dim]
    tile = noise.grid(shape, tileable=True)
    periodic = noise.tiling(shape)
    assert periodic.period[:dim] == tuple(n // 32 for n in reversed(shape))
    doubled = periodic.grid(tuple(2 * n for n in shape))
    for corner in np.ndindex(*(2,) * dim):
        block = tuple(slice(c * n, (c + 1) * n) for c, n in zip(corner, shape))
        np.testing.assert_array_equal(doubled[block], tile)
    assert noise.tiling(shape) is periodic                         # made once per period
    assert periodic.tiling(shape) is periodic
    assert noise.period is None                                    # the original is unchanged


def test_tileable_refuses_fractional_extents_and_lacunarities(queue):
    noise = pn.Noise(octaves=3, device=queue)
    with pytest.raises(ValueError, match="along x the grid spans 2.96875 cells"):
        noise.grid((64, 95), tileable=True)
    with pytest.raises(ValueError, match="along y"):
        noise.grid((63, 64), step=1 / 32, tileable=True)
    broken = pn.Noise(octaves=3, lacunarity=2.5, device=queue)
    with pytest.raises(ValueError, match="lacunarity 2.5 breaks the period"):
        broken.grid((64, 64), tileable=True)
    # 1/3 is not exact in binary: 96 samples of it are 32 cells all the same
    assert noise.tiling((96,), step=1 / 3).period[0] == 32


def test_period_with_a_fractional_lacunarity_warns(queue):
    with pytest.warns(UserWarning, match=r"octave 1 on x, y, z, w \(4 × 2.17\^1 = 8.68 cells"):
        pn.Noise(octaves=2, lacunarity=2.17, period=4, device=queue)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pn.Noise(octaves=5, lacunarity=3.0, period=4, device=queue)   # integer: no warning
        pn.Noise(octaves=3, lacunarity=2.5, period=(4, 8), device=queue)  # 4·2.5² = 25: whole cells
        pn.Noise(octaves=1, lacunarity=2.17, period=4, device=queue)  # one octave: nothing to break


#: |noise| bounds from the gradients' geometry, written out (not taken from the code under
#: test): the 12 edge gradients have length sqrt(2) in 3D, and their first two components
#: (1, 1) in 2D, first component 1 in 1D; bound = max|g| * sqrt(dim) / 2.
EDGE_BOUNDS = {1: 0.5, 2: 1.0, 3: math.sqrt(6) / 2}


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("fractal", ["fbm", "turbulence"])
@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_remap_is_the_bound_affine_map(queue, fp64, dim, fractal, dtype):
    if dtype == "float64" and not fp64:
        pytest.skip("the device has no float64")
    signed = pn.Noise("improved", octaves=3, fractal=fractal, dtype=dtype, device=queue)
    mapped = pn.Noise("improved", octaves=3, fractal=fractal, dtype=dtype, device=queue, remap=(0, 1))
    shape = SHAPES[dim]
    v, r = signed.grid(shape).astype(np.float64), mapped.grid(shape)
    bound = EDGE_BOUNDS[dim]
    exact = v / bound if fractal == "turbulence" else (v + bound) / (2 * bound)
    eps = float(np.finfo(dtype).eps)
    assert np.max(np.abs(r - exact)) <= 2 * eps                   # two roundings of values in [0, 1]
    assert 0.0 <= float(r.min()) and float(r.max()) <= 1.0
    back = unmap(r, mapped, dim)
    assert np.max(np.abs(back - v)) <= remap_tolerance(mapped, dim)
    assert remap_tolerance(mapped, dim) <= 2 * eps * 2 * bound
    # the same bits on the device, at points and in a region
    np.testing.assert_array_equal(mapped.grid(shape, on_device=True).get(), r)
    region = tuple(slice(2, n - 3) for n in shape)
    np.testing.assert_array_equal(mapped.grid_region(shape, region), r[region])
    points = np.stack(np.meshgrid(*[np.arange(n) / 32 for n in reversed(shape)], indexing="ij"), -1)
    points = points.transpose(*range(dim - 1, -1, -1), dim).reshape(-1, dim)
    np.testing.assert_array_equal(mapped.at(points), r.reshape(-1))


def test_remap_other_ranges_and_bad_values(queue):
    mapped = pn.Noise(remap=(-1, 3), device=queue)
    v = pn.Noise(device=queue).grid((16, 32, 32)).astype(np.float64)
    r = mapped.grid((16, 32, 32))
    np.testing.assert_allclose(r, -1 + 4 * (v + EDGE_BOUNDS[3]) / (2 * EDGE_BOUNDS[3]), atol=4e-7)
    rebuilt = pn.Noise.from_parameters(mapped.parameters(), device=queue)
    assert rebuilt.parameters()["remap"] == [-1.0, 3.0]
    np.testing.assert_array_equal(rebuilt.grid((16, 32, 32)), r)
    assert "remap" not in pn.Noise(device=queue).parameters()    # old recipes stay as they were
    for bad, error in (((1, 0), ValueError), ((0, math.inf), ValueError), ("0..1", TypeError), ((0,), TypeError)):
        with pytest.raises(error, match="remap"):
            pn.Noise(remap=bad, device=queue)


def _step_defaults():
    """Every public method and writer that takes a grid's ``step``, by name."""
    from pyperlin_cl.curl_outputs import CurlOutput
    from pyperlin_cl.io import atlas, dask, exr, exr_4d, npy, vti, zarr

    found = {f"Noise.{name}": getattr(pn.Noise, name) for name in
             ("grid", "grid_region", "to_dask", "to_zarr", "tiling", "check_grid")}
    found.update({f"CurlNoise.{name}": getattr(pn.CurlNoise, name) for name in
                  ("grid", "grid_region", "to_dask", "to_zarr", "staggered_grid", "staggered_grid_region",
                   "potential_grid", "potential_grid_region")})
    found.update({f"CurlOutput.{name}": getattr(CurlOutput, name) for name in
                  ("grid", "grid_region", "periodic_axes", "to_dask")})
    found.update({"npy.write": npy.write, "exr.write_slices": exr.write_slices, "exr_4d.write_volumes":
                  exr_4d.write_volumes, "atlas.write_atlas": atlas.write_atlas, "vti.write": vti.write,
                  "zarr.write": zarr.write, "zarr.to_zarr": zarr.to_zarr, "dask.to_dask": dask.to_dask})
    return found


def test_every_grid_method_and_writer_defaults_to_the_default_step():
    import inspect

    wrong = {name: inspect.signature(f).parameters["step"].default for name, f in _step_defaults().items()
             if inspect.signature(f).parameters["step"].default != pn.DEFAULT_STEP}
    assert not wrong, wrong


def test_curl_noise_follows_the_noise_conventions(queue, tmp_path):
    """CurlNoise's step defaults to DEFAULT_STEP and its seed to None (the default potentials, those
    of seed 0, as Noise's None is its default tables); Noise.to_zarr takes derivatives= as to_dask."""
    import inspect

    assert inspect.signature(pn.CurlNoise).parameters["seed"].default is None
    assert inspect.signature(pn.Noise).parameters["seed"].default is None
    curl = pn.CurlNoise(octaves=2, impl="direct", device=queue)
    assert curl.seed is None and repr(curl).startswith("CurlNoise('improved', default seed")
    seeded = pn.CurlNoise(seed=0, octaves=2, impl="direct", device=queue)
    assert [p.seed for p in curl.potentials] == [p.seed for p in seeded.potentials]
    shape = (6, 7, 8)
    field = curl.grid(shape)
    np.testing.assert_array_equal(field, seeded.grid(shape, step=1 / 32))
    assert np.abs(curl.grid(shape, step=1.0)).max() > 0          # not all lattice points: the values differ
    assert not np.array_equal(field, curl.grid(shape, step=1.0))
    region = (slice(1, 5), slice(0, 7), slice(2, 8))
    np.testing.assert_array_equal(curl.grid_region(shape, region), field[(slice(None), *region)])
    np.testing.assert_array_equal(curl.to_dask(shape, chunks=4).compute(scheduler="sync"), field)
    noise = pn.Noise(octaves=2, impl="direct", device=queue)
    noise.to_zarr(tmp_path / "d.zarr", (4, 5), derivatives=1, scheduler="sync", progress=False)
    from pyperlin_cl.io.zarr import open_noise_array

    np.testing.assert_array_equal(open_noise_array(tmp_path / "d.zarr")[...], noise.grid((4, 5), derivatives=1))
