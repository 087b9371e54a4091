"""Fewer table lookups per sample, the same bits: the direct kernels' hash tables (``PERM_PAIRS``)
against the reference's hashes, exhaustively, and the direct kernels with and without them."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import reference
from pyperlin_cl.engine.direct import DirectEngine
from pyperlin_cl.engine.direct_tables import PAIR_TABLE, hash_table, perm_with_hash_table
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


@pytest.mark.parametrize("impl", ["direct", "runs"])
@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
def test_split_modulo_256_gives_the_bits_of_the_general_split(queue, variant, dtype, impl):
    """Without periods the kernels' split takes the modulus 256 as known (SPLIT_MOD256); a period
    of 4096 on every axis (the general split) wraps the table indices alike, so every value
    agrees: at points near and far (up to the 2^51 bound of the kernel split, and past it,
    where the host splits), on lattice planes, at -0.0, and on 1D grids split in the kernel."""
    plain = pn.Noise(variant, dtype=dtype, impl=impl, device=queue, octaves=3)
    periodic = pn.Noise(variant, dtype=dtype, impl=impl, device=queue, octaves=3, period=(4096, 4096, 4096))
    assert dict(plain.engine.macros())["SPLIT_MOD256"] == 1
    assert dict(periodic.engine.macros())["SPLIT_MOD256"] == 0
    rng = np.random.default_rng(19)
    for dim in (1, 2, 3):
        points = rng.uniform(-1, 1, size=(600, dim)) * 10.0 ** rng.uniform(-2, 15.3, size=(600, dim))
        points[:40] = np.floor(points[:40])
        points[40] = -0.0
        points[41, 0] = -(2.0**50) - 0.5
        points[42, 0] = 2.0**51 + 2.0
        for inputs in (points, points.astype(np.float32)):
            assert np.array_equal(bits(plain.at(inputs)), bits(periodic.at(inputs))), (dim, inputs.dtype)
    for origin, step in ((-700.3, 0.37), (-2.0**40, 1.0), (1e12, 3.25)):
        assert np.array_equal(bits(plain.grid((500,), origin, step)), bits(periodic.grid((500,), origin, step)))


@pytest.mark.parametrize("period, mod256", [
    (None, True), ((256, None, None), True), ((None, 4096), False), ((None, None, 128), False)])
def test_split_modulo_256_only_where_every_octave_wraps_at_256(queue, period, mod256):
    """Octave periods double with the default lacunarity: 256 at octave 0 is 512 at octave 1."""
    for octaves, expected in ((1, mod256), (2, mod256 and period is None)):
        noise = pn.Noise("improved", device=queue, octaves=octaves, period=period)
        assert dict(noise.engine.macros())["SPLIT_MOD256"] == int(expected), octaves
