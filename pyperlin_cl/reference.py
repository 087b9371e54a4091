"""The pure-Python oracle: Perlin noise step by step, in plain Python floats.

This module is the specification of every kernel in ``kernels/``. It is written to be read,
not to be fast: one scalar function per step of the published algorithms (Perlin 1985,
``noise.c``; Perlin 2002, ``ImprovedNoise.java``), no numpy, no vectorisation.

Conventions shared with the kernels:

* A point has 1 to 4 coordinates ``(x[, y[, z[, w]]])`` in lattice units; the 4D hash and
  gradients are in :mod:`pyperlin_cl.reference_4d`.
* The corner ``(X, Y, Z)`` of a cell is hashed through the permutation ``P`` with every index
  taken modulo 256 (the doubled tables of the originals do exactly this).
* ``random`` gradients: 1D ``G1[P[X]]``, 2D ``G2[P[P[X]+Y]]``, 3D ``G3[P[P[X]+Y]+Z]`` (noise.c).
* ``edges`` gradients: ``EDGE_GRADIENTS[P[P[P[X]+Y]+Z] & 15]`` (ImprovedNoise.java). In 2D and 1D
  the missing coordinates are 0, so 2D and 1D ``edges`` noise is the 3D function on the plane
  z = 0 and the line y = z = 0.
* ``period`` (cells per axis) wraps corner coordinates before hashing: noise(p + period e_i) =
  noise(p). Without a period, the noise repeats every 256 cells (the table size).
* Fractal sums: octave o samples ``noise(lacunarity**o * p)`` with weight ``gain**o`` and period
  ``octave_period(period, lacunarity, o)``; ``fbm`` sums the values, ``turbulence`` their absolute
  values, ``ridged`` Musgrave's ridged signals (:func:`ridged_signal`), and all three divide by the
  sum of the weights.
"""

from __future__ import annotations

import math
from typing import Sequence

from .reference_4d import corner_gradient_4d, corner_value_4d
from .reference_ridged import ridged_bounds, ridged_signal, ridged_signal_jet
from .tables import EDGE_GRADIENTS, EDGE_GRADIENTS_4D, TABLE_SIZE, Tables
from .variants import Variant

# --- step 1: the fade curves --------------------------------------------------------------


def fade_cubic(t: float) -> float:
    """Perlin 1985: s(t) = 3t^2 - 2t^3. Its second derivative 6 - 12t is +-6 at the cell faces."""
    return t * t * (3.0 - 2.0 * t)


def fade_quintic(t: float) -> float:
    """Perlin 2002: s(t) = 6t^5 - 15t^4 + 10t^3, with zero first and second derivatives at 0 and 1."""
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def fade(t: float, kind: str) -> float:
    """The fade curve named ``kind`` (``"cubic"`` or ``"quintic"``) at ``t`` in [0, 1]."""
    return fade_cubic(t) if kind == "cubic" else fade_quintic(t)


def lerp(t: float, a: float, b: float) -> float:
    """Linear interpolation from ``a`` (t = 0) to ``b`` (t = 1)."""
    return a + t * (b - a)


# --- step 2: lattice cell and position inside it ------------------------------------------


def split(coordinate: float) -> tuple[int, float]:
    """The lattice cell below ``coordinate`` and the position in it: (floor(c), c - floor(c))."""
    cell = math.floor(coordinate)
    return cell, coordinate - cell


def wrap(cell: int, period: int | None) -> int:
    """The table index of lattice coordinate ``cell``: modulo the period (if any), then 256."""
    if period is not None:
        cell %= period
    return cell % TABLE_SIZE


# --- step 3: a pseudo-random gradient for each lattice corner ------------------------------


def hash_corner(perm: Sequence[int], corner: Sequence[int]) -> int:
    """P[(P[(P[X] + Y) % 256] + Z) % 256] with missing coordinates taken as 0 (ImprovedNoise.java)."""
    x, y, z = (list(corner) + [0, 0])[:3]
    return perm[(perm[(perm[x] + y) % TABLE_SIZE] + z) % TABLE_SIZE]


def random_gradient(tables: Tables, corner: Sequence[int]) -> tuple[float, ...]:
    """noise.c's gradient lookup: G1[P[X]], G2[P[P[X]+Y]] or G3[P[P[X]+Y]+Z]."""
    p = tables.perm
    if len(corner) == 1:
        return (tables.g1[p[corner[0]]],)
    if len(corner) == 2:
        return tuple(tables.g2[p[(p[corner[0]] + corner[1]) % TABLE_SIZE]])
    x, y, z = corner
    return tuple(tables.g3[(p[(p[x] + y) % TABLE_SIZE] + z) % TABLE_SIZE])


