"""The ``bench`` command's options, their checks, and the command itself."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..engine import GRID_IMPLS
from .cases import BENCH_FRACTALS, CASE_PRESETS, FULL_SHAPES, OCTAVE_CHOICES, QUICK_OPTIONS
from .points import FULL_POINTS, QUICK_POINTS
from .compare import ab_markdown, load_report
from .plots import octave_plot_path, plot, plot_octaves
from .report import markdown, write_json
from .run import run_benchmark


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults shown after each option's help, and the examples laid out as written."""


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``bench`` command on a ``pyperlin-cl`` subparsers object."""
    parser = subparsers.add_parser(
        "bench", help="benchmark the grid kernels beside peer libraries and machine limits",
        description="Benchmark every grid kernel variant and implementation, beside peer libraries and the "
                    "machine's limits, in one run. Prints a markdown table; writes JSON and a PNG plot.",
        epilog=BENCH_EPILOG, formatter_class=_HelpFormatter)
    configure_parser(parser)
    parser.set_defaults(run=command_bench)
    return parser


#: The wall time of ``bench --quick``, measured on the machine of docs/benchmarks.md (2 threads of
#: a Xeon, PoCL, compiler caches warm); the one place the figure is stated for --help.
QUICK_RUNTIME = ("about 30 s on a 2-thread CPU with PoCL (a first run, compiling every kernel, takes "
                 "about a tenth longer)")


def configure_parser(parser: argparse.ArgumentParser) -> None:
    """The ``bench`` options, on ``parser``."""
    parser.add_argument("--quick", action="store_true",
                        help="a small subset (3D 128^3, 1 and 4 octaves, improved and original, 3 runs): "
                             f"{QUICK_RUNTIME}")
    parser.add_argument("--preset", choices=sorted(CASE_PRESETS), default="standard",
                        help="which cases: 'standard' (every 3D variant and dtype; periodic, 2D and 1D for "
                             "improved float32), 'full' (every combination: long) or 'quick'; the options "
                             "below narrow it further")
    parser.add_argument("--dims", type=int, nargs="+", choices=(1, 2, 3, 4), default=[3, 2, 1],
                        help="grid dimensions to measure (4: (w, z, y, x) grids, beside FastNoise2's 4D with "
                             "--fastnoise2)")
    parser.add_argument("--octaves", type=int, nargs="+", default=list(OCTAVE_CHOICES),
                        help="octave counts of the fBm cases")
    parser.add_argument("--variants", nargs="+",
                        help="presets (improved, original, ...) or fade+gradients; default: all four variants")
    parser.add_argument("--dtypes", nargs="+", choices=("float32", "float64"), default=["float32", "float64"],
                        help="sample types")
    parser.add_argument("--periodic", nargs="+", choices=("no", "yes"), default=["no", "yes"],
                        help="without and/or with a period (32 cells)")
    parser.add_argument("--impls", nargs="+", choices=GRID_IMPLS, default=list(GRID_IMPLS),
                        help="grid kernel implementations (see Noise's impl)")
    parser.add_argument("--fractals", nargs="+", choices=BENCH_FRACTALS, default=list(BENCH_FRACTALS),
                        help="fractal sums to time: fbm, and ridged (the presets time ridged for improved "
                             "float32 only)")
    parser.add_argument("--shape-4d", type=int, nargs=4, default=list(FULL_SHAPES[4]), metavar="N",
                        help="samples per axis of the 4D grid (NW NZ NY NX)")
    parser.add_argument("--shape-3d", type=int, nargs=3, default=list(FULL_SHAPES[3]), metavar="N",
                        help="samples per axis of the 3D grid (NZ NY NX); every grid spans 32 cells per axis")
    parser.add_argument("--shape-2d", type=int, nargs=2, default=list(FULL_SHAPES[2]), metavar="N",
                        help="samples per axis of the 2D grid (NY NX)")
    parser.add_argument("--shape-1d", type=int, nargs=1, default=list(FULL_SHAPES[1]), metavar="N",
                        help="samples of the 1D grid")
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per measurement (after one warm-up)")
    parser.add_argument("--no-peers", action="store_true", help="skip the peer libraries")
    parser.add_argument("--points", type=int, default=FULL_POINTS, metavar="N",
                        help="random points per point-set case (Noise.at; --quick: 2^20)")
    parser.add_argument("--no-points", action="store_true", help="skip the point-set cases")
    parser.add_argument("--fastnoise2", metavar="PATH",
                        help="FastNoise2's libFastNoise.so: time its Perlin grids and point sets too (speed only)")
    parser.add_argument("--device", help="gpu, cpu, pocl, or a platform/device name substring")
    parser.add_argument("--compare", metavar="OLD.json",
                        help="a report saved by an earlier run (--json): print an A/B table of this run "
                             "against it, case by case, with ratios")
    parser.add_argument("--json", default="bench.json", help="where to write the JSON report")
    parser.add_argument("--plot", default="bench.png",
                        help="where to write the PNG plot of every case ('' for none); the throughput against "
                             "octave count goes beside it, as NAME-octaves.png")


BENCH_EPILOG = """\
examples:
  pyperlin-cl bench --quick        # QUICK
  pyperlin-cl bench --json before.json                        # the standard set
  pyperlin-cl bench --compare before.json --json after.json   # after a change: an A/B table
  pyperlin-cl bench --dims 3 --octaves 4 --variants improved --dtypes float32 --periodic no

The table's columns are explained below it. Rates are Msamples/s (million samples per
second); ratios are worded as "1.25× slower" or "1.05× faster", never backwards.""".replace("QUICK", QUICK_RUNTIME)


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
    if args.compare is not None:
        load_report(args.compare)          # a bad file is refused before the long run
    if args.fastnoise2 is not None and not Path(args.fastnoise2).is_file():
        raise ValueError(f"--fastnoise2: no such file {args.fastnoise2}")
    if any(o < 1 for o in args.octaves):
        raise ValueError(f"--octaves must be positive, got {args.octaves}")
    for name in ("shape_4d", "shape_3d", "shape_2d", "shape_1d"):
        if any(n < 2 for n in getattr(args, name)):
            raise ValueError(f"--{name.replace('_', '-')} needs at least 2 samples per axis")


def command_bench(args) -> int:
    """Run the benchmark; print the table, write the JSON report and the plot."""
    check_options(args)
    report = run_benchmark(args)
    print(markdown(report))
    if args.compare is not None:
        print(ab_markdown(report, load_report(args.compare), args.compare))
    write_json(report, Path(args.json))
    written = [args.json]
    if args.plot:
        plot(report, Path(args.plot))
        written.append(args.plot)
        octaves = octave_plot_path(Path(args.plot))
        if plot_octaves(report, octaves):
            written.append(str(octaves))
    print(f"\nwrote {', '.join(written)}", file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python benchmarks/bench_kernels.py``: the same command outside ``pyperlin-cl``."""
    parser = argparse.ArgumentParser(prog="bench_kernels", description="Benchmark pyperlin-cl's grid kernels.",
                                     epilog=BENCH_EPILOG, formatter_class=_HelpFormatter)
    configure_parser(parser)
    args = parser.parse_args(argv)
    try:
        return command_bench(args)
    except (ValueError, TypeError) as error:
        print(f"bench_kernels: error: {error}", file=sys.stderr)
        return 2
