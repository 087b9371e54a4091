"""Analytic derivatives (``derivatives=1, 2``) of grids and points against the reference, the
layout of the components, the value's bits, the exact values at lattice points, and bad input,
for both implementations (``direct`` and ``runs``)."""

from __future__ import annotations

import functools

import numpy as np
import pyopencl.array as cl_array
import pytest

import pyperlin_cl as pn
from pyperlin_cl import accuracy
from pyperlin_cl import reference as R

IMPLS = ["direct", "runs"]
DTYPES = ["float32", "float64"]

# (variant, fractal settings): every variant alone, the fractal modes on two of them
CASES = {
    **{f"{v.name}-single": (v, dict(octaves=1)) for v in pn.ALL_VARIANTS},
    "improved-fbm3": (pn.PRESETS["improved"], dict(octaves=3, lacunarity=2.0, gain=0.5)),
    "original-turbulence3-periodic": (pn.PRESETS["original"],
                                      dict(octaves=3, lacunarity=1.9, gain=0.6, fractal="turbulence", period=6)),
    "cubic+edges-fbm3-periodic": (pn.Variant("cubic", "edges"), dict(octaves=3, lacunarity=2.3, period=(5, 7, 3))),
    "improved-ridged3": (pn.PRESETS["improved"], dict(octaves=3, fractal="ridged")),
    "original-ridged3-periodic": (pn.PRESETS["original"], dict(octaves=3, lacunarity=1.9, gain=0.6, fractal="ridged",
                                                               offset=0.9, ridge_gain=1.4, period=6)),
}


def make(case: str, dtype: str, impl: str, queue, **extra) -> pn.Noise:
    variant, params = CASES[case]
    return pn.Noise(variant, dtype=dtype, impl=impl, device=queue, seed=11, **params, **extra)


def reference_components(noise: pn.Noise, points: np.ndarray, order: int = 2) -> np.ndarray:
    """The reference's components (rows) at ``points`` (N, d) for ``noise``'s parameters."""
    offset, ridge_gain = noise.ridge or (1.0, 2.0)
    rows = [R.fractal_derivatives(list(p), noise.variant, noise.tables, noise.octaves, noise.lacunarity, noise.gain,
                                  noise.fractal, noise.period, order=order, offset=offset, ridge_gain=ridge_gain)
            for p in points.tolist()]
    return np.array(rows, dtype=np.float64).T.reshape(-1, len(points))


#: How far from a kink a compared sample must be (in units of the octave's noise, and of the
#: ridged weight's argument): 100 times float32's value tolerance, so that float32 kernels cannot
#: land on the kink's other side, where the derivatives jump.
KINK_MARGIN = 1e-4


def clear_of_kinks(noise: pn.Noise, points: np.ndarray) -> np.ndarray:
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


@functools.cache
def point_set(dim: int, count: int = 300) -> np.ndarray:
    rng = np.random.default_rng(dim)
    return rng.uniform(-40.0, 40.0, size=(count, dim))


@functools.cache
def expected_at_points(case: str, dim: int) -> np.ndarray:
    variant, params = CASES[case]
    noise = pn.Noise(variant, seed=11, impl="direct", **params)
    return reference_components(noise, point_set(dim))


def assert_close(noise: pn.Noise, got, expected, dim: int, keep=None) -> None:
    got = np.asarray(got, dtype=np.float64).reshape(len(expected), -1)
    expected = np.asarray(expected).reshape(len(expected), -1)
    if keep is not None:
        got, expected = got[:, keep], expected[:, keep]
    bound = R.bound(noise.variant, noise.tables, dim)
    limits = accuracy.derivative_tolerances(noise.dtype, expected, dim, bound)
    if noise.ridge is not None:  # the ridged value's own tolerance (its signals carry the noise's error)
        limits[0] = accuracy.ridged_tolerance(noise.dtype, bound, *noise.ridge, noise.octaves)
    errors = np.abs(got - expected).max(axis=1)
    names = R.component_names(dim, 2)[:len(expected)]
    assert np.all(errors <= limits), {n: (float(e), float(t)) for n, e, t in zip(names, errors, limits) if e > t}


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("impl", IMPLS)
def test_points_match_the_reference(queue, fp64, impl, case, dtype):
    if dtype == "float64" and not fp64:
        pytest.skip("no float64 on this device")
    noise = make(case, dtype, impl, queue)
    for dim in (1, 2, 3):
        points = point_set(dim)
        got = noise.at(points, derivatives=2)
        assert got.shape == (len(R.component_names(dim, 2)), len(points))
        assert_close(noise, got, expected_at_points(case, dim), dim, clear_of_kinks(noise, points))
        assert np.array_equal(got[0], noise.at(points))  # the value component has the bits of derivatives=0


