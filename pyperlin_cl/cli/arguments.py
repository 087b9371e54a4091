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
from ..curl import CurlNoise
from ..engine import engine_for
from ..engine.device import resolve_queue
from ..loops import loop_period
from ..noise import Noise
from ..remap import DEFAULT_K, Remap
from ..tiling import broken_octaves, tile_period, untiled_axes
from ..variants import Variant
from .argument_types import fraction, value_range  # re-exported here
from .errors import UsageError


def _one_or_each(values: Sequence):
    """One value as a scalar (the library applies it to every axis), several as a tuple."""
    return values[0] if len(values) == 1 else tuple(values)


def noise_from_args(args: argparse.Namespace, grid: tuple | None = None, period="options", *,
                    impl: str = "auto", device=None) -> Noise:
    """The Noise the command-line options describe; ``grid`` = (shape, origin, step) as
    :func:`grid_from_args` gives it, for ``--tileable`` (the period is the grid's extent) and
    for the warning that a ``--period`` does not divide the grid's extent; ``period``: that of
    :func:`loop_from_args` instead of ``--period``. ``impl`` and ``device`` (a resolved queue)
    override the defaults (``--device``)."""
    variant, keywords = _noise_keywords(args, grid, period)
    noise = Noise(variant, impl=impl, device=args.device if device is None else device,
                  remap=remap_from_args(args), **keywords)
    if period == "options":
        _warn_seams(args, grid, noise.period)
    return noise


def remap_from_args(args: argparse.Namespace) -> "Remap | None":
    """The :class:`~pyperlin_cl.remap.Remap` of ``--remap``, ``--remap-by`` and ``--remap-k``."""
    value, by, k = getattr(args, "remap", None), getattr(args, "remap_by", None), getattr(args, "remap_k", None)
    if value is None:
        if by is not None or k is not None:
            raise UsageError(f"--remap-{'by' if by is not None else 'k'} says how --remap maps: give --remap LO..HI too")
        return None
    if k is not None and by != "sd":
        raise UsageError("--remap-k is the sd map's number of standard deviations: give --remap-by sd with it")
    try:
        base = Remap.parse(value)
        if by == "fit":
            return Remap.fit(base.lo, base.hi)
        if by == "sd":
            return Remap.stddev(base.lo, base.hi, DEFAULT_K if k is None else k)
        return base
    except (TypeError, ValueError) as error:
        raise UsageError(f"--{error}") from None


def _noise_keywords(args: argparse.Namespace, grid: tuple | None, period="options") -> tuple[Variant, dict]:
    """The variant and the keywords of Noise (but device, impl and remap) the options give."""
    base = Variant.parse(args.variant)
    variant = Variant(args.fade or base.fade, args.gradients or base.gradients)
    looping = period != "options"
    if not looping:
        period = None if args.period is None else _one_or_each(args.period)
    step = None
    if grid is not None:
        shape = grid[0]
        step = checks.per_axis("step", grid[2], len(shape))
    if getattr(args, "tileable", False):
        if args.period is not None:
            raise UsageError("give --period or --tileable (the period that makes the grid tile), not both")
        try:
            if looping:     # the space axes tile, the time axis (the slowest) loops
                period = (*tile_period(shape[1:], step[:-1]), period[-1])
            else:
                period = tile_period(shape, step)
        except ValueError as error:
            raise UsageError(f"--{error}") from None          # "tileable needs ..."
        broken = broken_octaves(period, args.lacunarity, args.octaves)
        if broken:
            raise UsageError(f"--tileable: --lacunarity {args.lacunarity:g} breaks the period "
                             f"{' '.join(map(str, period))}, since {broken[0]}; use an integer --lacunarity")
    return variant, dict(seed=args.seed, octaves=args.octaves, lacunarity=args.lacunarity, gain=args.gain,
                         fractal=args.fractal, offset=args.offset, ridge_gain=args.ridge_gain, period=period,
                         dtype=args.dtype)


def _warn_seams(args: argparse.Namespace, grid: tuple | None, period) -> None:
    if grid is not None and args.period is not None:
        shape = grid[0]
        step = checks.per_axis("step", grid[2], len(shape))
        seams = untiled_axes(period, shape, step)
        if seams:
            warnings.warn(f"--period {' '.join(map(str, args.period))} does not divide the grid's extent "
                          f"({'; '.join(seams)}): its opposite edges will not meet seamlessly (--tileable "
                          "sets the period that does)", UserWarning, stacklevel=3)


def field_source_from_args(args: argparse.Namespace, grid: tuple, period="options"
                           ) -> "tuple[Noise | CurlNoise, int]":
    """What ``generate`` samples, and the derivative order its writer is given: a Noise (order 0,
    or ``--derivatives``), or a CurlNoise for ``--curl`` (order 0: its field is the velocity).

    Components need kernels that compute derivatives: where the default implementation of
    the chosen device lacks the order asked for (its engine says which orders it has), the
    noise is built with ``impl="direct"``, which has every order; the record says so.
    """
    derivatives = 0 if args.derivatives is None else checks.derivatives(args.derivatives)
    remap_from_args(args)                  # --remap-by / --remap-k without --remap: refused for every field
    staggered, potential = getattr(args, "staggered", False), getattr(args, "potential", False)
    if (staggered or potential) and not args.curl:
        raise UsageError(f"{'--staggered' if staggered else '--potential'} applies to --curl (the layout of its "
                         "velocity, or its vector potential): add --curl")
    if args.curl and args.derivatives is not None:
        raise UsageError("give --curl or --derivatives, not both (--curl writes the velocity, itself made of first "
                         "derivatives of its potentials)")
    if args.curl and len(grid[0]) == 1:
        raise UsageError("--curl needs a 2D, 3D or 4D --shape (NY NX, NZ NY NX, or NW NZ NY NX: the 3D velocity "
                         f"over time): a curl field has 2 or 3 components, got the 1D shape {grid[0][0]}")
    if not (args.curl or derivatives):
        return noise_from_args(args, grid, period), 0
    if args.curl and getattr(args, "remap", None) is not None:
        raise UsageError("--remap maps values, not velocities: drop it with --curl")
    queue = resolve_queue(args.device)
    order = 1 if args.curl else derivatives
    impl = "auto" if order in engine_for("auto", queue.device).DERIVATIVE_ORDERS else "direct"
    if not args.curl:
        return noise_from_args(args, grid, period, impl=impl, device=queue), derivatives
    variant, keywords = _noise_keywords(args, grid, period)
    seed = keywords.pop("seed")
    curl = CurlNoise(variant, seed=seed, device=queue, impl=impl, **keywords)
    _warn_seams(args, grid, curl.potentials[0].period)
    if potential:
        return curl.potential("staggered" if staggered else "collocated"), 0
    return (curl.staggered() if staggered else curl), 0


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
