"""The 4D reference: the published check value, an independent transcription of
ImprovedNoise4D, the 32 hypercube edges, the 4D tables' recipe and pinned golden points."""

import itertools
import math
import random

import numpy as np
import pytest

from pyperlin_cl import reference as R
from pyperlin_cl.reference_4d import edge_value, hash_corner_4d
from pyperlin_cl.tables import EDGE_GRADIENTS_4D, GlibcRandom, SplitMix64, Tables
from pyperlin_cl.variants import ALL_VARIANTS, PRESETS, Variant

IMPROVED = PRESETS["improved"]
SOURCES = {"improved": Tables.improved, "noise_c": Tables.noise_c, "seed7": lambda: Tables.from_seed(7)}


def test_corrected_improved_noise_4d_check_value():
    # The check value of the corrected ImprovedNoise4D at (3.14, 42, 7, 0.5), float64.
    assert R.noise((3.14, 42, 7, 0.5), IMPROVED, Tables.improved()) == 0.35757996761599986


def _perlin_4d(x, y, z, w, p, posted=False):
    """ImprovedNoise4D written out the way Perlin's Java does it (doubled permutation, nested
    hashes, 15 lerps), with the intended or the posted grad: a model independent of reference.py."""
    def fade(t):
        return t * t * t * (t * (t * 6 - 15) + 10)

    def lerp(t, a, b):
        return a + t * (b - a)

    def grad(h, x, y, z, w):
        h &= 31
        a, b, c = y, z, w
        sel = h >> 3
        if sel == 0 and not posted:
            a, b, c = x, y, z
        elif sel == 1:
            a, b, c = w, x, y
        elif sel == 2:
            a, b, c = z, w, x
        return ((a if h & 4 else -a) + (b if h & 2 else -b)) + (c if h & 1 else -c)

    P = list(p) + list(p)
    X, Y, Z, W = (math.floor(v) & 255 for v in (x, y, z, w))
    x, y, z, w = (v - math.floor(v) for v in (x, y, z, w))
    a, b, c, d = fade(x), fade(y), fade(z), fade(w)
    A = P[X] + Y; AA = P[A] + Z; AB = P[A + 1] + Z
    B = P[X + 1] + Y; BA = P[B] + Z; BB = P[B + 1] + Z
    AAA, AAB, ABA, ABB = P[AA] + W, P[AA + 1] + W, P[AB] + W, P[AB + 1] + W
    BAA, BAB, BBA, BBB = P[BA] + W, P[BA + 1] + W, P[BB] + W, P[BB + 1] + W

    def plane(wo, i):
        return lerp(c, lerp(b, lerp(a, grad(P[AAA + i], x, y, z, wo), grad(P[BAA + i], x - 1, y, z, wo)),
                            lerp(a, grad(P[ABA + i], x, y - 1, z, wo), grad(P[BBA + i], x - 1, y - 1, z, wo))),
                    lerp(b, lerp(a, grad(P[AAB + i], x, y, z - 1, wo), grad(P[BAB + i], x - 1, y, z - 1, wo)),
                         lerp(a, grad(P[ABB + i], x, y - 1, z - 1, wo), grad(P[BBB + i], x - 1, y - 1, z - 1, wo))))
    return lerp(d, plane(w, 0), plane(w - 1, 1))


def test_reference_matches_an_independent_transcription_of_improved_noise_4d():
    rnd = random.Random(11)
    tables = Tables.improved()
    for _ in range(400):
        point = tuple(rnd.uniform(-300, 300) for _ in range(4))
        assert R.noise(point, IMPROVED, tables) == _perlin_4d(*point, tables.perm)
    assert _perlin_4d(3.14, 42, 7, 0.5, tables.perm) == 0.35757996761599986


def test_posted_grad_differs_and_has_no_zero_w():
    rnd = random.Random(5)
    values = {h: edge_value(h, *(rnd.uniform(-1, 1) for _ in range(4)), posted=True) for h in range(32)}
    # the posted form evaluates group 0 as group 3 (no zero w)
    unit = (0.5, 0.25, 0.125, 0.0625)
    for h in range(8):
        assert edge_value(h, *unit, posted=True) == edge_value(h + 24, *unit)
        assert edge_value(h, *unit) != edge_value(h, *unit, posted=True)
    assert len(values) == 32
    point = (3.14, 42, 7, 0.5)
    posted = _perlin_4d(*point, Tables.improved().perm, posted=True)
    assert posted != R.noise(point, IMPROVED, Tables.improved())


