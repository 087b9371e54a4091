"""The reference's analytic derivatives against central differences of its own values (error ~ h^2),
and the exact values at lattice points."""

from __future__ import annotations

import math
import random

import pytest

from pyperlin_cl import reference as R
from pyperlin_cl.reference_4d import edge_value, hash_corner_4d, partial_hash_4d
from pyperlin_cl.tables import Tables
from pyperlin_cl.variants import ALL_VARIANTS

FRACTALS = {  # name: fractal parameters
    "single": dict(octaves=1),
    "fbm3": dict(octaves=3, lacunarity=2.0, gain=0.5, mode="fbm"),
    "turbulence3": dict(octaves=3, lacunarity=1.9, gain=0.6, mode="turbulence", period=5),
    "ridged3": dict(octaves=3, lacunarity=2.0, gain=0.5, mode="ridged"),
    "ridged3-periodic": dict(octaves=3, lacunarity=1.9, gain=0.6, mode="ridged", period=5, offset=0.9,
                             ridge_gain=1.4),
}
H = 1e-2  # the larger step; the error at H / 2 must be about a quarter of the error at H


def tables_for(variant) -> Tables:
    return Tables.noise_c() if variant.gradients == "random" else Tables.improved()


def ridged_kink_sides(point, variant, tables, params) -> tuple[tuple[int, int], ...]:
    """Per octave of the ridged sum at ``point``: the sign of its noise n (|n| has a kink at 0)
    and which piece of its weight's clamp(ridge_gain s_prev, 0, 1) holds (0 below, 1 inside,
    2 above; octave 0 has no weight)."""
    octaves, lacunarity = params["octaves"], params.get("lacunarity", 2.0)
    offset, ridge_gain = params.get("offset", 1.0), params.get("ridge_gain", 2.0)
    sides, previous = [], None
    for o in range(octaves):
        n = R.noise([lacunarity**o * c for c in point], variant, tables, R.octave_period(params.get("period"),
                                                                                         lacunarity, o))
        piece = 1 if previous is None else (0 if previous * ridge_gain <= 0 else 1 if previous * ridge_gain < 1 else 2)
        sides.append((R.sign(n), piece))
        previous = R.ridged_signal(n, previous, offset, ridge_gain)
    return tuple(sides)


