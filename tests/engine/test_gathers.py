"""Fewer table lookups per sample, the same bits: the direct kernels' hash tables (``PERM_PAIRS``)
against the reference's hashes, exhaustively, and both table reads of the direct and the runs
point kernels (``POINTS_PAIRED``) against each other and the grids."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import reference
from pyperlin_cl.engine.direct import DirectEngine
from pyperlin_cl.engine.direct_tables import PAIR_TABLE, hash_table, perm_with_hash_table
from pyperlin_cl.engine.runs import RunsEngine
from pyperlin_cl.tables import EDGE_GRADIENTS, Tables
from pyperlin_cl.variants import ALL_VARIANTS

SOURCES = {
    "improved": Tables.improved,
    "noise_c": Tables.noise_c,
    "seed 7": lambda: Tables.from_seed(7),
    "user": lambda: Tables.from_arrays(np.random.default_rng(3).permutation(256)),
}


@pytest.mark.parametrize("gradients", ["edges", "random"])
@pytest.mark.parametrize("source", sorted(SOURCES))
def test_hash_tables_give_the_reference_hashes_at_every_corner(source, gradients):
    """Every (x, y) of the 2D and 3D tables and every x of the 1D one, against reference.py."""
    tables = SOURCES[source]()
    perm = tables.perm
    one, two, three = (hash_table(perm, dim, gradients).tolist() for dim in (1, 2, 3))
    assert len(one) == 256 and len(two) == len(three) == 256 * 256
    for x in range(256):
        if gradients == "edges":
            assert one[x] == reference.hash_corner(perm, (x,)), x
        else:
            assert tables.g1[one[x]] == reference.random_gradient(tables, (x,))[0], x
        for y in range(256):
            at = x * 256 + y
            # 3D: the partial hash; P is a bijection, so one z pins it for all z
            assert perm[three[at]] == reference.hash_corner(perm, (x, y, 0)), (x, y)
            if gradients == "edges":
                assert two[at] == reference.hash_corner(perm, (x, y)), (x, y)
            else:
                assert tuple(tables.g2[two[at]]) == reference.random_gradient(tables, (x, y)), (x, y)
    if gradients == "random":  # the kernels read G3 of the doubled table at partial hash + z
        for x, y, z in ((0, 0, 255), (255, 255, 255), (17, 200, 131)):
            assert tuple(tables.g3[(three[x * 256 + y] + z) % 256]) == reference.random_gradient(tables, (x, y, z))


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_hash_table_follows_the_doubled_permutation(dim):
    tables = Tables.from_seed(11)
    perm, _ = tables.device_arrays(dim, np.float32)
    combined = perm_with_hash_table(perm, dim, "edges")
    assert combined.dtype == np.uint8 and PAIR_TABLE == 512
    assert np.array_equal(combined[:PAIR_TABLE], perm)
    assert np.array_equal(combined[PAIR_TABLE:], hash_table(perm, dim, "edges"))


def bits(values) -> np.ndarray:
    values = np.asarray(values)
    return values.view(np.uint32 if values.dtype == np.float32 else np.uint64)


def random_points(dim: int, count: int = 500) -> np.ndarray:
    points = np.random.default_rng(dim).uniform(-300.0, 300.0, size=(count, dim))
    points[:8] = np.floor(points[:8])  # on lattice planes
    return points


def outputs(noise: pn.Noise, derivatives: int) -> list[np.ndarray]:
    """Grids and point values of 1 to 3 dimensions (with derivatives, every component)."""
    results = []
    for dim, shape in ((1, (70,)), (2, (9, 13)), (3, (4, 5, 11))):
        step = (0.37,) * dim
        results.append(noise.grid(shape, (-3.1,) * dim, step, derivatives=derivatives))
        points = random_points(dim)
        for inputs in (points, points.astype(np.float32)):
            results.append(noise.at(inputs, derivatives=derivatives))
    return results


def derivative_orders(variant) -> list[int]:
    return [0, 1] if variant.name == "improved" else [0]


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
def test_direct_kernels_give_the_same_bits_with_and_without_hash_tables(queue, monkeypatch, variant, dtype):
    noises = {}
    for flag in (False, True):
        monkeypatch.setattr(DirectEngine, "PAIR_TABLE", flag)
        noises[flag] = pn.Noise(variant, dtype=dtype, impl="direct", device=queue, octaves=3, period=(5, 7, 3))
        assert noises[flag].engine.pair_table() is flag
    for derivatives in derivative_orders(variant):
        for old, new in zip(outputs(noises[False], derivatives), outputs(noises[True], derivatives)):
            assert np.array_equal(bits(old), bits(new)), derivatives


@pytest.mark.parametrize("period, paired", [
    (None, True), ((7, None, None), True), ((None, 256, 512), True), ((3, 512, 100), False),
    ((None, 128), False), ((None, None, 5), False)])
def test_points_are_paired_only_where_no_y_or_z_period_wraps_inside_the_table(queue, period, paired):
    """Octave periods double with the default lacunarity: 128 at octave 0 wraps, 256 up does not."""
    noise = pn.Noise("improved", impl="runs", device=queue, octaves=3, period=period)
    assert noise.engine.points_paired() is paired
    assert dict(noise.engine.macros())["POINTS_PAIRED"] == (RunsEngine.PAIRED_POINTS if paired else 0)


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
def test_paired_point_kernels_give_the_bits_of_unpaired_ones_and_of_grids(queue, monkeypatch, variant, dtype):
    """The runs engine's points with paired table reads (each way) against corner-by-corner reads,
    at points and at grid samples (which the grid kernels compute)."""
    sides = {}
    for way in (0, 1, 2):
        monkeypatch.setattr(RunsEngine, "PAIRED_POINTS", way)
        sides[way] = pn.Noise(variant, dtype=dtype, impl="runs", device=queue, octaves=3, period=(5, 256, 512))
        assert dict(sides[way].engine.macros())["POINTS_PAIRED"] == way
    for derivatives in derivative_orders(variant):
        baseline = outputs(sides[0], derivatives)
        for way in (1, 2):
            for old, new in zip(baseline, outputs(sides[way], derivatives)):
                assert np.array_equal(bits(old), bits(new)), (way, derivatives)
        grids = baseline[::3]
        for dim, grid in zip((1, 2, 3), grids):  # the grid's own samples as points
            shape = grid.shape[-dim:]
            axes = [-3.1 + 0.37 * np.arange(n) for n in reversed(shape)]
            mesh = np.meshgrid(*reversed(axes), indexing="ij")
            points = np.stack([m.ravel() for m in reversed(mesh)], axis=1)
            values = sides[RunsEngine.PAIRED_POINTS].at(points, derivatives=derivatives)
            assert np.array_equal(bits(values), bits(grid.reshape(values.shape))), (dim, derivatives)