def edge_gradient(tables: Tables, corner: Sequence[int]) -> tuple[float, ...]:
    """ImprovedNoise.java's gradient: one of the 16 edge vectors, chosen by hash & 15."""
    vector = EDGE_GRADIENTS[hash_corner(tables.perm, corner) & 15]
    return tuple(float(c) for c in vector[: len(corner)])


def corner_gradient(variant: Variant, tables: Tables, corner: Sequence[int]) -> tuple[float, ...]:
    """The gradient attached to a (wrapped) lattice corner under ``variant``."""
    if variant.gradients == "random":
        return random_gradient(tables, corner)
    return edge_gradient(tables, corner)


# --- step 4: blend the corner contributions --------------------------------------------------


def dot(gradient: Sequence[float], offset: Sequence[float]) -> float:
    """g . (p - corner), summed in axis order x, y, z."""
    total = 0.0
    for g, d in zip(gradient, offset):
        total += g * d
    return total


def _periods(period, dim: int) -> list[int | None]:
    if period is None:
        return [None] * dim
    if isinstance(period, int):
        return [period] * dim
    return (list(period) + [None] * dim)[:dim]


def noise(point: Sequence[float], variant: Variant, tables: Tables, period=None) -> float:
    """Perlin noise at ``point`` (1 to 4 coordinates): gradients at the cell corners, blended.

    The blend interpolates along x first, then y, then z (then w), as noise.c,
    ImprovedNoise.java and ImprovedNoise4D do.
    """
    dim = len(point)
    periods = _periods(period, dim)
    cells, fractions = zip(*(split(float(c)) for c in point))
    weights = [fade(f, variant.fade) for f in fractions]

    # Corner values, indexed by their bit pattern: bit a set means "cell + 1 along axis a".
    values = []
    for bits in range(1 << dim):
        offsets = [(bits >> a) & 1 for a in range(dim)]
        corner = [wrap(cells[a] + offsets[a], periods[a]) for a in range(dim)]
        offset = [fractions[a] - offsets[a] for a in range(dim)]
        if dim == 4:
            values.append(corner_value_4d(variant.gradients, tables, corner, offset))
        else:
            values.append(dot(corner_gradient(variant, tables, corner), offset))

    # Collapse one axis at a time: x pairs first, then y, then z.
    for axis in range(dim):
        values = [lerp(weights[axis], values[i], values[i + 1]) for i in range(0, len(values), 2)]
    return values[0]


# --- fractal sums over octaves ------------------------------------------------------------


def octave_period(period, lacunarity: float, octave: int):
    """The period of octave ``octave``: period * lacunarity**octave, rounded to whole cells."""
    if period is None:
        return None
    if isinstance(period, int):
        return max(1, round(period * lacunarity**octave))
    return tuple(None if p is None else max(1, round(p * lacunarity**octave)) for p in period)


def fractal(point: Sequence[float], variant: Variant, tables: Tables, octaves: int = 1,
            lacunarity: float = 2.0, gain: float = 0.5, mode: str = "fbm", period=None,
            offset: float = 1.0, ridge_gain: float = 2.0) -> float:
    """The fractal sum of ``mode``, normalised by the weights gain**o:

    * ``fbm``: sum of gain**o * noise;
    * ``turbulence``: sum of gain**o * |noise|;
    * ``ridged``: sum of gain**o * s_o, with s_o the ridged signal of octave o
      (:func:`ridged_signal`, reading ``offset`` and ``ridge_gain``; the other modes ignore them).
    """
    total = 0.0
    weight_sum = 0.0
    previous = None
    for octave in range(octaves):
        frequency = lacunarity**octave
        weight = gain**octave
        value = noise([frequency * c for c in point], variant, tables,
                      octave_period(period, lacunarity, octave))
        if mode == "turbulence":
            value = abs(value)
        elif mode == "ridged":
            value = previous = ridged_signal(value, previous, offset, ridge_gain)
        total += weight * value
        weight_sum += weight
    return total / weight_sum


# --- grids and bounds -------------------------------------------------------------------


def grid_coordinate(origin: float, step: float, index: int) -> float:
    """The coordinate of sample ``index`` along an axis: origin + index * step."""
    return origin + index * step


def grid(shape: Sequence[int], origin: Sequence[float], step: Sequence[float], variant: Variant,
         tables: Tables, **fractal_params) -> list[float]:
    """Fractal noise over a grid, flattened in C order of ``shape`` = ([nz,] [ny,] nx).

    ``origin`` and ``step`` are per axis in x, y, z order; sample [k, j, i] is at
    (origin[0] + i step[0], origin[1] + j step[1], origin[2] + k step[2]).
    """
    dim = len(shape)
    sizes_xyz = list(reversed(shape))
    values = []

    def walk(axis: int, index: list[int]) -> None:
        if axis < 0:
            point = [grid_coordinate(origin[a], step[a], index[a]) for a in range(dim)]
            values.append(fractal(point, variant, tables, **fractal_params))
            return
        for i in range(sizes_xyz[axis]):
            index[axis] = i
            walk(axis - 1, index)

    walk(dim - 1, [0] * dim)
    return values


