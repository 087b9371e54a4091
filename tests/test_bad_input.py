"""Bad input everywhere: every public parameter x each kind of bad value -> ValueError/TypeError naming it.

Also: far-away coordinates give the documented result (see pyperlin_cl.engine.lattice), never garbage.
"""

from __future__ import annotations

import re

import numpy as np
import pyopencl.array as cl_array
import pytest

import pyperlin_cl as pn
from pyperlin_cl.accuracy import noise_tolerance
from reference_values import reference_points

NAN, INF = float("nan"), float("inf")
GRID = (2, 3)

#: (parameter, kind of bad value, value). Kinds: type, nan/inf, negative, zero, huge, shape, dtype, value.
NOISE_CASES = [
    ("variant", "type", 3), ("variant", "type", None), ("variant", "type", ["improved"]),
    ("variant", "value", "perlin"), ("variant", "value", "cubic+"), ("variant", "nan/inf", NAN),
    ("seed", "type", "1"), ("seed", "type", 1.5), ("seed", "type", True), ("seed", "nan/inf", NAN),
    ("seed", "negative", -1), ("seed", "huge", 2**64), ("seed", "dtype", np.float64(3)),
    ("seed", "shape", np.array([1, 2])),
    ("perm", "type", 5), ("perm", "type", "abc"), ("perm", "nan/inf", [NAN] * 256),
    ("perm", "negative", list(range(-1, 255))), ("perm", "zero", [0] * 256),
    ("perm", "huge", [v * 2**40 for v in range(256)]), ("perm", "shape", list(range(255))),
    ("perm", "shape", np.arange(256).reshape(16, 16)), ("perm", "dtype", np.arange(256.0)),
    ("perm", "value", list(range(1, 257))),
    ("gradients", "type", 5), ("gradients", "type", [1, 2]), ("gradients", "nan/inf", {1: np.full(256, NAN)}),
    ("gradients", "nan/inf", {3: np.full((256, 3), INF)}), ("gradients", "huge", {1: np.full(256, 1e300)}),
    ("gradients", "shape", {1: np.zeros(3)}), ("gradients", "shape", {2: np.zeros(256)}),
    ("gradients", "dtype", {1: np.zeros(256, complex)}), ("gradients", "dtype", {1: ["a"] * 256}),
    ("gradients", "value", {4: np.zeros(256)}), ("gradients", "zero", {0: np.zeros(256)}),
    ("gradients", "negative", {-1: np.zeros(256)}), ("gradients", "type", {"1": np.zeros(256)}),
    ("gradients", "dtype", {1.0: np.zeros(256)}),
    ("octaves", "zero", 0), ("octaves", "negative", -1), ("octaves", "dtype", 2.0), ("octaves", "type", "3"),
    ("octaves", "huge", 65), ("octaves", "huge", 10**30), ("octaves", "nan/inf", NAN), ("octaves", "type", None),
    ("octaves", "type", True), ("octaves", "dtype", np.float64(2)),
    ("lacunarity", "zero", 0), ("lacunarity", "negative", -2.0), ("lacunarity", "nan/inf", NAN),
    ("lacunarity", "nan/inf", INF), ("lacunarity", "type", "2"), ("lacunarity", "type", None),
    ("lacunarity", "type", True), ("lacunarity", "shape", [2.0]), ("lacunarity", "huge", 1e308),
    ("gain", "zero", 0), ("gain", "negative", -0.5), ("gain", "nan/inf", NAN), ("gain", "nan/inf", -INF),
    ("gain", "type", "0.5"), ("gain", "type", None), ("gain", "shape", [0.5]), ("gain", "huge", 1e200),
    ("fractal", "value", "brownian"), ("fractal", "value", "FBM"), ("fractal", "type", 1), ("fractal", "type", None),
    ("period", "zero", 0), ("period", "negative", -1), ("period", "negative", [4, -3]), ("period", "dtype", 2.5),
    ("period", "type", "4"), ("period", "shape", [1, 2, 3, 4, 5]), ("period", "shape", []),
    ("period", "nan/inf", NAN), ("period", "nan/inf", INF), ("period", "zero", [0, 1, 1]),
    ("period", "huge", 2**70), ("period", "huge", [8, 2**31]), ("period", "type", True),
    ("period", "shape", np.array([[1, 2]])), ("period", "dtype", [1.5]),
    ("dtype", "value", "float16"), ("dtype", "value", "int32"), ("dtype", "type", 5), ("dtype", "type", "nope"),
    ("dtype", "type", None), ("dtype", "value", np.complex64), ("dtype", "value", object),
    ("dtype", "dtype", np.dtype(np.float32).newbyteorder("S")),          # '>f4' here: not the kernels' byte order
    ("dtype", "dtype", np.dtype(np.float64).newbyteorder("S").str),
    ("device", "type", 5), ("device", "value", "no-such-device"), ("device", "nan/inf", NAN),
    ("device", "type", ["cpu"]), ("device", "value", ""), ("device", "value", "   "),    # "" matched Oclgrind
    ("max_tile_bytes", "zero", 0), ("max_tile_bytes", "negative", -1), ("max_tile_bytes", "dtype", 1.5),
    ("max_tile_bytes", "type", "1"), ("max_tile_bytes", "nan/inf", NAN), ("max_tile_bytes", "nan/inf", INF),
    ("max_tile_bytes", "type", True),
]

