"""One writer per output: a second run on an output another run is writing is refused, and the
output is that of the run that wrote it, never a mix.

The lock is an ``fcntl.flock`` on ``.<name>.lock`` beside the output: it is held here by the
test itself (as a running writer holds it), and by real concurrent ``pyperlin-cl`` processes.
"""

from __future__ import annotations

import signal
import subprocess
import time

import numpy as np
import pytest
import zarr

import pyperlin_cl as pn
from pyperlin_cl import cli
from pyperlin_cl.io import exr, locks
from pyperlin_cl.io.frames import FramePattern
from pyperlin_cl.io.zarr import open_noise_array

from cli_process import start
from faults import signal_when

STEP = 1 / 32
#: --output, the name the lock is taken on, and the options of a small run of that format.
OUTPUTS = {
    "npy": ("v.npy", "v.npy", ()),
    "sequence": ("n.%04d.exr", "n.####.exr", ()),      # #### and %04d name the same frames: one lock
    "multipart": ("m.exr", "m.exr", ("--multipart",)),
    "zarr": ("v.zarr", "v.zarr", ("--chunks", "2", "--scheduler", "sync")),
}


@pytest.mark.parametrize("kind", OUTPUTS)
def test_a_second_writer_is_refused_and_touches_nothing(tmp_path, capsys, kind):
    output, locked, options = OUTPUTS[kind]
    with locks.hold(tmp_path / locked):
        status = cli.main(["generate", "--shape", "3", "4", "4", *options, "--output", str(tmp_path / output)])
        assert status == cli.EXIT_USAGE
        (line,) = capsys.readouterr().err.splitlines()
        assert line.startswith(f"pyperlin-cl: error: another pyperlin-cl run is writing {tmp_path}"), line
        assert [p.name for p in tmp_path.iterdir()] == [f".{locked}.lock"]
    assert list(tmp_path.iterdir()) == []                   # released, and the lock file removed
    assert cli.main(["generate", "--shape", "3", "4", "4", *options, "--output", str(tmp_path / output)]) == 0


def test_a_lock_left_by_a_killed_run_does_not_block(tmp_path):
    (tmp_path / ".v.npy.lock").write_text("12345\n")        # the file a SIGKILLed run leaves; nobody holds it
    assert cli.main(["generate", "--shape", "3", "4", "4", "--quiet", "--output", str(tmp_path / "v.npy")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.npy", "v.npy.json"]


def _holder(lock) -> str:
    try:
        return lock.read_text().strip()
    except OSError:
        return ""


def _reader(kind, tmp_path, expected):
    """Whether the output on disk is exactly ``expected`` (the noise of one run)."""
    if kind == "zarr":
        array = open_noise_array(tmp_path / "v.zarr", mode="r")
        return array.attrs["pyperlin_cl"]["complete"] and np.array_equal(array[...], expected)
    if kind == "npy":
        return np.array_equal(np.load(tmp_path / "v.npy"), expected)
    pattern = FramePattern.parse(str(tmp_path / "n.####.exr"))
    frames = pattern.existing_frames()
    return frames == list(range(1, len(expected) + 1)) and all(
        np.array_equal(exr.read_parts(pattern.path(f))[0].pixels, expected[f - 1]) for f in frames)


@pytest.mark.parametrize("kind, output, options", [
    ("zarr", "v.zarr", ("--chunks", "4", "64", "64")),
    ("sequence", "n.####.exr", ()),
    ("npy", "v.npy", ()),
], ids=("zarr", "sequence", "npy"))
def test_two_runs_at_once_never_mix(tmp_path, kind, output, options):
    """Run A (seed 5) is writing (stopped with SIGSTOP once it holds its lock, so that it is
    still writing whatever the machine's speed) when run B (seed 6, --force) starts: B is
    refused at once, and what A leaves is all seed 5 (two such runs used to leave a mix)."""
    shape = (24, 64, 64)
    common = ("generate", "--shape", *shape, "--octaves", 8, *options, "--output", tmp_path / output)
    first = start(*common, "--seed", 5)
    deadline = time.monotonic() + 120
    while _holder(tmp_path / f".{output}.lock") != str(first.pid):      # A holds its lock (and wrote its pid)
        assert first.poll() is None and time.monotonic() < deadline, first.communicate()
        time.sleep(0.002)
    first.send_signal(signal.SIGSTOP)
    try:
        second = subprocess.run([str(a) for a in (first.args[0], *common, "--seed", 6, "--force")],
                                capture_output=True, text=True, timeout=300)
    finally:
        first.send_signal(signal.SIGCONT)
    _, stderr = first.communicate(timeout=300)
    assert first.returncode == 0, stderr
    assert second.returncode == cli.EXIT_USAGE, second.stderr
    assert "another pyperlin-cl run is writing" in second.stderr, second.stderr
    assert _reader(kind, tmp_path, pn.Noise(octaves=8, seed=5).grid(shape, step=STEP))


def test_an_interrupted_writer_releases_its_lock(tmp_path):
    output = tmp_path / "n.####.exr"
    process = start("generate", "--shape", 48, 256, 256, "--octaves", 8, "--output", output)
    pattern = FramePattern.parse(str(output))
    status, _ = signal_when(process, lambda: len(pattern.existing_frames()) >= 2, signal.SIGTERM)
    assert status == cli.EXIT_INTERRUPTED
    assert not (tmp_path / ".n.####.exr.lock").exists()
    assert cli.main(["generate", "--shape", "48", "256", "256", "--octaves", "8", "--resume", "--quiet",
                     "--output", str(output)]) == 0
