"""Property-based tests: the invariants of the noise over generated variants, tables and grids.

Expected values come from :mod:`pyperlin_cl.reference`; tolerances from :mod:`pyperlin_cl.accuracy`.
Example counts are modest by default, and the noise parameters that choose a program are drawn
from a few (:data:`BUILDS`); ``PYPERLIN_HYPOTHESIS_PROFILE=thorough`` multiplies the counts by 20
and draws every parameter freely (``=quick`` divides them, for a smoke run).
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
import pickle
import subprocess
import sys

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import pyperlin_cl as pn
from pyperlin_cl import reference
from pyperlin_cl.accuracy import noise_tolerance
from conftest import full_profile
from reference_values import reference_grid, reference_points

PROFILES = {"quick": 0.2, "ci": 1, "thorough": 20}
PROFILE = os.environ.get("PYPERLIN_HYPOTHESIS_PROFILE", "ci")
if PROFILE not in PROFILES:
    raise ValueError(f"PYPERLIN_HYPOTHESIS_PROFILE must be one of {sorted(PROFILES)}, got {PROFILE!r}")


def examples(ci_count: int):
    """Hypothesis settings for ``ci_count`` examples, scaled by the chosen profile."""
    return settings(max_examples=max(1, round(ci_count * PROFILES[PROFILE])), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# --- strategies ---------------------------------------------------------------------------

variants = st.sampled_from(pn.ALL_VARIANTS)
dtypes = st.sampled_from(["float32", "float64"])
periods = st.one_of(st.none(), st.integers(1, 300), st.tuples(*[st.integers(1, 40)] * 3))
origins = st.floats(-1e4, 1e4, allow_nan=False)
steps = st.floats(-3.0, 3.0, allow_nan=False)


def gradient_table(dim: int):
    shape = (256,) if dim == 1 else (256, dim)
    return hnp.arrays(np.float64, shape, elements=st.floats(-4.0, 4.0, allow_nan=False, width=32))


@st.composite
def table_args(draw, variant):
    """Perlin's tables (no argument), a seed, or a user permutation (and gradients for 'random')."""
    source = draw(st.sampled_from(["default", "seed", "user"]))
    if source == "seed":
        return {"seed": draw(st.integers(0, 2**64 - 1))}
    if source == "user":
        args = {"perm": draw(st.permutations(range(256)))}
        if variant.gradients == "random":
            dims = draw(st.sets(st.sampled_from([1, 2, 3])))
            args["gradients"] = {d: draw(gradient_table(d)) for d in dims}
        return args
    return {}


#: The builds (variant, dtype, octaves, fractal) a default run draws from: each variant in both
#: dtypes, each octave count twice and both sums, in eight programs that every property shares
#: (a program is a compilation on PoCL: drawn freely, a run would build a hundred). The thorough
#: profile and ``PYPERLIN_TESTS=full`` draw any combination.
BUILDS = [(pn.ALL_VARIANTS[v], dtype, octaves, fractal) for v, dtype, octaves, fractal in [
    (0, "float32", 1, "fbm"), (0, "float64", 4, "turbulence"), (1, "float32", 3, "turbulence"), (1, "float64", 2, "fbm"),
    (2, "float32", 2, "turbulence"), (2, "float64", 1, "fbm"), (3, "float32", 4, "fbm"), (3, "float64", 3, "fbm")]]
FREE_BUILDS = PROFILE == "thorough" or full_profile()


@st.composite
def noise_args(draw, lacunarities=st.floats(0.5, 4.0)):
    if FREE_BUILDS:
        variant, dtype, octaves = draw(variants), draw(dtypes), draw(st.integers(1, 4))
        fractal = draw(st.sampled_from(["fbm", "turbulence"]))
    else:
        variant, dtype, octaves, fractal = draw(st.sampled_from(BUILDS))
    args = dict(variant=variant, dtype=dtype, period=draw(periods), octaves=octaves, **draw(table_args(variant)))
    if octaves > 1:
        args.update(lacunarity=draw(lacunarities), gain=draw(st.floats(0.1, 1.5)), fractal=fractal)
    return args


