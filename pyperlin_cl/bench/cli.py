"""The ``bench`` command: its options' checks, the command itself, and the same benchmark as a
script of its own (the options: :mod:`.options`, re-exported here)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .compare import ab_markdown, case_changes, load_report, parse_threshold, slower_cases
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
    if not 0 < args.precision < 1:
        raise ValueError(f"--precision must be a fraction between 0 and 1 (0.05: intervals 5% wide), "
                         f"got {args.precision}")
    if not args.budget > 0:
        raise ValueError(f"--budget must be a positive number of seconds, got {args.budget}")
    if args.fail_slower is not None:
        if args.compare is None:
            raise ValueError("--fail-slower needs --compare OLD.json (the run to compare against)")
        args.fail_slower_fraction = parse_threshold(args.fail_slower)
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
    """Run the benchmark; print the tables, write the JSON report and the plots. Exit status 1
    when ``--fail-slower`` finds a case slower than the saved run beyond its interval."""
    check_options(args)
    report = run_benchmark(args)
    print(markdown(report))
    status = 0
    if args.compare is not None:
        old = load_report(args.compare)
        threshold = getattr(args, "fail_slower_fraction", None)
        print(ab_markdown(report, old, args.compare, threshold))
        if threshold is not None and slower_cases(case_changes(report, old)[0], threshold):
            status = 1
    write_json(report, Path(args.json))
    written = [args.json]
    if args.plot:
        plot(report, Path(args.plot))
        written.append(args.plot)
        octaves = octave_plot_path(Path(args.plot))
        if plot_octaves(report, octaves):
            written.append(str(octaves))
    print(f"\nwrote {', '.join(written)}", file=sys.stderr)
    return status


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
