"""Computing and writing at once: a thread that writes each batch while the next one is computed.

A writer that computes a block and then checksums and writes it leaves the device idle
while the disk works, and the disk idle while the device computes. :class:`WriterThread`
takes the writing part (``zlib.crc32``, ``os.pwrite``, numpy's min and max, OpenEXR's
encoding: work that releases the GIL) into a thread of its own: the caller computes a batch
into one of a few buffers (:meth:`WriterThread.buffer`), hands it over
(:meth:`WriterThread.put`) and computes the next one into another buffer while the thread
writes the first. Jobs are done one at a time, in the order they were handed over.

Errors: a job that fails stops the thread, and the caller's next :meth:`~WriterThread.buffer`,
:meth:`~WriterThread.put` or :meth:`~WriterThread.finish` raises that very exception (an
``OSError`` keeps its errno). Leaving the ``with`` block on an error of the caller's own (an
interrupt, a failed launch) first waits until the jobs already handed over are done (the
thread is drained; a second interrupt does not cut the wait short), so that when the
caller's error handling runs no write is in flight, and everything computed before the
error is written.
"""

from __future__ import annotations

import collections
import os
import threading
from concurrent.futures import Future
from typing import Any, Callable, Iterable

__all__ = ["WriterThread", "batch_length", "settled", "store_threads", "BATCH_BYTES", "MIN_BATCHES", "STORE_THREADS"]

#: Most bytes (every component) one launch computes: several slabs or slices at once.
BATCH_BYTES = 8 * 2**20
#: Batches a run makes at least, where it has that many items: computing one overlaps writing the
#: one before (a grid of fewer slabs or slices is computed one a launch).
MIN_BATCHES = 8


#: Threads that checksum and write the slabs of one batch at once (None: one per core, at most 4).
STORE_THREADS: int | None = None


def store_threads() -> int:
    return max(1, STORE_THREADS or min(4, os.cpu_count() or 1))


def settled(futures: Iterable[Future]) -> tuple[list, BaseException | None]:
    """Wait for every one of ``futures``: their results in order (None for those that failed) and
    the first failure (None when none failed)."""
    results, failure = [], None
    for future in futures:
        try:
            results.append(future.result())
        except BaseException as error:      # the others are still waited for: none is left in flight
            results.append(None)
            failure = failure or error
    return results, failure


def batch_length(count: int, item_bytes: int) -> int:
    """How many of ``count`` items (slabs, slices) of ``item_bytes`` each one launch computes: as many
    as :data:`BATCH_BYTES` holds, and at most a :data:`MIN_BATCHES`-th of them (at least one)."""
    return max(1, min(BATCH_BYTES // max(int(item_bytes), 1), int(count) // MIN_BATCHES))


class WriterThread:
    """Run ``work(job)`` in a thread for every job handed over, in order.

    ``buffers``: the buffers jobs are computed into; a job's buffer returns to the free ones
    when its work is done. ``depth``: at most this many jobs wait to be done (those without a
    buffer; with buffers, their number is the bound).
    """

    def __init__(self, work: Callable[[Any], None], buffers: Iterable = (), depth: int = 2,
                 name: str = "pyperlin-writer") -> None:
        self._work = work
        self._free = collections.deque(buffers)
        self._jobs: collections.deque = collections.deque()
        self._depth = max(1, int(depth))
        self._condition = threading.Condition()
        self._error: BaseException | None = None
        self._closed = False
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name)
        self._thread.start()

    # --- the caller's side -------------------------------------------------------------------

    def buffer(self):
        """A free buffer (waits until the thread is done with one); the thread's error if it failed."""
        with self._condition:
            while not self._free and self._error is None:
                self._condition.wait()
            self._raise_error()
            return self._free.popleft()

    def put(self, job, buffer=None) -> None:
        """Hand ``job`` over (``buffer``: the one it was computed into, free again once it is written)."""
        with self._condition:
            while buffer is None and len(self._jobs) >= self._depth and self._error is None:
                self._condition.wait()
            self._raise_error()
            self._jobs.append((job, buffer))
            self._condition.notify_all()

    def finish(self) -> None:
        """Wait until every job handed over is done; the thread's error if one failed."""
        self._drain()
        self._raise_error()

    def __enter__(self) -> "WriterThread":
        return self

    def __exit__(self, kind, error, traceback) -> None:
        if error is None:
            self.finish()
        else:
            self._drain()          # the caller's error goes on; the jobs handed over are written first

    # --- the thread ----------------------------------------------------------------------------

    def _run(self) -> None:
        try:
            while True:
                with self._condition:
                    while not self._jobs and not self._closed:
                        self._condition.wait()
                    if not self._jobs:
                        return
                    job, buffer = self._jobs[0]
                try:
                    self._work(job)
                except BaseException as error:      # an interrupt raised inside a job stops it too
                    with self._condition:
                        self._error = error
                        self._jobs.clear()
                        self._condition.notify_all()
                    return
                with self._condition:
                    self._jobs.popleft()
                    if buffer is not None:
                        self._free.append(buffer)
                    self._condition.notify_all()
        finally:
            self._stopped.set()

    def _drain(self) -> None:
        with self._condition:
            self._closed = True
            self._condition.notify_all()
        while True:
            try:
                self._stopped.wait()
                break
            except KeyboardInterrupt:      # a second interrupt: a write still in flight could race what follows
                continue
        self._thread.join()

    def _raise_error(self) -> None:
        if self._error is not None:
            raise self._error
