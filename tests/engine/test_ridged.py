"""The ridged multifractal (``fractal="ridged"``) against its reference definition.

Both implementations, every variant, 1D to 3D, both dtypes, with and without periods, at
thousands of points and on grids that span several chunks of the runs kernels and all their
paths; ``at`` equals ``grid`` bit for bit; values stay inside the derived bounds
(:func:`pyperlin_cl.reference.ridged_bounds`). Tolerances: :func:`pyperlin_cl.accuracy.ridged_tolerance`.
"""

import functools
import itertools
import pickle

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import reference as R
from pyperlin_cl.accuracy import ridged_tolerance
from pyperlin_cl.engine import GRID_IMPLS
from pyperlin_cl.noise import FRACTALS
from pyperlin_cl.variants import ALL_VARIANTS

DTYPES = ["float32", "float64"]
#: Musgrave's defaults, and other constants with a lacunarity that puts no octave on the lattice.
RIDGED = {
    "default": dict(octaves=3, fractal="ridged"),
    "custom": dict(octaves=3, fractal="ridged", lacunarity=1.9, gain=0.6, offset=0.9, ridge_gain=1.7),
}
PERIODS = {"free": None, "periodic": (5, 7, 3)}
POINTS = 2000
#: Per dimension: (shape, origin, step) of a grid with a fine x step (many samples a cell: the
#: runs kernels' long-segment and per-segment paths) and of one with a coarse x step (their row
#: tables); more than two 256-sample chunks along x.
GRIDS = {
    1: [((700,), (-3.3,), (0.025,)), ((700,), (11.7,), (0.61,))],
    2: [((2, 600), (-3.3, 1.2), (0.025, 0.7)), ((2, 600), (4.1, -7.9), (0.61, 0.37))],
    3: [((2, 2, 520), (-3.3, 1.2, 0.4), (0.025, 0.7, 0.9)), ((2, 2, 520), (4.1, -7.9, 2.2), (0.61, 0.37, 0.5))],
}
CASES = list(itertools.product(ALL_VARIANTS, [1, 2, 3], DTYPES, GRID_IMPLS, RIDGED, PERIODS))


def ridge_params(fractal: str) -> dict:
    """The reference's keywords for a RIDGED entry (its defaults where the entry gives none)."""
    kwargs = RIDGED[fractal]
    return dict(octaves=kwargs["octaves"], lacunarity=kwargs.get("lacunarity", 2.0), gain=kwargs.get("gain", 0.5),
                mode="ridged", offset=kwargs.get("offset", 1.0), ridge_gain=kwargs.get("ridge_gain", 2.0))


@functools.lru_cache(maxsize=None)
def expected_values(variant: pn.Variant, dim: int, fractal: str, period: str):
    """The reference at the test's points and grids (shared by both dtypes and implementations)."""
    tables = pn.Noise(variant).tables
    params = dict(ridge_params(fractal), period=PERIODS[period])
    rng = np.random.default_rng(dim * 7 + len(fractal))
    points = rng.uniform(-40.0, 40.0, size=(POINTS, dim))
    at_points = np.array([R.fractal(list(p), variant, tables, **params) for p in points])
    grids = [np.array(R.grid(shape, origin, step, variant, tables, **params)).reshape(shape)
             for shape, origin, step in GRIDS[dim]]
    return points, at_points, grids


def grid_points(shape, origin, step) -> np.ndarray:
    """The coordinates of every sample of a grid, in its C order, as an (N, d) point set."""
    axes = [o + np.arange(n, dtype=np.float64) * s for n, o, s in zip(reversed(shape), origin, step)]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")
    return np.stack([m.ravel() for m in reversed(mesh)], axis=1)


@pytest.mark.parametrize("variant, dim, dtype, impl, fractal, period", CASES,
                         ids=lambda v: v.name if isinstance(v, pn.Variant) else str(v))
