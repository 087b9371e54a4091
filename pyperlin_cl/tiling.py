"""Periods that make a grid tile, and the checks that say when a period will not.

A grid of ``n`` samples ``step`` apart tiles seamlessly (its right edge continues into its
left) when the noise repeats after exactly ``n * step`` cells on that axis: the period is the
grid's extent, which must be a whole number of cells. The noise repeats with the period only
when every octave does: octave ``o`` has ``period * lacunarity**o`` cells, rounded
(:func:`pyperlin_cl.reference.octave_period`), so a lacunarity that makes that a fraction
breaks the repetition of the sum.
"""

from __future__ import annotations

import math
from typing import Sequence

from . import checks

__all__ = ["tile_period", "broken_octaves", "untiled_axes", "AXIS_NAMES"]

AXIS_NAMES = "xyz"
#: How close ``n * step`` must come to a whole number of cells (relative): steps such as 1/3
#: are not exact in binary, so their products miss the integer by a few units in the last place.
WHOLE_CELLS = 1e-9


def _whole(cells: float) -> int | None:
    nearest = round(cells)
    return nearest if nearest >= 1 and abs(cells - nearest) <= WHOLE_CELLS * max(1.0, abs(cells)) else None


def tile_period(shape: Sequence[int], step: Sequence[float]) -> tuple[int, ...]:
    """The period (x, y, z order) under which the grid of ``shape`` (C order) and ``step`` (x, y, z)
    tiles: its extent ``n * |step|`` per axis. ValueError naming the axis where that is not a
    whole number of cells (then no period makes the grid tile)."""
    sizes_xyz = tuple(reversed(tuple(shape)))
    if len(step) != len(sizes_xyz):
        raise ValueError(f"step must have {len(sizes_xyz)} values, one per axis of shape, got {len(step)}")
    periods = []
    for axis, (n, d) in enumerate(zip(sizes_xyz, step)):
        cells = n * abs(float(d))
        whole = _whole(cells)
        if whole is None:
            raise ValueError(f"tileable needs a whole number of cells along each axis; along "
                             f"{AXIS_NAMES[axis]} the grid spans {cells:g} cells ({n} samples × step {d:g}): "
                             f"choose a step of k/{n} cells (k a whole number)")
        periods.append(checks.positive_int(f"period[{axis}]", whole, checks.MAX_PERIOD))
    return tuple(periods)


def broken_octaves(period: Sequence[int] | None, lacunarity: float, octaves: int) -> list[str]:
    """Where a fractal sum of ``octaves`` at ``lacunarity`` does not repeat with ``period``: for each
    octave whose ``period * lacunarity**o`` is not a whole number of cells on some axis, a
    description ``"octave 2 on x (4 × 2.5² = 25.0 cells, rounded to 25)"``; empty if none."""
    if period is None:
        return []
    axes_of: dict[int, list[str]] = {}
    for axis, p in enumerate(period):
        if p is not None:           # an axis that does not repeat has nothing to break
            axes_of.setdefault(p, []).append(AXIS_NAMES[axis])
    found = []
    for octave in range(1, octaves):
        for p, axes in axes_of.items():
            cells = p * lacunarity**octave
            if _whole(cells) is None:
                found.append(f"octave {octave} on {', '.join(axes)} ({p} × {lacunarity:g}^{octave} = {cells:g} "
                             f"cells, rounded to {max(1, round(cells))})")
    return found


def untiled_axes(period: Sequence[int] | None, shape: Sequence[int], step: Sequence[float]) -> list[str]:
    """Axes along which a grid of ``shape`` and ``step`` does not span a whole number of periods
    (so its edges do not meet seamlessly), each as ``"z: 4 cells, period 8"``."""
    if period is None:
        return []
    sizes_xyz = tuple(reversed(tuple(shape)))
    found = []
    for axis, n in enumerate(sizes_xyz):
        if axis >= len(period):
            break
        cells = n * abs(float(step[axis]))
        repeats = cells / period[axis]
        if _whole(repeats) is None and not math.isclose(repeats, 0.0):
            found.append(f"{AXIS_NAMES[axis]}: {cells:g} cells, period {period[axis]}")
    return found
