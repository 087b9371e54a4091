"""``pyperlin-cl`` end to end through its console script: outputs, bad input, resuming, previews.

Killed exports are tested in test_faults.py.
"""

from __future__ import annotations

import os
import re
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.io import exr

from cli_process import SCRIPT, run

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("command", [[], ["generate"], ["preview"], ["figures"], ["devices"]],
                         ids=lambda c: c[0] if c else "top")
def test_help_has_examples(command):
    done = run(*command, "--help")
    assert "usage: pyperlin-cl" in done.stdout
    assert "examples:" in done.stdout


def test_devices_lists_the_default():
    done = run("devices")
    lines = done.stdout.rstrip().splitlines()
    assert lines[-1].startswith("default (*): ")
    assert sum(line.startswith("*") for line in lines) == 1
    devices = [line for line in lines[:-1] if line[:2] in ("* ", "  ") and not line.startswith("    builds for LLVM CPU ")]
    assert devices and all("fp64" in line and "max allocation" in line for line in devices)
    # then what became of each runtime from a Python package, and why
    runtimes = [line for line in lines[:-1] if line.startswith("runtime: ")]
    assert len(devices) + len(runtimes) + sum(line.startswith("    builds") for line in lines) == len(lines) - 1
    assert any(line.startswith("runtime: Intel(R) OpenCL CPU runtime") for line in runtimes)


@pytest.mark.parametrize("dtype", ("float32", "float64"))
@pytest.mark.parametrize("shape", [(9, 12, 14), (12, 14), (30,)], ids=("3D", "2D", "1D"))
def test_generate_npy_equals_grid(tmp_path, shape, dtype):
    dim = len(shape)
    origin, step = (0.5, -2.25, 7.0)[:dim], (0.1, 0.3, 1 / 7)[:dim]
    done = run("generate", "--variant", "quintic+random", "--seed", "11", "--octaves", "3", "--dtype", dtype,
               "--shape", *shape, "--origin", *map(repr, origin), "--step", *map(repr, step),
               "--output", tmp_path / "vol.npy")
    volume = np.load(tmp_path / "vol.npy")
    expected = pn.Noise("quintic+random", seed=11, octaves=3, dtype=dtype).grid(shape, origin=origin, step=step)
    assert volume.dtype == np.dtype(dtype)
    np.testing.assert_array_equal(volume, expected)
    # stdout: one summary line; stderr: nothing (no terminal, so no progress bar)
    assert done.stderr == ""
    (line,) = done.stdout.splitlines()
    assert line.startswith(f"wrote {tmp_path / 'vol.npy'}") and "Msamples/s" in line
    assert f"[{expected.min():.4f}, {expected.max():.4f}]" in line


def test_generate_accepts_fractions_and_per_axis_period(tmp_path):
    run("generate", "--shape", 8, 64, "--step", "1/16", "--period", 2, 3, "--output", tmp_path / "t.npy")
    volume = np.load(tmp_path / "t.npy")
    np.testing.assert_array_equal(volume, pn.Noise(period=(2, 3)).grid((8, 64), step=1 / 16))
    np.testing.assert_array_equal(volume[:, :32], volume[:, 32:])   # period 2 cells = 32 samples in x


def test_progress_bar_on_a_terminal(tmp_path):
    """With stderr on a terminal, work longer than a second shows tqdm's bar (slices done, rate,
    time left); shorter work shows none. The run's own timing (summary line) says which applies."""
    import fcntl
    import pty
    import struct
    import termios

    frames = 64
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))   # a 100-column terminal
    process = subprocess.Popen([SCRIPT, "generate", "--octaves", "8", "--shape", str(frames), "384", "384",
                                "--output", str(tmp_path / "n.####.exr")],
                               stdout=subprocess.PIPE, stderr=follower, text=True)
    os.close(follower)
    screen = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # the terminal closes when the process exits
            break
        if not chunk:
            break
        screen += chunk
    summary, _ = process.communicate(timeout=300)
    os.close(leader)
    assert process.returncode == 0
    seconds = float(re.search(r"; ([0-9.]+) s generating and writing \(", summary).group(1))
    text = screen.decode(errors="replace")
    shown = "slice/s" in text and f"/{frames} [" in text and "<" in text   # rate, total, time left
    if seconds > 1.5:
        assert shown, (seconds, text[-300:])
    elif seconds < 0.9:
        assert text.strip() == "", (seconds, text[-300:])


