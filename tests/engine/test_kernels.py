"""Kernels against the pure-Python reference, over every variant, dimension, dtype, fractal
mode, period and table source; points (``at``) and grids (``grid``).

Tolerances are :mod:`pyperlin_cl.accuracy`'s (float32: rounding of the fractions and the
arithmetic; float64: operation order and FMA contraction), times the value bound.
"""

import itertools

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import reference as R
from pyperlin_cl.accuracy import FAR_FLOAT32, tolerance
from pyperlin_cl.variants import ALL_VARIANTS

DTYPES = ["float32", "float64"]
FRACTALS = {
    "single": dict(octaves=1),
    "fbm3": dict(octaves=3, lacunarity=2.0, gain=0.5, fractal="fbm"),
    "turbulence3": dict(octaves=3, lacunarity=1.9, gain=0.6, fractal="turbulence"),
}
PERIODS = {"free": None, "periodic": (5, 7, 3)}
TABLE_SOURCES = ["default", "seed", "user"]
GRID_SHAPES = {1: (61,), 2: (7, 9), 3: (3, 4, 5)}


def table_kwargs(source: str, variant) -> dict:
    if source == "seed":
        return {"seed": 11}
    if source == "user":
        rng = np.random.default_rng(5)
        kwargs = {"perm": rng.permutation(256)}
        if variant.gradients == "random":
            kwargs["gradients"] = {1: rng.uniform(-1, 1, 256), 2: rng.normal(size=(256, 2)),
                                   3: rng.normal(size=(256, 3))}
        return kwargs
    return {}


def reference_params(noise: pn.Noise, period) -> dict:
    return dict(octaves=noise.octaves, lacunarity=noise.lacunarity, gain=noise.gain, mode=noise.fractal,
                period=period)


@pytest.fixture(scope="module")
def make_noise(queue, fp64):
    def make(variant, dtype, fractal, period, source):
        if dtype == "float64" and not fp64:
            pytest.fail("this device has no fp64; select one with PYOPENCL_CTX")
        return pn.Noise(variant, dtype=dtype, period=PERIODS[period], device=queue,
                        **FRACTALS[fractal], **table_kwargs(source, pn.Variant.parse(variant)))
    return make


CASES = list(itertools.product(ALL_VARIANTS, [1, 2, 3], DTYPES, FRACTALS, PERIODS, TABLE_SOURCES))


@pytest.mark.parametrize("variant, dim, dtype, fractal, period, source", CASES,
                         ids=lambda v: v.name if isinstance(v, pn.Variant) else str(v))
def test_points_and_grid_agree_with_reference(make_noise, variant, dim, dtype, fractal, period, source):
    noise = make_noise(variant, dtype, fractal, period, source)
    params = reference_params(noise, PERIODS[period])
    bound = R.bound(noise.variant, noise.tables, dim)
    tol = tolerance(dtype, bound)

    rng = np.random.default_rng(dim * 1000 + len(CASES))
    points = rng.uniform(-40.0, 40.0, size=(48, dim))
    got = noise.at(points)
    expected = [R.fractal(list(p), noise.variant, noise.tables, **params) for p in points]
    assert got.dtype == np.dtype(dtype)
    np.testing.assert_allclose(got, expected, rtol=0, atol=tol)

    shape = GRID_SHAPES[dim]
    origin = tuple(rng.uniform(-30, 30, dim))
    step = tuple(rng.uniform(-0.7, 0.7, dim))
    grid = noise.grid(shape, origin=origin, step=step)
    expected_grid = np.array(R.grid(shape, origin, step, noise.variant, noise.tables, **params)).reshape(shape)
    assert grid.shape == shape and grid.dtype == np.dtype(dtype)
    np.testing.assert_allclose(grid, expected_grid, rtol=0, atol=tol)
    assert np.abs(grid).max() <= bound


@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("dtype", DTYPES)
def test_thousands_of_points(queue, variant, dtype):
    noise = pn.Noise(variant, dtype=dtype, device=queue)
    rng = np.random.default_rng(1)
    points = rng.uniform(-300.0, 300.0, size=(2000, 3))
    expected = [R.noise(list(p), noise.variant, noise.tables) for p in points]
    np.testing.assert_allclose(noise.at(points), expected, rtol=0, atol=tolerance(dtype, 1.3))


@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_large_coordinates_float32_match_float64_reference(queue, variant, dim):
    """Coordinates up to +-1e7 and grid origins up to +-2**31 cells stay within 1e-5 (the README's figure)."""
    noise = pn.Noise(variant, device=queue)
    rng = np.random.default_rng(dim)
    points = rng.uniform(-1e7, 1e7, size=(300, dim))
    expected = [R.noise(list(p), noise.variant, noise.tables) for p in points]
    np.testing.assert_allclose(noise.at(points), expected, rtol=0, atol=FAR_FLOAT32)

    shape = GRID_SHAPES[dim]
    for sign in (1, -1):
        origin = tuple(sign * (2.0**31 - 3.3) for _ in range(dim))
        step = tuple([0.37] * dim)
        expected_grid = np.array(R.grid(shape, origin, step, noise.variant, noise.tables)).reshape(shape)
        np.testing.assert_allclose(noise.grid(shape, origin=origin, step=step), expected_grid, rtol=0,
                                   atol=FAR_FLOAT32)
