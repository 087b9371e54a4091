"""The fade claim, exactly: what the noise's second derivative does at a cell face x = k.

Across the face the noise is n = (1 - s(f)) A + s(f) B in each of the two cells, with s the
fade, f the fraction along x, A and B the (y, z)-blends of the two lattice planes' corner
contributions g . (p - c) (linear in x). Differentiating twice, every term with s' vanishes at
the face (s'(0) = s'(1) = 0 for both fades), and so do A'' and B'', leaving

    right side (cell [k, k+1], f -> 0):   s''(0) (P[k+1] - P[k])
    left side  (cell [k-1, k], f -> 1):   s''(1) (P[k] - P[k-1])

where P[j] is the (y, z)-blend of plane j's corner contributions at the point (k, y, z). The
quintic fade has s''(0) = s''(1) = 0: d2n/dx2 = 0 from both sides. The cubic fade has s''(0) = 6
and s''(1) = -6, so the one-sided second derivatives differ by

    jump = right - left = 6 (P[k+1] - P[k-1]),

a value fixed by the two neighbouring planes alone (in 1D: -6 (g[k+1] + g[k-1])).
:func:`predicted_jump` evaluates this formula; the reference's analytic second derivatives
(:func:`one_sided_curvatures`) confirm it, and :func:`markdown` prints both beside the
finite-difference estimates of :mod:`.artefacts` for the ``figures`` command.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .. import reference as R
from ..noise import Noise
from .artefacts import LINE_SAMPLES_PER_CELL, LINE_Y, LINE_Y_STEP, LINE_Z, face_changes


def plane_blend(noise: Noise, plane: int, face: int, rest: Sequence[float]) -> float:
    """P[plane]: the (y, z)-blend, with the fade weights of ``rest`` = (y[, z]), of lattice plane
    x = ``plane``'s corner contributions at the point (``face``, *rest)."""
    cells = [math.floor(c) for c in rest]
    fractions = [c - cell for c, cell in zip(rest, cells)]
    weights = [R.fade(f, noise.variant.fade) for f in fractions]
    total = 0.0
    for bits in range(1 << len(rest)):
        offsets = [(bits >> a) & 1 for a in range(len(rest))]
        weight = 1.0
        for w, o in zip(weights, offsets):
            weight *= w if o else 1.0 - w
        corner = [R.wrap(plane, _axis_period(noise, 0))] + \
                 [R.wrap(cell + o, _axis_period(noise, a + 1)) for a, (cell, o) in enumerate(zip(cells, offsets))]
        gradient = R.corner_gradient(noise.variant, noise.tables, corner)
        offset = [float(face - plane)] + [f - o for f, o in zip(fractions, offsets)]
        total += weight * R.dot(gradient, offset)
    return total


def _axis_period(noise: Noise, axis: int) -> int | None:
    return None if noise.period is None else noise.period[axis]


def predicted_jump(noise: Noise, face: int, rest: Sequence[float]) -> float:
    """right - left of d2n/dx2 at (face, *rest): s''(0) (P[k+1] - P[k]) - s''(1) (P[k] - P[k-1])
    (6 (P[k+1] - P[k-1]) for the cubic fade, 0 for the quintic)."""
    kind = noise.variant.fade
    above, here, below = (plane_blend(noise, face + d, face, rest) for d in (1, 0, -1))
    return R.fade_curvature(0.0, kind) * (above - here) - R.fade_curvature(1.0, kind) * (here - below)


def one_sided_curvatures(noise: Noise, face: int, rest: Sequence[float]) -> tuple[float, float]:
    """(left, right) d2n/dx2 at (face, *rest) from the reference's analytic derivatives: the jet of
    the cell below at fraction 1 and of the cell above at fraction 0 (one octave)."""
    cells = [math.floor(c) for c in rest]
    fractions = [c - cell for c, cell in zip(rest, cells)]
    left = R.noise_jet_in_cell([face - 1, *cells], [1.0, *fractions], noise.variant, noise.tables, noise.period)
    right = R.noise_jet_in_cell([face, *cells], [0.0, *fractions], noise.variant, noise.tables, noise.period)
    return left.hessian[0], right.hessian[0]


def face_rows(noise: Noise, faces: int = 6, samples_per_cell: int = LINE_SAMPLES_PER_CELL) -> list[tuple]:
    """For faces x = 1..faces on the first line of :func:`.artefacts.face_changes` (y = LINE_Y,
    z = LINE_Z): (x, left, right, exact jump, predicted jump, finite-difference jump at h, at h/2)."""
    estimates = [face_changes(noise, cells=faces + 1, lines=1, samples_per_cell=n)[0][0]
                 for n in (samples_per_cell, 2 * samples_per_cell)]
    rows = []
    for k in range(1, faces + 1):
        left, right = one_sided_curvatures(noise, k, (LINE_Y, LINE_Z))
        rows.append((k, left, right, right - left, predicted_jump(noise, k, (LINE_Y, LINE_Z)),
                     float(estimates[0][k - 1]), float(estimates[1][k - 1])))
    return rows


def markdown(noises: Sequence[Noise], faces: int = 6) -> str:
    """The section of figures.md with the exact one-sided values beside the estimates."""
    lines = ["", "## The second derivative at cell faces, exactly", "",
             "One-sided d2n/dx2 at the faces x = k of the first line above (y = "
             f"{LINE_Y}, z = {LINE_Z}), from the reference's analytic derivatives; the predicted jump is "
             "s''(0) (P[k+1] - P[k]) - s''(1) (P[k] - P[k-1]), P[j] being lattice plane j's blended corner "
             "contributions on the face (6 (P[k+1] - P[k-1]) for the cubic fade: pyperlin_cl/study/fade_jump.py). "
             f"The estimates are the finite-difference jumps above at h = 1/{LINE_SAMPLES_PER_CELL} and h/2 "
             f"(y step {LINE_Y_STEP} between lines).", "",
             "| variant | x | left | right | exact jump | predicted jump | estimate (h) | estimate (h/2) |",
             "|---|---|---|---|---|---|---|---|"]
    for noise in noises:
        for k, left, right, jump, predicted, coarse, fine in face_rows(noise, faces):
            lines.append(f"| {noise.variant.name} | {k} | {left:.6g} | {right:.6g} | {jump:.6g} | {predicted:.6g} | "
                         f"{coarse:.6g} | {fine:.6g} |")
    return "\n".join(lines) + "\n"


def kernel_face_curvatures(noise: Noise, faces: Sequence[int], rest: Sequence[float]) -> np.ndarray:
    """d2n/dx2 that ``noise``'s kernels give at (k, *rest) for each face k: the right side (the
    split puts a face in the cell above)."""
    points = np.array([[float(k), *rest] for k in faces])
    return noise.at(points, derivatives=2)[1 + points.shape[1]]