GRIDS = {1: ((37,), (-3.3,), (0.29,)), 2: ((9, 11), (1.7, -2.2), (0.31, 0.43)),
         3: ((5, 6, 7), (0.35, -1.1, 2.6), (0.37, 0.23, 0.41))}


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("case", ["improved-single", "original-single", "original-turbulence3-periodic",
                                  "cubic+edges-fbm3-periodic", "original-ridged3-periodic"])
@pytest.mark.parametrize("impl", IMPLS)
def test_grids_match_the_reference_and_keep_the_values_bits(queue, fp64, impl, case, dtype):
    if dtype == "float64" and not fp64:
        pytest.skip("no float64 on this device")
    noise = make(case, dtype, impl, queue)
    for dim, (shape, origin, step) in GRIDS.items():
        fields = noise.grid(shape, origin, step, derivatives=2)
        assert fields.shape == (len(noise.components(2, dim)), *shape) and fields.dtype == noise.dtype
        # sample [.., j, i] at origin + index * step, x first
        axes = [origin[a] + np.arange(shape[::-1][a]) * step[a] for a in range(dim)]
        points = np.stack(np.meshgrid(*axes[::-1], indexing="ij")[::-1], axis=-1).reshape(-1, dim)
        assert_close(noise, fields, reference_components(noise, points), dim, clear_of_kinks(noise, points))
        values = noise.grid(shape, origin, step)
        assert np.array_equal(fields[0].view(f"u{noise.dtype.itemsize}"), values.view(f"u{noise.dtype.itemsize}"))
        gradient = noise.grid(shape, origin, step, derivatives=1)
        assert np.array_equal(gradient, fields[:1 + dim])
        # points at the grid's coordinates give the grid's bits
        assert np.array_equal(noise.at(points, derivatives=2), fields.reshape(len(fields), -1))


@pytest.mark.parametrize("case", ["improved-fbm3", "improved-ridged3"])
@pytest.mark.parametrize("impl", IMPLS)
def test_tiles_chunks_regions_and_device_outputs_give_the_same_bits(queue, impl, case):
    whole = make(case, "float32", impl, queue)
    tiled = make(case, "float32", impl, queue, max_tile_bytes=10 * 4 * 40)  # tiles of a few rows
    for dim, (shape, origin, step) in GRIDS.items():
        expected = whole.grid(shape, origin, step, derivatives=2)
        assert np.array_equal(tiled.grid(shape, origin, step, derivatives=2), expected)
        on_device = whole.grid(shape, origin, step, derivatives=2, on_device=True)
        assert isinstance(on_device, cl_array.Array) and np.array_equal(on_device.get(), expected)
        out = np.full(expected.shape, np.nan, dtype=np.float32)
        assert whole.grid(shape, origin, step, derivatives=2, out=out) is out and np.array_equal(out, expected)
        region = tuple(slice(1, n - 1) for n in shape)
        part = whole.grid_region(shape, region, origin, step, derivatives=2)
        assert np.array_equal(part, expected[(slice(None), *region)])
        # a non-contiguous out: every third sample along x of a larger array
        wide = np.zeros((expected.shape[0], *shape[:-1], 3 * shape[-1]), dtype=np.float32)
        tiled.grid(shape, origin, step, derivatives=2, out=wide[..., ::3])
        assert np.array_equal(wide[..., ::3], expected)
    points = point_set(3)
    expected = whole.at(points, derivatives=2)
    assert np.array_equal(tiled.at(points, derivatives=2), expected)  # many chunks
    device_points = cl_array.to_device(whole.queue, points)
    assert np.array_equal(whole.at(device_points, derivatives=2).get(), expected)
    device_out = cl_array.zeros(tiled.queue, expected.shape, np.float32)
    tiled.at(points, derivatives=2, out=device_out)  # host points in chunks into a device array
    assert np.array_equal(device_out.get(), expected)
    assert np.array_equal(tiled.at(device_points, derivatives=2).get(), expected)
    strided = np.asfortranarray(points.astype(np.float32))
    assert np.array_equal(whole.at(strided, derivatives=1), whole.at(points.astype(np.float32), derivatives=2)[:4])


