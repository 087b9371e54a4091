"""Curl noise: the field against the reference's potentials, its divergence (analytic from the
potentials' Hessians, and by central differences falling as h^2), periodicity, the seed rule,
outputs, and bad input."""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array
import pytest

import pyperlin_cl as pn
from pyperlin_cl import accuracy
from pyperlin_cl import reference as R
from pyperlin_cl.curl import potential_seeds

IMPLS = ["direct", "runs"]
SETTINGS = {
    "improved-fbm3-periodic": ("improved", dict(octaves=3, period=8)),
    "original-turbulence3": ("original", dict(octaves=3, fractal="turbulence", lacunarity=2.2)),
    "improved-ridged3": ("improved", dict(octaves=3, fractal="ridged", offset=0.9, ridge_gain=1.6)),
}


def reference_curl(curl: pn.CurlNoise, points: np.ndarray) -> np.ndarray:
    """v from the reference gradients of the potentials (the formulas of pyperlin_cl.curl, written out)."""
    dim = points.shape[1]
    used = curl.potentials if dim == 3 else curl.potentials[-1:]
    grads = []
    for noise in used:
        offset, ridge_gain = noise.ridge or (1.0, 2.0)
        grads.append(np.array([R.fractal_derivatives(list(p), noise.variant, noise.tables, noise.octaves,
                                                     noise.lacunarity, noise.gain, noise.fractal, noise.period,
                                                     order=1, offset=offset, ridge_gain=ridge_gain)[1:]
                               for p in points.tolist()]).T)
    if dim == 2:
        (g,) = grads
        return np.stack([g[1], -g[0]])
    g1, g2, g3 = grads
    return np.stack([g3[1] - g2[2], g1[2] - g3[0], g2[0] - g1[1]])


def kink_distance(curl: pn.CurlNoise, points: np.ndarray) -> np.ndarray:
    """Per point, how near the potentials used come to a kink of their derivatives: the least
    |n| of an octave (turbulence and ridged) and, for the ridged sum, the least distance of a
    weight's argument ridge_gain * s_prev from the clamp's ends 0 and 1 (inf for fBm)."""
    distance = np.full(len(points), np.inf)
    used = curl.potentials if points.shape[1] == 3 else curl.potentials[-1:]
    for noise in used:
        if noise.fractal == "fbm":
            continue
        offset, ridge_gain = noise.ridge or (1.0, 2.0)
        for i, p in enumerate(points.tolist()):
            previous = None
            for o in range(noise.octaves):
                n = R.noise([noise.lacunarity**o * c for c in p], noise.variant, noise.tables,
                            R.octave_period(noise.period, noise.lacunarity, o))
                distance[i] = min(distance[i], abs(n))
                if noise.fractal == "ridged":
                    if previous is not None:
                        distance[i] = min(distance[i], abs(previous * ridge_gain), abs(previous * ridge_gain - 1))
                    previous = R.ridged_signal(n, previous, offset, ridge_gain)
    return distance


def kink_sides(curl: pn.CurlNoise, points: np.ndarray) -> np.ndarray:
    """Per point, per octave of every ridged potential used: the sign of its noise (|n| turns at 0)
    and the piece of its weight's clamp (0 below, 1 inside, 2 above; octave 0 has no weight),
    as (N, 2 * potentials * octaves) integers."""
    rows = []
    used = curl.potentials if points.shape[1] == 3 else curl.potentials[-1:]
    for p in points.tolist():
        row = []
        for noise in used:
            offset, ridge_gain = noise.ridge
            previous = None
            for o in range(noise.octaves):
                n = R.noise([noise.lacunarity**o * c for c in p], noise.variant, noise.tables,
                            R.octave_period(noise.period, noise.lacunarity, o))
                raw = None if previous is None else previous * ridge_gain
                row += [R.sign(n), 1 if raw is None else (0 if raw <= 0 else 1 if raw < 1 else 2)]
                previous = R.ridged_signal(n, previous, offset, ridge_gain)
        rows.append(row)
    return np.array(rows)