def test_quiet_prints_nothing(tmp_path):
    done = run("generate", "--quiet", "--shape", 4, 4, 4, "--output", tmp_path / "q.npy")
    assert done.stdout == "" and done.stderr == ""


def _bad_inputs(tmp: Path):
    (tmp / "exists.npy").write_bytes(b"x")
    (tmp / "a-file").write_text("x")
    (tmp / "frames").mkdir()
    (tmp / "frames" / "f.0002.exr").write_bytes(b"x")
    exr.write_image(tmp / "whole.exr", np.zeros((64, 64), np.float32), exr.SliceFormat(compression="none"), {})
    (tmp / "cut.exr").write_bytes((tmp / "whole.exr").read_bytes()[:5000])
    g = ["generate", "--shape", "4", "4", "4"]
    return [
        (g[:1] + ["--output", "v.npy"], "--shape"),
        (["generate", "--shape", "0", "4", "4", "--output", "v.npy"], "--shape takes 1 to 4 positive sizes"),
        (["generate", "--shape", "1", "2", "3", "4", "5", "--output", "v.npy"], "--shape must have 1 to 4 entries"),
        (["generate", "--shape", "-4", "--output", "v.npy"], "--shape"),
        (["generate", "--shape", "4", "x", "--output", "v.npy"], "invalid int value"),
        (g + ["--step", "0", "--output", "v.npy"], "--step takes non-zero numbers"),
        (g + ["--step", "nan", "--output", "v.npy"], "--step must be finite"),
        (g + ["--step", "1/0", "--output", "v.npy"], "fraction"),
        (g + ["--step", "0.1", "0.2", "--output", "v.npy"], "--step must have 3 values"),
        (g + ["--origin", "inf", "--output", "v.npy"], "--origin must be finite"),
        (g + ["--period", "0", "--output", "v.npy"], "--period must be a positive integer"),
        (g + ["--period", "1", "2", "3", "4", "5", "--output", "v.npy"], "--period must have 1 to 4 values"),
        (g + ["--variant", "bogus", "--output", "v.npy"], "--variant"),
        (g + ["--fade", "linear", "--output", "v.npy"], "--fade"),
        (g + ["--octaves", "0", "--output", "v.npy"], "--octaves"),
        (g + ["--lacunarity", "-2", "--output", "v.npy"], "--lacunarity"),
        (g + ["--seed", "-1", "--output", "v.npy"], "--seed"),
        (g + ["--device", "no-such-device", "--output", "v.npy"], "matches no OpenCL device"),
        (g + ["--output", "v.txt"], "expected vol.npy"),
        (g + ["--output", "exists.npy"], "exists (use --force"),
        (g + ["--output", "a-file/v.npy"], "cannot create folder a-file: a-file is a file"),
        (g + ["--output", "a-file/deeper/v.zarr"], "a-file/deeper: "),
        (g + ["--output", "frames"], "expected vol.npy"),
        (g + ["--output", "a-file/f.####.exr"], "a-file is a file"),
        (g + ["--output", "v.exr"], "no frame field (#### or %04d) for a 4-slice export"),
        (["generate", "--shape", "3", "5", "--axis", "y", "--output", "v.exr"], "for a 3-slice export along y"),
        (g + ["--output", "f.##.%04d.exr"], "2 frame fields"),
        (g + ["--multipart", "--output", "f.####.exr"], "--multipart writes one file"),
        (g + ["--dtype", "float64", "--output", "f.####.exr"], "EXR stores 16- or 32-bit floats"),
        (g + ["--half", "--output", "v.npy"], "--half does not apply to npy"),
        (g + ["--resume", "--force", "--output", "v.npy"], "either --resume or --force"),
        (g + ["--resume", "--output", "exists.npy"], "--resume: exists.npy has no record of the parameters"),
        (g + ["--resume", "--output", "frames"], "expected vol.npy"),
        (g + ["--resume", "--multipart", "--output", "v.exr"], "--resume applies to slice sequences"),
        (g + ["--compression", "jpeg", "--output", "f.####.exr"], "--compression"),
        (g + ["--channel", "", "--output", "f.####.exr"], "--channel must be a non-empty name"),
        (g + ["--output", "frames/f.####.exr"], "has frames 2 already (use --resume"),
        (g + ["--resume", "--output", "frames/f.####.exr"], "frames/f.0002.exr cannot be read"),
        (["generate", "--shape", "4", "4", "--axis", "z", "--output", "f.####.exr"], "--axis z"),
        (["preview", "--output", "p.png"], "give an input volume"),
        (["preview", "exists.npy", "--shape", "4", "--output", "p.png"], "not both"),
        (["preview", "nothing.npy", "--output", "p.png"], "does not exist"),
        (["preview", "a-file", "--output", "p.png"], "can read .npy, .exr"),
        (["preview", "exists.npy", "--output", "p.png"], "not a readable .npy"),
        (["preview", "--shape", "4", "4", "4", "--output", "p.jpg"], "PNG"),
        (["preview", "--shape", "4", "4", "4", "--index", "9", "--output", "p.png"], "outside 0..3"),
        (["preview", "--shape", "4", "4", "4", "--montage", "0", "--output", "p.png"], "--montage"),
        (["preview", "missing.####.exr", "--output", "p.png"], "no frames match"),
        (["preview", "cut.exr", "--output", "p.png"], "cut.exr is damaged or truncated"),
        (["figures", "--output", "a-file"], "is a file"),
        (["figures", "--output", "fig", "--size", "8"], "--size"),
        (["unknown-command"], "invalid choice"),
    ]


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    cases = _bad_inputs(tmp_path)
    # Python's streams buffered, as from a plain shell: what a library prints through them must
    # not slip out around the one line (a damaged EXR's warning did, when they were)
    env = {name: value for name, value in os.environ.items() if name != "PYTHONUNBUFFERED"}
    with ThreadPoolExecutor(max_workers=4) as pool:   # independent processes: overlap their start-up
        results = list(pool.map(lambda case: run(*case[0], cwd=tmp_path, check_status=None, env=env), cases))
    for (argv, message), done in zip(cases, results):
        assert done.returncode == 2, (argv, done.stderr)
        assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, (argv, done.stderr)
        assert done.stdout == "", (argv, done.stdout)
        assert message in done.stderr, (argv, done.stderr)
    assert (tmp_path / "exists.npy").read_bytes() == b"x"           # never overwritten without --force
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file", "cut.exr", "exists.npy", "frames", "whole.exr"]
    assert sorted(p.name for p in (tmp_path / "frames").iterdir()) == ["f.0002.exr"]