@st.composite
def grid_args(draw, max_side=6):
    dim = draw(st.integers(1, 3))
    shape = tuple(draw(st.lists(st.integers(1, max_side), min_size=dim, max_size=dim)))
    origin = tuple(draw(st.lists(origins, min_size=dim, max_size=dim)))
    step = tuple(draw(st.lists(steps, min_size=dim, max_size=dim)))
    return shape, origin, step


def make(queue, args, **extra) -> pn.Noise:
    """The Noise of ``args`` on the session's queue (each build-option set is compiled once per run)."""
    return pn.Noise(**args, **extra, device=queue)


def grid_points(shape, origin, step) -> np.ndarray:
    """The (N, d) coordinates of every grid sample in C order, computed as the grid computes them."""
    axes = [o + np.arange(n, dtype=np.float64) * s for o, s, n in zip(origin, step, reversed(shape))]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")  # [z, y, x] order
    return np.stack([m.ravel() for m in reversed(mesh)], axis=1)


# --- properties -----------------------------------------------------------------------------


def test_grid_near_a_lattice_plane_agrees_with_reference(queue):
    """The worst float64 case the property test below has found (accuracy.py): samples 1.3e-10
    cells from a lattice plane, two identical octaves; both implementations within tolerance."""
    args = dict(variant=pn.Variant("quintic", "edges"), dtype="float64", octaves=2, lacunarity=1.0, gain=0.125)
    shape, origin, step = (2, 1, 4), (0.0, -2.75, -6.488181540156196e-11), (1.5, 0.0, -6.488181540156196e-11)
    for impl in ("runs", "direct"):
        noise = make(queue, args, impl=impl)
        np.testing.assert_allclose(noise.grid(shape, origin, step), reference_grid(noise, shape, origin, step),
                                   rtol=0, atol=noise_tolerance(noise, len(shape)))


@examples(100)
@given(noise_args(), grid_args())
def test_grid_agrees_with_reference(queue, args, grid):
    shape, origin, step = grid
    noise = make(queue, args)
    np.testing.assert_allclose(noise.grid(shape, origin, step), reference_grid(noise, shape, origin, step),
                               rtol=0, atol=noise_tolerance(noise, len(shape)))


@examples(100)
@given(noise_args(), st.integers(1, 3), st.data())
def test_points_agree_with_reference(queue, args, dim, data):
    points = data.draw(hnp.arrays(np.float64, (data.draw(st.integers(1, 30)), dim),
                                  elements=st.floats(-1e5, 1e5, allow_nan=False)))
    noise = make(queue, args)
    np.testing.assert_allclose(noise.at(points), reference_points(noise, points), rtol=0,
                               atol=noise_tolerance(noise, dim))


@examples(100)
@given(noise_args(), grid_args())
def test_grid_equals_at_bitwise(queue, args, grid):
    # Both paths split the same float64 coordinates on the host and run the same noise code.
    shape, origin, step = grid
    noise = make(queue, args)
    assert noise.grid(shape, origin, step).ravel().tobytes() == noise.at(grid_points(shape, origin, step)).tobytes()


