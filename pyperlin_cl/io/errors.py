"""The error a writer raises when it stops before its output is complete."""

from __future__ import annotations


class IncompleteOutput(Exception):
    """A run stopped before its output was complete; the message says what is missing.

    ``interrupted`` is True for an interrupt (Ctrl-C, or SIGTERM turned into one), False for
    a failure. Files under their final names are complete all the same.
    """

    def __init__(self, message: str, interrupted: bool) -> None:
        super().__init__(message)
        self.interrupted = interrupted
