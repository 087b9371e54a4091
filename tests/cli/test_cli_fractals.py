"""``pyperlin-cl generate`` with ``--fractal ridged --offset --ridge-gain`` and ``--loop N``."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.io import exr

from cli_process import run


def test_ridged_npy_equals_grid(tmp_path):
    run("generate", "--fractal", "ridged", "--offset", "0.8", "--ridge-gain", "1.5", "--octaves", "3",
        "--shape", "5", "300", "--step", "0.11", "--output", tmp_path / "r.npy")
    expected = pn.Noise(fractal="ridged", offset=0.8, ridge_gain=1.5, octaves=3).grid((5, 300), step=0.11)
    assert np.array_equal(np.load(tmp_path / "r.npy"), expected)


def test_ridged_exr_header_records_the_constants(tmp_path):
    run("generate", "--fractal", "ridged", "--ridge-gain", "1.25", "--octaves", "2", "--shape", "2", "8", "8",
        "--output", tmp_path / "f.####.exr")
    part = exr.read_parts(tmp_path / "f.0001.exr")[0]
    assert (part.attribute("offset"), part.attribute("ridgeGain")) == (1.0, 1.25)
    noise = exr.noise_from_header(part)
    assert (noise.fractal, noise.ridge) == ("ridged", (1.0, 1.25))


def test_ridged_loop_frame_n_equals_frame_0(tmp_path):
    """8 frames of a 2D ridged animation (z is time, 1/4 cell a frame): the file holds frames
    0..7, and frame 8, computed alone, is frame 0 bit for bit."""
    run("generate", "--fractal", "ridged", "--octaves", "3", "--loop", "8", "--shape", "8", "6", "300",
        "--origin", "0.5", "-1.25", "0.375", "--step", "1/16", "0.3", "1/4", "--output", tmp_path / "loop.npy")
    clip = np.load(tmp_path / "loop.npy")
    period = pn.loop_period(8, 0.25, 0.375, octaves=3)
    noise = pn.Noise(octaves=3, fractal="ridged", period=(None, None, period))
    assert np.array_equal(clip, noise.grid((8, 6, 300), origin=(0.5, -1.25, 0.375), step=(1 / 16, 0.3, 0.25)))
    frame_8 = noise.grid_region((9, 6, 300), (slice(8, 9), slice(None), slice(None)), origin=(0.5, -1.25, 0.375),
                                step=(1 / 16, 0.3, 0.25))
    assert np.array_equal(frame_8[0], clip[0]) and not np.array_equal(clip[1], clip[0])


BAD = [
    (["--offset", "0.5"], "--offset must be left out unless --fractal ridged"),
    (["--fractal", "turbulence", "--ridge-gain", "3"], "--ridge-gain must be left out unless --fractal ridged"),
    (["--fractal", "ridged", "--ridge-gain", "-1"], "--ridge-gain must be >= 0"),
    (["--fractal", "ridged", "--offset", "nan"], "--offset must be finite"),
]


@pytest.mark.parametrize("options, message", BAD, ids=[" ".join(o) for o, _ in BAD])
def test_bad_input_names_the_option(tmp_path, options, message):
    done = run("generate", "--shape", "4", "4", "4", *options, "--output", tmp_path / "v.npy", check_status=None)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr and done.stderr.count("\n") == 1, done.stderr
    assert not list(tmp_path.iterdir())
