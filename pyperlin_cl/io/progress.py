"""The progress bar of long writes (tqdm), silent when nobody is watching."""

from __future__ import annotations

import sys

from tqdm import tqdm

#: Work finishing sooner than this many seconds shows no bar at all.
SHOW_AFTER_SECONDS = 1.0


def progress_bar(total: int, unit: str, quiet: bool = False, description: str | None = None) -> tqdm:
    """A bar on stderr counting ``total`` ``unit``s with rate and time left.

    Disabled with ``quiet`` or when stderr is not a terminal (logs and pipes stay clean);
    appears only once the work has taken longer than :data:`SHOW_AFTER_SECONDS`.
    """
    return tqdm(total=total, unit=unit, desc=description, file=sys.stderr, leave=False,
                disable=quiet or not sys.stderr.isatty(), delay=SHOW_AFTER_SECONDS, dynamic_ncols=True)