def test_ridged_agrees_with_reference(queue, fp64, variant, dim, dtype, impl, fractal, period):
    if dtype == "float64" and not fp64:
        pytest.fail("this device has no fp64; select one with PYOPENCL_CTX")
    noise = pn.Noise(variant, dtype=dtype, impl=impl, period=PERIODS[period], device=queue, **RIDGED[fractal])
    params = ridge_params(fractal)
    bound = R.bound(noise.variant, noise.tables, dim)
    tol = ridged_tolerance(dtype, bound, params["offset"], params["ridge_gain"], params["octaves"])
    low, high = R.ridged_bounds(bound, params["offset"], params["octaves"], params["gain"])
    points, at_points, grids = expected_values(noise.variant, dim, fractal, period)

    got = noise.at(points)
    assert got.dtype == np.dtype(dtype)
    np.testing.assert_allclose(got, at_points, rtol=0, atol=tol)
    assert low - tol <= got.min() and got.max() <= high + tol
    for (shape, origin, step), expected in zip(GRIDS[dim], grids):
        grid = noise.grid(shape, origin=origin, step=step)
        np.testing.assert_allclose(grid, expected, rtol=0, atol=tol)
        assert low - tol <= grid.min() and grid.max() <= high + tol
        # the same coordinates as points: the same arithmetic, bit for bit
        assert np.array_equal(noise.at(grid_points(shape, origin, step)), grid.ravel())


@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_tiling_never_changes_a_ridged_value(queue, impl, dim):
    """Tiles of 100 samples (rows cut inside the runs kernels' 256-sample chunks) give the whole grid's bits."""
    shape = {1: (700,), 2: (3, 700), 3: (2, 2, 700)}[dim]
    args = dict(shape=shape, origin=(0.3, -1.2, 2.1)[:dim], step=(0.07, 0.9, 0.4)[:dim])
    whole = pn.Noise(octaves=4, fractal="ridged", impl=impl, device=queue).grid(**args)
    tiled = pn.Noise(octaves=4, fractal="ridged", impl=impl, device=queue, max_tile_bytes=400).grid(**args)
    assert np.array_equal(whole, tiled)


@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("offset", [1.0, 2.0, 0.5, -0.5])
def test_ridged_stays_within_its_bounds(queue, impl, dtype, offset):
    """Over a large 2D grid of the 3D noise, for offsets above the noise bound (a positive lower
    end), inside it and below zero. Where the upper end is offset**2 (reached where the noise
    crosses 0, every weight 1 when offset**2 * ridge_gain >= 1), the values come near it: the
    bound is not vacuous."""
    noise = pn.Noise("improved", octaves=4, fractal="ridged", offset=offset, ridge_gain=1.5, dtype=dtype,
                     impl=impl, device=queue)
    bound = R.bound(noise.variant, noise.tables, 3)
    low, high = R.ridged_bounds(bound, offset, 4, noise.gain)
    tol = ridged_tolerance(dtype, bound, offset, 1.5, 4)
    values = noise.grid((1, 256, 256), origin=(0.3, 0.1, 0.45), step=(0.093, 0.087, 1.0))
    assert low - tol <= values.min() and values.max() <= high + tol
    if high == offset**2 and high * 1.5 >= 1:
        assert values.max() >= 0.8 * high


@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("dtype", DTYPES)
def test_lattice_points_reach_offset_squared(queue, impl, dtype):
    """Where every octave's noise is 0 (lattice points, lacunarity 2) each signal is offset**2 and
    its weight clamp(offset**2 * ridge_gain, 0, 1): with offset 1 and ridge gain 2, the sum is 1."""
    noise = pn.Noise("improved", octaves=3, fractal="ridged", dtype=dtype, impl=impl, device=queue)
    values = noise.grid((3, 4, 5), origin=(-2.0, 3.0, 7.0), step=1.0)
    tol = ridged_tolerance(dtype, R.bound(noise.variant, noise.tables, 3), 1.0, 2.0, 3)
    np.testing.assert_allclose(values, 1.0, rtol=0, atol=tol)