def test_outputs_get_ordinary_file_permissions(tmp_path):
    umask = os.umask(0)
    os.umask(umask)
    run("generate", "--shape", 2, 3, 3, "--output", tmp_path / "v.npy")
    run("generate", "--shape", 2, 3, 3, "--output", tmp_path / "s.####.exr")
    run("preview", tmp_path / "v.npy", "--output", tmp_path / "p.png")
    for path in tmp_path.iterdir():
        assert path.stat().st_mode & 0o777 == 0o666 & ~umask, path


def test_force_overwrites(tmp_path):
    target = tmp_path / "v.npy"
    target.write_bytes(b"old")
    run("generate", "--shape", 3, 3, 3, "--force", "--output", target)
    np.testing.assert_array_equal(np.load(target), pn.Noise().grid((3, 3, 3), step=1 / 32))


def test_resume_refuses_frames_of_other_parameters(tmp_path):
    pattern = tmp_path / "n.####.exr"
    run("generate", "--shape", 3, 5, 5, "--seed", 1, "--output", pattern)
    (tmp_path / "n.0002.exr").unlink()
    done = run("generate", "--shape", 3, 5, 5, "--seed", 2, "--resume", "--output", pattern, check_status=2)
    assert "n.0001.exr was written with other noise or grid parameters" in done.stderr
    done = run("generate", "--shape", 3, 5, 5, "--seed", 1, "--half", "--resume", "--output", pattern,
               check_status=2)
    assert "pixel type" in done.stderr


def test_resume_with_nothing_missing(tmp_path):
    pattern = tmp_path / "n.####.exr"
    run("generate", "--shape", 2, 4, 4, "--output", pattern)
    before = {p: p.stat().st_mtime_ns for p in tmp_path.iterdir()}
    done = run("generate", "--shape", 2, 4, 4, "--resume", "--output", pattern)
    assert done.stdout.startswith("nothing to write: all 2 frames")
    assert {p: p.stat().st_mtime_ns for p in tmp_path.iterdir()} == before


