"""Musgrave's ridged multifractal, one octave's signal and the bounds of the sum: the part of
:mod:`pyperlin_cl.reference` that the ``ridged`` fractal mode adds (re-exported there)."""

from __future__ import annotations

from typing import Sequence

__all__ = ["ridged_signal", "ridged_signal_jet", "ridged_bounds"]


def ridged_signal(value: float, previous: float | None, offset: float, ridge_gain: float) -> float:
    """One octave's term of Musgrave's RidgedMultifractal (Ebert et al., *Texturing & Modeling*, 3rd ed., 2003).

    The ridge is ``(offset - |value|)**2``: largest where the noise crosses zero. From the second
    octave on (``previous`` is the signal of the octave before, None for the first) it is weighted
    by ``clamp(previous * ridge_gain, 0, 1)``, so fine detail grows only on the ridges of the
    coarser octaves.
    """
    ridge = offset - abs(value)
    signal = ridge * ridge
    if previous is None:
        return signal
    return signal * min(max(previous * ridge_gain, 0.0), 1.0)


def ridged_signal_jet(value: float, gradient: Sequence[float], hessian: Sequence[float],
                      pairs: Sequence[tuple[int, int]], previous, offset: float, ridge_gain: float):
    """:func:`ridged_signal` with its gradient and Hessian, by the chain rule: ``(s, ds, dds)``.

    ``value``, ``gradient`` and ``hessian`` are one octave's noise n and its derivatives with
    respect to the sum's coordinates (the octave's frequency already applied), the Hessian in
    the order of ``pairs`` (the (i, j) of each entry); ``previous`` is the ``(s, ds, dds)`` of
    the octave before, None for the first. Step by step:

    * the ridge a = offset - |n|: da = -sign(n) dn, dda = -sign(n) ddn, with sign(0) = 0 (the
      kink of |n| at n = 0 is given the derivative 0, as turbulence's is);
    * its square r = a**2: dr = 2 a da, dr_ij = 2 (da_i da_j + a dda_ij);
    * the weight w = clamp(ridge_gain s_prev, 0, 1): dw = ridge_gain ds_prev and dw_ij =
      ridge_gain dds_prev_ij strictly inside the clamp (0 < ridge_gain s_prev < 1); 0 where it
      is active, on its boundary too (there w is continuous and its one-sided derivatives
      differ; the constant side is taken);
    * the signal s = r w: ds = w dr + r dw, dds_ij = w dr_ij + dr_i dw_j + dw_i dr_j + r dw_ij.

    The value is :func:`ridged_signal`'s, bit for bit.
    """
    sign = (value > 0) - (value < 0)
    ridge = offset - abs(value)
    ridge_gradient = [-sign * d for d in gradient]
    ridge_hessian = [-sign * d for d in hessian]
    square = ridge * ridge
    square_gradient = [2.0 * ridge * d for d in ridge_gradient]
    square_hessian = [2.0 * (ridge_gradient[i] * ridge_gradient[j] + ridge * d)
                      for (i, j), d in zip(pairs, ridge_hessian)]
    if previous is None:
        return square, square_gradient, square_hessian
    previous_value, previous_gradient, previous_hessian = previous
    raw = previous_value * ridge_gain
    weight = min(max(raw, 0.0), 1.0)
    slope = ridge_gain if 0.0 < raw < 1.0 else 0.0   # the clamp's derivative: 0 where it is active
    weight_gradient = [slope * d for d in previous_gradient]
    weight_hessian = [slope * d for d in previous_hessian]
    signal_gradient = [weight * dr + square * dw for dr, dw in zip(square_gradient, weight_gradient)]
    signal_hessian = [weight * dr_ij + square_gradient[i] * weight_gradient[j]
                      + weight_gradient[i] * square_gradient[j] + square * dw_ij
                      for (i, j), dr_ij, dw_ij in zip(pairs, square_hessian, weight_hessian)]
    return square * weight, signal_gradient, signal_hessian


def ridged_bounds(noise_bound: float, offset: float, octaves: int, gain: float) -> tuple[float, float]:
    """The interval holding the ridged sum when every octave's |noise| is at most ``noise_bound`` (B).

    ``offset - |n|`` lies in [offset - B, offset], so the first signal s_0 = (offset - |n|)**2 lies in
    [low, high] with high = max(offset**2, (offset - B)**2) and low = 0 where the interval holds 0
    (0 <= offset <= B), else min(offset**2, (offset - B)**2). The weights clamp(., 0, 1) put every
    later signal in [0, high]. The normalised sum therefore lies in [low / sum(gain**o), high]
    (only s_0 is sure to reach its lower end).
    """
    ends = (offset * offset, (offset - noise_bound) ** 2)
    low = 0.0 if 0.0 <= offset <= noise_bound else min(ends)
    weight_sum = sum(gain**o for o in range(octaves))
    return low / weight_sum, max(ends)
