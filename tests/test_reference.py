"""The pure-Python reference against published values and an independent model of noise.c."""

import math
import random

import pytest

import noise_c_model
from pyperlin_cl import reference as R
from pyperlin_cl.tables import Tables
from pyperlin_cl.variants import PRESETS, Variant

IMPROVED, ORIGINAL = PRESETS["improved"], PRESETS["original"]


def test_improved_noise_published_value():
    # ImprovedNoise.java's noise(3.14, 42, 7) = 0.13691995878400012 (the widely quoted value).
    assert R.noise((3.14, 42, 7), IMPROVED, Tables.improved()) == 0.13691995878400012


# Golden points pinned from this reference, one per value of hash & 15 at the cell's (0,0,0)
# corner (the first tuple entry), so all 16 edge gradients are exercised.
IMPROVED_GOLDEN = [
    (0, (0.25, 6.5, 3.75), 0.011600017547607422),
    (1, (0.25, 1.5, 3.75), 0.5237083435058594),
    (2, (1.25, 1.5, 3.75), 0.1920785903930664),
    (3, (0.25, 4.5, 3.75), -0.2950606346130371),
    (4, (0.25, 3.5, 3.75), 0.3691873550415039),
    (5, (0.25, 0.5, 3.75), 0.011600017547607422),
    (6, (9.25, 7.5, 3.75), 0.5991997718811035),
    (7, (1.25, 5.5, 3.75), 0.5357632637023926),
    (8, (5.25, 4.5, 3.75), 0.6902055740356445),
    (9, (2.25, 2.5, 3.75), 0.27944231033325195),
    (10, (0.25, 2.5, 3.75), 0.27944231033325195),
    (11, (0.25, 7.5, 3.75), 0.11436319351196289),
    (12, (0.25, 5.5, 3.75), 0.041497230529785156),
    (13, (1.25, 0.5, 3.75), 0.3155817985534668),
    (14, (5.25, 2.5, 3.75), 0.49107885360717773),
    (15, (1.25, 3.5, 3.75), -0.33208465576171875),
]


@pytest.mark.parametrize("hash_value, point, expected", IMPROVED_GOLDEN)
def test_improved_golden_points_cover_all_hashes(hash_value, point, expected):
    tables = Tables.improved()
    corner = tuple(math.floor(c) for c in point)
    assert R.hash_corner(tables.perm, corner) & 15 == hash_value
    assert R.noise(point, IMPROVED, tables) == expected


ORIGINAL_GOLDEN = [  # pinned from this reference with noise.c's tables (3D, 2D, 1D)
    ((0.5, 0.5, 0.5), -0.17469315824564546, 0.12813912890851498, 0.0810546875),
    ((1.25, -2.5, 3.75), -0.17385415416720207, 0.2794251116574742, 0.041107177734375),
    ((100.1, -7.3, 0.9), -0.06055915790508676, 0.2191021664199857, 0.017043749999998747),
]


@pytest.mark.parametrize("point, n3, n2, n1", ORIGINAL_GOLDEN)
def test_original_golden_points(point, n3, n2, n1):
    tables = Tables.noise_c()
    assert R.noise(point, ORIGINAL, tables) == n3
    assert R.noise(point[:2], ORIGINAL, tables) == n2
    assert R.noise(point[:1], ORIGINAL, tables) == n1


def test_seeded_golden_values():
    tables = Tables.from_seed(7)
    assert R.noise((1.3, 2.7, -0.4), ORIGINAL, tables) == -0.3555018629200446
    assert R.noise((1.3, 2.7, -0.4), IMPROVED, tables) == -0.1677167736766464


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_original_agrees_with_a_float32_model_of_noise_c(dim):
    """noise.c quantises through float32 + 4096 offsets: agreement to ~1e-3, same structure."""
    tables = Tables.noise_c()
    model = {1: noise_c_model.noise1, 2: noise_c_model.noise2, 3: noise_c_model.noise3}[dim]
    rng = random.Random(11)
    worst = 0.0
    for _ in range(400):
        point = [rng.uniform(-60.0, 60.0) for _ in range(dim)]
        worst = max(worst, abs(R.noise(point, ORIGINAL, tables) - model(tables, *point)))
    assert worst < 1e-3