@examples(100)
@given(noise_args(), grid_args(max_side=9), st.data())
def test_tiling_never_changes_a_value(queue, args, grid, data):
    shape, origin, step = grid
    whole = make(queue, args).grid(shape, origin, step)
    itemsize = whole.dtype.itemsize
    per_sample = itemsize + (args["octaves"] * (4 + itemsize) if len(shape) == 1 else 0)
    tile_samples = data.draw(st.integers(1, whole.size), label="samples per tile")  # 1 = one-voxel tiles
    tiled = make(queue, args, max_tile_bytes=tile_samples * per_sample).grid(shape, origin, step)
    assert tiled.tobytes() == whole.tobytes()
    # Into a non-contiguous view (the staged copy path) and on the device: the same bits.
    host = np.full(shape[:-1] + (shape[-1] + 3,), np.nan, dtype=whole.dtype)
    make(queue, args, max_tile_bytes=tile_samples * per_sample).grid(shape, origin, step, out=host[..., 1:-2])
    assert host[..., 1:-2].tobytes() == whole.tobytes()
    assert np.isnan(host[..., :1]).all() and np.isnan(host[..., -2:]).all()
    assert make(queue, args).grid(shape, origin, step, on_device=True).get().tobytes() == whole.tobytes()


@st.composite
def periodic_case(draw):
    """Dyadic origins and steps with an integer lacunarity: every coordinate, shifted or not, is exact."""
    args = draw(noise_args(lacunarities=st.sampled_from([2.0, 3.0])))
    args["period"] = draw(st.tuples(*[st.integers(1, 40)] * 3))
    dim = draw(st.integers(1, 3))
    shape = tuple(draw(st.lists(st.integers(1, 5), min_size=dim, max_size=dim)))
    origin = tuple(draw(st.integers(-2**12, 2**12)) / 64 for _ in range(dim))
    step = tuple(draw(st.integers(-2**7, 2**7)) / 64 for _ in range(dim))
    shift = tuple(draw(st.integers(-3, 3)) for _ in range(dim))
    return args, shape, origin, step, shift


@examples(100)
@given(periodic_case())
def test_periodicity_to_the_last_bit(queue, case):
    args, shape, origin, step, shift = case
    noise = make(queue, args)
    shifted = tuple(o + k * p for o, k, p in zip(origin, shift, noise.period))
    base = noise.grid(shape, origin, step)
    assert noise.grid(shape, shifted, step).tobytes() == base.tobytes()
    points = grid_points(shape, shifted, step)
    assert noise.at(points).tobytes() == base.ravel().tobytes()


@examples(100)
@given(noise_args(), grid_args(max_side=8))
def test_values_stay_inside_the_documented_bound(queue, args, grid):
    shape, origin, step = grid
    noise = make(queue, args)
    values = noise.grid(shape, origin, step)
    limit = reference.bound(noise.variant, noise.tables, len(shape)) + noise_tolerance(noise, len(shape))
    assert np.all(np.isfinite(values)) and np.abs(values).max() <= limit


NEW_PROCESS = """
import base64, hashlib, json, pickle, sys
import pyperlin_cl as pn
for case in json.loads(sys.stdin.read()):
    for noise in (pn.Noise.from_parameters(case["parameters"]), pickle.loads(base64.b64decode(case["pickle"]))):
        values = noise.grid(tuple(case["shape"]), case["origin"], case["step"])
        print(hashlib.sha256(values.tobytes()).hexdigest())
"""


@examples(6)
@given(st.lists(st.tuples(noise_args(), grid_args()), min_size=1, max_size=4))
def test_same_parameters_give_same_bits_in_a_new_process(queue, cases):
    # Rebuilt from parameters() sent as JSON, and unpickled.

    payload, expected = [], []
    for args, (shape, origin, step) in cases:
        noise = make(queue, args)
        expected += [hashlib.sha256(noise.grid(shape, origin, step).tobytes()).hexdigest()] * 2
        payload.append(dict(parameters=noise.parameters(), pickle=base64.b64encode(pickle.dumps(noise)).decode(),
                            shape=shape, origin=origin, step=step))
    env = dict(os.environ)
    env.pop("PYOPENCL_CTX", None)
    child = subprocess.run([sys.executable, "-c", NEW_PROCESS], input=json.dumps(payload), capture_output=True,
                           text=True, env=env, timeout=300)
    assert child.returncode == 0, child.stderr[-3000:]
    assert child.stdout.split() == expected
