"""Errors the command line reports as one line: bad usage (exit 2) and unfinished outputs."""

from __future__ import annotations


class UsageError(Exception):
    """Bad command-line input: reported as one line on stderr, exit status 2."""


class IncompleteOutput(Exception):
    """A run stopped before its output was complete; the message says what is missing.

    ``interrupted`` is True for Ctrl-C / SIGTERM (exit 130), False for a failure (exit 1).
    """

    def __init__(self, message: str, interrupted: bool) -> None:
        super().__init__(message)
        self.interrupted = interrupted