POINTS_CASES = [
    ("type", 5), ("type", "a"), ("type", None), ("shape", np.zeros(5)), ("shape", np.zeros((3, 5))),
    ("shape", np.zeros((3, 0))), ("shape", np.zeros((1, 2, 3))), ("shape", [[1, 2], [3]]),
    ("nan/inf", np.full((2, 2), NAN)), ("nan/inf", [[0.0, INF]]), ("dtype", np.zeros((2, 2), complex)),
    ("dtype", np.array([["a", "b"]])), ("dtype", np.zeros((2, 2), bool)), ("huge", [[1e308, 0.0]]),
]

GRID_CASES = [
    ("shape", "negative", -1), ("shape", "negative", (2, -3)), ("shape", "dtype", 2.5), ("shape", "type", "5"),
    ("shape", "shape", (1, 2, 3, 4, 5)), ("shape", "shape", ()), ("shape", "nan/inf", (2, NAN)),
    ("shape", "type", True), ("shape", "type", None), ("shape", "dtype", (2.0, 3)),
    ("shape", "huge", 10**20), ("shape", "huge", (2, 2**63 - 1)), ("shape", "huge", (2**30, 2**30, 2**30)),
    ("shape", "shape", np.zeros((2, 2), int)), ("shape", "dtype", np.array(2.5)),
    ("origin", "nan/inf", NAN), ("origin", "nan/inf", (0.0, INF)), ("origin", "shape", (1, 2, 3)),
    ("origin", "type", "a"), ("origin", "type", None), ("origin", "type", True),
    ("origin", "shape", np.zeros((2, 2))), ("origin", "huge", 1e308), ("origin", "type", np.array("a")),
    ("step", "nan/inf", NAN), ("step", "nan/inf", [INF, 1.0]), ("step", "shape", (1.0,)), ("step", "type", "x"),
    ("step", "type", None), ("step", "huge", 1e308), ("step", "dtype", [1j, 1.0]),
    ("out", "shape", np.zeros((2, 4), np.float32)), ("out", "dtype", np.zeros(GRID, np.float64)),
    ("out", "type", [[0.0] * 3] * 2), ("out", "type", 5), ("out", "value", np.zeros(GRID, np.float32)),
    ("out", "shape", "device (3, 2)"),
    ("on_device", "type", "yes"), ("on_device", "type", 2), ("on_device", "type", None),
]


def noise_kwargs(queue, param, value) -> dict:
    kwargs = {param: value}
    if param == "gradients":
        kwargs["variant"] = "original"
    if param in ("lacunarity", "gain"):
        kwargs["octaves"] = 3
    if param != "device":
        kwargs["device"] = queue
    return kwargs


def check_error(call, name: str):
    with pytest.raises((ValueError, TypeError)) as caught:
        call()
    assert name in str(caught.value), f"error does not name {name!r}: {caught.value}"
    assert type(caught.value) in (ValueError, TypeError), f"{type(caught.value)} is not a plain ValueError/TypeError"


@pytest.mark.parametrize("param, kind, value", NOISE_CASES, ids=[f"{p}-{k}-{i}" for i, (p, k, _) in enumerate(NOISE_CASES)])
def test_noise_parameter(queue, param, kind, value):
    check_error(lambda: pn.Noise(**noise_kwargs(queue, param, value)), param)


def test_gradients_refused_by_edge_variants(queue):
    check_error(lambda: pn.Noise("improved", gradients={1: np.zeros(256)}, device=queue), "gradients")


def test_seed_and_perm_together_refused(queue):
    check_error(lambda: pn.Noise(seed=1, perm=list(range(256)), device=queue), "perm")


@pytest.mark.parametrize("kind, value", POINTS_CASES, ids=[f"{k}-{i}" for i, (k, _) in enumerate(POINTS_CASES)])
def test_points_parameter(queue, kind, value):
    noise = pn.Noise(octaves=2, device=queue)
    check_error(lambda: noise.at(value), "points")


