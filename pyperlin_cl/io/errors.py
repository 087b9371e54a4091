"""The errors a writer raises of its own: its output is incomplete, or another run is writing it."""

from __future__ import annotations


class IncompleteOutput(Exception):
    """A run stopped before its output was complete; the message says what is missing.

    ``interrupted`` is True for an interrupt (Ctrl-C, or SIGTERM turned into one), False for
    a failure. Files under their final names are complete all the same.
    """

    def __init__(self, message: str, interrupted: bool) -> None:
        super().__init__(message)
        self.interrupted = interrupted


class OutputBusy(Exception):
    """Another run holds the lock of this output (:mod:`pyperlin_cl.io.locks`); nothing was touched."""
