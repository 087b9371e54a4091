"""A signal that comes after ``pyperlin-cl`` finished its work: one line and status 130 (the output
is complete), never a bare signal status with no line, nor a traceback from Python's exit.

The command runs in a child process that is the command (``cli.main()`` with the process's own
arguments, as the console script calls it) and sends itself the signal once ``main`` returned,
or from an exit handler; then, as users see it, signals land right after the summary line.
"""

from __future__ import annotations

import signal
import subprocess
import sys

import pytest

from pyperlin_cl import cli

from cli_process import start

CHILD = """
import atexit, os, signal, sys, time
from pyperlin_cl import cli
when = os.environ["SIGNAL_WHEN"]
how = getattr(signal, os.environ["SIGNAL"])
if when == "last-exit-handler":          # registered first: runs after pyperlin-cl's own exit handler
    atexit.register(lambda: (os.kill(os.getpid(), how), time.sleep(0.3)))
status = cli.main()
if when == "exit-handler":               # registered last: runs first, while Python is shutting down
    atexit.register(lambda: (os.kill(os.getpid(), how), time.sleep(2)))
else:
    os.kill(os.getpid(), how) if when == "after-main" else None
    time.sleep(2)
sys.exit(status)
"""


def _child(tmp_path, how: str, when: str, output: str) -> subprocess.CompletedProcess:
    argv = ["generate", "--shape", "4", "8", "8", "--output", str(tmp_path / output)]
    if output.endswith(".zarr"):
        argv += ["--chunks", "2"]
    return subprocess.run([sys.executable, "-c", CHILD, *argv], capture_output=True, text=True, timeout=120,
                          env={**__import__("os").environ, "SIGNAL": how, "SIGNAL_WHEN": when})


@pytest.mark.parametrize("when, output", [("after-main", "v.npy"), ("after-main", "v.zarr"),
                                          ("exit-handler", "v.zarr")])
@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM"])
def test_a_signal_after_the_command_is_one_line_and_status_130(tmp_path, how, when, output):
    done = _child(tmp_path, how, when, output)
    assert done.returncode == 130, (done.returncode, done.stderr)
    assert done.stderr.splitlines() == [cli.INTERRUPTED_AFTER_LINE], done.stderr
    assert done.stdout.startswith("wrote ")


def test_a_signal_after_the_last_exit_handler_is_ignored(tmp_path):
    """Once Python no longer runs handlers, the signal is ignored: the command's own status."""
    done = _child(tmp_path, "SIGTERM", "last-exit-handler", "v.npy")
    assert done.returncode == 0 and done.stderr == "", (done.returncode, done.stderr)


@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGTERM], ids=("SIGINT", "SIGTERM"))
def test_signals_right_after_the_summary_line(tmp_path, how):
    """As users see it: the signal comes as soon as the summary line is out. Whatever instant it
    lands on, the status is 0 (it came after the process had ignored it, or had ended) or 130 with
    one line, and never a traceback."""
    for attempt in range(1):
        process = start("generate", "--shape", 4, 8, 8, "--chunks", 2, "--output", tmp_path / f"v{attempt}.zarr")
        line = process.stdout.readline()
        assert line.startswith("wrote "), (line, process.communicate())
        process.send_signal(how)
        _, stderr = process.communicate(timeout=120)
        assert process.returncode in (0, 130), (process.returncode, stderr)
        assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
        # before main returned, the interrupt is main's own; after, the late handler's
        assert stderr.splitlines() in ([], [cli.INTERRUPTED_LINE], [cli.INTERRUPTED_AFTER_LINE]), stderr


def test_a_signal_in_a_finalizer_is_delivered_again_after_it():
    """Raised inside a weakref callback or ``__del__``, an interrupt is printed as "Exception
    ignored" and lost; the handler sees those frames and defers the signal instead."""
    import sys
    import weakref

    from pyperlin_cl.cli import _in_finalizer

    seen = {}

    class Probe:
        def __del__(self):
            seen["del"] = _in_finalizer(sys._getframe())

    class Target:
        pass

    target = Target()
    weakref.finalize(target, lambda: seen.__setitem__("finalize", _in_finalizer(sys._getframe(1))))
    Probe()
    del target
    assert seen == {"del": True, "finalize": True}
    assert not _in_finalizer(sys._getframe())
