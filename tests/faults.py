"""Fault injection for the tests, in one place: driver errors, failing kernel launches and
buffer allocations, a full disk (a file-size limit, an injected ENOSPC, a file system that
cannot reserve space, a real small file system where it can be mounted), an interrupt at a
chosen point, and a signal delivered at a kill point of a running process.

Faults are simulated where the real one cannot be had on demand (a full device, a driver
status); the error types and the code paths they take are the real ones.
"""

from __future__ import annotations

import contextlib
import errno
import os
import resource
import signal
import subprocess
import time
from typing import Callable

import pyopencl as cl

from pyperlin_cl.io import atomic
from pyperlin_cl.engine.program import NoiseProgram


# --- the OpenCL driver -------------------------------------------------------------------------


def driver_error(kind, code: int, routine: str, status: str):
    """A pyopencl error as the driver's status code produces it (the fault is simulated, the error type is real)."""
    return kind(cl._cl._ErrorRecord(msg=f"{routine} failed: {status}", code=code, routine=routine))


def out_of_resources() -> cl.MemoryError:
    """The driver's OUT_OF_RESOURCES for a kernel launch: the device cannot run it."""
    return driver_error(cl.MemoryError, cl.status_code.OUT_OF_RESOURCES, "clEnqueueNDRangeKernel",
                        "OUT_OF_RESOURCES")


def failing_launch(monkeypatch, at: int, error: Callable[[], BaseException]) -> None:
    """Make the ``at``-th kernel launch from now on raise ``error()``; the others run as usual."""
    real = NoiseProgram.launch
    launches = [0]

    def launch(self, *args, **kwargs):
        launches[0] += 1
        if launches[0] == at:
            raise error()
        return real(self, *args, **kwargs)

    monkeypatch.setattr(NoiseProgram, "launch", launch)


def failing_allocation_after(monkeypatch, successes: int, oversize: bool = False) -> None:
    """Make buffer creations after the first ``successes`` fail.

    Default: the driver reports MEM_OBJECT_ALLOCATION_FAILURE (simulated: a full device).
    ``oversize``: a genuine driver error, a real request beyond the device's allocation limit.
    """
    real = cl.Buffer
    count = [0]

    def allocate(context, flags, size=0, hostbuf=None):
        count[0] += 1
        if count[0] > successes:
            if oversize:
                return real(context, cl.mem_flags.READ_WRITE, 2**62)
            raise driver_error(cl.MemoryError, cl.status_code.MEM_OBJECT_ALLOCATION_FAILURE, "clCreateBuffer",
                               "MEM_OBJECT_ALLOCATION_FAILURE")
        return real(context, flags, size, hostbuf) if hostbuf is not None else real(context, flags, size)

    monkeypatch.setattr(cl, "Buffer", allocate)


# --- files and interrupts ----------------------------------------------------------------------


def file_size_limit(limit: int) -> Callable[[], None]:
    """For ``preexec_fn``: no file larger than ``limit`` bytes (Python ignores SIGXFSZ, so writes
    beyond it fail with EFBIG, as on a full disk)."""
    return lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))


def full_disk(monkeypatch, room: int | None = None) -> None:
    """A full disk (ENOSPC), simulated: reserving space fails, and so does any ``os.pwrite`` beyond
    ``room`` bytes from now on (None: writes are not limited, only reservations fail)."""
    def no_room(handle, offset, length):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "posix_fallocate", no_room)
    if room is not None:
        _limit_writes(monkeypatch, room)


def no_fallocate(monkeypatch, room: int | None = None) -> None:
    """A file system that cannot reserve space (``posix_fallocate`` answers EOPNOTSUPP, as on some
    network and FUSE file systems); with ``room``, writes beyond that many bytes fail with ENOSPC."""
    def unsupported(handle, offset, length):
        raise OSError(errno.EOPNOTSUPP, os.strerror(errno.EOPNOTSUPP))

    monkeypatch.setattr(os, "posix_fallocate", unsupported)
    if room is not None:
        _limit_writes(monkeypatch, room)


