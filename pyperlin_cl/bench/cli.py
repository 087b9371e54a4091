"""The ``bench`` command's options, their checks, and the command itself."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..engine import GRID_IMPLS
from .cases import BENCH_FRACTALS, CASE_PRESETS, FULL_SHAPES, OCTAVE_CHOICES, QUICK_OPTIONS
from .points import FULL_POINTS, QUICK_POINTS
from .report import markdown, plot, write_json
from .run import run_benchmark


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``bench`` command on a ``pyperlin-cl`` subparsers object."""
    parser = subparsers.add_parser(
        "bench", help="benchmark the grid kernels beside peer libraries and machine limits",
        description="Benchmark every grid kernel variant and implementation, beside peer libraries and the "
                    "machine's limits, in one run. Prints a markdown table; writes JSON and a PNG plot.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    configure_parser(parser)
    parser.set_defaults(run=command_bench)
    return parser


def configure_parser(parser: argparse.ArgumentParser) -> None:
    """The ``bench`` options, on ``parser``."""
    parser.add_argument("--quick", action="store_true",
                        help="a small subset (3D 128^3, improved and original, 3 runs) that runs in about a minute")
    parser.add_argument("--preset", choices=sorted(CASE_PRESETS), default="standard",
                        help="which cases: 'standard' (every 3D variant and dtype; periodic, 2D and 1D for "
                             "improved float32), 'full' (every combination: long) or 'quick'; the options "
                             "below narrow it further")
    parser.add_argument("--dims", type=int, nargs="+", choices=(1, 2, 3), default=[3, 2, 1])
    parser.add_argument("--octaves", type=int, nargs="+", default=list(OCTAVE_CHOICES))
    parser.add_argument("--variants", nargs="+", help="presets or fade+gradients (default: all four)")
    parser.add_argument("--dtypes", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    parser.add_argument("--periodic", nargs="+", choices=("no", "yes"), default=["no", "yes"])
    parser.add_argument("--impls", nargs="+", choices=GRID_IMPLS, default=list(GRID_IMPLS))
    parser.add_argument("--fractals", nargs="+", choices=BENCH_FRACTALS, default=list(BENCH_FRACTALS),
                        help="fractal sums to time: fbm, and ridged (the presets time ridged for improved "
                             "float32 only)")
    parser.add_argument("--shape-3d", type=int, nargs=3, default=list(FULL_SHAPES[3]), metavar="N")
    parser.add_argument("--shape-2d", type=int, nargs=2, default=list(FULL_SHAPES[2]), metavar="N")
    parser.add_argument("--shape-1d", type=int, nargs=1, default=list(FULL_SHAPES[1]), metavar="N")
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per measurement (after one warm-up)")
    parser.add_argument("--no-peers", action="store_true", help="skip the peer libraries")
    parser.add_argument("--points", type=int, default=FULL_POINTS, metavar="N",
                        help="random points per point-set case (Noise.at; --quick: 2^20)")
    parser.add_argument("--no-points", action="store_true", help="skip the point-set cases")
    parser.add_argument("--fastnoise2", metavar="PATH",
                        help="FastNoise2's libFastNoise.so: time its Perlin grids and point sets too (speed only)")
    parser.add_argument("--device", help="gpu, cpu, pocl, or a platform/device name substring")
    parser.add_argument("--json", default="bench.json", help="where to write the JSON report")
    parser.add_argument("--plot", default="bench.png", help="where to write the PNG plot ('' for none)")


def configure_defaults() -> dict:
    """Every option's default value."""
    parser = argparse.ArgumentParser()
    configure_parser(parser)
    return vars(parser.parse_args([]))


def check_options(args) -> None:
    """Apply ``--quick`` (to the options left at their defaults); refuse impossible values."""
    if args.quick:
        args.preset = "quick"
        defaults = configure_defaults()
        for key, value in QUICK_OPTIONS.items():
            if getattr(args, key) == defaults[key]:
                setattr(args, key, value)
        if args.points == defaults["points"]:
            args.points = QUICK_POINTS
    if args.repeat < 1:
        raise ValueError(f"--repeat must be at least 1, got {args.repeat}")
    if args.points < 1:
        raise ValueError(f"--points must be at least 1, got {args.points}")
    if args.fastnoise2 is not None and not Path(args.fastnoise2).is_file():
        raise ValueError(f"--fastnoise2: no such file {args.fastnoise2}")
    if any(o < 1 for o in args.octaves):
        raise ValueError(f"--octaves must be positive, got {args.octaves}")
    for name in ("shape_3d", "shape_2d", "shape_1d"):
        if any(n < 2 for n in getattr(args, name)):
            raise ValueError(f"--{name.replace('_', '-')} needs at least 2 samples per axis")


def command_bench(args) -> int:
    """Run the benchmark; print the table, write the JSON report and the plot."""
    check_options(args)
    report = run_benchmark(args)
    print(markdown(report))
    write_json(report, Path(args.json))
    if args.plot:
        plot(report, Path(args.plot))
    print(f"\nwrote {args.json}" + (f" and {args.plot}" if args.plot else ""), file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python benchmarks/bench_kernels.py``: the same command outside ``pyperlin-cl``."""
    parser = argparse.ArgumentParser(prog="bench_kernels", description="Benchmark pyperlin-cl's grid kernels.")
    configure_parser(parser)
    args = parser.parse_args(argv)
    try:
        return command_bench(args)
    except (ValueError, TypeError) as error:
        print(f"bench_kernels: error: {error}", file=sys.stderr)
        return 2
