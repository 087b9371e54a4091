"""The ridged multifractal in 4D (x, y, z, w) against its reference definition, both implementations.

Every variant, both dtypes, with and without periods, at points and on grids whose x step takes
the runs kernels' long-segment, per-segment and row-table paths over more than one 256-sample
chunk; ``at`` equals ``grid`` bit for bit; values stay inside
:func:`pyperlin_cl.reference.ridged_bounds`; tiling changes no bit; a 4D ridged loop
(:func:`pyperlin_cl.loop_period`) repeats frame 0 bit for bit; the derivatives where every clamp
is active (their reference comparison is in ``tests/test_derivatives_4d.py``). Tolerances:
:func:`pyperlin_cl.accuracy.ridged_tolerance` (derived; float64 is also held to 1e-12 of the bound).
"""

import functools
import itertools

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import reference as R
from pyperlin_cl.accuracy import ridged_tolerance
from pyperlin_cl.engine import GRID_IMPLS
from pyperlin_cl.variants import ALL_VARIANTS

DTYPES = ["float32", "float64"]
RIDGED = {
    "default": dict(octaves=3, fractal="ridged"),
    "custom": dict(octaves=3, fractal="ridged", lacunarity=1.9, gain=0.6, offset=0.9, ridge_gain=1.7),
}
PERIODS = {"free": None, "periodic": (5, 7, 3, 4)}
POINTS = 600
#: (shape, origin, step): a fine x step (many samples a cell) and a coarse one (row tables), 300 along x.
GRIDS = [((2, 2, 2, 300), (-3.3, 1.2, 0.4, 2.7), (0.025, 0.7, 0.9, 0.55)),
         ((2, 2, 2, 300), (4.1, -7.9, 2.2, -1.3), (0.61, 0.37, 0.5, 0.45))]
CASES = list(itertools.product(ALL_VARIANTS, DTYPES, GRID_IMPLS, RIDGED, PERIODS))


def ridge_params(fractal: str) -> dict:
    kwargs = RIDGED[fractal]
    return dict(octaves=kwargs["octaves"], lacunarity=kwargs.get("lacunarity", 2.0), gain=kwargs.get("gain", 0.5),
                mode="ridged", offset=kwargs.get("offset", 1.0), ridge_gain=kwargs.get("ridge_gain", 2.0))


@functools.lru_cache(maxsize=None)
def expected_values(variant: pn.Variant, fractal: str, period: str):
    """The reference at the test's points and grids (shared by both dtypes and implementations)."""
    tables = pn.Noise(variant).tables
    params = dict(ridge_params(fractal), period=PERIODS[period])
    points = np.random.default_rng(len(fractal) + 4).uniform(-40.0, 40.0, size=(POINTS, 4))
    at_points = np.array([R.fractal(list(p), variant, tables, **params) for p in points])
    grids = [np.array(R.grid(shape, origin, step, variant, tables, **params)).reshape(shape)
             for shape, origin, step in GRIDS]
    return points, at_points, grids


def grid_points(shape, origin, step) -> np.ndarray:
    """The coordinates of every sample of a grid, in its C order, as an (N, 4) point set."""
    axes = [o + np.arange(n, dtype=np.float64) * s for n, o, s in zip(reversed(shape), origin, step)]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")
    return np.stack([m.ravel() for m in reversed(mesh)], axis=1)


@pytest.mark.parametrize("variant, dtype, impl, fractal, period", CASES,
                         ids=lambda v: v.name if isinstance(v, pn.Variant) else str(v))
