"""Animated curl noise: 4D potentials psi(x, y, z, w), the 3D curl over x, y, z at every w.
The field against the reference's 4D gradients, at() == grid() bitwise, regions, the divergence
(analytic from the potentials' 4D Hessians, and by central differences in x, y, z at fixed w,
falling as h^2), its change with w, periodicity and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import accuracy
from pyperlin_cl import reference as R

IMPLS = ["direct", "runs"]
#: components dxy, dxz, dyz of a 4D Hessian (value, 4 first derivatives, then dxx dyy dzz dww dxy dxz dxw dyz ...)
XY, XZ, YZ = 9, 10, 12


def reference_curl_4d(curl: pn.CurlNoise, points: np.ndarray) -> np.ndarray:
    """v from the reference's 4D gradients of the potentials: the 3D curl's formulas over x, y, z."""
    grads = []
    for noise in curl.potentials:
        grads.append(np.array([R.fractal_derivatives(list(p), noise.variant, noise.tables, noise.octaves,
                                                     noise.lacunarity, noise.gain, "fbm", noise.period, order=1)[1:]
                               for p in points.tolist()]).T)
    g1, g2, g3 = grads
    return np.stack([g3[1] - g2[2], g1[2] - g3[0], g2[0] - g1[1]])


def grid_points(shape, origin, step) -> np.ndarray:
    axes = [o + np.arange(n, dtype=np.float64) * s for n, o, s in zip(reversed(shape), origin, step)]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")
    return np.stack([m.ravel() for m in reversed(mesh)], axis=1)


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("impl", IMPLS)
def test_animated_curl_is_the_curl_of_the_reference_potentials(queue, impl, dtype):
    curl = pn.CurlNoise("improved", seed=3, octaves=2, period=(8, 8, 8, 6), dtype=dtype, impl=impl, device=queue)
    assert curl.components(4) == ("vx", "vy", "vz")
    points = np.random.default_rng(5).uniform(-20, 20, size=(150, 4))
    expected = reference_curl_4d(curl, points)
    got = curl.at(points)
    assert got.shape == (3, len(points)) and got.dtype == np.dtype(dtype)
    # each component is a difference of two gradient components: twice their tolerance
    assert np.abs(got - expected).max() <= 2 * accuracy.DERIVATIVE_TOLERANCE[dtype] * np.abs(expected).max()
    shape, origin, step = (3, 2, 4, 5), (0.3, -1.1, 0.7, 2.2), (0.7, 0.45, 0.6, 0.35)
    grid = curl.grid(shape, origin, step)
    assert grid.shape == (3, *shape)
    assert np.array_equal(curl.at(grid_points(shape, origin, step)), grid.reshape(3, -1))
    region = (slice(1, 3), slice(0, 2), slice(1, 4), slice(2, 5))
    assert np.array_equal(curl.grid_region(shape, region, origin, step), grid[(slice(None), *region)])
    out = np.empty((3, *shape), dtype=dtype)
    assert curl.grid(shape, origin, step, out=out) is out and np.array_equal(out, grid)
    assert np.array_equal(curl.grid(shape, origin, step, on_device=True).get(), grid)


def test_animated_curl_is_divergence_free_at_every_w(queue):
    curl = pn.CurlNoise("original", seed=9, octaves=3, dtype="float64", impl="direct", device=queue)
    points = np.random.default_rng(1).uniform(-30, 30, size=(2000, 4))
    h1, h2, h3 = (p.at(points, derivatives=2) for p in curl.potentials)
    divergence = (h3[XY] - h2[XZ]) + (h1[YZ] - h3[XY]) + (h2[XZ] - h1[YZ])
    scale = max(np.abs(h[5:]).max() for h in (h1, h2, h3))
    assert np.abs(divergence).max() <= 4 * np.finfo(np.float64).eps * scale
    # v uses only x, y, z derivatives: exactly the gradient components the formulas name
    v = curl.at(points)
    g1, g2, g3 = (h[1:4] for h in (h1, h2, h3))
    assert np.array_equal(v, np.stack([g3[1] - g2[2], g1[2] - g3[0], g2[0] - g1[1]]))


def test_animated_curl_divergence_by_central_differences_falls_as_h_squared(queue):
    """Differences in x, y and z only, at each point's own w: div v -> 0 as h^2; shifts in w change v."""
    curl = pn.CurlNoise("improved", seed=2, octaves=2, dtype="float64", impl="direct", device=queue)
    points = np.random.default_rng(4).uniform(-10, 10, size=(400, 4))
    frac = [(2.0**o * points) % 1.0 for o in range(2)]
    points = points[np.all([(f > 0.1) & (f < 0.9) for f in frac], axis=(0, 2))]

    def divergence(h):
        total = np.zeros(len(points))
        for axis in range(3):
            shift = np.zeros(4)
            shift[axis] = h
            total += (curl.at(points + shift)[axis] - curl.at(points - shift)[axis]) / (2 * h)
        return np.abs(total).max()
    coarse, fine = divergence(0.01), divergence(0.005)
    assert coarse < 0.05 and 3.5 < coarse / fine < 4.5, (coarse, fine)
    later = curl.at(points + np.array([0.0, 0.0, 0.0, 0.37]))
    assert np.abs(later - curl.at(points)).max() > 0.1  # the field moves with w


def test_animated_curl_loops_with_a_w_period(queue):
    frames, time_step = 8, 0.25
    period = pn.loop_period(frames, time_step, octaves=2)
    curl = pn.CurlNoise("improved", seed=1, octaves=2, period=(None, None, None, period), impl="direct",
                        device=queue)
    clip = curl.grid((frames + 1, 2, 3, 5), step=(0.3, 0.4, 0.5, time_step))
    assert np.array_equal(clip[:, frames], clip[:, 0]) and not np.array_equal(clip[:, 1], clip[:, 0])


def test_animated_curl_bad_input(queue):
    curl = pn.CurlNoise(device=queue, impl="direct")
    with pytest.raises(ValueError, match=r"shape \(3, 2, 2, 3, 4\)"):
        curl.grid((2, 2, 3, 4), out=np.empty((4, 2, 2, 3, 4), dtype=np.float32))
    one = pn.CurlNoise(potentials=(pn.Noise(device=queue, impl="direct"),))
    with pytest.raises(ValueError, match="a 4D field needs three potentials"):
        one.at(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="2D or 3D field"):
        curl.at(np.zeros((3, 1)))
    with pytest.raises(ValueError, match="shape must have 1 to 4 entries"):
        curl.grid((2, 2, 2, 2, 2))


def test_animated_curl_to_npy_and_refused_by_exr(queue, tmp_path):
    from pyperlin_cl.io import exr, npy
    curl = pn.CurlNoise(seed=4, device=queue, impl="direct")
    shape, step = (2, 2, 3, 5), (0.3, 0.4, 0.5, 0.25)
    npy.write(tmp_path / "v.npy", curl, shape, step=step, progress=False)
    assert np.array_equal(np.load(tmp_path / "v.npy"), curl.grid(shape, step=step))
    with pytest.raises(ValueError, match="curl noise is a 2D or 3D field: a 4D grid"):
        exr.write_slices(tmp_path / "v.####.exr", curl, shape, step=step, progress=False)
