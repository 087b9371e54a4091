"""EXR outputs: what a stopped sequence says is true, damaged frames are written again, frame
numbers fit the headers' 32-bit ints, a multi-part file that cannot fit in memory is refused
before any work, and later runs remove the temporary files of killed ones."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import cli
from pyperlin_cl.io import exr, space

from faults import failing_launch, interrupted_folder_sync

STEP = 1 / 32
SHAPE = ("6", "16", "16")


def _slices(seed=None):
    return pn.Noise(seed=seed).grid(tuple(map(int, SHAPE)), step=STEP)


def _frame(folder, frame):
    return exr.read_parts(folder / f"n.{frame:04d}.exr")[0].pixels


def _only_line(capsys) -> str:
    (line,) = capsys.readouterr().err.splitlines()
    return line


def test_force_over_a_sequence_then_an_interrupt_says_which_frames_are_from_before(tmp_path, monkeypatch, capsys):
    """--force over all frames of another seed, interrupted after frame 4: the line says frames 5-6
    are still the earlier files (it used to say all frames were complete)."""
    pattern = str(tmp_path / "n.####.exr")
    assert cli.main(["generate", "--shape", *SHAPE, "--seed", "1", "--quiet", "--output", pattern]) == 0
    failing_launch(monkeypatch, at=5, error=KeyboardInterrupt)
    assert cli.main(["generate", "--shape", *SHAPE, "--seed", "2", "--force", "--output", pattern]) == 130
    line = _only_line(capsys)
    assert "after writing 4 of 6 frames" in line and "frames 5-6 are still the files that were there before this " \
           "run" in line and "--force" in line and "complete" not in line, line
    new, old = _slices(2), _slices(1)
    for frame in range(1, 7):                    # and it is so
        np.testing.assert_array_equal(_frame(tmp_path, frame), (new if frame <= 4 else old)[frame - 1])


def test_an_interrupt_just_after_a_frame_was_renamed_counts_that_frame(tmp_path, monkeypatch, capsys):
    """The interrupt lands while the folder is synced after frame 3's rename: 3 frames were
    written, 4-6 are missing (it used to say 2 written and missing 4-6, with 3 present)."""
    interrupted_folder_sync(monkeypatch, at=3)
    pattern = str(tmp_path / "n.####.exr")
    assert cli.main(["generate", "--shape", *SHAPE, "--output", pattern]) == 130
    line = _only_line(capsys)
    assert "after writing 3 of 6 frames; " in line and "is missing frames 4-6 (the others are complete)" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"n.{f:04d}.exr" for f in (1, 2, 3)]


def test_resume_writes_damaged_frames_again_and_says_so(tmp_path, capsys):
    pattern = str(tmp_path / "n.####.exr")
    argv = ["generate", "--shape", *SHAPE, "--compression", "none", "--output", pattern]
    assert cli.main(argv + ["--quiet"]) == 0
    truncated, overwritten = tmp_path / "n.0002.exr", tmp_path / "n.0005.exr"
    truncated.write_bytes(truncated.read_bytes()[:-300])
    data = bytearray(overwritten.read_bytes())
    data[-200:-100] = np.random.default_rng(2).bytes(100)      # pixels only: the header still reads
    overwritten.write_bytes(bytes(data))
    assert cli.main(argv + ["--resume"]) == 0
    assert "wrote 2 of 6 frames" in (out := capsys.readouterr().out) and "2 of them replacing damaged files" in out
    expected = _slices()
    for frame in range(1, 7):
        np.testing.assert_array_equal(_frame(tmp_path, frame), expected[frame - 1])


def test_resume_still_refuses_a_file_it_cannot_tell_is_its_frame(tmp_path, capsys):
    pattern = str(tmp_path / "n.####.exr")
    assert cli.main(["generate", "--shape", *SHAPE, "--quiet", "--output", pattern]) == 0
    (tmp_path / "n.0003.exr").write_bytes(b"not an image")
    assert cli.main(["generate", "--shape", *SHAPE, "--resume", "--output", pattern]) == 2
    assert "n.0003.exr cannot be read" in _only_line(capsys)
    assert (tmp_path / "n.0003.exr").read_bytes() == b"not an image"


@pytest.mark.parametrize("first", ["99999999999999999999", "2147483648", "2147483644", "-2147483649"])
def test_frame_numbers_beyond_32_bits_are_refused(tmp_path, capsys, first):
    """EXR int attributes are 32-bit: 2147483648 used to be written as -2147483648, and a 20-digit
    number gave a garbled library message after the noise was computed."""
    pattern = str(tmp_path / "n.####.exr")
    assert cli.main(["generate", "--shape", *SHAPE, "--first-frame", first, "--output", pattern]) == 2
    line = _only_line(capsys)
    assert line.startswith("pyperlin-cl: error: --first-frame must be from -2147483648 to 2147483642 for 6 "
                           "slices"), line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("first", [2147483642, -2147483648])
def test_frame_numbers_at_the_32_bit_limits_are_written_as_they_are(tmp_path, first):
    pattern = str(tmp_path / "n.####.exr")
    assert cli.main(["generate", "--shape", *SHAPE, "--first-frame", str(first), "--quiet", "--output", pattern]) == 0
    for index in range(6):
        part = exr.read_parts(exr.FramePattern.parse(pattern).path(first + index))[0]
        assert part.attribute("frame") == first + index


def test_multipart_that_cannot_fit_in_memory_is_refused_before_any_work(tmp_path, monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(pn.Noise, "grid_region", lambda *args, **kwargs: calls.append(1))
    monkeypatch.setattr(space, "available_memory", lambda: 8 * 2**20)
    output = tmp_path / "v.exr"
    assert cli.main(["generate", "--shape", "16", "512", "256", "--multipart", "--output", str(output)]) == 1
    line = _only_line(capsys)
    assert "--multipart holds all 16 slices in memory until the file is written (about 16 MiB), more than the " \
           "8 MiB available" in line and "frame sequence" in line, line
    assert not calls and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("flags", [(), ("--force",)], ids=("plain", "force"))
def test_later_runs_remove_what_killed_runs_left(tmp_path, flags):
    """Temporary files of killed runs: of a multi-part file and of any frame of a sequence."""
    left = [tmp_path / ".m.exr.0123456789abcdef.partial", tmp_path / ".n.0003.exr.0123456789abcdef.partial",
            tmp_path / ".n.0042.exr.fedcba9876543210.partial"]
    for path in left:
        path.write_bytes(b"\0" * 4096)
    keep = tmp_path / ".other.0003.exr.0123456789abcdef.partial"      # another output's: not touched
    keep.write_bytes(b"x")
    if flags:
        (tmp_path / "m.exr").write_bytes(b"old")
    base = ["generate", "--shape", *SHAPE, "--quiet", *flags]
    assert cli.main([*base, "--multipart", "--output", str(tmp_path / "m.exr")]) == 0
    assert cli.main([*base, "--output", str(tmp_path / "n.####.exr")]) == 0
    assert not any(p.exists() for p in left) and keep.exists()
