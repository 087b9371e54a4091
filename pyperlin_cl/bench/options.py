"""The ``bench`` command's options and their defaults, built without loading OpenCL or matplotlib.

:func:`add_parser` registers the command with :func:`~pyperlin_cl.bench.cli.command_bench` as
its run function, imported when the command runs (``pyperlin-cl --help`` lists it without
loading the benchmark).
"""

from __future__ import annotations

import argparse

from ..lazy import LazyFunction
from ..parameters import GRID_IMPLS
from .presets import BENCH_FRACTALS, CASE_PRESETS, DEFAULT_PRECISION, FULL_POINTS, FULL_SHAPES, OCTAVE_CHOICES


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults shown after each option's help, and the examples laid out as written."""


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``bench`` command on a ``pyperlin-cl`` subparsers object."""
    parser = subparsers.add_parser(
        "bench", help="benchmark the grid kernels beside peer libraries and machine limits",
        description="Benchmark every grid kernel variant and implementation, beside peer libraries and the "
                    "machine's limits, in one run. Prints a markdown table; writes JSON and a PNG plot.",
        epilog=BENCH_EPILOG, formatter_class=HelpFormatter)
    configure_parser(parser)
    parser.set_defaults(run=LazyFunction("pyperlin_cl.bench.cli:command_bench"))
    return parser


#: The wall time of ``bench --quick``, measured on a first run (empty compiler caches) on the machine
#: of docs/benchmarks.md; the one place the figure is stated for --help.
QUICK_RUNTIME = ("measured on first runs (empty compiler caches): 1.5 to 2.5 min of wall time, 47 s of CPU "
                 "time, on 2 vCPUs of an AMD EPYC with PoCL shared with other jobs (load average 8 to 12)")


def configure_parser(parser: argparse.ArgumentParser) -> None:
    """The ``bench`` options, on ``parser``."""
    parser.add_argument("--quick", action="store_true",
                        help="a small subset (3D 128^3, 1 and 4 octaves, improved and original; 6 rounds, at most 3 s "
                             "of rounds a group): "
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
    parser.add_argument("--repeat", type=int, default=6,
                        help="the least number of interleaved rounds per group of cases (after one warm-up); "
                             "6 is the least whose interval of a median reaches 95%%")
    parser.add_argument("--precision", type=float, default=DEFAULT_PRECISION, metavar="FRACTION",
                        help="repeat rounds until every interval (a case's median time, each ratio) is narrower "
                             "than this (high / low - 1), within --budget")
    parser.add_argument("--budget", type=float, default=30.0, metavar="SECONDS",
                        help="the most seconds of rounds per group of cases (and per peer comparison); the "
                             "output says which groups it stopped before reaching --precision")
    parser.add_argument("--no-peers", action="store_true", help="skip the peer libraries")
    parser.add_argument("--points", type=int, default=FULL_POINTS, metavar="N",
                        help="random points per point-set case (Noise.at; --quick: 2^20)")
    parser.add_argument("--no-points", action="store_true", help="skip the point-set cases")
    parser.add_argument("--fastnoise2", metavar="PATH",
                        help="FastNoise2's libFastNoise.so (v1.1.1, see docs/benchmarks.md): its Perlin on the 3D and "
                             "4D grids at 1 and 2 threads, in the grid table, and on the point sets (speed only)")
    parser.add_argument("--device", help="gpu, cpu, pocl, intel, or a platform/device name substring")
    parser.add_argument("--compare", metavar="OLD.json",
                        help="a report saved by an earlier run (--json): this run against it, case by case, with "
                             "95%% intervals; only the cases that moved are listed")
    parser.add_argument("--fail-slower", metavar="PERCENT",
                        help="with --compare: exit with status 1 when a case is slower than the saved run by more "
                             "than PERCENT (e.g. 5%%) beyond its 95%% interval")
    parser.add_argument("--no-first-run", action="store_true",
                        help="skip the first-run probe (child processes with empty compiler caches)")
    parser.add_argument("--json", default="bench.json", help="where to write the JSON report")
    parser.add_argument("--plot", default="bench.png",
                        help="where to write the PNG plot of every case ('' for none); the throughput against "
                             "octave count goes beside it, as NAME-octaves.png")


BENCH_EPILOG = """\
examples:
  pyperlin-cl bench --quick        # QUICK
  pyperlin-cl bench --json before.json                        # the standard set
  pyperlin-cl bench --compare before.json --fail-slower 5%    # after a change: exit 1 on a regression
  pyperlin-cl bench --dims 3 --octaves 4 --variants improved --dtypes float32 --periodic no

The table's columns are explained below it. Rates are Msamples/s (million samples per
second); every ratio comes with its 95% interval and is worded from it: "1.21× slower
(1.17–1.25)", or "no difference (0.97–1.04)" when the interval holds 1.""".replace("QUICK", QUICK_RUNTIME)


def configure_defaults() -> dict:
    """Every option's default value."""
    parser = argparse.ArgumentParser()
    configure_parser(parser)
    return vars(parser.parse_args([]))