def test_fade_curves_and_their_second_derivatives():
    h = 1e-4
    for kind, expected in (("cubic", 6.0), ("quintic", 0.0)):
        assert R.fade(0.0, kind) == 0.0 and R.fade(1.0, kind) == 1.0 and R.fade(0.5, kind) == 0.5
        second_at_0 = (R.fade(2 * h, kind) - 2 * R.fade(h, kind) + R.fade(0.0, kind)) / h**2
        assert second_at_0 == pytest.approx(expected, abs=1e-2)


@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_bound_blend_term_peaks_at_one_quarter(kind):
    assert R.fade_blend_peak(kind) == pytest.approx(0.25, abs=1e-12)


@pytest.mark.parametrize("variant", [ORIGINAL, IMPROVED, Variant("cubic", "edges"), Variant("quintic", "random")])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_reference_periodicity_and_lattice_zeros(variant, dim):
    tables = Tables.noise_c()
    rng = random.Random(dim)
    for _ in range(50):
        # Dyadic coordinates, so that adding the period is exact in floating point.
        point = [rng.randint(-20 * 1024, 20 * 1024) / 1024 for _ in range(dim)]
        shifted = list(point)
        shifted[0] += 7
        assert R.noise(point, variant, tables, period=(7, 5, 3)) == R.noise(shifted, variant, tables, period=(7, 5, 3))
        lattice = [float(rng.randint(-300, 300)) for _ in range(dim)]
        assert R.noise(lattice, variant, tables) == 0.0


# --- the ridged multifractal (Musgrave's RidgedMultifractal, Texturing & Modeling, 3rd ed.) --------


def test_ridged_signal_by_hand():
    assert R.ridged_signal(0.3, None, 1.0, 2.0) == pytest.approx(0.49, abs=1e-15)            # (1 - 0.3)^2
    assert R.ridged_signal(-0.3, 0.49, 1.0, 2.0) == pytest.approx(0.49 * 0.98, abs=1e-15)     # weight 0.98
    assert R.ridged_signal(0.5, 0.1, 0.9, 2.0) == pytest.approx(0.16 * 0.2, abs=1e-15)        # (0.4)^2 * 0.2
    assert R.ridged_signal(0.0, 0.9, 1.0, 2.0) == 1.0                                          # weight clamped to 1
    assert R.ridged_signal(0.7, 0.5, 1.0, 0.0) == 0.0                                          # ridge gain 0


@pytest.mark.parametrize("variant", [IMPROVED, ORIGINAL], ids=lambda v: v.name)
def test_ridged_sum_is_musgraves_recurrence(variant):
    """fractal(mode='ridged') against the recurrence written out over the reference's noise()."""
    tables = Tables.improved() if variant is IMPROVED else Tables.noise_c()
    point, octaves, lacunarity, gain, offset, ridge_gain = (1.37, -4.2, 0.61), 4, 2.1, 0.6, 0.9, 1.7
    signals = []
    for o in range(octaves):
        n = R.noise([lacunarity**o * c for c in point], variant, tables)
        s = (offset - abs(n)) ** 2
        if o:
            s *= min(1.0, max(0.0, signals[-1] * ridge_gain))
        signals.append(s)
    expected = sum(gain**o * s for o, s in enumerate(signals)) / sum(gain**o for o in range(octaves))
    got = R.fractal(point, variant, tables, octaves=octaves, lacunarity=lacunarity, gain=gain, mode="ridged",
                    offset=offset, ridge_gain=ridge_gain)
    assert got == pytest.approx(expected, rel=1e-14)
    assert 0.0 < got < 1.0


def test_ridged_is_one_on_the_lattice_with_the_defaults():
    """Every octave's noise is 0 at a lattice point (lacunarity 2): each signal is 1, each weight 1."""
    for point in [(0.0, 0.0, 0.0), (3.0, -7.0, 12.0), (255.0, 1.0, -1.0)]:
        assert R.fractal(point, IMPROVED, Tables.improved(), octaves=6, mode="ridged") == 1.0


def test_ridged_bounds_by_hand():
    assert R.ridged_bounds(1.2, 1.0, 3, 0.5) == (0.0, 1.0)                       # 0 <= offset <= B
    low, high = R.ridged_bounds(1.2, 2.0, 3, 0.5)                               # offset > B: (2 - 1.2)^2
    assert low == pytest.approx(0.64 / 1.75) and high == 4.0
    low, high = R.ridged_bounds(1.2, -0.5, 2, 1.0)                              # offset < 0
    assert low == pytest.approx(0.25 / 2) and high == pytest.approx(1.7**2)
