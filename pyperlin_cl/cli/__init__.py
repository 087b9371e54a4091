"""The ``pyperlin-cl`` command: generate noise volumes, preview them, draw the figures, list devices.

A thin layer over the library: :mod:`.parsing` builds the parser, one module per command
carries it out with the :mod:`pyperlin_cl.io` writers, and :func:`main` turns whatever
they raise into one line on stderr and an exit status (:mod:`.errors`), naming options
where the library names parameters.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

import pyopencl as cl

from ..io.errors import IncompleteOutput, OutputBusy
from .errors import EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_USAGE, UsageError, option_message
from .parsing import build_parser

__all__ = ["main", "build_parser", "UsageError", "EXIT_USAGE", "EXIT_FAILURE", "EXIT_INTERRUPTED"]


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C so that temporary files are cleaned up."""


def _on_sigterm(signum, frame):
    raise _Terminated()


def _fail(message: str, status: int) -> int:
    print(f"pyperlin-cl: error: {option_message(message)}", file=sys.stderr)
    return status


def _run_command(args: argparse.Namespace) -> int:
    """Run the parsed command; every error it raises becomes one line and an exit status
    (an interrupt that no writer turned into IncompleteOutput is :func:`main`'s)."""
    try:
        return args.run(args)
    except IncompleteOutput as error:
        return _fail(str(error), EXIT_INTERRUPTED if error.interrupted else EXIT_FAILURE)
    except (UsageError, OutputBusy, ValueError, TypeError, IndexError, FileExistsError, FileNotFoundError,
            IsADirectoryError, NotADirectoryError, PermissionError) as error:
        return _fail(str(error), EXIT_USAGE)
    except (MemoryError, RuntimeError, OSError, cl.Error) as error:
        return _fail(str(error) or type(error).__name__, EXIT_FAILURE)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm) if in_main_thread else None
        try:
            return _run_command(args)
        finally:
            if in_main_thread:
                signal.signal(signal.SIGTERM, previous)
    except KeyboardInterrupt:
        # Ctrl-C or SIGTERM anywhere: in the command, while the SIGTERM handler is set or
        # restored, or while an error line is printed. Files under final names are complete
        # all the same (each writer renames only complete files).
        print("pyperlin-cl: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
