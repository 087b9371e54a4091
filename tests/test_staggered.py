"""Staggered (MAC) curl noise and the vector potential: the discrete divergence is zero to rounding
(float32 and float64, periodic and not, 2D to 4D), the field is the discrete curl of the potential
on the edges, it converges to ``CurlNoise.grid`` at the face centres as h^2, and regions give the
whole grid's bits. The divergence and curl stencils are written out here from the MAC layout
(Harlow and Welch 1965), not taken from the package."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn

#: Face positions of vx, vy, vz in steps from the grid point (x, y, z): the MAC layout.
FACES = [(0.0, 0.5, 0.5), (0.5, 0.0, 0.5), (0.5, 0.5, 0.0)]
#: Edge positions of psix, psiy, psiz.
EDGES = [(0.5, 0.0, 0.0), (0.0, 0.5, 0.0), (0.0, 0.0, 0.5)]


def forward(values: np.ndarray, axis: int, periodic: bool) -> np.ndarray:
    """values[i + 1] - values[i] along C-order ``axis``: wrapped if periodic, else the n - 1 differences."""
    if periodic:
        return np.roll(values, -1, axis=axis) - values
    return np.diff(values, axis=axis)


def divergence(v: np.ndarray, step, periodic: bool) -> np.ndarray:
    """The discrete divergence of each cell of a MAC field (c,) + shape, in float64; without periods
    the cells 0 .. n - 2 of each space axis (those whose every face is stored)."""
    v = v.astype(np.float64)
    space, dim = v.shape[0], v.ndim - 1
    total = 0
    for c in range(space):
        axis = dim - 1 - c
        d = forward(v[c], axis, periodic) / step
        if not periodic:
            d = d[tuple(slice(0, n - 1) if a >= dim - space and a != axis else slice(None)
                        for a, n in enumerate(v.shape[1:]))]
        total = total + d
    return total


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("dim", [2, 3])
def test_the_discrete_divergence_is_zero_to_rounding(queue, dim, periodic, dtype):
    params = dict(period=2) if periodic else {}
    curl = pn.CurlNoise("improved", seed=4, octaves=2, impl="direct", dtype=dtype, device=queue, **params)
    shape, step = ((16, 16, 16) if dim == 3 else (16, 16)), 1 / 8     # 2 cells: whole periods
    v = curl.staggered_grid(shape, origin=0.37, step=step)
    assert v.shape == (dim, *shape) and v.dtype == np.dtype(dtype)
    assert curl.staggered().periodic_axes(shape, step) == (periodic,) * dim
    div = divergence(v, step, periodic)
    eps = np.finfo(dtype).eps
    scale = np.abs(v).max() / step                      # the size of each face difference over the step
    assert np.abs(div).max() <= 8 * eps * scale, (np.abs(div).max(), scale)
    # the collocated field's central-difference divergence is far from zero: the property is the layout's
    collocated = curl.grid(shape, origin=0.37, step=step).astype(np.float64)
    central = sum((np.roll(collocated[c], -1, dim - 1 - c) - np.roll(collocated[c], 1, dim - 1 - c)) / (2 * step)
                  for c in range(dim))
    assert np.sqrt(np.mean(central**2)) > 1e-4 * scale
    if periodic:                                         # the field repeats: the next tile starts where this one does
        twice = curl.staggered_grid(tuple(2 * n for n in shape), origin=0.37, step=step)
        np.testing.assert_allclose(twice[(slice(None), *[slice(n, 2 * n) for n in shape])], v,
                                   rtol=0, atol=16 * eps * np.abs(v).max())


def test_the_field_is_the_discrete_curl_of_the_potential_on_the_edges(queue):
    curl = pn.CurlNoise("improved", seed=2, octaves=2, dtype="float64", impl="direct", device=queue)
    shape, origin, step = (6, 7, 8), (0.3, -1.2, 2.5), (0.25, 0.125, 0.2)
    psi = curl.potential_grid(tuple(n + 1 for n in shape), origin, step, layout="staggered")
    for c, offset in enumerate(EDGES):     # each component is its potential at the edge centres
        moved = tuple(o + f * h for o, f, h in zip(origin, offset, step))
        np.testing.assert_array_equal(psi[c], curl.potentials[c].grid(psi.shape[1:], moved, step))
    px, py, pz = psi
    inner = tuple(slice(0, n) for n in shape)
    dx, dy, dz = step
    expected = np.stack([
        ((pz[:, 1:] - pz[:, :-1]) / dy)[inner] - ((py[1:] - py[:-1]) / dz)[inner],
        ((px[1:] - px[:-1]) / dz)[inner] - ((pz[..., 1:] - pz[..., :-1]) / dx)[inner],
        ((py[..., 1:] - py[..., :-1]) / dx)[inner] - ((px[:, 1:] - px[:, :-1]) / dy)[inner]])
    v = curl.staggered_grid(shape, origin, step)
    np.testing.assert_allclose(v, expected, rtol=0, atol=1e-13 * np.abs(expected).max())
    collocated = curl.potential_grid(shape, origin, step)
    for c in range(3):
        np.testing.assert_array_equal(collocated[c], curl.potentials[c].grid(shape, origin, step))
    # 2D: the stream function psi3 on the nodes, v = (dpsi/dy, -dpsi/dx) on the faces
    psi2 = curl.potential_grid((8, 9), origin[:2], step[:2], layout="staggered")
    assert psi2.shape == (1, 8, 9)
    np.testing.assert_array_equal(psi2[0], curl.potentials[2].grid((8, 9), origin[:2], step[:2]))
    v2 = curl.staggered_grid((7, 8), origin[:2], step[:2])
    np.testing.assert_allclose(v2[0], (np.diff(psi2[0], axis=0) / dy)[:, :8], rtol=0, atol=1e-13)
    np.testing.assert_allclose(v2[1], -(np.diff(psi2[0], axis=1) / dx)[:7], rtol=0, atol=1e-13)


def test_the_staggered_field_converges_to_the_curl_at_the_faces_as_h_squared(queue):
    """At fixed face centres (those of the coarsest grid, h0 = 1/4), the staggered field of step
    h0 / 2^l against CurlNoise.grid there: the error falls by 4 per halving."""
    curl = pn.CurlNoise("improved", seed=2, octaves=2, dtype="float64", impl="direct", device=queue)
    n0, h0, origin = 4, 0.25, np.array([0.3, 0.2, 0.1])
    exact = np.stack([curl.grid((n0,) * 3, origin=origin + h0 * np.array(f), step=h0)[c] for c, f in enumerate(FACES)])
    errors = []
    for level in (2, 3, 4):
        h, k = h0 / 2**level, 2**level
        m = k * (n0 - 1) + 1
        # the grid whose faces (index k i) fall on the coarse faces: origin moved by the offset times h0 - h
        got = np.stack([curl.staggered_grid((m,) * 3, origin=origin + np.array(f) * (h0 - h), step=h)[c][::k, ::k, ::k]
                        for c, f in enumerate(FACES)])
        errors.append(np.abs(got - exact).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 1.9) & (orders < 2.1)), (errors, orders)


def test_regions_and_slabs_give_the_whole_grids_bits(queue):
    curl = pn.CurlNoise("improved", seed=4, octaves=2, impl="direct", period=2, device=queue)
    slabbed = pn.CurlNoise("improved", seed=4, octaves=2, impl="direct", period=2, device=queue, max_tile_bytes=4096)
    shape, step = (16, 8, 16), 1 / 8                   # periodic along x and z only (8 / 8 = 1 cell in y)
    assert curl.staggered().periodic_axes(shape, step) == (True, False, True)
    whole = curl.staggered_grid(shape, step=step)
    assert np.array_equal(slabbed.staggered_grid(shape, step=step), whole)
    region = (slice(9, 16), slice(2, 8), slice(0, 16))
    assert np.array_equal(curl.staggered_grid_region(shape, region, step=step), whole[(slice(None), *region)])
    out = np.empty_like(whole)
    assert curl.staggered_grid(shape, step=step, out=out) is out and np.array_equal(out, whole)
    psi = curl.potential_grid(shape, step=step, layout="staggered")
    assert np.array_equal(curl.potential_grid_region(shape, region, step=step, layout="staggered"),
                          psi[(slice(None), *region)])
    lazy = curl.staggered().to_dask(shape, step=step, chunks=(5, 8, 6))       # chunks across the wrap
    assert lazy.chunks[0] == (1, 1, 1) and np.array_equal(lazy.compute(scheduler="sync"), whole)
    stream = curl.potential("staggered").to_dask(shape[1:], step=step, chunks=4)
    assert stream.shape == (1, 8, 16)
    assert np.array_equal(stream.compute(scheduler="sync"), curl.potential_grid(shape[1:], step=step,
                                                                                layout="staggered"))


def test_animated_fields_are_staggered_at_every_w(queue):
    curl = pn.CurlNoise("improved", seed=3, octaves=2, period=(8, 8, 8, 6), impl="direct", device=queue)
    shape, step = (2, 16, 16, 16), (0.5, 0.5, 0.5, 0.75)
    v = curl.staggered_grid(shape, step=step)
    assert v.shape == (3, *shape) and curl.staggered().periodic_axes(shape, step) == (True, True, True)
    for w in range(2):
        div = sum(forward(v[c, w].astype(np.float64), 2 - c, True) / 0.5 for c in range(3))
        assert np.abs(div).max() <= 8 * np.finfo(np.float32).eps * np.abs(v).max() / 0.5
    three = pn.CurlNoise(potentials=[pn.Noise.from_parameters(p.parameters(), device=queue) for p in curl.potentials])
    assert three.staggered().components(4) == ("vx", "vy", "vz")
    assert curl.potential().components(4) == ("psix", "psiy", "psiz")


def test_bad_input_is_refused(queue):
    curl = pn.CurlNoise(device=queue, impl="direct")
    with pytest.raises(ValueError, match="layout must be one of collocated, staggered"):
        curl.potential("edges")
    with pytest.raises(ValueError, match="2D or 3D"):
        curl.staggered_grid((8,))
    with pytest.raises(ValueError, match=r"shape \(3, 2, 3, 4\)"):
        curl.staggered_grid((2, 3, 4), out=np.empty((2, 3, 4), dtype=np.float32))
    single = pn.CurlNoise(potentials=[curl.potentials[2]])
    with pytest.raises(ValueError, match="three potentials"):
        single.staggered_grid((3, 4, 5))
    assert single.potential().components(2) == ("psiz",)
