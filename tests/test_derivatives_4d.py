"""Analytic derivatives of 4D noise (``derivatives=1, 2`` with (nw, nz, ny, nx) grids and (N, 4)
points; fBm, turbulence and the ridged sum) against the reference's 4D jets, for both
implementations: the components' layout and
names, the value's bits, ``at`` == ``grid`` bit for bit, the exact values at lattice points,
periodic derivatives, tiling invariance and ``out=`` checks."""

from __future__ import annotations

import functools

import numpy as np
import pyopencl.array as cl_array
import pytest

import pyperlin_cl as pn
from pyperlin_cl import accuracy
from pyperlin_cl import reference as R
from pyperlin_cl.reference_4d import edge_value, hash_corner_4d, partial_hash_4d

IMPLS = ["direct", "runs"]
DTYPES = ["float32", "float64"]
NAMES = ("value", "dx", "dy", "dz", "dw", "dxx", "dyy", "dzz", "dww", "dxy", "dxz", "dxw", "dyz", "dyw", "dzw")

# every variant alone, the fractal modes with periods on two of them
CASES = {
    **{f"{v.name}-single": (v, dict(octaves=1)) for v in pn.ALL_VARIANTS},
    "improved-fbm3": (pn.PRESETS["improved"], dict(octaves=3, lacunarity=2.0, gain=0.5)),
    "original-turbulence3-periodic": (pn.PRESETS["original"],
                                      dict(octaves=3, lacunarity=2.0, gain=0.6, fractal="turbulence",
                                           period=(6, 5, 4, 3))),
    "cubic+edges-fbm3-periodic": (pn.Variant("cubic", "edges"), dict(octaves=3, lacunarity=3.0, period=(5, 7, 3, 4))),
    "improved-ridged3": (pn.PRESETS["improved"], dict(octaves=3, fractal="ridged")),
    "original-ridged3-periodic": (pn.PRESETS["original"], dict(octaves=3, gain=0.6, fractal="ridged", offset=0.9,
                                                               ridge_gain=1.7, period=(6, 5, 4, 3))),
}
#: How far from a kink a compared sample must be (in units of the octave's noise, and of the
#: ridged weight's argument), so that float32 kernels cannot land on the kink's other side.
KINK_MARGIN = 1e-4
#: (shape, origin, step): a fine x step over two 256-sample chunks (runs segments of many samples)
#: and a coarse one (segments of one sample)
GRIDS = [((1, 2, 2, 300), (-3.3, 1.2, 0.4, 2.7), (0.03, 0.7, 0.9, 0.55)),
         ((2, 3, 2, 9), (0.35, -1.1, 2.6, -0.8), (0.67, 0.23, 0.41, 0.52))]


def make(case: str, dtype: str, impl: str, queue, **extra) -> pn.Noise:
    variant, params = CASES[case]
    return pn.Noise(variant, dtype=dtype, impl=impl, device=queue, seed=11, **params, **extra)


def reference_components(noise: pn.Noise, points: np.ndarray, order: int = 2) -> np.ndarray:
    offset, ridge_gain = noise.ridge or (1.0, 2.0)
    rows = [R.fractal_derivatives(list(p), noise.variant, noise.tables, noise.octaves, noise.lacunarity, noise.gain,
                                  noise.fractal, noise.period, order=order, offset=offset, ridge_gain=ridge_gain)
            for p in points.tolist()]
    return np.array(rows, dtype=np.float64).T.reshape(-1, len(points))


def clear_of_turbulence_zeros(noise: pn.Noise, points: np.ndarray) -> np.ndarray:
    """Which points keep KINK_MARGIN from the kinks of the sum's derivatives: every octave's |n|
    from 0 (turbulence and ridged: |n| turns there) and, for the ridged sum, every weight's
    argument ridge_gain * s_prev from the clamp's ends 0 and 1."""
    if noise.fractal == "fbm":
        return np.ones(len(points), dtype=bool)
    offset, ridge_gain = noise.ridge or (1.0, 2.0)
    keep = []
    for p in points.tolist():
        clear, previous = True, None
        for o in range(noise.octaves):
            n = R.noise([noise.lacunarity**o * c for c in p], noise.variant, noise.tables,
                        R.octave_period(noise.period, noise.lacunarity, o))
            clear &= abs(n) > KINK_MARGIN
            if noise.fractal == "ridged":
                if previous is not None:
                    clear &= min(abs(previous * ridge_gain), abs(previous * ridge_gain - 1.0)) > KINK_MARGIN
                previous = R.ridged_signal(n, previous, offset, ridge_gain)
        keep.append(clear)
    return np.array(keep)


