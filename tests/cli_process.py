"""Running the ``pyperlin-cl`` console script as a separate process, as users do."""

from __future__ import annotations

import shutil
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


def signal_when(process: subprocess.Popen, reached: Callable[[], bool], how: int,
                timeout: float = 120) -> tuple[int, str]:
    """Send signal ``how`` as soon as ``reached()`` (polled every few ms) holds; (exit status, stderr).

    Fails if the process ends first: a kill point must fall inside the run it interrupts.
    """
    deadline = time.monotonic() + timeout
    while not reached():
        if process.poll() is not None:
            out, err = process.communicate()
            raise AssertionError(f"the run ended (status {process.returncode}) before the kill point: {out}{err}")
        assert time.monotonic() < deadline, "the kill point was never reached"
        time.sleep(0.005)
    process.send_signal(how)
    _, stderr = process.communicate(timeout=timeout)
    return process.returncode, stderr