def test_the_32_edges_of_the_hypercube():
    assert len(set(EDGE_GRADIENTS_4D)) == 32
    for g in EDGE_GRADIENTS_4D:
        assert sorted(abs(c) for c in g) == [0, 1, 1, 1]
    for axis in range(4):  # each component is the zero one in exactly 8 edges
        assert sum(g[axis] == 0 for g in EDGE_GRADIENTS_4D) == 8
    rnd = random.Random(2)
    for h in range(32):  # the table is the function
        offset = [rnd.uniform(-1, 1) for _ in range(4)]
        assert edge_value(h, *offset) == pytest.approx(sum(g * d for g, d in zip(EDGE_GRADIENTS_4D[h], offset)),
                                                       abs=1e-15)


def _recipe_4d(rnd, draws_before):
    for _ in range(draws_before):
        rnd()
    table = []
    for _ in range(256):
        while True:
            v = [(rnd() % 512 - 256) / 256 for _ in range(4)]
            if any(v):
                break
        s = float(np.float32(math.sqrt(sum(c * c for c in v))))
        table.append(tuple(float(np.float32(c / s)) for c in v))
    return tuple(table)


def test_noise_c_4d_table_follows_the_1d_to_3d_draws_and_the_shuffle():
    # noise.c's init draws 256 * (1 + 2 + 3) gradient components, then 255 shuffle values.
    assert Tables.noise_c().g4 == _recipe_4d(GlibcRandom(1), 256 * 6 + 255)
    assert Tables.improved().g4 == Tables.noise_c().g4


def test_seeded_4d_table_is_drawn_last_from_the_same_stream():
    # SplitMix64(seed): 6 * 256 gradient draws (no all-zero 2D/3D vector for seed 7), then the
    # Fisher-Yates shuffle's below() draws, then the 4D table.
    rnd = SplitMix64(7)
    for _ in range(6 * 256):
        rnd()
    for i in range(255, 0, -1):
        rnd.below(i + 1)
    assert Tables.from_seed(7).g4 == _recipe_4d(rnd, 0)


@pytest.mark.parametrize("source", sorted(SOURCES))
def test_4d_gradients_are_unit_vectors(source):
    for g in SOURCES[source]().g4:
        assert math.sqrt(sum(c * c for c in g)) == pytest.approx(1.0, abs=1e-6)


def test_user_4d_table():
    g4 = np.random.default_rng(1).normal(size=(256, 4))
    tables = Tables.from_arrays(list(range(256)), {4: g4})
    assert np.array_equal(np.array(tables.g4), g4)
    assert tables.g3 == Tables.noise_c().g3
    # user gradients feed the reference's 4D random set
    point = (0.3, 0.6, 0.2, 0.9)
    assert R.noise(point, Variant("quintic", "random"), tables) != R.noise(point, Variant("quintic", "random"),
                                                                         Tables.from_arrays(list(range(256))))


@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
def test_4d_lattice_points_give_zero_and_periods_repeat(variant):
    tables = Tables.from_seed(3)
    for corner in itertools.product((-3, 0, 7), (1, 250), (-1, 4), (0, 300)):
        assert R.noise(corner, variant, tables) == 0.0
    rnd = random.Random(8)
    period = (3, 5, 4, 6)
    for _ in range(50):
        p = [rnd.uniform(-10, 10) for _ in range(4)]
        for axis in range(4):
            q = list(p)
            q[axis] += 2 * period[axis]
            assert R.noise(p, variant, tables, period) == pytest.approx(R.noise(q, variant, tables, period),
                                                                       abs=1e-13)


@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
def test_4d_bound(variant):
    tables = Tables.from_seed(5)
    bound = R.bound(variant, tables, 4)
    rnd = random.Random(9)
    largest = max(abs(R.noise([rnd.uniform(-50, 50) for _ in range(4)], variant, tables)) for _ in range(3000))
    assert largest <= bound
    assert bound == (math.sqrt(3) if variant.gradients == "edges" else pytest.approx(1.0, abs=1e-6))