def test_ridged_differs_from_fbm_and_turbulence(queue):
    """The build option reaches the kernels: the same octaves summed three ways give three fields."""
    fields = [pn.Noise(octaves=3, fractal=f, device=queue).grid((8, 300), step=0.13) for f in FRACTALS]
    for a, b in itertools.combinations(fields, 2):
        assert np.abs(a - b).max() > 0.1


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_parameters_and_pickling_keep_offset_and_ridge_gain(queue, impl):
    noise = pn.Noise("original", octaves=3, fractal="ridged", offset=0.8, ridge_gain=1.25, impl=impl, device=queue)
    params = noise.parameters()
    assert (params["fractal"], params["offset"], params["ridge_gain"]) == ("ridged", 0.8, 1.25)
    expected = noise.grid((4, 300), step=0.17)
    for copy in (pn.Noise.from_parameters(params, device=queue), pickle.loads(pickle.dumps(noise))):
        assert copy.ridge == (0.8, 1.25)
        assert np.array_equal(copy.grid((4, 300), step=0.17), expected)
    assert "offset=0.8, ridge_gain=1.25" in repr(noise)
    # other sums record neither (their parameters are those of before)
    assert not {"offset", "ridge_gain"} & set(pn.Noise(octaves=3, device=queue).parameters())
    assert pn.Noise(fractal="ridged", device=queue).ridge == (1.0, 2.0)


@pytest.mark.parametrize("fractal", ["fbm", "turbulence"])
@pytest.mark.parametrize("name", ["offset", "ridge_gain"])
def test_ridge_constants_refused_without_ridged(queue, fractal, name):
    with pytest.raises(ValueError, match=rf"^{name} must be left out unless fractal='ridged'.*fractal='{fractal}'"):
        pn.Noise(octaves=2, fractal=fractal, device=queue, **{name: 1.0})


@pytest.mark.parametrize("name, value, error, message", [
    ("offset", float("nan"), ValueError, "offset must be finite"),
    ("offset", "1", TypeError, "offset must be a real number"),
    ("ridge_gain", float("inf"), ValueError, "ridge_gain must be finite"),
    ("ridge_gain", -0.5, ValueError, "ridge_gain must be >= 0"),
    ("ridge_gain", True, TypeError, "ridge_gain must be a real number"),
])
def test_bad_ridge_constants(queue, name, value, error, message):
    with pytest.raises(error, match=f"^{message}"):
        pn.Noise(fractal="ridged", device=queue, **{name: value})


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_ridged_derivatives_where_every_clamp_is_active(queue, impl):
    """ridge_gain 0 puts every weight's argument on the clamp's lower end: weight 0, and the
    derivative 0 there by the documented convention, so octaves 1 and 2 add nothing and the sum's
    components are the first octave's, times its weight 1 / (1 + gain + gain^2)."""
    coarse = pn.Noise("improved", octaves=3, gain=0.5, fractal="ridged", ridge_gain=0.0, impl=impl,
                      dtype="float64", device=queue)
    single = pn.Noise("improved", octaves=1, fractal="ridged", impl=impl, dtype="float64", device=queue)
    points = np.random.default_rng(3).uniform(-20, 20, size=(200, 3))
    expected = single.at(points, derivatives=2) / 1.75
    np.testing.assert_allclose(coarse.at(points, derivatives=2), expected, rtol=1e-14, atol=1e-14)
    shape, origin, step = (3, 4, 300), (0.1, -0.2, 0.3), (0.07, 0.3, 0.5)
    np.testing.assert_allclose(coarse.grid(shape, origin, step, derivatives=2),
                               single.grid(shape, origin, step, derivatives=2) / 1.75, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("lacunarity", [2.0, 3.0])
def test_ridged_loop_frame_n_equals_frame_0(queue, impl, dtype, lacunarity):
    """A 2D ridged animation (z is time) over pn.loop_period's period: frame N is frame 0 bit for
    bit (every octave's signal and weight included), computed in the grid and alone."""
    frames, time_step, time_origin = 12, 0.25, 0.625
    period = pn.loop_period(frames, time_step, time_origin, octaves=3, lacunarity=lacunarity)
    noise = pn.Noise(octaves=3, lacunarity=lacunarity, fractal="ridged", offset=0.9, ridge_gain=1.7,
                     period=(None, None, period), dtype=dtype, impl=impl, device=queue)
    shape, origin, step = (frames + 1, 5, 300), (-3.125, 0.75, time_origin), (0.0625, 0.3, time_step)
    clip = noise.grid(shape, origin=origin, step=step)
    assert np.array_equal(clip[frames], clip[0])
    assert not np.array_equal(clip[1], clip[0]) and not np.array_equal(clip[frames - 1], clip[0])
    alone = noise.grid((1, 5, 300), origin=origin[:2] + (time_origin + frames * time_step,), step=step)
    assert np.array_equal(alone[0], clip[0])