@pytest.mark.parametrize("param, kind, value", GRID_CASES, ids=[f"{p}-{k}-{i}" for i, (p, k, _) in enumerate(GRID_CASES)])
def test_grid_parameter(queue, param, kind, value):
    noise = pn.Noise(octaves=2, device=queue)
    if param == "out" and kind == "value":
        value.flags.writeable = False
    if isinstance(value, str) and value.startswith("device"):
        value = cl_array.zeros(queue, (3, 2), np.float32)
    kwargs = {"shape": GRID} if param != "shape" else {}
    kwargs[param] = value
    check_error(lambda: noise.grid(**kwargs), param)


def test_zero_dimensional_arrays_are_the_scalars_they_hold(queue):
    """``np.array(5)`` is 5 for a shape, an origin, a step and a period (they used to fail with
    "iteration over a 0-d array", naming nothing)."""
    noise = pn.Noise(octaves=2, device=queue)
    np.testing.assert_array_equal(noise.grid(np.array(5), origin=np.array(0.5), step=np.array(0.25)),
                                  noise.grid(5, origin=0.5, step=0.25))
    periodic = pn.Noise(period=np.array(4), device=queue)
    assert periodic.period == (4, 4, 4, 4)


def test_out_with_on_device_names_both(queue):
    noise = pn.Noise(device=queue)
    for out in (np.zeros(GRID, np.float32), [[0.0] * 3] * 2):
        with pytest.raises(TypeError, match=r"^out must be a pyopencl.array.Array with on_device=True"):
            noise.grid(GRID, out=out, on_device=True)


@pytest.mark.parametrize("chunks", [0, (2, 0), -2, ((2, 0), 3)])
def test_to_dask_chunk_sizes_must_be_positive(queue, chunks):
    check_error(lambda: pn.Noise(device=queue).to_dask((4, 6), chunks=chunks), "chunks")


def test_another_byte_order_is_named_as_such(queue):
    """'>f4' was refused as "got float32", as if float32 were wrong."""
    other = np.dtype(np.float32).newbyteorder("S")
    with pytest.raises(ValueError, match=rf"in this machine's byte order .*got {re.escape(other.str)} "
                                         rf"\((big|little)-endian float32\)"):
        pn.Noise(dtype=other.str, device=queue)


def test_native_byte_order_is_accepted(queue):
    native = np.dtype(np.float32).newbyteorder("=")
    assert pn.Noise(dtype=native.str, device=queue).dtype == np.float32


class OneBad(dict):
    """A Noise's parameters with these values changed (the Noise is made in the test, on its queue)."""


@pytest.mark.parametrize("params, name", [
    (5, "params"), (["fade"], "params"), ({"fade": "quintic"}, "params"),
    (OneBad(fade="linear"), "fade"),
    (OneBad(octaves=0), "octaves"),
])
def test_from_parameters_bad_params(queue, params, name):
    if isinstance(params, OneBad):
        params = {**pn.Noise(device=queue).parameters(), **params}
    check_error(lambda: pn.Noise.from_parameters(params, device=queue), name)


def test_huge_tile_bytes_are_capped_at_the_device_limit(queue):
    noise = pn.Noise(max_tile_bytes=10**30, device=queue)
    assert noise.max_tile_bytes == queue.device.max_mem_alloc_size
    assert noise.grid(GRID).shape == GRID


# --- coordinates beyond the precise range (documented in pyperlin_cl.engine.lattice) ----------------


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("variant", pn.ALL_VARIANTS, ids=lambda v: v.name)
def test_far_coordinates_follow_the_reference(queue, variant, dtype):
    # Between the precise range (2**28) and 2**53 the result is the reference at the float64
    # coordinate; from 2**53 on every float64 is a lattice point and the noise is exactly 0.
    noise = pn.Noise(variant, dtype=dtype, octaves=3, device=queue)  # the suite's common build options
    rng = np.random.default_rng(3)
    for dim in (1, 2, 3):
        far = rng.uniform(2.0**28, 2.0**51, size=(20, dim)) * rng.choice([-1, 1], size=(20, dim))
        np.testing.assert_allclose(noise.at(far), reference_points(noise, far), rtol=0, atol=noise_tolerance(noise, dim))
        beyond = np.array([[2.0**53] * dim, [-(2.0**60) - 2048.0] * dim, [1e300] * dim, [-1.7e307] * dim])
        values = noise.at(beyond)
        assert np.all(values == 0.0) and np.all(reference_points(noise, beyond) == 0.0)
        grid = noise.grid((3,) * dim, origin=1e300, step=1e299)
        assert np.all(grid == 0.0)


def test_coordinates_that_overflow_are_refused(queue):
    noise = pn.Noise(octaves=4, lacunarity=2.0, device=queue)
    check_error(lambda: noise.at([[1e308, 0.0]]), "points")
    check_error(lambda: noise.grid((4,), origin=1.7e308), "origin")
    check_error(lambda: noise.grid((4,), step=1e308), "step")
