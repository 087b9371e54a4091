"""Running the ``pyperlin-cl`` console script as a separate process, as users do."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

SCRIPT = shutil.which("pyperlin-cl", path=str(Path(sys.executable).parent)) or shutil.which("pyperlin-cl")


def run(*args, cwd=None, check_status: int | None = 0, **popen) -> subprocess.CompletedProcess:
    """Run ``pyperlin-cl ARGS`` to the end; assert its exit status unless ``check_status`` is None."""
    assert SCRIPT, "the pyperlin-cl console script is not installed"
    done = subprocess.run([SCRIPT, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=300,
                          **popen)
    if check_status is not None:
        assert done.returncode == check_status, done.stderr
    return done


def start(*args) -> subprocess.Popen:
    """Start ``pyperlin-cl ARGS`` in the background, stdout and stderr captured."""
    assert SCRIPT, "the pyperlin-cl console script is not installed"
    return subprocess.Popen([SCRIPT, *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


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