def _limit_writes(monkeypatch, room: int) -> None:
    real = os.pwrite
    written = [0]

    def pwrite(handle, data, offset):
        size = memoryview(data).nbytes
        if written[0] + size > room:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        written[0] += size
        return real(handle, data, offset)

    monkeypatch.setattr(os, "pwrite", pwrite)


@contextlib.contextmanager
def small_filesystem(folder, size: str = "20m"):
    """A real tmpfs of ``size`` mounted on ``folder`` (which must exist) for the block; skips the
    test where mounting is not allowed (not root, or a container without the capability)."""
    import pytest

    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
                             capture_output=True, text=True) if os.geteuid() == 0 else None
    if mounted is None or mounted.returncode != 0:
        pytest.skip("cannot mount a small file system here (needs root and the capability)")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


@contextlib.contextmanager
def read_only_folder(folder):
    """``folder`` (which must exist and be empty) made unwritable for the block: its permissions
    for an ordinary user; for root, whom permissions do not stop, a read-only tmpfs mounted on it
    (the test is skipped where that is not allowed)."""
    import pytest

    if os.geteuid() != 0:
        os.chmod(folder, 0o555)
        try:
            yield folder
        finally:
            os.chmod(folder, 0o755)
        return
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(folder)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip("cannot make a folder read-only for root here (mounting is not allowed)")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


def interrupted_folder_sync(monkeypatch, at: int) -> None:
    """Ctrl-C (KeyboardInterrupt) as the ``at``-th folder sync of an atomic write from now on
    returns: after that write's rename, so its file is complete under its final name."""
    real = atomic.fsync_folder
    syncs = [0]

    def sync(folder):
        syncs[0] += 1
        real(folder)
        if syncs[0] == at:
            raise KeyboardInterrupt

    monkeypatch.setattr(atomic, "fsync_folder", sync)


# --- signals to a running process --------------------------------------------------------------


def signal_when(process: subprocess.Popen, reached: Callable[[], bool], how: int, delay: float = 0.0,
                timeout: float = 120, unfinished: Callable[[], bool] | None = None) -> tuple[int, str]:
    """Send signal ``how`` ``delay`` seconds after ``reached()`` (polled every few ms) holds;
    return (exit status, stderr).

    At the kill point the process is first stopped (SIGSTOP), so that it stays where the kill
    lands while ``unfinished()`` is checked, and the signal is delivered there when it continues
    (SIGCONT). Fails if the process ended first, or if ``unfinished()`` is false: a kill point
    must fall inside the run it interrupts, before its output is complete.
    """
    deadline = time.monotonic() + timeout
    while not reached():
        _assert_running(process)
        assert time.monotonic() < deadline, "the kill point was never reached"
        time.sleep(0.005)
    time.sleep(delay)
    _stop(process)
    if unfinished is not None:
        assert unfinished(), "the run had written all of its output when the kill point came"
    process.send_signal(how)
    process.send_signal(signal.SIGCONT)
    _, stderr = process.communicate(timeout=timeout)
    return process.returncode, stderr


def _stop(process: subprocess.Popen) -> None:
    """Stop ``process`` with SIGSTOP and wait until it is stopped; fail if it ended first."""
    _assert_running(process)
    process.send_signal(signal.SIGSTOP)
    pid, status = os.waitpid(process.pid, os.WUNTRACED)   # reports the stop, or reaps an ended process
    if not os.WIFSTOPPED(status):
        process.returncode = os.waitstatus_to_exitcode(status)
        out, err = process.communicate()
        raise AssertionError(f"the run ended (status {process.returncode}) before the kill point: {out}{err}")


def _assert_running(process: subprocess.Popen) -> None:
    if process.poll() is not None:
        out, err = process.communicate()
        raise AssertionError(f"the run ended (status {process.returncode}) before the kill point: {out}{err}")