def grid_points(shape, origin, step) -> np.ndarray:
    axes = [o + np.arange(n, dtype=np.float64) * s for n, o, s in zip(reversed(shape), origin, step)]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")
    return np.stack([m.ravel() for m in reversed(mesh)], axis=1)


@functools.cache
def point_set(count: int = 200) -> np.ndarray:
    return np.random.default_rng(44).uniform(-40.0, 40.0, size=(count, 4))


@functools.cache
def expected(case: str):
    """The reference's components at the test's points and grids (both dtypes and implementations)."""
    noise = make(case, "float64", "direct", None)
    return (reference_components(noise, point_set()),
            [reference_components(noise, grid_points(*grid)) for grid in GRIDS])


def assert_close(noise: pn.Noise, got, want, keep) -> None:
    got = np.asarray(got, dtype=np.float64).reshape(len(want), -1)[:, keep]
    want = want[:, keep]
    bound = R.bound(noise.variant, noise.tables, 4)
    limits = accuracy.derivative_tolerances(noise.dtype, want, 4, bound)
    if noise.ridge is not None:  # the ridged value's own tolerance (its signals carry the noise's error)
        limits[0] = accuracy.ridged_tolerance(noise.dtype, bound, *noise.ridge, noise.octaves)
    if noise.dtype == np.float64:
        assert limits[0] <= 1e-12
    errors = np.abs(got - want).max(axis=1)
    assert np.all(errors <= limits), {n: (float(e), float(t)) for n, e, t in zip(NAMES, errors, limits) if e > t}


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("impl", IMPLS)
def test_4d_derivatives_match_reference(queue, impl, case, dtype):
    noise = make(case, dtype, impl, queue)
    at_points, at_grids = expected(case)
    points = point_set()
    got = noise.at(points, derivatives=2)
    assert got.shape == (15, len(points)) and got.dtype == noise.dtype
    assert_close(noise, got, at_points, clear_of_turbulence_zeros(noise, points))
    assert np.array_equal(got[0], noise.at(points))  # the value component has the bits of derivatives=0
    assert np.array_equal(noise.at(points, derivatives=1), got[:5])
    for (shape, origin, step), want in zip(GRIDS, at_grids):
        fields = noise.grid(shape, origin, step, derivatives=2)
        assert fields.shape == (15, *shape) and fields.dtype == noise.dtype
        coords = grid_points(shape, origin, step)
        assert_close(noise, fields, want, clear_of_turbulence_zeros(noise, coords))
        assert np.array_equal(fields[0], noise.grid(shape, origin, step))
        assert np.array_equal(noise.grid(shape, origin, step, derivatives=1), fields[:5])
        # points at the grid's coordinates give the grid's bits
        assert np.array_equal(noise.at(coords, derivatives=2), fields.reshape(15, -1))


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("variant", pn.ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("impl", IMPLS)
def test_at_4d_lattice_points_the_value_is_zero_and_the_gradient_the_corners(queue, impl, variant, dtype):
    """The gradient there is the corner's own: ImprovedNoise4D's edge (grad() at the unit vectors)
    or the random table's G4 entry, exactly; the Hessian of the quintic fade vanishes there."""
    noise = pn.Noise(variant, dtype=dtype, impl=impl, device=queue, seed=4)
    corners = np.random.default_rng(7).integers(-600, 600, size=(200, 4))
    got = noise.at(corners.astype(np.float64), derivatives=2)
    assert np.all(got[0] == 0.0)
    wanted = []
    for corner in corners.tolist():
        wrapped = [c % 256 for c in corner]
        if variant.gradients == "edges":
            h = hash_corner_4d(noise.tables.perm, wrapped)
            wanted.append([edge_value(h, *(float(a == k) for a in range(4))) for k in range(4)])
        else:
            wanted.append(noise.tables.g4[partial_hash_4d(noise.tables.perm, wrapped)])
    assert np.array_equal(got[1:5], np.array(wanted).T.astype(noise.dtype))
    grid = noise.grid((2, 2, 3, 4), origin=(-3.0, 5.0, 2.0, -7.0), step=1.0, derivatives=1)
    assert np.all(grid[0] == 0.0)
    if variant.fade == "quintic":
        assert np.all(got[5:] == 0.0)


@pytest.mark.parametrize("impl", IMPLS)
def test_4d_derivatives_of_periodic_noise_are_periodic(queue, impl):
    noise = pn.Noise("improved", octaves=2, period=(4, 6, 5, 3), impl=impl, dtype="float64", device=queue)
    points = point_set()
    shifted = points + np.array([4.0, 6.0, 5.0, 3.0]) * np.array([3, -2, 7, 5])
    np.testing.assert_allclose(noise.at(shifted, derivatives=2), noise.at(points, derivatives=2), rtol=0, atol=1e-11)
    # on a grid of exact coordinates, shifted by whole periods in every axis: the same bits
    shape, step = (3, 2, 3, 20), (0.25, 0.5, 0.125, 0.75)
    base = noise.grid(shape, (0.5, -1.25, 2.0, 0.75), step, derivatives=2)
    moved = noise.grid(shape, (0.5 + 8.0, -1.25 - 6.0, 2.0 + 5.0, 0.75 + 3.0), step, derivatives=2)
    assert np.array_equal(base, moved)


@pytest.mark.parametrize("impl", IMPLS)
def test_4d_tiles_regions_and_device_outputs_give_the_same_bits(queue, impl):
    whole = make("improved-fbm3", "float32", impl, queue)
    tiled = make("improved-fbm3", "float32", impl, queue, max_tile_bytes=15 * 4 * 100)  # tiles of a few rows
    shape, origin, step = (2, 2, 3, 280), (0.3, -1.2, 2.1, 0.7), (0.07, 0.9, 0.4, 0.35)
    want = whole.grid(shape, origin, step, derivatives=2)
    assert np.array_equal(tiled.grid(shape, origin, step, derivatives=2), want)
    on_device = whole.grid(shape, origin, step, derivatives=2, on_device=True)
    assert isinstance(on_device, cl_array.Array) and np.array_equal(on_device.get(), want)
    out = np.full(want.shape, np.nan, dtype=np.float32)
    assert whole.grid(shape, origin, step, derivatives=2, out=out) is out and np.array_equal(out, want)
    region = tuple(slice(1, n - 1) if n > 2 else slice(0, n) for n in shape)
    part = whole.grid_region(shape, region, origin, step, derivatives=2)
    assert np.array_equal(part, want[(slice(None), *region)])
    points = point_set()
    at = whole.at(points, derivatives=2)
    assert np.array_equal(tiled.at(points, derivatives=2), at)  # many chunks
    assert np.array_equal(whole.at(cl_array.to_device(whole.queue, points), derivatives=2).get(), at)
    strided = np.asfortranarray(points.astype(np.float32))
    assert np.array_equal(whole.at(strided, derivatives=1), whole.at(points.astype(np.float32), derivatives=2)[:5])


def test_4d_out_must_have_the_components_shape(queue):
    noise = pn.Noise(device=queue)
    with pytest.raises(ValueError, match=r"shape \(5, 2, 2, 3, 4\).*components"):
        noise.grid((2, 2, 3, 4), derivatives=1, out=np.empty((2, 2, 3, 4), dtype=np.float32))
    with pytest.raises(ValueError, match=r"shape \(15, 2, 2, 3, 4\)"):
        noise.grid((2, 2, 3, 4), derivatives=2, out=np.empty((5, 2, 2, 3, 4), dtype=np.float32))
    with pytest.raises(ValueError, match=r"shape \(5, 8\)"):
        noise.at(np.zeros((8, 4)), derivatives=1, out=np.empty(8, dtype=np.float32))


def test_4d_components_name_the_layout(queue):
    noise = pn.Noise(device=queue)
    assert noise.components(2, dim=4) == NAMES
    assert noise.components(1, dim=4) == NAMES[:5]
    assert noise.components(0, dim=4) == ("value",)


@pytest.mark.parametrize("impl", IMPLS)
def test_4d_host_split_and_kernel_split_give_the_same_bits(queue, monkeypatch, impl):
    """The points4 kernel (cells split on the host) and points4_split_* (split in the kernel)."""
    noise = make("original-turbulence3-periodic", "float64", impl, queue)
    points = point_set()
    in_kernel = noise.at(points, derivatives=2)
    ordered = noise.engine.at_order(2)
    with monkeypatch.context() as patch:
        patch.setattr(ordered.point_sets, "in_kernel", False)
        on_host = noise.at(points, derivatives=2)
    assert np.array_equal(in_kernel.view(np.uint64), on_host.view(np.uint64))
