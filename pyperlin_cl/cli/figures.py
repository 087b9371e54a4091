"""``pyperlin-cl figures``: the fade and gradient comparisons, with their measured numbers."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..io.atomic import check_folder_writable, make_folders
from .arguments import say
from .errors import UsageError

#: Smallest image side the figures are drawn at: below it the cells are too few to compare.
MIN_SIZE = 32


def command_figures(args: argparse.Namespace) -> int:
    from ..study.figures import write_figures   # matplotlib loads only for this command

    if args.size < MIN_SIZE:
        raise UsageError(f"--size must be at least {MIN_SIZE} pixels, got {args.size}")
    if args.tables < 2:
        raise UsageError(f"--tables must be at least 2 (error bars need two), got {args.tables}")
    folder = Path(args.output)
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"--output {folder} is a file; figures go into a folder")
    check_folder_writable(folder)
    make_folders(folder)
    start = time.perf_counter()
    written = write_figures(folder, size=args.size, device=args.device, force=args.force,
                            tables=args.tables)
    say(args, f"wrote {len(written)} files to {folder}: {', '.join(p.name for p in written)} "
              f"({time.perf_counter() - start:.1f} s)")
    return 0
