"""The interval every value of a Noise lies in, and whether a floating-point type can hold it.

A value that does not fit its type is stored as ``inf``: silent garbage in a file that looks
complete. The bounds are known before anything is computed, so a grid whose values cannot fit
is refused up front, naming the parameter that makes them too large:

* the noise is bounded by ``B`` = :func:`pyperlin_cl.reference.bound` (fBm in ``[-B, B]``,
  turbulence in ``[0, B]``; fractal sums are normalised), the ridged multifractal by
  :func:`pyperlin_cl.reference.ridged_bounds` (its signal ``(offset - |n|)**2`` grows as
  ``offset**2``), each intermediate of the kernels within the same bound;
* a remap (:mod:`pyperlin_cl.remap`) clamps every value into its ``[lo, hi]``, whichever map
  (an intermediate beyond the type rounds to inf and is clamped to its end).

Derivatives and curl fields have no such bound here: writers check their blocks as they are
computed (:func:`check_finite`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from . import reference

if TYPE_CHECKING:
    from .noise import Noise

__all__ = ["value_bounds", "check_fits", "check_noise", "check_finite", "ValuesOverflow", "HALF_MAX", "HALF_OVERFLOW"]

#: The largest finite 16-bit float (OpenEXR's half), and the magnitude from which a value converted
#: to it becomes inf (round to nearest: below it, values round to HALF_MAX).
HALF_MAX = float(np.finfo(np.float16).max)
HALF_OVERFLOW = 65520.0


class ValuesOverflow(RuntimeError):
    """Values computed for an output exceed what its type holds (they would be stored as inf)."""


def _ridged_high(noise: "Noise", bound: float) -> float:
    """The ridged signal's largest value, max(offset, offset - B)**2 (inf beyond float64)."""
    offset = noise.ridge[0]
    largest = max(abs(offset), abs(offset - bound))
    return largest * largest if largest < math.sqrt(np.finfo(np.float64).max) else math.inf


def _noise_bounds(noise: "Noise", dim: int) -> tuple[float, float]:
    """The interval of the values before the remap."""
    bound = reference.bound(noise.variant, noise.tables, dim)
    if noise.fractal == "ridged":
        high = _ridged_high(noise, bound)
        if not math.isfinite(high):
            return 0.0, high
        return reference.ridged_bounds(bound, noise.ridge[0], noise.octaves, noise.gain)
    if noise.fractal == "turbulence":
        return 0.0, bound
    return -bound, bound


def value_bounds(noise: "Noise", dim: int) -> tuple[float, float]:
    """``(low, high)``: every value ``noise`` gives over ``dim`` dimensions lies in it (after its remap)."""
    low, high = _noise_bounds(noise, dim)
    if noise.remap is None:
        return low, high
    return noise.remap.lo, noise.remap.hi   # every map clamps its values into [lo, hi]


def _largest_magnitude(noise: "Noise", dim: int) -> float:
    """The largest |value| a result reaches: the noise's bound, or the ends of its remap."""
    low, high = _noise_bounds(noise, dim)
    largest = max(abs(low), abs(high))
    if noise.remap is not None:
        # every map clamps into [lo, hi]; before the clamp a value is at most half the range from
        # its middle (a range wider than float64 holds makes the map's scale inf)
        lo, hi = noise.remap.lo, noise.remap.hi
        return max(abs(lo), abs(hi), (hi - lo) / 2)
    return largest


def check_fits(noise: "Noise", dim: int, *, half: bool = False) -> None:
    """Raise a ValueError naming the parameter at fault where a value of ``noise`` over ``dim``
    dimensions would not fit its dtype, or, ``half``, a 16-bit float (what the value becomes
    when converted: 65504 at most, larger ones rounding to inf from 65520 on)."""
    if not hasattr(noise, "variant"):
        return      # a curl field (CurlNoise, or its outputs): no bound known; writers check its blocks
    kind = np.dtype(noise.dtype)
    # a margin of a few roundings of the computation's type: values at the bound itself are
    # rounded as they are made
    margin = 1 + 8 * float(np.finfo(kind).eps)
    largest = _largest_magnitude(noise, dim) * margin
    if (largest < HALF_OVERFLOW) if half else (largest <= float(np.finfo(kind).max)):
        return
    low, high = value_bounds(noise, dim)
    reach = f"[{low:.6g}, {high:.6g}]" if math.isfinite(low) and math.isfinite(high) else "beyond float64's range"
    if half:
        cause = "" if noise.remap is None else f" (the remap to [{noise.remap.lo:g}, {noise.remap.hi:g}])"
        raise ValueError(f"half=True stores 16-bit floats, at most {HALF_MAX:g} in magnitude, but these values reach "
                         f"{reach}{cause}: leave out half=True (32-bit floats), or remap to a smaller range")
    limit, name = float(np.finfo(kind).max), kind.name
    wider = " (or dtype='float64')" if kind == np.float32 else ""
    if noise.fractal == "ridged" and not _ridged_high(noise, reference.bound(noise.variant, noise.tables, dim)
                                                      ) * margin <= limit:
        raise ValueError(f"offset must keep the ridged values, up to max(offset, offset - B)**2, within {name}'s "
                         f"largest {limit:.3g}; offset={noise.ridge[0]:g} makes them reach {reach}: use |offset| at "
                         f"most about {math.sqrt(limit):.3g}{wider}")
    raise ValueError(f"remap must map into {name}'s range (largest {limit:.3g}); the remap to "
                     f"[{noise.remap.lo:g}, {noise.remap.hi:g}] makes values reach {reach}: use a smaller range{wider}")


def check_noise(noise: "Noise") -> None:
    """:func:`check_fits` for every dimension ``noise`` has gradients for (1D to 3D, and 4D where
    its tables have a 4D table): what a Noise checks when it is made."""
    for dim in range(1, 5):
        try:
            reference.bound(noise.variant, noise.tables, dim)
        except ValueError:            # no gradient table of this dimension: no grid of it either
            continue
        check_fits(noise, dim)


def check_finite(values: np.ndarray, what: str, advice: str) -> None:
    """Raise :class:`ValuesOverflow` where ``values`` (a block just computed, or converted to the
    output's type) hold an infinity or NaN: ``what`` names the values, ``advice`` what to change."""
    if values.size and not np.isfinite(values).all():
        count = int(values.size - np.count_nonzero(np.isfinite(values)))
        raise ValuesOverflow(f"{what}: {count} of {values.size} values of a block exceed the range of "
                             f"{values.dtype.name} (they would be stored as inf); {advice}")
