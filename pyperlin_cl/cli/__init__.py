"""The ``pyperlin-cl`` command: generate noise volumes, preview them, draw the figures, list devices.

A thin layer over the library: :mod:`.parsing` builds the parser, one module per command
carries it out with the :mod:`pyperlin_cl.io` writers, and :func:`main` turns whatever
they raise into one line on stderr and an exit status (:mod:`.errors`), naming options
where the library names parameters. A command's module is imported when it runs, so that
``--help`` and each command load only what they use.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import os
import signal
import sys
import threading
import warnings

from ..io.errors import IncompleteOutput, OutputBusy
from .errors import EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_USAGE, UsageError, option_message
from .parsing import build_parser

__all__ = ["main", "build_parser", "UsageError", "EXIT_USAGE", "EXIT_FAILURE", "EXIT_INTERRUPTED", "INTERRUPTED_LINE",
           "INTERRUPTED_AFTER_LINE"]


#: The line for an interrupt no writer reported (before any file was touched, or after the last).
INTERRUPTED_LINE = "pyperlin-cl: interrupted; files under their final names are complete"
#: The line for a signal after the command finished.
INTERRUPTED_AFTER_LINE = "pyperlin-cl: interrupted after the command had finished; its output is complete"


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C so that temporary files are cleaned up."""


def _on_sigterm(signum, frame):
    raise _Terminated()


class _ProcessSignals:
    """SIGINT and SIGTERM for a process that is this command (``main()`` run as ``pyperlin-cl``).

    While the command runs, both raise an interrupt, which the writers turn into a clean stop.
    Once it has finished (:meth:`finished`), the output is what the summary or error line said,
    and a signal ends the process at once: with one line and status 130 after a success (the
    output is complete), silently with the command's own status after a failure. Python's exit
    (joining threads, exit handlers) then never sees an interrupt it would print a traceback
    for. The last exit handler ignores both signals, so that none lands after Python stopped
    handling them.
    """

    def __init__(self) -> None:
        self.status: int | None = None
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, self._handle)
        atexit.register(self._ignore)

    def finished(self, status: int) -> None:
        self.status = status

    def _handle(self, signum, frame):
        status = self.status
        if status is None:
            if _in_finalizer(frame):
                # Raised in a finalizer or weakref callback, the interrupt would be printed as
                # "Exception ignored" and lost: deliver the signal again once it has returned.
                threading.Timer(0.01, os.kill, (os.getpid(), signum)).start()
                return
            raise _Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()
        if status == 0:
            status = EXIT_INTERRUPTED
            with contextlib.suppress(Exception):
                sys.stdout.flush()
                print(INTERRUPTED_AFTER_LINE, file=sys.stderr, flush=True)
        os._exit(status)

    @staticmethod
    def _ignore() -> None:
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, signal.SIG_IGN)


def _in_finalizer(frame) -> bool:
    """Whether ``frame`` runs a ``__del__`` or a weakref callback, where Python prints and drops
    any exception instead of raising it."""
    while frame is not None:
        code = frame.f_code
        if code.co_name == "__del__" or code.co_filename.endswith(("weakref.py", "_weakrefset.py")):
            return True
        frame = frame.f_back
    return False


def _fail(message: str, status: int) -> int:
    print(f"pyperlin-cl: error: {option_message(message)}", file=sys.stderr)
    return status


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning of the library or the command as one line on stderr, in option names."""
    print(f"pyperlin-cl: warning: {option_message(str(message))}", file=sys.stderr, flush=True)


def _run_command(args: argparse.Namespace) -> int:
    """Run the parsed command; every error it raises becomes one line and an exit status
    (an interrupt that no writer turned into IncompleteOutput is :func:`main`'s). Warnings
    print as one line each, as they come."""
    with warnings.catch_warnings():
        warnings.simplefilter("default", UserWarning)
        warnings.showwarning = _show_warning
        return _run_checked(args)


def _run_checked(args: argparse.Namespace) -> int:
    try:
        return args.run(args)
    except IncompleteOutput as error:
        return _fail(str(error), EXIT_INTERRUPTED if error.interrupted else EXIT_FAILURE)
    except (UsageError, OutputBusy, ValueError, TypeError, IndexError, FileExistsError, FileNotFoundError,
            IsADirectoryError, NotADirectoryError, PermissionError) as error:
        return _fail(str(error), EXIT_USAGE)
    except (MemoryError, RuntimeError, OSError, *_opencl_errors()) as error:
        return _fail(str(error) or type(error).__name__, EXIT_FAILURE)


def _opencl_errors() -> tuple[type[Exception], ...]:
    """pyopencl's error class once a command has loaded pyopencl (none can be raised before):
    looked up, not imported, so that a command that needs no OpenCL does not load it."""
    opencl = sys.modules.get("pyopencl")
    error = getattr(opencl, "Error", None)
    return (error,) if isinstance(error, type) else ()


def main(argv: list[str] | None = None) -> int:
    """Run ``pyperlin-cl`` with ``argv`` (default: the process's arguments); returns the exit status.

    Called without ``argv`` in the main thread, it is the process's command, and also handles
    signals that come after the command finished (:class:`_ProcessSignals`). Called with
    ``argv`` (from Python), it leaves the signal handlers as they were once it returns.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    if argv is None and in_main_thread:
        return _run_as_process(args, _ProcessSignals())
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
        print(INTERRUPTED_LINE, file=sys.stderr)
        return EXIT_INTERRUPTED


def _run_as_process(args: argparse.Namespace, signals: "_ProcessSignals") -> int:
    """The command, then the hand-over to :meth:`_ProcessSignals.finished`, which an interrupt can
    land anywhere around: each one is caught here until the hand-over is done (from then on a
    signal no longer raises)."""
    status = None
    told = False
    while signals.status is None:
        try:
            if status is None:
                try:
                    status = _run_command(args)
                except KeyboardInterrupt:
                    status = EXIT_INTERRUPTED
                    print(INTERRUPTED_LINE, file=sys.stderr)
                    told = True
            signals.finished(status)
        except KeyboardInterrupt:
            if status is None:
                status = EXIT_INTERRUPTED
            if status == EXIT_INTERRUPTED and not told:
                told = True
                print(INTERRUPTED_LINE, file=sys.stderr)
    return signals.status