def fade_blend_peak(kind: str, samples: int = 10001) -> float:
    """max over t of (1 - s(t)) t^2 + s(t) (1 - t)^2: the per-axis term of the value bound (1/4)."""
    return max((1 - fade(t, kind)) * t * t + fade(t, kind) * (1 - t) ** 2
               for t in (i / (samples - 1) for i in range(samples)))


def bound(variant: Variant, tables: Tables, dim: int) -> float:
    """An upper bound on |noise|: max|g| * sqrt(dim) / 2.

    Noise is a convex blend (weights >= 0, sum 1) of g_c . r_c, so |noise| <= sum w_c |g| |r_c|
    <= |g|max sqrt(sum w_c |r_c|^2), and the last sum is per axis (1-s)t^2 + s(1-t)^2 <= 1/4
    (see :func:`fade_blend_peak`). Fractal sums are normalised, so the bound holds for them too.
    """
    if variant.gradients == "edges":
        edges = EDGE_GRADIENTS_4D if dim == 4 else EDGE_GRADIENTS
        longest = max(math.sqrt(sum(c * c for c in g[:dim])) for g in edges)
    else:
        table = tables.gradient_table(dim)
        longest = max(abs(g) if dim == 1 else math.sqrt(sum(c * c for c in g)) for g in table)
    return longest * math.sqrt(dim) / 2.0


# --- analytic derivatives -----------------------------------------------------------------
#
# Noise is a product of fade weights and corner dot products, blended by lerps; its derivatives
# follow from the product rule, lerp by lerp. With s = fade(f) along the lerp's axis a,
#     lerp(s, A, B) = A + s (B - A)
#     d_i  = A_i  + s (B_i  - A_i)  + [i = a] s' (B - A)
#     d_ij = A_ij + s (B_ij - A_ij) + [i = a] s' (B_j - A_j) + [j = a] s' (B_i - A_i)
#            + [i = j = a] s'' (B - A)
# and a corner's contribution g . (p - corner) has gradient g and no curvature. Derivatives are
# with respect to the coordinates in lattice units; octave o at frequency l**o contributes its
# first derivatives times l**o and its second times l**(2o).

#: Component names by dimension and derivative order: the value, the gradient, then the Hessian.
#: The Hessian's entries (i, j): the diagonal in axis order, then i < j in lexicographic order.
HESSIAN_PAIRS = {1: ((0, 0),), 2: ((0, 0), (1, 1), (0, 1)), 3: ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)),
                 4: ((0, 0), (1, 1), (2, 2), (3, 3), (0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))}


def component_names(dim: int, order: int) -> tuple[str, ...]:
    """``("value", "dx", ...)``: the components of derivative ``order`` (0, 1, 2) in ``dim`` (1 to 4)
    dimensions: the value, the first derivatives in axis order (x, y, z, w), then the Hessian in
    :data:`HESSIAN_PAIRS` order (4D: dxx, dyy, dzz, dww, dxy, dxz, dxw, dyz, dyw, dzw)."""
    axes = "xyzw"[:dim]
    names = ("value",) + tuple(f"d{a}" for a in axes) * (order >= 1)
    if order < 2:
        return names
    return names + tuple(f"d{axes[i]}{axes[j]}" for i, j in HESSIAN_PAIRS[dim])


def fade_slope(t: float, kind: str) -> float:
    """s'(t): cubic 6t(1 - t); quintic 30t^2 (t - 1)^2 (zero at both ends)."""
    if kind == "cubic":
        return 6.0 * t * (1.0 - t)
    return 30.0 * t * t * (t - 1.0) * (t - 1.0)


def fade_curvature(t: float, kind: str) -> float:
    """s''(t): cubic 6 - 12t (+-6 at the ends); quintic 60t (t - 1)(2t - 1) (zero at both ends)."""
    if kind == "cubic":
        return 6.0 - 12.0 * t
    return 60.0 * t * (t - 1.0) * (2.0 * t - 1.0)


class Jet:
    """A function's value, gradient (per axis) and Hessian (in :data:`HESSIAN_PAIRS` order) at a point."""

    def __init__(self, value: float, gradient: Sequence[float], hessian: Sequence[float]) -> None:
        self.value, self.gradient, self.hessian = value, tuple(gradient), tuple(hessian)

    def components(self, order: int) -> tuple[float, ...]:
        """value[, gradient[, Hessian]] as one tuple."""
        return (self.value,) + self.gradient * (order >= 1) + self.hessian * (order >= 2)


