"""The ``bench`` command: its options' checks, the command itself, and the same benchmark as a
script of its own (the options: :mod:`.options`, re-exported here)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .compare import ab_markdown, load_report
from .options import BENCH_EPILOG, HelpFormatter, configure_defaults, configure_parser
from .options import QUICK_RUNTIME, add_parser  # re-exported here, where they were
from .plots import octave_plot_path, plot, plot_octaves
from .presets import QUICK_OPTIONS, QUICK_POINTS
from .report import markdown, write_json
from .run import run_benchmark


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
                                     epilog=BENCH_EPILOG, formatter_class=HelpFormatter)
    configure_parser(parser)
    args = parser.parse_args(argv)
    try:
        return command_bench(args)
    except (ValueError, TypeError) as error:
        print(f"bench_kernels: error: {error}", file=sys.stderr)
        return 2
