"""Musgrave's ridged multifractal, one octave's signal and the bounds of the sum: the part of
:mod:`pyperlin_cl.reference` that the ``ridged`` fractal mode adds (re-exported there)."""

from __future__ import annotations

__all__ = ["ridged_signal", "ridged_bounds"]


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