def lerp_jet(axis: int, s: tuple[float, float, float], a: Jet, b: Jet) -> Jet:
    """lerp(s, a, b) and its derivatives, where ``s = (fade, fade', fade'')`` varies along ``axis`` only."""
    weight, slope, curvature = s
    dim = len(a.gradient)
    rise = b.value - a.value
    gradient = [a.gradient[i] + weight * (b.gradient[i] - a.gradient[i]) + (slope * rise if i == axis else 0.0)
                for i in range(dim)]
    hessian = []
    for (i, j), a_ij, b_ij in zip(HESSIAN_PAIRS[dim], a.hessian, b.hessian):
        h = a_ij + weight * (b_ij - a_ij)
        if i == axis:
            h += slope * (b.gradient[j] - a.gradient[j])
        if j == axis:
            h += slope * (b.gradient[i] - a.gradient[i])
        if i == j == axis:
            h += curvature * rise
        hessian.append(h)
    return Jet(lerp(weight, a.value, b.value), gradient, hessian)


def noise_jet(point: Sequence[float], variant: Variant, tables: Tables, period=None) -> Jet:
    """:func:`noise` at ``point`` with its gradient and Hessian (the value is :func:`noise`'s, bit for bit)."""
    cells, fractions = zip(*(split(float(c)) for c in point))
    return noise_jet_in_cell(cells, fractions, variant, tables, period)


def noise_jet_in_cell(cells: Sequence[int], fractions: Sequence[float], variant: Variant, tables: Tables,
                      period=None) -> Jet:
    """The noise jet of cell ``cells`` at ``fractions`` in [0, 1] (1 included: the limit from inside
    the cell, as on a face's lower side, which :func:`split` never gives)."""
    dim = len(cells)
    periods = _periods(period, dim)
    fades = [(fade(f, variant.fade), fade_slope(f, variant.fade), fade_curvature(f, variant.fade))
             for f in fractions]
    flat = [0.0] * len(HESSIAN_PAIRS[dim])
    jets = []
    for bits in range(1 << dim):
        offsets = [(bits >> a) & 1 for a in range(dim)]
        corner = [wrap(cells[a] + offsets[a], periods[a]) for a in range(dim)]
        offset = [fractions[a] - offsets[a] for a in range(dim)]
        if dim == 4:  # the value as noise() takes it (reference_4d), its gradient the corner's
            jets.append(Jet(corner_value_4d(variant.gradients, tables, corner, offset),
                            corner_gradient_4d(variant.gradients, tables, corner), flat))
            continue
        gradient = corner_gradient(variant, tables, corner)
        jets.append(Jet(dot(gradient, offset), gradient, flat))
    for axis in range(dim):
        jets = [lerp_jet(axis, fades[axis], jets[i], jets[i + 1]) for i in range(0, len(jets), 2)]
    return jets[0]


def sign(value: float) -> float:
    """-1, 0 or 1: the derivative of |n| is sign(n) n' (taken as 0 where n = 0)."""
    return (value > 0) - (value < 0)


def fractal_derivatives(point: Sequence[float], variant: Variant, tables: Tables, octaves: int = 1,
                        lacunarity: float = 2.0, gain: float = 0.5, mode: str = "fbm", period=None,
                        order: int = 2, offset: float = 1.0, ridge_gain: float = 2.0) -> tuple[float, ...]:
    """:func:`fractal` and its derivatives up to ``order``: the components of :func:`component_names`.

    Term by term: d/dp sum w_o n(l^o p) = sum w_o l^o n'(l^o p), and l^(2o) for the Hessian;
    turbulence differentiates |n| as sign(n) n'; ridged chains each octave's signal through
    :func:`ridged_signal_jet`. The value is :func:`fractal`'s, bit for bit.
    """
    dim = len(point)
    size = len(component_names(dim, order))
    total = [0.0] * size
    weight_sum = 0.0
    previous = None
    for octave in range(octaves):
        frequency = lacunarity**octave
        weight = gain**octave
        jet = noise_jet([frequency * c for c in point], variant, tables, octave_period(period, lacunarity, octave))
        if mode == "ridged":
            previous = ridged_signal_jet(jet.value, [frequency * d for d in jet.gradient],
                                         [frequency * frequency * d for d in jet.hessian], HESSIAN_PAIRS[dim],
                                         previous, offset, ridge_gain)
            signal = Jet(*previous).components(order)
            for c in range(size):
                total[c] += weight * signal[c]
            weight_sum += weight
            continue
        factor = sign(jet.value) if mode == "turbulence" else 1.0
        value = abs(jet.value) if mode == "turbulence" else jet.value
        total[0] += weight * value
        scales = [frequency] * dim * (order >= 1) + [frequency * frequency] * len(jet.hessian) * (order >= 2)
        for c, (derivative, scale) in enumerate(zip(jet.components(order)[1:], scales), start=1):
            total[c] += weight * scale * factor * derivative
        weight_sum += weight
    return tuple(t / weight_sum for t in total)
