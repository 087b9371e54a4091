"""Remapping noise values to a range such as [0, 1], by the variant's bound: exact and reversible.

Perlin noise is signed, bounded by ``B`` = :func:`pyperlin_cl.reference.bound` (the variant's
and tables' bound in the grid's dimension: 0.5 in 1D, 1 in 2D and sqrt(6)/2 ≈ 1.2247 in 3D for
the 12 edge gradients; fractal sums are normalised, so the bound holds for them too). A
:class:`Remap` to ``(lo, hi)`` is the fixed affine map that sends ``[-B, B]`` onto ``[lo, hi]``
(turbulence, which is never negative, sends ``[0, B]``)::

    r = v * scale + offset,   scale = (hi - lo) / (2B),  offset = (lo + hi) / 2      (fbm)
                              scale = (hi - lo) / B,     offset = lo                 (turbulence)

The map depends on nothing but the variant, tables, dimension and ``(lo, hi)``: no clipping and
no scaling by the data, so every value lands inside ``[lo, hi]`` and :func:`unmap` gives the
noise back. It is computed in the output's dtype as one multiplication then one addition,
each rounded once, on the host and on the device alike (the same bits for ``grid``, ``at`` and
device arrays); undoing it recovers each value to within those two roundings: at most
``(|v·scale| + |r|) · eps/2 / scale`` (eps of the dtype).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pyopencl.array as cl_array

from . import reference

if TYPE_CHECKING:
    from .noise import Noise

__all__ = ["Remap", "unmap", "remap_tolerance"]


@dataclass(frozen=True)
class Remap:
    """The target range ``(lo, hi)`` of a remap (lo < hi, both finite)."""

    lo: float
    hi: float

    @classmethod
    def parse(cls, value) -> "Remap | None":
        """None, a :class:`Remap`, or a pair ``(lo, hi)`` such as ``(0, 1)``."""
        if value is None or isinstance(value, Remap):
            return value
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 2:
            raise TypeError(f"remap must be a pair (lo, hi) such as (0, 1), got {value!r}")
        try:
            lo, hi = float(value[0]), float(value[1])
        except (TypeError, ValueError):
            raise TypeError(f"remap must be a pair of numbers (lo, hi), got {value!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
            raise ValueError(f"remap must be finite (lo, hi) with lo < hi, got {value!r}")
        return cls(lo, hi)

    def as_list(self) -> list[float]:
        return [self.lo, self.hi]

    def coefficients(self, bound: float, turbulence: bool) -> tuple[float, float]:
        """(scale, offset) of the map for a noise of ``bound`` (see the module docstring)."""
        if turbulence:
            return (self.hi - self.lo) / bound, self.lo
        return (self.hi - self.lo) / (2.0 * bound), (self.lo + self.hi) / 2.0


def _coefficients(noise: "Noise", dim: int) -> tuple[float, float]:
    bound = reference.bound(noise.variant, noise.tables, dim)
    return noise.remap.coefficients(bound, noise.fractal == "turbulence")


def apply(noise: "Noise", values, dim: int, derivatives: int = 0):
    """Remap ``values`` (a numpy or device array of ``noise``'s dtype, ``dim``-dimensional
    noise) in place, as ``noise.remap`` says; returns ``values``.

    With ``derivatives`` 1 or 2, ``values`` holds components (value first): the value takes the
    affine map, every derivative the same scale (the derivative of the map), so the components
    stay the derivatives of the remapped value."""
    scale, offset = _coefficients(noise, dim)
    kind = noise.dtype.type
    if isinstance(values, cl_array.Array):
        values *= kind(scale)
        value = values[0] if derivatives else values
        value += kind(offset)
    else:
        np.multiply(values, kind(scale), out=values)
        value = values[0] if derivatives else values
        np.add(value, kind(offset), out=value)
    return values


def unmap(values, noise: "Noise", dim: int) -> np.ndarray:
    """The noise values before ``noise``'s remap (float64), for values it produced in ``dim``
    dimensions (a grid's ``len(shape)``, or the columns of the points)."""
    if noise.remap is None:
        return np.asarray(values, dtype=np.float64)
    scale, offset = _coefficients(noise, dim)
    return (np.asarray(values, dtype=np.float64) - offset) / scale


def remap_tolerance(noise: "Noise", dim: int) -> float:
    """The largest error :func:`unmap` can leave, for any value (the module docstring's bound
    at ``|v| = B``, ``|r| = max(|lo|, |hi|)``)."""
    scale, _ = _coefficients(noise, dim)
    bound = reference.bound(noise.variant, noise.tables, dim)
    eps = float(np.finfo(noise.dtype).eps)
    return (bound * scale + max(abs(noise.remap.lo), abs(noise.remap.hi))) * eps / 2.0 / scale