def clear_of_ridged_kinks(point, variant, tables, params, reach) -> bool:
    """Whether the ridged sum is smooth over the stencils' box around ``point`` (every corner,
    edge midpoint and face centre of the cube of half-width ``reach``; a stencil reaches at most
    that far along each axis): every octave's sign of n and piece of the clamp are the same at
    all of them as at the point, and at the point |n| and |ridge_gain s_prev - 1| keep 0.02 (in
    the octave's and the weight's own units). A kink between those samples would break the h^2
    ratio the test asserts, so the few this misses cannot make it pass wrongly."""
    dim = len(point)
    centre = ridged_kink_sides(point, variant, tables, params)
    lacunarity, ridge_gain = params.get("lacunarity", 2.0), params.get("ridge_gain", 2.0)
    previous = None
    for o in range(params["octaves"]):
        n = R.noise([lacunarity**o * c for c in point], variant, tables,
                    R.octave_period(params.get("period"), lacunarity, o))
        if abs(n) < 0.02 or (previous is not None and abs(previous * ridge_gain - 1.0) < 0.02):
            return False
        previous = R.ridged_signal(n, previous, params.get("offset", 1.0), ridge_gain)
    for shift in range(3**dim):
        offsets = [(shift // 3**a) % 3 - 1 for a in range(dim)]
        if ridged_kink_sides([c + reach * d for c, d in zip(point, offsets)], variant, tables, params) != centre:
            return False
    return True


def smooth_points(variant, tables, dim, params, count, margin, rng) -> list[tuple[float, ...]]:
    """Random points whose every octave's fractions keep ``margin`` (in that octave's units) from
    the cell faces, for turbulence whose octaves keep clear of n = 0 (|n| has a kink there), and
    for the ridged sum clear of its kinks (:func:`clear_of_ridged_kinks`, over the stencils' reach)."""
    points = []
    octaves, lacunarity = params.get("octaves", 1), params.get("lacunarity", 2.0)
    while len(points) < count:
        point = tuple(rng.uniform(-9.0, 9.0) for _ in range(dim))
        ok = True
        for o in range(octaves):
            scaled = [lacunarity**o * c for c in point]
            if any(min(c - math.floor(c), math.ceil(c) - c) < margin * lacunarity**o for c in scaled):
                ok = False
            period = R.octave_period(params.get("period"), lacunarity, o)
            if params.get("mode") == "turbulence" and abs(R.noise(scaled, variant, tables, period)) < 0.05:
                ok = False
        if ok and params.get("mode") == "ridged":
            ok = clear_of_ridged_kinks(point, variant, tables, params, margin / 3)
        if ok:
            points.append(point)
    return points


def central_differences(f, point, h) -> tuple[float, ...]:
    """Gradient (f(p + h e_i) - f(p - h e_i)) / 2h and Hessian by the second-order stencils."""
    dim = len(point)

    def at(*shifts):
        p = list(point)
        for axis, amount in shifts:
            p[axis] += amount
        return f(p)
    centre = at()
    gradient = [(at((i, h)) - at((i, -h))) / (2 * h) for i in range(dim)]
    hessian = []
    for i, j in R.HESSIAN_PAIRS[dim]:
        if i == j:
            hessian.append((at((i, h)) - 2 * centre + at((i, -h))) / (h * h))
        else:
            hessian.append((at((i, h), (j, h)) - at((i, h), (j, -h)) - at((i, -h), (j, h))
                            + at((i, -h), (j, -h))) / (4 * h * h))
    return (centre, *gradient, *hessian)


@pytest.mark.parametrize("fractal", sorted(FRACTALS))
@pytest.mark.parametrize("dim", [1, 2, 3, 4])
@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
def test_derivatives_match_central_differences_to_order_h_squared(variant, dim, fractal):
    params = FRACTALS[fractal]
    tables = tables_for(variant)
    rng = random.Random(f"{variant.name}{dim}{fractal}")
    points = smooth_points(variant, tables, dim, params, 6, 3 * H, rng)

    def value(p):
        return R.fractal(p, variant, tables, **params)
    errors = {}
    scales = [1.0, 1.0]  # the largest magnitude of the exact gradient and Hessian components (at least 1)
    for h in (H, H / 2):
        worst_gradient = worst_hessian = 0.0
        for point in points:
            exact = R.fractal_derivatives(point, variant, tables, **params, order=2)
            scales = [max(scales[0], *map(abs, exact[1:1 + dim])), max(scales[1], *map(abs, exact[1 + dim:]))]
            estimate = central_differences(value, point, h)
            assert exact[0] == estimate[0]  # the value is fractal()'s, bit for bit
            worst_gradient = max(worst_gradient, *(abs(a - b) for a, b in zip(exact[1:1 + dim], estimate[1:1 + dim])))
            worst_hessian = max(worst_hessian, *(abs(a - b) for a, b in zip(exact[1 + dim:], estimate[1 + dim:])))
        errors[h] = (worst_gradient, worst_hessian)
    for part in (0, 1):
        coarse, fine = errors[H][part], errors[H / 2][part]
        # the analytic values are the limit the stencils approach (the ridged sum's Hessians, products
        # of gradients at up to lacunarity^2 the octave's frequency, are larger: the bound scales with them)
        assert coarse < 0.2 * scales[part], (errors, scales)
        assert 3.5 < coarse / fine < 4.5, (part, errors)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
def test_at_a_lattice_point_the_gradient_is_the_corners_and_the_value_zero(variant, dim):
    tables = tables_for(variant)
    rng = random.Random(dim)
    for _ in range(20):
        corner = [rng.randrange(-300, 300) for _ in range(dim)]
        jet = R.noise_jet([float(c) for c in corner], variant, tables)
        assert jet.value == 0.0
        expected = R.corner_gradient(variant, tables, [c % 256 for c in corner])
        assert jet.gradient == pytest.approx(expected, abs=0.0)  # exactly: every other weight is 0


@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
def test_at_a_4d_lattice_point_the_gradient_is_the_corners_and_the_value_zero(variant):
    """The 4D corner's gradient: edge h & 31 read off ImprovedNoise4D's grad() at the unit vectors
    (reference_4d.edge_value, as intended), or the random table's G4[P[P[P[X]+Y]+Z]+W] entry."""
    tables = tables_for(variant)
    rng = random.Random(4)
    for _ in range(20):
        corner = [rng.randrange(-300, 300) for _ in range(4)]
        wrapped = [c % 256 for c in corner]
        jet = R.noise_jet([float(c) for c in corner], variant, tables)
        assert jet.value == 0.0
        if variant.gradients == "edges":
            h = hash_corner_4d(tables.perm, wrapped)
            expected = [edge_value(h, *(float(a == k) for a in range(4))) for k in range(4)]
            assert sum(c == 0 for c in expected) == 1 and all(abs(c) in (0.0, 1.0) for c in expected)
        else:
            expected = tables.g4[partial_hash_4d(tables.perm, wrapped)]
        assert jet.gradient == pytest.approx(tuple(expected), abs=0.0)


def test_component_names_follow_the_layout():
    assert R.component_names(4, 2) == ("value", "dx", "dy", "dz", "dw", "dxx", "dyy", "dzz", "dww",
                                       "dxy", "dxz", "dxw", "dyz", "dyw", "dzw")
    assert R.component_names(4, 1) == ("value", "dx", "dy", "dz", "dw")
    assert R.component_names(4, 0) == ("value",)
    assert R.component_names(3, 2) == ("value", "dx", "dy", "dz", "dxx", "dyy", "dzz", "dxy", "dxz", "dyz")
    assert R.component_names(2, 2) == ("value", "dx", "dy", "dxx", "dyy", "dxy")
    assert R.component_names(1, 2) == ("value", "dx", "dxx")
    assert R.component_names(2, 1) == ("value", "dx", "dy")
    assert R.component_names(3, 0) == ("value",)


@pytest.mark.parametrize("kind", ["cubic", "quintic"])
def test_fade_slope_and_curvature_are_the_fades_derivatives(kind):
    h = 1e-4
    for i in range(1, 20):
        t = i / 20
        slope = (R.fade(t + h, kind) - R.fade(t - h, kind)) / (2 * h)
        curvature = (R.fade(t + h, kind) - 2 * R.fade(t, kind) + R.fade(t - h, kind)) / h**2
        assert R.fade_slope(t, kind) == pytest.approx(slope, abs=1e-7)
        assert R.fade_curvature(t, kind) == pytest.approx(curvature, abs=1e-5)
    assert R.fade_slope(0.0, kind) == R.fade_slope(1.0, kind) == 0.0
    expected_ends = (6.0, -6.0) if kind == "cubic" else (0.0, 0.0)
    assert (R.fade_curvature(0.0, kind), R.fade_curvature(1.0, kind)) == expected_ends


def test_the_ridged_chain_by_hand_inside_and_on_the_clamp():
    """One octave's ridged jet in 1D, worked by hand: n = 0.3, n' = 1, n'' = 2, offset 1, so
    a = 0.7, a' = -1, a'' = -2, r = 0.49, r' = 2 a a' = -1.4, r'' = 2 (a'^2 + a a'') = -0.8."""
    pairs = R.HESSIAN_PAIRS[1]
    first = R.ridged_signal_jet(0.3, [1.0], [2.0], pairs, None, 1.0, 2.0)
    assert first[0] == pytest.approx(0.49) and first[1] == pytest.approx([-1.4]) and first[2] == pytest.approx([-0.8])
    # inside the clamp: s_prev = 0.25, s_prev' = 0.4, s_prev'' = 0.1, ridge gain 2: w = 0.5, w' = 0.8, w'' = 0.2;
    # s' = w r' + r w' = -0.308, s'' = w r'' + 2 r' w' + r w'' = -2.542
    inside = R.ridged_signal_jet(0.3, [1.0], [2.0], pairs, (0.25, [0.4], [0.1]), 1.0, 2.0)
    assert inside[0] == pytest.approx(0.245) and inside[1] == pytest.approx([-0.308])
    assert inside[2] == pytest.approx([-2.542])
    # on the clamp's upper end (2 * 0.5 = 1) and above it: w = 1 and the constant side's derivative 0
    for previous in (0.5, 0.8):
        clamped = R.ridged_signal_jet(0.3, [1.0], [2.0], pairs, (previous, [0.4], [0.1]), 1.0, 2.0)
        assert clamped[0] == pytest.approx(0.49) and clamped[1] == pytest.approx([-1.4])
        assert clamped[2] == pytest.approx([-0.8])
    # at n = 0 the kink of |n| takes sign(0) = 0: the ridge's derivatives vanish there
    kink = R.ridged_signal_jet(0.0, [1.0], [2.0], pairs, None, 1.0, 2.0)
    assert kink == (1.0, [0.0], [0.0])
