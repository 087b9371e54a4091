"""Physical coordinates for a grid: a domain such as [0, 2 pi) per axis, recorded beside the lattice.

A :class:`Domain` maps a grid of ``n`` samples along an axis onto ``[lo, hi)``: sample ``i`` lies at
``lo + i * (hi - lo) / n``, so the grid's extent (``n * step`` lattice cells) spans the interval
and a periodic grid's next sample, ``i = n``, is ``hi`` (a domain of one period, such as
[0, 2 pi), with a tileable grid). Writers record it where each format keeps coordinates: Zarr's
coordinate arrays (and the OME scale), the ``.vti`` origin and spacing, EXR headers and the
``.npy`` record. The samples themselves are unchanged: values and derivatives stay per lattice
unit, and :meth:`Domain.record` gives the factor (lattice cells per domain unit) that converts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = ["Domain", "check_domain"]

AXIS_NAMES = "xyzw"


@dataclass(frozen=True)
class Domain:
    """``bounds``: one (lo, hi) per axis, x, y, z[, w] order."""

    bounds: tuple[tuple[float, float], ...]

    def spacing(self, shape: Sequence[int]) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(origin, step) in domain units, x, y, z order, for a grid of ``shape`` (C order)."""
        sizes = tuple(reversed(tuple(shape)))
        origin = tuple(lo for lo, _ in self.bounds)
        step = tuple((hi - lo) / max(n, 1) for (lo, hi), n in zip(self.bounds, sizes))
        return origin, step

    def coordinates(self, shape: Sequence[int], axis: int, start: int = 0, stop: int | None = None) -> np.ndarray:
        """The domain coordinates of samples ``start:stop`` along C-order ``axis``, float64."""
        dim = len(shape)
        stop = shape[axis] if stop is None else stop
        lo, hi = self.bounds[dim - 1 - axis]
        return lo + np.arange(start, stop, dtype=np.float64) * ((hi - lo) / max(shape[axis], 1))

    def record(self, shape: Sequence[int], step: Sequence[float]) -> dict:
        """What the writers record: the bounds, the spacing, and lattice cells per domain unit per axis."""
        _, spacing = self.spacing(shape)
        return {"bounds": [list(b) for b in self.bounds], "spacing": list(spacing),
                "lattice_per_domain_unit": [abs(float(d)) / s for d, s in zip(step, spacing)],
                "rule": "sample i of n along an axis lies at lo + i * (hi - lo) / n; values and derivatives stay "
                        "per lattice unit: a derivative along an axis times that axis's lattice_per_domain_unit "
                        "is per domain unit"}


def check_domain(domain, dim: int) -> Domain | None:
    """None, one (lo, hi) pair for every axis, or one pair per axis (x, y, z[, w] order) with
    finite lo < hi; a ValueError or TypeError naming ``domain`` otherwise."""
    if domain is None:
        return None
    if isinstance(domain, (str, bytes)) or not isinstance(domain, (Sequence, np.ndarray)):
        raise TypeError(f"domain must be a (lo, hi) pair or one pair per axis (x, y, z order), got {domain!r}")
    items = list(domain)
    if len(items) == 2 and all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in items):
        items = [tuple(items)] * dim
    elif len(items) == 1:                      # one pair, as a list of pairs: every axis
        items = items * dim
    if len(items) != dim:
        raise ValueError(f"domain must give one (lo, hi) pair for every axis or one per axis ({dim} for this "
                         f"grid, x first), got {len(items)}")
    bounds = []
    for axis, pair in enumerate(items):
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise TypeError(f"domain[{axis}] must be a (lo, hi) pair of numbers, got {pair!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"domain[{axis}] must have finite lo < hi (axis {AXIS_NAMES[axis]}), got ({lo:g}, {hi:g})")
        bounds.append((lo, hi))
    return Domain(tuple(bounds))
