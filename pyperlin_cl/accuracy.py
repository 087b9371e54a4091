"""How close kernel results must come to the pure-Python reference (:mod:`pyperlin_cl.reference`).

The tests, and anything else that checks kernels against the reference, take their figures
from here, so that one claim has one number.

Where the error comes from. Coordinates are split into lattice cell and fraction in float64
(on the host, or for 1D grids on float64 devices in the kernel, with the same operations and
bits), exactly as the reference splits them: a kernel and the reference see the same cell
and the same float64 fraction, whatever the size of the coordinate. What differs is the
arithmetic after the split:

* float32 kernels round the fraction to float32 (2**-24 relative) and round again in each
  of the few dozen float32 operations of the fade, the corner dot products, the lerps and
  the fractal sum. Measured worst case on PoCL 3.0 (CPU): 6.6e-7 times ``max(1, bound)``
  over every variant, 1-3D, 1 octave and 3-octave fbm and turbulence, Perlin's and user
  tables, both grid implementations (150 points and a grid each, coordinates up to +-40
  and their octave multiples); 4.4e-7 over 2,400 points with gradients no longer than
  sqrt(2). :data:`TOLERANCE` ``float32`` = 1e-6 leaves a margin of 1.5 over the former.
* float64 kernels do the same operations in float64; they differ from the reference only in
  operation order and FMA contraction, a few units in the last place of values of order 1.
  Measured worst case (same matrix): 1.0e-15 times ``max(1, bound)``; 6.1e-16 over the
  2,400 points. The property tests found a worse one: 2.1e-15 times the bound, for a runs
  grid whose samples lie 1.3e-10 cells from a lattice plane (2-octave fbm at lacunarity 1;
  the runs kernels' cell constants, D0 = (S0(X1) - S1(X1)) - A0, subtract terms as large as
  the bound, so their rounding is not reduced by the small value left). ``float64`` = 4e-15,
  18 units in the last place of 1.0, leaves a margin of 1.9 over it.

Both scale with ``max(1, bound)`` (:func:`pyperlin_cl.reference.bound`): the rounding errors
grow with the gradient lengths that set the bound (user gradient tables may be longer than
the unit ones), and are never counted on a scale below that of unit values.

:data:`FAR_FLOAT32` = 1e-5 is the README's promise for float32 far from the origin
(coordinates up to +-1e7, grid origins up to +-2**31 cells). Since the split is in float64,
the error there is still float32 rounding (measured worst case 6.1e-7): the figure is the
documented guarantee, an order of magnitude above the level measured, and the tests hold
the code to the guarantee as written.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import reference

if TYPE_CHECKING:
    from .noise import Noise

#: Absolute tolerance per dtype against the reference, for a noise whose bound is at most 1;
#: multiplied by the bound above that (see :func:`tolerance`).
TOLERANCE: dict[str, float] = {"float32": 1e-6, "float64": 4e-15}

#: The README's bound on the error of float32 kernels for coordinates up to +-1e7 and grid
#: origins up to +-2**31 cells, absolute (Perlin's tables).
FAR_FLOAT32 = 1e-5


def tolerance(dtype, bound: float) -> float:
    """Absolute tolerance of a ``dtype`` kernel result against the reference, for a noise
    whose values are bounded by ``bound`` (:func:`pyperlin_cl.reference.bound`)."""
    return TOLERANCE[np.dtype(dtype).name] * max(1.0, bound)


def noise_tolerance(noise: "Noise", dim: int) -> float:
    """:func:`tolerance` of ``noise`` (its dtype, and its variant's and tables' bound) in ``dim`` dimensions."""
    return tolerance(noise.dtype, reference.bound(noise.variant, noise.tables, dim))


def ridged_tolerance(dtype, bound: float, offset: float, ridge_gain: float, octaves: int) -> float:
    """:func:`tolerance` carried through the ridged multifractal's signals (derived, not measured).

    With each octave's noise within e = ``tolerance(dtype, bound)`` and R = max(|offset|,
    |offset - bound|) the largest |offset - |n||, the first signal (offset - |n|)**2 is within
    d0 = 2 R e, plus rounding of the square, taken as TOLERANCE * max(1, R**2). A later signal is
    the square times clamp(s_prev * ridge_gain, 0, 1): the clamp passes at most ridge_gain times
    the previous signal's error, scaled by the square (at most R**2), so
    d_o = d0 + R**2 * ridge_gain * d_(o-1). The normalised sum is a mean of the signals, so
    d_(octaves-1) bounds its error too.
    """
    unit = TOLERANCE[np.dtype(dtype).name]
    reach = max(abs(offset), abs(offset - bound))
    first = 2.0 * reach * tolerance(dtype, bound) + unit * max(1.0, reach * reach)
    error = first
    for _ in range(1, octaves):
        error = first + reach * reach * ridge_gain * error
    return error


def agreement(dtype, bound: float) -> float:
    """How far two kernel results for the same samples (two implementations, say) may be
    apart: each lies within :func:`tolerance` of the reference, so twice that."""
    return 2.0 * tolerance(dtype, bound)


def max_error(got, expected) -> float:
    """The largest absolute difference between ``got`` and ``expected`` (0.0 for no samples)."""
    difference = np.asarray(got, dtype=np.float64) - np.asarray(expected, dtype=np.float64)
    return float(np.max(np.abs(difference), initial=0.0))


# --- derivatives ----------------------------------------------------------------------------
#
# The gradient and the Hessian (``derivatives=1, 2``) are held to a tolerance relative to the
# scale of their order: the largest magnitude of any gradient (resp. Hessian) component of the
# reference over the samples compared (:func:`derivative_tolerances`). The value component keeps
# :func:`tolerance`.
#
# float64: the kernels do the reference's operations in another order, with contraction: a
# few units in the last place of terms of the component's scale. Measured worst case on PoCL
# (CPU), every variant, 1-3D, 1 octave, 3-octave fbm and periodic turbulence, 300 points of
# +-40 each: 1.5e-15 of the scale. The figure, 1e-12, is the promise made to users.
#
# float32: two sources, both of relative size 2**-24 = 6e-8.
# * The fraction is rounded to float32 (by at most 2**-24, the split being exact in float64).
#   A component of order k then moves by 2**-24 times the derivative of order k + 1 in the
#   octave's units. The fades' derivatives grow by at most a factor 10 per order (s'' peaks
#   at 6, s''' at 60 for the quintic), the corners' contributions are linear: the next order
#   is at most ~10 times the scale of this one, so this gives ~10 * 2**-24 = 6e-7 of the scale.
# * The arithmetic: the Hessian's longest chain is 7 lerps of ~4 operations (~30 roundings)
#   of terms up to ~6 times the result (u'' times the rise against 2 u' times the slope); as a
#   random walk sqrt(30) * 6 * 2**-24 = 2e-6, linearly 30 * 6 * 2**-24 = 1.1e-5.
# DERIVATIVE_TOLERANCE ``float32`` = 4e-6 of the scale lies between the random-walk estimate of
# both and the linear worst case. Measured worst case (same matrix as above): 7.7e-7 for the
# gradient, 8.9e-7 for the Hessian: a margin of 4.5.
#
# The ridged sum's derivatives (reference_ridged.ridged_signal_jet) are held to the same figures,
# the value to :func:`ridged_tolerance`. Its chain multiplies each octave's derivatives by
# 2 (offset - |n|) and the clamped weight, and adds the previous signal's derivatives times
# ridge_gain (offset - |n|)^2: a handful of float32 roundings more per octave, on products of
# two or three factors each within the noise's own relative error, so a linear worst case is a
# few times the noise's. Measured worst case on PoCL (CPU), every variant, 1-3D, 3-octave
# ridged sums (offset 1, ridge gain 2; and offset 0.9, ridge gain 1.4, lacunarity 1.9, periodic),
# both implementations, 300 points of +-40 each, samples 1e-4 or more from the kinks: float32
# 1.0e-6 of the scale for the gradient, 1.3e-6 for the Hessian (a margin of 3 under 4e-6);
# float64 2.2e-15 (the 1e-12 promise holds by far).
#
# Turbulence's derivatives change sign with n: a sample whose octave noise lies within the value
# tolerance of 0 may take the other sign in float32; comparisons leave such samples out. The
# ridged sum has those kinks and the ends of each weight's clamp: comparisons leave out the
# samples near either.

#: Tolerance on the gradient and Hessian components relative to the scale of their order.
DERIVATIVE_TOLERANCE: dict[str, float] = {"float32": 4e-6, "float64": 1e-12}


def derivative_tolerances(dtype, expected, dim: int, bound: float) -> np.ndarray:
    """Per component of ``expected`` (the reference's components x samples, as ``derivatives=``
    orders them in ``dim`` dimensions), the absolute tolerance of a ``dtype`` kernel: the value's
    :func:`tolerance`, then :data:`DERIVATIVE_TOLERANCE` times the largest magnitude over the
    samples of the gradient's components, and likewise for the Hessian's."""
    expected = np.abs(np.asarray(expected, dtype=np.float64)).reshape(len(expected), -1)
    relative = DERIVATIVE_TOLERANCE[np.dtype(dtype).name]
    result = np.empty(len(expected))
    result[0] = tolerance(dtype, bound)
    for part in (slice(1, 1 + dim), slice(1 + dim, len(expected))):
        if expected[part].size:
            result[part] = relative * expected[part].max()
    return result