def test_ridged_4d_agrees_with_reference(queue, variant, dtype, impl, fractal, period):
    noise = pn.Noise(variant, dtype=dtype, impl=impl, period=PERIODS[period], device=queue, **RIDGED[fractal])
    params = ridge_params(fractal)
    bound = R.bound(noise.variant, noise.tables, 4)
    tol = ridged_tolerance(dtype, bound, params["offset"], params["ridge_gain"], params["octaves"])
    if dtype == "float64":
        assert tol <= 1e-12 * bound
    low, high = R.ridged_bounds(bound, params["offset"], params["octaves"], params["gain"])
    points, at_points, grids = expected_values(noise.variant, fractal, period)

    got = noise.at(points)
    assert got.dtype == np.dtype(dtype)
    np.testing.assert_allclose(got, at_points, rtol=0, atol=tol)
    assert low - tol <= got.min() and got.max() <= high + tol
    for (shape, origin, step), expected in zip(GRIDS, grids):
        grid = noise.grid(shape, origin=origin, step=step)
        np.testing.assert_allclose(grid, expected, rtol=0, atol=tol)
        assert low - tol <= grid.min() and grid.max() <= high + tol
        assert np.array_equal(noise.at(grid_points(shape, origin, step)), grid.ravel())


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_ridged_4d_differs_from_fbm(queue, impl):
    """The build option reaches the 4D kernels (a ridged sum is not an fBm one)."""
    args = dict(shape=(2, 2, 3, 40), step=(0.13, 0.3, 0.4, 0.5))
    ridged = pn.Noise(octaves=3, fractal="ridged", impl=impl, device=queue).grid(**args)
    fbm = pn.Noise(octaves=3, impl=impl, device=queue).grid(**args)
    assert np.abs(ridged - fbm).max() > 0.1 and ridged.min() >= 0


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_tiling_never_changes_a_ridged_4d_value(queue, impl):
    """Tiles of 100 samples (rows cut inside the runs kernels' 256-sample chunks) give the whole grid's bits."""
    args = dict(shape=(2, 2, 2, 600), origin=(0.3, -1.2, 2.1, 0.7), step=(0.07, 0.9, 0.4, 0.35))
    whole = pn.Noise(octaves=4, fractal="ridged", impl=impl, device=queue).grid(**args)
    tiled = pn.Noise(octaves=4, fractal="ridged", impl=impl, device=queue, max_tile_bytes=400).grid(**args)
    assert np.array_equal(whole, tiled)


@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("dtype", DTYPES)
def test_lattice_points_reach_offset_squared_4d(queue, impl, dtype):
    """Every octave's noise is 0 at lattice points (lacunarity 2): offset 1, ridge gain 2 give exactly 1."""
    noise = pn.Noise("improved", octaves=4, fractal="ridged", dtype=dtype, impl=impl, device=queue)
    values = noise.grid((2, 3, 2, 5), origin=(-2.0, 3.0, 7.0, 1.0), step=1.0)
    tol = ridged_tolerance(dtype, R.bound(noise.variant, noise.tables, 4), 1.0, 2.0, 4)
    np.testing.assert_allclose(values, 1.0, rtol=0, atol=tol)


@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("lacunarity", [2.0, 3.0])
def test_ridged_4d_loop_frame_n_equals_frame_0(queue, impl, dtype, lacunarity):
    """A 4D ridged animation (w is time) over pn.loop_period's period: frame N is frame 0 bit for
    bit (every octave's signal and weight), in the animation and computed alone."""
    frames, time_step, time_origin = 12, 0.25, 0.625
    period = pn.loop_period(frames, time_step, time_origin, octaves=3, lacunarity=lacunarity)
    noise = pn.Noise(octaves=3, lacunarity=lacunarity, fractal="ridged", offset=0.9, ridge_gain=1.7,
                     period=(None, None, None, period), dtype=dtype, impl=impl, device=queue)
    shape, origin, step = (frames + 1, 2, 3, 280), (-3.125, 0.75, 0.3, time_origin), (0.0625, 0.3, 0.45, time_step)
    clip = noise.grid(shape, origin=origin, step=step)
    assert np.array_equal(clip[frames], clip[0])
    assert not np.array_equal(clip[1], clip[0]) and not np.array_equal(clip[frames - 1], clip[0])
    alone = noise.grid((1,) + shape[1:], origin=origin[:3] + (time_origin + frames * time_step,), step=step)
    assert np.array_equal(alone[0], clip[0])


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_ridged_4d_derivatives_where_every_clamp_is_active(queue, impl):
    """ridge_gain 0 puts every weight's argument on the clamp's lower end: weight 0 and, by the
    documented convention, derivative 0, so octaves 1 and 2 add nothing: the sum's 15 components
    are the first octave's, times its weight 1 / (1 + gain + gain^2) = 1 / 1.75."""
    coarse = pn.Noise("improved", octaves=3, gain=0.5, fractal="ridged", ridge_gain=0.0, impl=impl,
                      dtype="float64", device=queue)
    single = pn.Noise("improved", octaves=1, fractal="ridged", impl=impl, dtype="float64", device=queue)
    points = np.random.default_rng(3).uniform(-20, 20, size=(200, 4))
    expected = single.at(points, derivatives=2) / 1.75
    np.testing.assert_allclose(coarse.at(points, derivatives=2), expected, rtol=1e-14, atol=1e-14)
    shape, origin, step = (2, 2, 3, 280), (0.1, -0.2, 0.3, 0.4), (0.07, 0.3, 0.5, 0.45)
    np.testing.assert_allclose(coarse.grid(shape, origin, step, derivatives=2),
                               single.grid(shape, origin, step, derivatives=2) / 1.75, rtol=1e-14, atol=1e-14)
