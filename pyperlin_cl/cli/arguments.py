"""Parsed options turned into the library's arguments: the Noise, and the grid's shape, origin and step.

Values go to the library as given (one value, or one per axis) and are checked there; the
command adds only its own rules: an output grid has at least one sample per axis, and a
step is never zero (one sample repeated).
"""

from __future__ import annotations

import argparse
import warnings
from typing import Sequence

from .. import checks
from ..noise import Noise
from ..tiling import broken_octaves, tile_period, untiled_axes
from ..variants import Variant
from .errors import UsageError


def fraction(text: str) -> float:
    """A float, also written as a fraction such as 1/32 (an argparse type)."""
    numerator, slash, denominator = text.partition("/")
    try:
        return float(numerator) / float(denominator) if slash else float(text)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"expected a number or a fraction such as 1/32, got {text!r}") from None


def value_range(text: str) -> tuple[float, float]:
    """``LO..HI`` such as ``0..1`` or ``-1..1`` (an argparse type)."""
    low, dots, high = text.partition("..")
    try:
        if not dots:
            raise ValueError
        return float(low), float(high)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a range LO..HI such as 0..1, got {text!r}") from None


def _one_or_each(values: Sequence):
    """One value as a scalar (the library applies it to every axis), several as a tuple."""
    return values[0] if len(values) == 1 else tuple(values)


def noise_from_args(args: argparse.Namespace, grid: tuple | None = None) -> Noise:
    """The Noise the command-line options describe; ``grid`` = (shape, origin, step) as
    :func:`grid_from_args` gives it, for ``--tileable`` (the period is the grid's extent) and
    for the warning that a ``--period`` does not divide the grid's extent."""
    base = Variant.parse(args.variant)
    variant = Variant(args.fade or base.fade, args.gradients or base.gradients)
    period = None if args.period is None else _one_or_each(args.period)
    step = None
    if grid is not None:
        shape = grid[0]
        step = checks.per_axis("step", grid[2], len(shape))
    if getattr(args, "tileable", False):
        if args.period is not None:
            raise UsageError("give --period or --tileable (the period that makes the grid tile), not both")
        try:
            period = tile_period(shape, step)
        except ValueError as error:
            raise UsageError(f"--{error}") from None          # "tileable needs ..."
        broken = broken_octaves(period, args.lacunarity, args.octaves)
        if broken:
            raise UsageError(f"--tileable: --lacunarity {args.lacunarity:g} breaks the period "
                             f"{' '.join(map(str, period))}, since {broken[0]}; use an integer --lacunarity")
    noise = Noise(variant, seed=args.seed, octaves=args.octaves, lacunarity=args.lacunarity, gain=args.gain,
                  fractal=args.fractal, period=period, dtype=args.dtype, device=args.device,
                  remap=getattr(args, "remap", None))
    if step is not None and args.period is not None:
        seams = untiled_axes(noise.period, shape, step)
        if seams:
            warnings.warn(f"--period {' '.join(map(str, args.period))} does not divide the grid's extent "
                          f"({'; '.join(seams)}): its opposite edges will not meet seamlessly (--tileable "
                          "sets the period that does)", UserWarning, stacklevel=2)
    return noise


def grid_from_args(args: argparse.Namespace) -> tuple[tuple[int, ...], object, object]:
    """(shape, origin, step) from ``--shape``, ``--origin`` and ``--step``; origin and step in
    x, y, z order, one value or one per axis, as :meth:`Noise.check_grid` takes them."""
    shape = tuple(args.shape)
    if any(n < 1 for n in shape):
        raise UsageError(f"--shape takes 1 to 3 positive sizes (NZ NY NX, NY NX or NX), got "
                         f"{' '.join(map(str, shape))}")
    if any(s == 0 for s in args.step):
        raise UsageError(f"--step takes non-zero numbers (a zero step repeats one sample), got "
                         f"{' '.join(map(str, args.step))}")
    return shape, _one_or_each(args.origin), _one_or_each(args.step)


def say(args: argparse.Namespace, text: str) -> None:
    """Print ``text`` unless ``--quiet``."""
    if not getattr(args, "quiet", False):
        print(text, flush=True)
