"""Files of a sequence written several at once and put in place in order (EXR frames).

Most of an EXR sequence's time is compression (OpenEXR's zip), which takes one core per
file. :class:`FrameFiles` writes a few files at once, each in a thread of a pool, under a
temporary name beside its final one, flushed to disk (:func:`.atomic.staged_path`), and
renames them into place one after the other in the order they were submitted
(:func:`.atomic.commit`, in a :class:`~.pipeline.WriterThread`). So the files under their
final names are always the first ones of the sequence, as when it was written one file
after the other, and each appears complete.

Errors are a WriterThread's: a write or rename that fails stops the renames there, and the
next :meth:`FrameFiles.submit` (or leaving the ``with`` block) raises it; an error of the
caller's own (an interrupt, a failed launch) first lets every file submitted be written and
renamed. Either way, once the ``with`` block is left no thread writes any more and no
temporary file is left of the files not put in place; :attr:`FrameFiles.committed` says which
files are (a rename that an interrupt interrupted included).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Hashable

from . import atomic
from .pipeline import WriterThread

__all__ = ["FrameFiles", "writer_threads"]

#: Threads that write files at once (None: one per core, and two more to encode while others wait for the disk).
WRITER_THREADS: int | None = None


def writer_threads() -> int:
    """How many files :class:`FrameFiles` writes at once."""
    return max(1, WRITER_THREADS or (os.cpu_count() or 1) + 2)


@dataclass
class _File:
    key: Hashable
    path: Path
    done: Callable[[Any], None] | None
    future: cf.Future | None = None


class FrameFiles:
    """Write files with ``write(temporary)`` in a pool of threads; rename them into place in order.

    ``window``: at most this many files submitted and not yet in place (the rest of
    :meth:`submit` waits), which bounds the memory the pending files' data holds.
    """

    def __init__(self, window: int | None = None) -> None:
        self.threads = writer_threads()
        self.committed: list = []          # keys of the files in place, in order
        self._temporaries: list[Path] = []  # every temporary file the pool made (renamed ones included)
        self._pool = cf.ThreadPoolExecutor(self.threads, thread_name_prefix="pyperlin-file")
        self._renames = WriterThread(self._commit, depth=window or 2 * self.threads + 2, name="pyperlin-renames")

    def submit(self, key: Hashable, path: "str | os.PathLike", write: Callable[[Path], Any],
               done: Callable[[Any], None] | None = None) -> None:
        """Write the file of ``path`` by ``write(temporary)`` in the pool, then rename it to ``path``
        after every file submitted before it, and call ``done`` with what ``write`` returned (in the
        renaming thread). ``key`` names the file in :attr:`committed`."""
        entry = _File(key, Path(path), done)
        entry.future = self._pool.submit(self._staged, entry.path, write)
        self._renames.put(entry)

    def _staged(self, path: Path, write: Callable[[Path], Any]) -> tuple[Path, Any]:
        """In a pool thread: ``write`` the file under a temporary name beside ``path``, flushed to disk."""
        with atomic.staged_path(path) as temporary:
            self._temporaries.append(temporary)
            result = write(temporary)
        return temporary, result

    def _commit(self, entry: _File) -> None:       # in the renaming thread, one file after the other
        temporary, result = entry.future.result()
        inode = os.stat(temporary).st_ino
        try:
            atomic.commit(temporary, entry.path)
        except BaseException:
            if _inode(entry.path) == inode:        # renamed before the error (an interrupt in the folder's sync)
                self.committed.append(entry.key)
            raise
        self.committed.append(entry.key)
        if entry.done is not None:
            entry.done(result)

    def __enter__(self) -> "FrameFiles":
        return self

    def __exit__(self, kind, error, traceback) -> None:
        try:
            self._renames.__exit__(kind, error, traceback)
        finally:
            self._discard_rest()

    def _discard_rest(self) -> None:
        """Wait for the pool's writes (those not started are cancelled) and remove the temporary files
        of the files that were not put in place (after a failure); those renamed are gone already."""
        while True:
            try:
                self._pool.shutdown(wait=True, cancel_futures=True)
                break
            except KeyboardInterrupt:          # a write still running could race what follows
                continue
        for temporary in self._temporaries:
            with contextlib.suppress(FileNotFoundError):
                temporary.unlink()


def _inode(path: Path) -> int | None:
    try:
        return os.stat(path).st_ino
    except OSError:
        return None