@pytest.mark.parametrize("change, words", [
    (("--seed", "5"), "was written with noise --seed 4, this run has --seed 5"),
    (("--origin", "1/32"), "was written with origin [0.0, 0.0, 0.0], this run has [0.03125, 0.03125, 0.03125]"),
    (("--octaves", "2"), "was written with noise --octaves 3, this run has --octaves 2"),
    (("--dtype", "float64"), "was written with dtype float32, this run has float64"),
    (("--shape", "5", "6", "8"), "was written with shape [5, 6, 7], this run has [5, 6, 8]"),
], ids=("seed", "origin", "octaves", "dtype", "shape"))
def test_npy_resume_keeps_the_complete_file_and_refuses_another(tmp_path, change, words):
    target = tmp_path / "v.npy"
    options = ("--shape", 5, 6, 7, "--octaves", 3, "--seed", 4)
    run("generate", *options, "--output", target)
    before = target.stat().st_mtime_ns, target.read_bytes()
    leftover = tmp_path / ".v.npy.0123abcd.partial"     # what a killed run leaves
    leftover.write_bytes(b"torn")
    done = run("generate", *options, "--resume", "--output", target)
    assert done.stdout == f"nothing to write: {target} is complete (5x6x7 float32; v.npy.json holds this run's " \
                          "parameters and the checksums of its 5 slabs, which its data matches)\n"
    assert not leftover.exists()
    done = run("generate", *options, *change, "--resume", "--output", target, check_status=2)
    (line,) = done.stderr.splitlines()
    assert line.startswith(f"pyperlin-cl: error: --resume: {target} ") and words in line and "--force" in line
    assert (target.stat().st_mtime_ns, target.read_bytes()) == before
    np.testing.assert_array_equal(np.load(target), pn.Noise(octaves=3, seed=4).grid((5, 6, 7), step=1 / 32))


def test_npy_resume_without_a_file_writes_it(tmp_path):
    done = run("generate", "--shape", 6, 9, "--resume", "--output", tmp_path / "v.npy")
    assert done.stdout.startswith(f"wrote {tmp_path / 'v.npy'}")
    np.testing.assert_array_equal(np.load(tmp_path / "v.npy"), pn.Noise().grid((6, 9), step=1 / 32))


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


@pytest.mark.parametrize("source", ("npy", "sequence", "multipart", "generated", "2D", "1D"))
def test_preview_writes_a_png(tmp_path, source):
    shape = ["6", "16", "20"]
    if source == "npy":
        run("generate", "--shape", *shape, "--output", tmp_path / "v.npy")
        inputs = [tmp_path / "v.npy"]
    elif source == "sequence":
        run("generate", "--shape", *shape, "--output", tmp_path / "s.####.exr")
        inputs = [tmp_path / "s.####.exr"]
    elif source == "multipart":
        run("generate", "--shape", *shape, "--multipart", "--half", "--output", tmp_path / "m.exr")
        inputs = [tmp_path / "m.exr"]
    elif source == "2D":
        run("generate", "--shape", "16", "20", "--output", tmp_path / "i.exr")
        inputs = [tmp_path / "i.exr"]
    elif source == "1D":
        inputs = ["--shape", "50"]
    else:
        inputs = ["--shape", *shape, "--variant", "original"]
    done = run("preview", *inputs, "--output", tmp_path / "one.png")
    assert done.stdout.startswith(f"wrote {tmp_path / 'one.png'}")
    width, height = _png_size(tmp_path / "one.png")
    assert width > 100 and height > 100
    if source not in ("2D", "1D"):
        done = run("preview", *inputs, "--montage", "4", "--axis", "y", "--output", tmp_path / "many.png")
        assert "(indices 0, 5, 10, 15 along y)" in done.stdout
        assert _png_size(tmp_path / "many.png")[0] > width


def test_preview_of_exr_equals_preview_of_npy(tmp_path):
    """The EXR reader stacks slices back into the volume: both sources draw the same image."""
    run("generate", "--shape", 5, 12, 14, "--output", tmp_path / "v.npy")
    run("generate", "--shape", 5, 12, 14, "--axis", "x", "--output", tmp_path / "x.####.exr")
    run("preview", tmp_path / "v.npy", "--axis", "y", "--index", 3, "--output", tmp_path / "a.png")
    run("preview", tmp_path / "x.####.exr", "--axis", "y", "--index", 3, "--output", tmp_path / "b.png")
    from pyperlin_cl.io.volumes import open_volume
    np.testing.assert_array_equal(open_volume(tmp_path / "x.####.exr").values, np.load(tmp_path / "v.npy"))
    assert _png_size(tmp_path / "a.png") == _png_size(tmp_path / "b.png")
