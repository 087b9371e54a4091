"""Many small tasks on a scheduler, a bounded number in flight: memory and start-up that do not grow with the work.

A chunked write of a volume is one task per chunk, and a large volume has millions of them
(8192³ in 128³ chunks: 262,144). Building them all as one task graph before the first runs
costs time and memory in proportion to the volume. :func:`run_windowed` instead takes the
tasks from an iterator and keeps at most ``window`` of them submitted: a new one goes in as
each finishes, so the first task starts at once, the client holds a few task descriptions
whatever the volume, and workers never wait for a batch to drain.

Where the tasks run (:class:`~.dask.Scheduler`): a ``dask.distributed`` client
(``client.submit``), a pool of threads or of processes of this machine (``threads`` and
``processes``, as many as Dask's local schedulers would use), or this thread (``sync``).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
from typing import Any, Callable, Iterable

from dask.system import CPU_COUNT

from .dask import Scheduler

__all__ = ["run_windowed", "SYNC", "PROCESSES", "window_size"]

#: Local scheduler names that run tasks in this thread, and in a pool of processes.
SYNC = ("sync", "synchronous", "single-threaded")
PROCESSES = ("processes", "multiprocessing")


def window_size(chosen: Scheduler) -> int:
    """Tasks kept in flight: twice the threads that run them (at least 4), so none waits for work."""
    if chosen.client is not None:
        threads = sum(chosen.client.nthreads().values()) or 1
    else:
        threads = _local_workers()
    return max(4, 2 * threads)


def _local_workers() -> int:
    import dask

    return int(dask.config.get("num_workers", None) or CPU_COUNT)


def _local_kind(chosen: Scheduler) -> str:
    """"sync", "processes" or "threads" for a local scheduler (None: Dask's configured default, else threads)."""
    name = chosen.local
    if name is None:
        import dask

        configured = dask.config.get("scheduler", None)
        name = configured if isinstance(configured, str) else "threads"
    return "sync" if name in SYNC else "processes" if name in PROCESSES else "threads"


def run_windowed(function: Callable, items: Iterable, chosen: Scheduler, on_result: Callable[[Any], None],
                 args: tuple = (), window: int | None = None) -> None:
    """Call ``function(*args, item)`` for every item, on ``chosen``, with at most ``window`` in flight.

    ``on_result`` gets each result as it comes (in this thread, in completion order). The
    first task that fails stops the run: the tasks not started are cancelled, those running
    are waited for (a local pool; a cluster's are cancelled), and its error is raised. An
    interrupt (KeyboardInterrupt) does the same. When this returns or raises, no task of
    this call is still running on a local scheduler.
    """
    window = window or window_size(chosen)
    if chosen.client is not None:
        _run_distributed(chosen.client, function, items, on_result, args, window)
        return
    kind = _local_kind(chosen)
    if kind == "sync":
        for item in items:
            on_result(function(*args, item))
        return
    if kind == "processes":
        pool = cf.ProcessPoolExecutor(_local_workers(), mp_context=multiprocessing.get_context("spawn"))
    else:
        pool = cf.ThreadPoolExecutor(_local_workers(), thread_name_prefix="pyperlin-chunk")
    try:
        _run_pool(pool, function, items, on_result, args, window)
    finally:
        _shut_down(pool)


def _run_pool(pool: cf.Executor, function, items, on_result, args, window: int) -> None:
    running: set = set()
    for item in items:
        while len(running) >= window:
            finished, running = cf.wait(running, return_when=cf.FIRST_COMPLETED)
            _collect(finished, on_result)
        running.add(pool.submit(function, *args, item))
    while running:
        finished, running = cf.wait(running, return_when=cf.FIRST_COMPLETED)
        _collect(finished, on_result)


def _collect(finished, on_result) -> None:
    for future in finished:
        on_result(future.result())


def _shut_down(pool: cf.Executor) -> None:
    """Cancel what has not started and wait for what runs (a second interrupt does not cut the wait
    short: a task still writing after the run has ended could race the next run)."""
    while True:
        try:
            pool.shutdown(wait=True, cancel_futures=True)
            return
        except KeyboardInterrupt:
            continue


def _run_distributed(client, function, items, on_result, args, window: int) -> None:
    from distributed import as_completed

    iterator = iter(items)
    live: set = set()
    queue = as_completed()

    def submit() -> bool:
        for item in iterator:
            future = client.submit(function, *args, item, pure=False)
            live.add(future)
            queue.add(future)
            return True
        return False

    try:
        for _ in range(window):
            if not submit():
                break
        for future in queue:
            live.discard(future)
            on_result(future.result())
            submit()
    except BaseException:
        client.cancel(list(live))
        raise
