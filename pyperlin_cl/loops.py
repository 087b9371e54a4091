"""Seamless loops: the period of the time axis that makes an N-frame animation repeat exactly.

An animation samples noise at frames ``origin + f * step`` of its time axis (w of a 4D grid,
z of a 3D grid read as 2D frames). With that axis periodic with period ``N * step`` cells,
frame N is frame 0 again, bit for bit, when every octave splits frame N's coordinate into the
same lattice cell (modulo the octave's period) and the same fraction as frame 0's. That needs
``N * step`` to be a whole number of cells and, for fractal sums, an integer lacunarity (each
octave's period is then ``lacunarity**o`` times the base one), and the float64 arithmetic of
the split (:mod:`pyperlin_cl.engine.lattice`) to land on the same values: :func:`loop_period`
checks exactly that, with the engine's own split, and refuses what cannot loop exactly.
"""

from __future__ import annotations

import numpy as np

from . import checks
from .engine.lattice import axis_tables


def loop_period(frames: int, step: float, origin: float = 0.0, *, octaves: int = 1,
                lacunarity: float = 2.0) -> int:
    """The time-axis period (cells) for which frame ``frames`` equals frame 0 bit for bit.

    ``step`` and ``origin`` are the time axis's; ``octaves`` and ``lacunarity`` the noise's.
    Raises ``ValueError`` naming ``loop`` when no period loops exactly: ``frames * step`` not a
    whole number of cells, a fractional lacunarity with several octaves, or float64 rounding
    that would put frame ``frames`` in another place than frame 0 in some octave.
    """
    frames = checks.positive_int("loop", frames)
    step = checks.finite_real("step", step)
    origin = checks.finite_real("origin", origin)
    octaves = checks.positive_int("octaves", octaves, checks.MAX_OCTAVES)
    lacunarity = checks.finite_real("lacunarity", lacunarity, positive=True)
    span = abs(frames * step)
    if span == 0 or span != round(span) or span > checks.MAX_PERIOD:
        raise ValueError(f"loop={frames} frames of step {step!r} span {span!r} cells on the time axis, which "
                         "cannot be a period: choose a step that makes frames * step a whole number of cells "
                         f"(such as {max(1, round(span))} / {frames})")
    if octaves > 1 and lacunarity != round(lacunarity):
        raise ValueError(f"loop={frames} with {octaves} octaves needs an integer lacunarity (each octave's period "
                         f"is lacunarity**o times the loop's), got {lacunarity!r}")
    period = int(span)
    cells, fractions = axis_tables(origin, step, 0, frames + 1, octaves, lacunarity, period, np.float64)
    cells, fractions = cells.reshape(octaves, frames + 1), fractions.reshape(octaves, frames + 1)
    same = (cells[:, 0] == cells[:, frames]) & (fractions[:, 0].view(np.int64) == fractions[:, frames].view(np.int64))
    if not same.all():
        octave = int(np.argmin(same))
        raise ValueError(f"loop={frames}: with origin {origin!r} and step {step!r}, frame {frames} does not land "
                         f"exactly on frame 0 in octave {octave} (float64 rounding); use a step and an origin "
                         "that are exact binary fractions, such as 1/16")
    return period