@pytest.mark.parametrize("case", ["original-turbulence3-periodic", "original-ridged3-periodic"])
@pytest.mark.parametrize("impl", IMPLS)
def test_host_split_and_kernel_split_give_the_same_bits(queue, monkeypatch, impl, case):
    noise = make(case, "float64", impl, queue)
    shape, origin, step = GRIDS[1]
    points = point_set(2)
    in_kernel = (noise.grid(shape, origin, step, derivatives=2), noise.at(points, derivatives=2))
    ordered = noise.engine.at_order(2)
    with monkeypatch.context() as patch:
        patch.setattr(type(ordered), "splits_in_kernel", lambda self, *args: False)
        patch.setattr(ordered.point_sets, "in_kernel", False)
        on_host = (noise.grid(shape, origin, step, derivatives=2), noise.at(points, derivatives=2))
    for a, b in zip(in_kernel, on_host):
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64))


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("variant", pn.ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("impl", IMPLS)
def test_at_lattice_points_the_value_is_zero_and_the_gradient_the_corners(queue, fp64, impl, variant, dtype):
    if dtype == "float64" and not fp64:
        pytest.skip("no float64 on this device")
    noise = pn.Noise(variant, dtype=dtype, impl=impl, device=queue, seed=4)
    rng = np.random.default_rng(7)
    for dim in (1, 2, 3):
        corners = rng.integers(-600, 600, size=(200, dim))
        got = noise.at(corners.astype(np.float64), derivatives=1)
        assert np.all(got[0] == 0.0)
        expected = np.array([R.corner_gradient(variant, noise.tables, [c % 256 for c in corner])
                             for corner in corners.tolist()]).T
        # the table's float32 entries (or the edge vectors' integers), exactly
        assert np.array_equal(got[1:], expected.astype(noise.dtype))


def test_components_name_the_layout(queue):
    noise = pn.Noise(device=queue)
    assert noise.components(2) == ("value", "dx", "dy", "dz", "dxx", "dyy", "dzz", "dxy", "dxz", "dyz")
    assert noise.components(1, dim=2) == ("value", "dx", "dy")
    assert noise.components(2, dim=1) == ("value", "dx", "dxx")
    assert noise.components(0) == ("value",)


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("fractal", ["fbm", "ridged"])
def test_derivatives_of_periodic_noise_are_periodic(queue, fractal, impl):
    noise = pn.Noise("improved", octaves=2, period=(4, 6, 5), impl=impl, dtype="float64", device=queue,
                     fractal=fractal)
    points = point_set(3)
    shifted = points + np.array([4.0, 6.0, 5.0]) * np.array([3, -2, 7])
    np.testing.assert_allclose(noise.at(shifted, derivatives=2), noise.at(points, derivatives=2), rtol=0, atol=1e-11)


def test_to_dask_has_a_leading_component_axis_of_one_component_chunks(queue):
    pytest.importorskip("dask")
    noise = pn.Noise("improved", octaves=2, impl="direct", device=queue)
    shape, origin, step = GRIDS[3]
    volume = noise.to_dask(shape, origin, step, chunks=(3, 4, 5), derivatives=2)
    assert volume.shape == (10, *shape) and volume.chunks[0] == (1,) * 10
    np.testing.assert_array_equal(volume.compute(scheduler="sync"), noise.grid(shape, origin, step, derivatives=2))
    plain = noise.to_dask(shape, origin, step, chunks=(3, 4, 5))
    assert plain.shape == shape


@pytest.mark.parametrize("bad, error", [(3, ValueError), (-1, ValueError), (1.0, TypeError), (True, TypeError),
                                        ("1", TypeError), (None, TypeError)])
def test_bad_derivatives_are_refused(queue, bad, error):
    noise = pn.Noise(device=queue, impl="direct")
    for call in (lambda: noise.grid((4, 4), derivatives=bad), lambda: noise.at(np.zeros((3, 2)), derivatives=bad),
                 lambda: noise.grid_region((4, 4), (slice(0, 2), slice(0, 2)), derivatives=bad),
                 lambda: noise.components(bad)):
        with pytest.raises(error, match="derivatives"):
            call()


def test_an_out_without_the_component_axis_is_refused(queue):
    noise = pn.Noise(device=queue, impl="direct")
    with pytest.raises(ValueError, match=r"shape \(3, 5, 6\).*components"):
        noise.grid((5, 6), derivatives=1, out=np.empty((5, 6), dtype=np.float32))
    with pytest.raises(ValueError, match=r"shape \(6, 5, 6\)"):
        noise.grid((5, 6), derivatives=2, out=np.empty((3, 5, 6), dtype=np.float32))
    with pytest.raises(ValueError, match=r"shape \(3, 8\)"):
        noise.at(np.zeros((8, 2)), derivatives=1, out=np.empty(8, dtype=np.float32))
    with pytest.raises(ValueError, match="components"):
        noise.grid((5, 6), derivatives=1, out=cl_array.empty(noise.queue, (5, 6), np.float32))
