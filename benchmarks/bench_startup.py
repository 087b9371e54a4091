"""Start-up time of ``pyperlin-cl`` and of ``import pyperlin_cl``, beside the imports they build on.

Run: ``python benchmarks/bench_startup.py [--rounds 10]`` with the environment's python (its
``pyperlin-cl`` is the one beside it). Each command is a fresh process, timed wall clock from
start to exit, in interleaved rounds (every command in turn, so that a busy spell of a shared
machine falls on all alike) after one warm-up round; prints the best and the median of each.
Limits: ``pyperlin-cl --help`` within 2x of ``import numpy`` (building the parser loads neither
numpy nor OpenCL), ``pyperlin-cl devices`` within 1.5x of ``import pyopencl`` (it needs OpenCL
and the platforms, nothing of the writers or the plots). Exit status 1 where a ratio of best
times is over its limit.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

BIN = Path(sys.executable).parent
#: Label -> command line, in the order printed.
COMMANDS = {
    'python -c "import numpy"': [sys.executable, "-c", "import numpy"],
    'python -c "import pyopencl"': [sys.executable, "-c", "import pyopencl"],
    'python -c "import pyperlin_cl"': [sys.executable, "-c", "import pyperlin_cl"],
    "pyperlin-cl --help": [str(BIN / "pyperlin-cl"), "--help"],
    "pyperlin-cl devices": [str(BIN / "pyperlin-cl"), "devices"],
}
#: Command -> (the command it is measured against, what that one does, the largest ratio of their times).
LIMITS = {
    "pyperlin-cl --help": ('python -c "import numpy"', "import numpy", 2.0),
    "pyperlin-cl devices": ('python -c "import pyopencl"', "import pyopencl", 1.5),
}


def wall_seconds(command: list[str]) -> float:
    """Seconds from the start of ``command`` to its exit; a failure raises."""
    start = time.perf_counter()
    subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=True)
    return time.perf_counter() - start


def measure(rounds: int) -> dict[str, list[float]]:
    """Each command's wall times over ``rounds`` interleaved rounds, after a warm-up round."""
    for command in COMMANDS.values():
        wall_seconds(command)
    times: dict[str, list[float]] = {label: [] for label in COMMANDS}
    for _ in range(rounds):
        for label, command in COMMANDS.items():
            times[label].append(wall_seconds(command))
    return times


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=10, help="timed rounds (after one warm-up round)")
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds must be at least 1, got {args.rounds}")
    times = measure(args.rounds)
    best = {label: min(values) for label, values in times.items()}
    median = {label: statistics.median(values) for label, values in times.items()}
    print(f"wall time of a fresh process, best and median of {args.rounds} interleaved rounds ({sys.executable})")
    width = max(map(len, COMMANDS))
    over = []
    for label in COMMANDS:
        line = f"  {label:{width}}  best {best[label] * 1e3:6.0f} ms  median {median[label] * 1e3:6.0f} ms"
        if label in LIMITS:
            base, name, limit = LIMITS[label]
            ratio = best[label] / best[base]
            line += (f"  {ratio:.2f}x {name} (median {median[label] / median[base]:.2f}x), limit {limit:g}x"
                     f"{'' if ratio <= limit else ': OVER'}")
            if ratio > limit:
                over.append(label)
        print(line)
    return 1 if over else 0


if __name__ == "__main__":
    raise SystemExit(main())