# One golden point per value of hash & 31 at the cell's (0,0,0,0) corner (the first entry):
# all 32 edge gradients are exercised. Pinned from this reference.
IMPROVED_GOLDEN_4D = [
    (0, (0.25, 0.5, 0.75, 0.375), 0.10476585169089958),
    (1, (0.25, 8.5, 0.75, 1.375), -0.3486011675122427),
    (2, (0.25, 1.5, 3.75, 2.375), 0.04580639392952435),
    (3, (0.25, 3.5, 0.75, 0.375), -0.04656159166188445),
    (4, (0.25, 0.5, 1.75, 3.375), -0.00730352578102611),
    (5, (0.25, 0.5, 0.75, 2.375), 0.03785582612908911),
    (6, (0.25, 0.5, 2.75, 0.375), -0.036067033841391094),
    (7, (0.25, 1.5, 3.75, 1.375), -0.3797844824875938),
    (8, (0.25, 1.5, 1.75, 2.375), 0.3825519822858041),
    (9, (0.25, 0.5, 1.75, 0.375), 0.2848201630404219),
    (10, (0.25, 4.5, 0.75, 3.375), 0.12883092828269582),
    (11, (0.25, 4.5, 3.75, 0.375), -0.19577661374933086),
    (12, (0.25, 0.5, 1.75, 2.375), 0.4442526131460909),
    (13, (0.25, 0.5, 3.75, 3.375), -0.16731507606164087),
    (14, (0.25, 9.5, 0.75, 3.375), 0.419460198681918),
    (15, (0.25, 3.5, 3.75, 0.375), -0.054041294584749267),
    (16, (0.25, 0.5, 3.75, 0.375), -0.03301953994377982),
    (17, (0.25, 0.5, 1.75, 1.375), -0.5851132713141851),
    (18, (0.25, 1.5, 0.75, 2.375), -0.4690016811800888),
    (19, (0.25, 1.5, 2.75, 2.375), -0.05160637033986859),
    (20, (0.25, 0.5, 2.75, 1.375), -0.23391247977269813),
    (21, (0.25, 2.5, 3.75, 2.375), -0.34093651943840086),
    (22, (0.25, 2.5, 3.75, 0.375), 0.2511483369162306),
    (23, (0.25, 0.5, 2.75, 2.375), 0.16975622771133203),
    (24, (0.25, 0.5, 2.75, 3.375), -0.1149121644848492),
    (25, (0.25, 1.5, 0.75, 1.375), 0.17647313240740914),
    (26, (0.25, 0.5, 0.75, 1.375), -0.3563492750399746),
    (27, (0.25, 0.5, 3.75, 1.375), -0.5573414014070295),
    (28, (0.25, 1.5, 2.75, 1.375), 0.08843808640085626),
    (29, (0.25, 7.5, 2.75, 1.375), -0.02428499086818192),
    (30, (0.25, 0.5, 0.75, 3.375), 0.17121255838719662),
    (31, (0.25, 2.5, 3.75, 1.375), 0.1857446047652047),
]

