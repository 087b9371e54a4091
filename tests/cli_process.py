"""Running the ``pyperlin-cl`` console script as a separate process, as users do (signals to it: faults.py)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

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
