"""Fault injection for the tests, in one place: driver errors, failing kernel launches and
buffer allocations, a full disk, an interrupt at a chosen point, and a signal delivered at a
kill point of a running process.

Faults are simulated where the real one cannot be had on demand (a full device, a driver
status); the error types and the code paths they take are the real ones.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import time
from typing import Callable

import pyopencl as cl

from pyperlin_cl.io import atomic
from pyperlin_cl.program import NoiseProgram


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