# (tables, variant, point, value), pinned from this reference.
GOLDEN_4D = [
    ('improved', 'original', (-10.558, -15.873, -4.158, -13.801), 0.018773905210117344),
    ('improved', 'original', (-17.339, -3.936, 16.718, 12.018), -0.21494868863893163),
    ('improved', 'original', (10.607, -11.123, 1.467, -8.933), -0.0005957111908044934),
    ('improved', 'improved', (-13.093, -15.753, -11.424, 17.099), -0.04689412595059568),
    ('improved', 'improved', (13.157, 12.266, 12.018, -12.263), 0.12419169309298583),
    ('improved', 'improved', (-7.606, 5.079, 9.276, 14.186), -0.10160567472095543),
    ('improved', 'quintic+random', (15.202, -16.531, 4.234, 6.868), -0.07049745007557393),
    ('improved', 'quintic+random', (0.238, -12.888, -1.056, -16.426), 0.164544012627932),
    ('improved', 'quintic+random', (17.384, 14.619, 1.906, -7.99), -0.0980326026402131),
    ('improved', 'cubic+edges', (16.355, 2.895, 15.293, 13.922), -0.0689600607217547),
    ('improved', 'cubic+edges', (0.335, -3.442, 3.956, -2.758), -0.3245194052806016),
    ('improved', 'cubic+edges', (-13.547, -7.796, 12.504, -18.27), 0.4030505922817318),
    ('noise_c', 'original', (-18.147, 5.054, -8.783, 1.385), -0.04000335542516576),
    ('noise_c', 'original', (-1.15, -6.286, 19.891, -12.177), 0.10923703555249814),
    ('noise_c', 'original', (-3.488, -11.893, 5.307, -8.948), -0.07354434836095348),
    ('noise_c', 'improved', (-5.767, 9.878, -7.173, 2.341), 0.46367555922520126),
    ('noise_c', 'improved', (16.173, -15.961, -17.536, -10.845), 0.1622164116453591),
    ('noise_c', 'improved', (10.606, 4.617, -10.503, -6.757), -0.16807786625799537),
    ('noise_c', 'quintic+random', (-12.898, -1.639, -18.288, 7.892), 0.27075890248081796),
    ('noise_c', 'quintic+random', (15.837, 18.19, 9.395, 18.395), 0.04674688194151184),
    ('noise_c', 'quintic+random', (-19.272, -8.44, 18.64, 11.01), -0.0032520374581438026),
    ('noise_c', 'cubic+edges', (-3.583, 17.732, 4.82, 12.717), -0.6417934921179024),
    ('noise_c', 'cubic+edges', (-8.264, -12.343, -2.234, -14.542), 0.02783448108808699),
    ('noise_c', 'cubic+edges', (-4.735, 18.473, -6.748, -19.624), -0.05981501177805344),
    ('seed7', 'original', (-18.208, -13.217, 11.35, -5.491), 0.06834581213915647),
    ('seed7', 'original', (-8.387, -16.116, 19.27, -3.042), 0.07270644204937943),
    ('seed7', 'original', (-11.683, -17.626, -17.789, -13.253), 0.3711950492216077),
    ('seed7', 'improved', (7.073, -14.014, -18.364, -0.373), 0.17988034961936927),
    ('seed7', 'improved', (-10.038, 19.905, -15.109, 1.17), 0.31939772054344473),
    ('seed7', 'improved', (10.952, -3.627, 19.506, -0.89), -0.24888300760915846),
    ('seed7', 'quintic+random', (-10.326, -3.575, -18.525, -3.151), 0.1096898433285291),
    ('seed7', 'quintic+random', (-10.057, 15.572, 13.242, -0.057), 0.18995901984247943),
    ('seed7', 'quintic+random', (-18.734, -9.824, -10.304, -11.677), -0.21151992638699352),
    ('seed7', 'cubic+edges', (-10.741, 14.788, -14.332, -17.949), 0.39696560143759885),
    ('seed7', 'cubic+edges', (17.121, 2.614, 19.623, -3.882), -0.5755380312015014),
    ('seed7', 'cubic+edges', (16.038, 6.159, 11.634, 9.789), 0.5025078830687942),
]

# (variant, mode, point, value) of 4-octave sums with period (5, 6, 7, 3), improved tables.
FRACTAL_GOLDEN_4D = [
    ('original', 'fbm', (-0.103, -7.328, -5.203, 6.729), 0.10753691659402084),
    ('original', 'turbulence', (7.196, 7.642, -2.941, 2.824), 0.14835687127661115),
    ('improved', 'fbm', (5.391, 2.565, 5.667, 0.504), -0.02755960593214412),
    ('improved', 'turbulence', (2.785, 3.347, -4.171, 7.61), 0.1993878578140622),
    ('quintic+random', 'fbm', (8.213, -7.661, 8.48, 8.312), 0.08098790837047362),
    ('quintic+random', 'turbulence', (3.03, -8.198, 7.181, -6.703), 0.10097507325048498),
    ('cubic+edges', 'fbm', (8.434, 3.009, -7.911, -5.989), -0.2162514917793014),
    ('cubic+edges', 'turbulence', (2.433, 1.246, 4.437, 7.695), 0.14909341262981762),
]


@pytest.mark.parametrize("h, point, value", IMPROVED_GOLDEN_4D)
def test_improved_golden_4d(h, point, value):
    tables = Tables.improved()
    assert hash_corner_4d(tables.perm, [math.floor(c) for c in point]) & 31 == h
    assert R.noise(point, IMPROVED, tables) == value


@pytest.mark.parametrize("source, variant, point, value", GOLDEN_4D)
def test_golden_4d(source, variant, point, value):
    assert R.noise(point, Variant.parse(variant), SOURCES[source]()) == value


@pytest.mark.parametrize("variant, mode, point, value", FRACTAL_GOLDEN_4D)
def test_fractal_golden_4d(variant, mode, point, value):
    assert R.fractal(point, Variant.parse(variant), Tables.improved(), octaves=4, mode=mode,
                     period=(5, 6, 7, 3)) == value
