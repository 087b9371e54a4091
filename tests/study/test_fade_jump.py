"""The fade claim, exactly: at a face x = k the quintic fade's d2n/dx2 is 0 from both sides; the
cubic fade's one-sided values differ by 6 (P[k+1] - P[k-1]), predicted from the neighbouring planes."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import accuracy
from pyperlin_cl.study import fade_jump

RESTS = {1: [()], 2: [(0.37,), (-4.81,)], 3: [(0.37, 0.71), (3.2, -1.45), (-7.9, 12.3)]}


@pytest.mark.parametrize("gradients", ["edges", "random"])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_quintic_second_derivative_is_zero_on_both_sides_of_a_face(queue, dim, gradients):
    noise = pn.Noise(pn.Variant("quintic", gradients), device=queue, impl="direct", dtype="float64")
    for rest in RESTS[dim]:
        for k in range(-5, 6):
            assert fade_jump.one_sided_curvatures(noise, k, rest) == (0.0, 0.0)
            assert fade_jump.predicted_jump(noise, k, rest) == 0.0
        assert np.all(fade_jump.kernel_face_curvatures(noise, range(-5, 6), rest) == 0.0)


@pytest.mark.parametrize("period", [None, 5])
@pytest.mark.parametrize("gradients", ["edges", "random"])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_cubic_jump_is_six_times_the_difference_of_the_neighbouring_planes(queue, dim, gradients, period):
    noise = pn.Noise(pn.Variant("cubic", gradients), device=queue, impl="direct", dtype="float64", period=period)
    jumps = []
    for rest in RESTS[dim]:
        faces = list(range(-5, 6))
        for k in faces:
            left, right = fade_jump.one_sided_curvatures(noise, k, rest)
            planes = [fade_jump.plane_blend(noise, k + d, k, rest) for d in (1, 0, -1)]
            assert right == pytest.approx(6 * (planes[0] - planes[1]), abs=1e-13)
            assert left == pytest.approx(-6 * (planes[1] - planes[2]), abs=1e-13)
            assert right - left == pytest.approx(6 * (planes[0] - planes[2]), abs=1e-13)
            assert fade_jump.predicted_jump(noise, k, rest) == pytest.approx(right - left, abs=1e-13)
            jumps.append(right - left)
        # the kernels give the right side (a face belongs to the cell above)
        kernel = fade_jump.kernel_face_curvatures(noise, faces, rest)
        rights = [fade_jump.one_sided_curvatures(noise, k, rest)[1] for k in faces]
        scale = max(1.0, float(np.abs(rights).max()))
        assert np.abs(kernel - rights).max() <= accuracy.DERIVATIVE_TOLERANCE["float64"] * scale
    assert np.abs(jumps).max() > 0.5  # a real jump, not rounding


def test_one_dimensional_jump_is_minus_six_times_the_neighbouring_gradients(queue):
    noise = pn.Noise("original", device=queue, impl="direct", dtype="float64")  # cubic, noise.c's G1
    for k in range(1, 20):
        g = [noise.tables.g1[noise.tables.perm[j % 256]] for j in (k - 1, k + 1)]
        left, right = fade_jump.one_sided_curvatures(noise, k, ())
        assert right - left == pytest.approx(-6 * (g[0] + g[1]), abs=1e-14)


def test_finite_difference_estimates_approach_the_exact_jumps(queue):
    cubic = pn.Noise(pn.Variant("cubic", "edges"), device=queue, dtype="float64")
    rows = fade_jump.face_rows(cubic, faces=4)
    for k, left, right, jump, predicted, coarse, fine in rows:
        assert predicted == pytest.approx(jump, abs=1e-12)
        # the one-sided stencils are O(h) accurate: halving h halves the estimate's error
        assert 1.7 < abs(coarse - jump) / abs(fine - jump) < 2.3, (coarse, fine, jump)
    text = fade_jump.markdown([cubic], faces=2)
    assert "exact jump" in text and text.count("| cubic+edges |") == 2