def clear_of_turbulence_zeros(curl: pn.CurlNoise, points: np.ndarray) -> np.ndarray:
    """Points 1e-4 or more from every kink (:func:`kink_distance`; all, for fBm): where an octave's
    noise or a ridged weight is nearer, float32 may fall on the kink's other side."""
    return kink_distance(curl, points) > 1e-4


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("impl", IMPLS)
def test_the_field_is_the_curl_of_the_reference_potentials(queue, impl, setting, dtype):
    variant, params = SETTINGS[setting]
    curl = pn.CurlNoise(variant, seed=3, dtype=dtype, impl=impl, device=queue, **params)
    rng = np.random.default_rng(5)
    for dim in (2, 3):
        points = rng.uniform(-20, 20, size=(150, dim))
        expected = reference_curl(curl, points)
        got = curl.at(points)
        assert got.shape == (dim, len(points))
        # each component is a difference of two gradient components: twice their tolerance
        limit = 2 * accuracy.DERIVATIVE_TOLERANCE[dtype] * np.abs(expected).max()
        keep = clear_of_turbulence_zeros(curl, points)  # where an octave is near 0 the sign may flip (accuracy.py)
        assert keep.mean() > 0.9
        assert np.abs(got - expected)[:, keep].max() <= limit
        shape = (4, 5, 6)[3 - dim:]
        grid = curl.grid(shape, origin=0.3, step=0.7)
        assert grid.shape == (dim, *shape)
        axes = [0.3 + 0.7 * np.arange(n) for n in shape[::-1]]
        grid_points = np.stack(np.meshgrid(*axes[::-1], indexing="ij")[::-1], axis=-1).reshape(-1, dim)
        assert np.array_equal(curl.at(grid_points), grid.reshape(dim, -1))


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("fractal", ["fbm", "ridged"])
def test_the_analytic_divergence_is_zero_to_rounding(queue, fractal, impl):
    curl = pn.CurlNoise("improved", seed=9, octaves=3, dtype="float64", impl=impl, device=queue, fractal=fractal)
    points = np.random.default_rng(1).uniform(-30, 30, size=(2000, 3))
    # the potentials' Hessians, components dxx dyy dzz dxy dxz dyz at 4..9
    h1, h2, h3 = (p.at(points, derivatives=2)[4:] for p in curl.potentials)
    xy, xz, yz = 3, 4, 5
    divergence = (h3[xy] - h2[xz]) + (h1[yz] - h3[xy]) + (h2[xz] - h1[yz])
    scale = max(np.abs(h).max() for h in (h1, h2, h3))
    assert np.abs(divergence).max() <= 4 * np.finfo(np.float64).eps * scale
    # in 2D, v = (dpsi/dy, -dpsi/dx) exactly, so div v = psi_xy - psi_xy: the one mixed derivative
    v = curl.at(points[:, :2])
    gradient = curl.potentials[-1].at(points[:, :2], derivatives=1)
    assert np.array_equal(v[0], gradient[2]) and np.array_equal(v[1], -gradient[1])


@pytest.mark.parametrize("fractal", ["fbm", "ridged"])
@pytest.mark.parametrize("dim", [2, 3])
def test_the_divergence_by_central_differences_falls_as_h_squared(queue, dim, fractal):
    curl = pn.CurlNoise("improved", seed=2, octaves=2, dtype="float64", impl="direct", device=queue, fractal=fractal)
    rng = np.random.default_rng(dim)
    points = rng.uniform(-10, 10, size=(400 if fractal == "fbm" else 1200, dim))
    # keep points whose every octave stays 3 h away from the cell faces (the derivatives are only C^1 there)
    frac = [(2.0**o * points) % 1.0 for o in range(2)]
    points = points[np.all([(f > 0.1) & (f < 0.9) for f in frac], axis=(0, 2))]
    # and, ridged, clear of the kinks: every octave's sign of n and piece of the clamp the same at
    # the point and at its stencils' ends (+-0.01 along each axis; a kink crossed twice in between
    # would be missed, and would break the ratio asserted below rather than pass it)
    if fractal == "ridged":
        sides = [kink_sides(curl, points)]
        for axis in range(dim):
            for h in (0.01, -0.01):
                shift = np.zeros(dim)
                shift[axis] = h
                sides.append(kink_sides(curl, points + shift))
        points = points[np.all([s == sides[0] for s in sides], axis=(0, 2))]
        assert len(points) > 30

    def divergence(h):
        total = np.zeros(len(points))
        for axis in range(dim):
            shift = np.zeros(dim)
            shift[axis] = h
            total += (curl.at(points + shift)[axis] - curl.at(points - shift)[axis]) / (2 * h)
        return np.abs(total).max()
    coarse, fine = divergence(0.01), divergence(0.005)
    assert coarse < 0.05 and 3.5 < coarse / fine < 4.5, (coarse, fine)


