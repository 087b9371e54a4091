"""Parsed options turned into the library's arguments: the Noise, and the grid's shape, origin and step.

Values go to the library as given (one value, or one per axis) and are checked there; the
command adds only its own rules: an output grid has at least one sample per axis, and a
step is never zero (one sample repeated).
"""

from __future__ import annotations

import argparse
from typing import Sequence

from .. import checks
from ..loops import loop_period
from ..noise import Noise
from ..variants import Variant
from .errors import UsageError


def fraction(text: str) -> float:
    """A float, also written as a fraction such as 1/32 (an argparse type)."""
    numerator, slash, denominator = text.partition("/")
    try:
        return float(numerator) / float(denominator) if slash else float(text)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"expected a number or a fraction such as 1/32, got {text!r}") from None


def _one_or_each(values: Sequence):
    """One value as a scalar (the library applies it to every axis), several as a tuple."""
    return values[0] if len(values) == 1 else tuple(values)


def noise_from_args(args: argparse.Namespace, period="options") -> Noise:
    """The Noise the command-line options describe (``period``: that of :func:`loop_from_args`
    instead of ``--period``)."""
    base = Variant.parse(args.variant)
    variant = Variant(args.fade or base.fade, args.gradients or base.gradients)
    if period == "options":
        period = None if args.period is None else _one_or_each(args.period)
    return Noise(variant, seed=args.seed, octaves=args.octaves, lacunarity=args.lacunarity, gain=args.gain,
                 fractal=args.fractal, period=period, dtype=args.dtype, device=args.device)


def grid_from_args(args: argparse.Namespace) -> tuple[tuple[int, ...], object, object]:
    """(shape, origin, step) from ``--shape``, ``--origin`` and ``--step``; origin and step in
    x, y, z, w order, one value or one per axis, as :meth:`Noise.check_grid` takes them."""
    shape = tuple(args.shape)
    if any(n < 1 for n in shape):
        raise UsageError(f"--shape takes 1 to 4 positive sizes (NW NZ NY NX, NZ NY NX, NY NX or NX), got "
                         f"{' '.join(map(str, shape))}")
    if any(s == 0 for s in args.step):
        raise UsageError(f"--step takes non-zero numbers (a zero step repeats one sample), got "
                         f"{' '.join(map(str, args.step))}")
    return shape, _one_or_each(args.origin), _one_or_each(args.step)


def loop_from_args(args: argparse.Namespace, shape: tuple[int, ...], origin, step):
    """``--loop N``: the periods (x first) that make the slowest axis (w of a 4D grid, z of a 3D
    one) loop every N frames, the other axes periodic as ``--period`` says (one value, or one per
    other axis); "options" without ``--loop``."""
    if getattr(args, "loop", None) is None:
        return "options"
    dim = len(shape)
    if dim < 3:
        raise UsageError(f"--loop makes the slowest axis of a 3D or 4D grid loop (z or w as time); "
                         f"--shape has {dim} entries")
    time_step = checks.per_axis("step", step, dim)[dim - 1]
    time_origin = checks.per_axis("origin", origin, dim)[dim - 1]
    if args.period is None:
        others = [None] * (dim - 1)
    elif len(args.period) == 1:
        others = list(args.period) * (dim - 1)
    elif len(args.period) == dim - 1:
        others = list(args.period)
    else:
        raise UsageError(f"--period with --loop takes one value or {dim - 1} (the axes other than time), got "
                         f"{len(args.period)}")
    return (*others, loop_period(args.loop, time_step, time_origin, octaves=args.octaves,
                                 lacunarity=args.lacunarity))


def say(args: argparse.Namespace, text: str) -> None:
    """Print ``text`` unless ``--quiet``."""
    if not getattr(args, "quiet", False):
        print(text, flush=True)
