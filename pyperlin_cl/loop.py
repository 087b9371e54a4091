"""Seamless loops: animations whose frame N equals frame 0 bit for bit.

An animation is a grid whose last axis (in x, y, z[, w] order, so the first entry of its
shape) is time: a 3D grid ``(frames, ny, nx)`` animates a 2D image with z as time, a 4D grid
``(frames, nz, ny, nx)`` a volume with w as time. It loops after ``N`` frames when the noise
repeats along time every ``N * step`` cells and each octave sees frame ``N`` exactly where it
sees frame 0, modulo that octave's period:

* ``N * step`` must be a whole number of cells (:func:`loop_period`): the time period;
* octave o repeats every ``period * lacunarity**o`` cells, whole cells for every octave only
  with an integer lacunarity (any lacunarity with one octave);
* the float64 coordinates ``origin + N * step`` (times ``lacunarity**o``) must split into the
  same lattice cell, modulo the period, and the same fraction as frame 0's: what the kernels
  read. :func:`check_loop` verifies exactly this, with the engine's own split.

The spatial axes need no period of their own: :func:`animation_period` gives them 256, the
tables' own repeat, which yields the very values of no period (for an integer lacunarity;
``tests/test_loop.py`` checks it bit for bit), or the periods asked for.

>>> import pyperlin_cl as pn
>>> frames, dt = 64, 1 / 16
>>> noise = pn.Noise(octaves=4, period=pn.animation_period(3, frames, dt))
>>> clip = noise.grid((frames, 256, 256), step=(1 / 32, 1 / 32, dt))   # frame 64 would be frame 0
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from . import checks
from .engine.lattice import axis_tables
from .tables import TABLE_SIZE

if TYPE_CHECKING:
    from .noise import Noise

#: The time axis is called after its place among the axes (x, y, z order).
AXIS_NAMES = ("x", "y", "z", "w")


def _whole_lacunarity(lacunarity: float) -> float:
    lacunarity = checks.finite_real("lacunarity", lacunarity, positive=True)
    if not lacunarity.is_integer():
        raise ValueError(f"lacunarity must be a whole number for a seamless loop over several octaves, got "
                         f"{lacunarity}: octave o repeats every period * lacunarity**o cells, which must be whole "
                         "cells (use 2 or 3, or one octave)")
    return lacunarity


def loop_period(frames: int, step: float, lacunarity: float = 2.0) -> int:
    """The time axis's period, in cells, for a loop of ``frames`` frames ``step`` cells apart.

    ``frames * step`` (in float64, as the grid places its samples) must be a whole number of
    cells; ``lacunarity`` must be a whole number (pass any whole number, such as 1, for a single
    octave). Raises ValueError naming the parameter otherwise.
    """
    frames = checks.positive_int("frames", frames)
    step = checks.finite_real("step", step)
    _whole_lacunarity(lacunarity)
    span = abs(frames * step)
    if not span.is_integer() or span == 0:
        raise ValueError(f"step must make frames * step a whole number of cells for a seamless loop, got "
                         f"{frames} * {step!r} = {span!r} cells: use a step of k / {frames} cells (k a whole number)")
    if span > checks.MAX_PERIOD:
        raise ValueError(f"frames * step must be at most {checks.MAX_PERIOD} cells (the largest period), "
                         f"got {span:.0f}")
    return int(span)


def animation_period(dim: int, frames: int, step: float, lacunarity: float = 2.0,
                     space: "int | Sequence[int] | None" = None) -> tuple[int, ...]:
    """The ``period=`` of a ``Noise`` whose ``dim``-axis grids loop along their last axis.

    The last axis (x, y, z[, w] order: z for a 2D animation, w for a 3D one) gets
    :func:`loop_period` of ``frames`` and ``step`` (that axis's step); the other ``dim - 1``
    axes get ``space``: None (the default) for 256 cells, the tables' own repeat (the same
    values as no period), one period for all of them, or one per axis.
    """
    if not checks.is_int(dim) or not 2 <= dim <= len(AXIS_NAMES):
        raise ValueError(f"dim must be 2 to {len(AXIS_NAMES)} (space axes and a time axis last), got {dim!r}")
    time = loop_period(frames, step, lacunarity)
    if space is None:
        space = TABLE_SIZE
    if checks.is_int(space):
        spatial = (checks.positive_int("space", space, checks.MAX_PERIOD),) * (dim - 1)
    else:
        spatial = tuple(space)
        if len(spatial) != dim - 1:
            raise ValueError(f"space must have {dim - 1} periods ({', '.join(AXIS_NAMES[:dim - 1])}) for "
                             f"{dim}-axis grids, got {len(spatial)}")
        spatial = tuple(checks.positive_int(f"space[{i}]", p, checks.MAX_PERIOD) for i, p in enumerate(spatial))
    return (*spatial, time)


def check_loop(noise: "Noise", shape, origin=0.0, step=checks.DEFAULT_STEP, frames: int | None = None) -> int:
    """Check that ``noise.grid(shape, origin, step)`` loops: frame ``frames`` (default: the time
    axis's length, ``shape[0]``) equals frame 0 bit for bit. Returns the frame count.

    Frames are the samples of the last axis. Raises ValueError naming the parameter at fault
    (the period the time axis lacks, a lacunarity that is not whole, a step or an origin whose
    float64 coordinates do not come back to frame 0's).
    """
    shape, origin, step = noise.check_grid(shape, origin, step)
    dim = len(shape)
    if dim < 2:
        raise ValueError(f"shape must have a time axis besides the space axes (2 to {len(AXIS_NAMES)} entries, "
                         f"time first), got {shape}")
    frames = shape[0] if frames is None else checks.positive_int("frames", frames)
    axis = AXIS_NAMES[dim - 1]
    time_period = noise.period[dim - 1] if noise.period is not None and len(noise.period) >= dim else None
    if time_period is None:
        raise ValueError(f"period must give the time axis ({axis}) a period for a seamless loop: pass "
                         f"period=animation_period({dim}, {frames}, {step[-1]!r})")
    if noise.octaves > 1:
        _whole_lacunarity(noise.lacunarity)
    span = frames * step[-1]
    if not float(span).is_integer() or span % time_period:
        raise ValueError(f"period must make the time axis ({axis}) repeat after {frames} frames: {frames} frames of "
                         f"step {step[-1]!r} span {abs(span)!r} cells, not a multiple of its period {time_period}")
    first, last = (axis_tables(origin[-1], step[-1], index, 1, noise.octaves, noise.lacunarity, time_period,
                               noise.dtype) for index in (0, frames))
    if not (np.array_equal(first[0], last[0]) and np.array_equal(first[1], last[1])):
        raise ValueError(f"origin must let frame {frames} land exactly one loop after frame 0: in float64, "
                         f"{origin[-1]!r} + {frames} * {step[-1]!r} (times lacunarity**o) rounds to another "
                         "point of its cell; use an origin and step with few binary digits (such as 0 and 1/16)")
    return frames