def test_periodic_potentials_give_a_periodic_field(queue):
    curl = pn.CurlNoise("original", seed=1, octaves=2, period=(5, 6, 7), dtype="float64", impl="direct", device=queue)
    points = np.random.default_rng(3).uniform(-9, 9, size=(300, 3))
    np.testing.assert_allclose(curl.at(points + np.array([5.0, -12.0, 21.0])), curl.at(points), rtol=0, atol=1e-12)


def test_the_seed_rule_is_splitmix64s_first_three_outputs(queue):
    # SplitMix64 from state 0 first outputs 0xE220A8397B1DCDAF (Steele, Lea & Flood 2014; the
    # widely published first value of the generator)
    assert potential_seeds(0)[0] == 0xE220A8397B1DCDAF
    curl = pn.CurlNoise(seed=0, device=queue, impl="direct")
    assert tuple(p.seed for p in curl.potentials) == potential_seeds(0)
    assert len(set(potential_seeds(12345))) == 3
    again = pn.CurlNoise(seed=0, device=queue, impl="direct")
    assert np.array_equal(curl.grid((3, 4, 5), step=0.3), again.grid((3, 4, 5), step=0.3))


def test_outputs_slabs_and_device_points_give_the_same_bits(queue):
    curl = pn.CurlNoise("improved", seed=4, octaves=2, impl="direct", device=queue)
    slabbed = pn.CurlNoise("improved", seed=4, octaves=2, impl="direct", device=queue, max_tile_bytes=4096)
    shape = (9, 10, 11)
    expected = curl.grid(shape, origin=(1, 2, 3), step=0.21)
    assert np.array_equal(slabbed.grid(shape, origin=(1, 2, 3), step=0.21), expected)
    out = np.empty_like(expected)
    assert curl.grid(shape, origin=(1, 2, 3), step=0.21, out=out) is out and np.array_equal(out, expected)
    on_device = curl.grid(shape, origin=(1, 2, 3), step=0.21, on_device=True)
    assert isinstance(on_device, cl_array.Array) and np.array_equal(on_device.get(), expected)
    points = np.random.default_rng(0).uniform(-5, 5, size=(100, 3)).astype(np.float32)
    host = curl.at(points)
    assert np.array_equal(curl.at(cl_array.to_device(curl.queue, points)).get(), host)


def test_own_potentials(queue):
    a, b, c = (pn.Noise("improved", seed=s, octaves=2, impl="direct", device=queue) for s in (1, 2, 3))
    curl = pn.CurlNoise(potentials=(a, b, c))
    assert curl.potentials == (a, b, c)
    single = pn.CurlNoise(potentials=[c])
    assert np.array_equal(single.grid((4, 5), step=0.3), curl.grid((4, 5), step=0.3))  # 2D uses psi3
    with pytest.raises(ValueError, match="three potentials"):
        single.grid((3, 4, 5))


def test_bad_input_is_refused(queue):
    a = pn.Noise(device=queue, impl="direct")
    with pytest.raises(ValueError, match="mixed dimensions"):
        pn.CurlNoise(potentials=(a, a))
    with pytest.raises(ValueError, match="another device"):
        pn.CurlNoise(potentials=(a, a, pn.Noise(impl="direct", device=cl.Context([queue.device]))))  # its own
    with pytest.raises(ValueError, match="dtype"):
        pn.CurlNoise(potentials=(a, a, pn.Noise(device=queue, dtype="float64")))
    with pytest.raises(TypeError, match=r"potentials\[1\]"):
        pn.CurlNoise(potentials=(a, "noise", a))
    with pytest.raises(TypeError, match="sequence"):
        pn.CurlNoise(potentials=a)
    with pytest.raises(ValueError, match="either potentials"):
        pn.CurlNoise(potentials=(a,), octaves=2)
    with pytest.raises(TypeError, match="potentials="):
        pn.CurlNoise(perm=list(range(256)))
    curl = pn.CurlNoise(device=queue, impl="direct")
    with pytest.raises(ValueError, match="2D or 3D"):
        curl.grid((8,))
    with pytest.raises(ValueError, match="2D or 3D"):
        curl.at(np.zeros((4, 1)))
    with pytest.raises(ValueError, match=r"shape \(3, 2, 3, 4\)"):
        curl.grid((2, 3, 4), out=np.empty((2, 3, 4), dtype=np.float32))
    with pytest.raises(TypeError, match="seed"):
        pn.CurlNoise(seed=1.5)
