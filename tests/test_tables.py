"""Tables: glibc random(), noise.c's init(), Perlin's permutation, seeded and user tables."""

import math

import numpy as np
import pytest

from pyperlin_cl.tables import EDGE_GRADIENTS, PERLIN_PERMUTATION, GlibcRandom, SplitMix64, Tables


def test_glibc_random_unseeded_matches_published_outputs():
    # glibc random() without srandom(): 1804289383, 846930886, 1681692777 (widely published).
    rnd = GlibcRandom(1)
    assert [rnd() for _ in range(3)] == [1804289383, 846930886, 1681692777]


def test_noise_c_tables_match_published_values():
    # Published facts about noise.c's init() on Linux: g1[0..3] and p[0..7].
    tables = Tables.noise_c()
    assert tables.g1[:4] == (0.40234375, -0.7109375, 0.9453125, -0.671875)
    assert tables.perm[:8] == (87, 194, 226, 61, 119, 248, 52, 150)


@pytest.mark.parametrize("source", [Tables.noise_c, Tables.improved, lambda: Tables.from_seed(7)])
def test_tables_are_permutations_with_unit_gradients(source):
    tables = source()
    assert sorted(tables.perm) == list(range(256))
    for table in (tables.g2, tables.g3):
        lengths = [math.sqrt(sum(c * c for c in g)) for g in table]
        assert max(abs(length - 1.0) for length in lengths) < 1e-6  # float32-normalised
    assert all(-1.0 <= g < 1.0 for g in tables.g1)


def test_perlin_permutation_is_the_published_one():
    # ImprovedNoise.java begins 151, 160, 137, 91 and ends 61, 156, 180.
    assert PERLIN_PERMUTATION[:4] == (151, 160, 137, 91)
    assert PERLIN_PERMUTATION[-3:] == (61, 156, 180)
    assert sorted(PERLIN_PERMUTATION) == list(range(256))


def test_edge_gradients_follow_improved_noise_java_selection():
    # grad(h, x, y, z) in ImprovedNoise.java: u = h<8 ? x : y; v = h<4 ? y : h==12||h==14 ? x : z.
    for h, vector in enumerate(EDGE_GRADIENTS):
        basis = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
        u = "x" if h < 8 else "y"
        v = "y" if h < 4 else ("x" if h in (12, 14) else "z")
        su = -1 if h & 1 else 1
        sv = -1 if h & 2 else 1
        expected = tuple(su * a + sv * b for a, b in zip(basis[u], basis[v]))
        assert vector == expected
    assert len(set(EDGE_GRADIENTS[:12])) == 12


def test_seeded_tables_are_stable():
    # Pinned from the generator at release time: the same seed gives the same tables forever.
    tables = Tables.from_seed(7)
    assert tables.perm[:16] == (68, 29, 254, 52, 185, 172, 58, 192, 35, 120, 250, 205, 63, 203, 221, 184)
    assert tables.g1[:3] == (0.83984375, -0.0390625, 0.3046875)
    assert Tables.from_seed(2**64 - 1).perm[:8] == (117, 75, 143, 99, 190, 16, 47, 204)
    assert Tables.from_seed(7) == Tables.from_seed(7)
    assert Tables.from_seed(7).perm != Tables.from_seed(8).perm


def test_splitmix64_matches_reference_outputs():
    # SplitMix64 seeded with 0: first output 0xE220A8397B1DCDAF (Vigna's reference splitmix64.c).
    assert SplitMix64(0)() == 0xE220A8397B1DCDAF


@pytest.mark.parametrize("seed, error", [(-1, ValueError), (2**64, ValueError), (1.5, TypeError),
                                         ("7", TypeError), (True, TypeError)])
def test_bad_seed(seed, error):
    with pytest.raises(error, match="seed"):
        Tables.from_seed(seed)


def test_user_tables_round_trip():
    rng = np.random.default_rng(3)
    perm = rng.permutation(256)
    g3 = rng.normal(size=(256, 3))
    tables = Tables.from_arrays(perm, {3: g3})
    assert tables.perm == tuple(perm.tolist())
    assert np.array_equal(np.array(tables.g3), g3)
    assert tables.g1 == Tables.noise_c().g1  # dimensions not given keep noise.c's tables


@pytest.mark.parametrize("perm, gradients, match", [
    (list(range(255)), None, "perm must have shape"),
    ([0] * 256, None, "permutation"),
    (np.arange(256.0), None, "integers"),
    (list(range(256)), {3: np.zeros((256, 2))}, r"gradients\[3\] must have shape"),
    (list(range(256)), {2: np.full((256, 2), np.nan)}, "finite"),
    (list(range(256)), {5: np.zeros((256, 5))}, "dimensions 1, 2, 3 or 4"),
    (list(range(256)), {4: np.zeros((256, 3))}, r"gradients\[4\] must have shape"),
])
def test_bad_user_tables(perm, gradients, match):
    with pytest.raises((ValueError, TypeError), match=match):
        Tables.from_arrays(perm, gradients)
