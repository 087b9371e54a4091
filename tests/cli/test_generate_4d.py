"""``pyperlin-cl generate --shape W Z Y X``: 4D volumes as .npy, Zarr (w, z, y, x) and EXR (one
multi-part file of z slices per time step), each equal to Noise.grid bit for bit; bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.io import exr

from cli_process import run

SHAPE = (3, 2, 5, 7)  # nw, nz, ny, nx
ORIGIN = (0.5, -2.25, 7.0, 1.125)
STEP = (0.1, 0.3, 1 / 7, 0.375)
ARGS = ("--variant", "quintic+random", "--seed", "11", "--octaves", "2", "--period", "4", "5", "6", "3",
        "--shape", *SHAPE, "--origin", *map(repr, ORIGIN), "--step", *map(repr, STEP))


def _expected(dtype="float32"):
    noise = pn.Noise("quintic+random", seed=11, octaves=2, period=(4, 5, 6, 3), dtype=dtype)
    return noise.grid(SHAPE, origin=ORIGIN, step=STEP)


@pytest.mark.parametrize("dtype", ("float32", "float64"))
def test_generate_4d_npy_equals_grid(tmp_path, dtype):
    run("generate", *ARGS, "--dtype", dtype, "--output", tmp_path / "vol.npy")
    volume = np.load(tmp_path / "vol.npy")
    assert volume.shape == SHAPE and volume.dtype == np.dtype(dtype)
    assert np.array_equal(volume, _expected(dtype))


def test_generate_4d_zarr_has_w_z_y_x(tmp_path):
    zarr = pytest.importorskip("zarr")
    run("generate", *ARGS, "--chunks", "2", "1", "3", "4", "--output", tmp_path / "vol.zarr")
    array = zarr.open_group(tmp_path / "vol.zarr", mode="r")["noise"]
    assert array.metadata.dimension_names == ("w", "z", "y", "x")
    assert np.array_equal(array[...], _expected())


def test_generate_4d_exr_one_multipart_file_per_time_step(tmp_path):
    done = run("generate", *ARGS, "--first-frame", "100", "--output", tmp_path / "t.####.exr")
    assert "3 time steps" in done.stdout
    expected = _expected()
    assert sorted(p.name for p in tmp_path.glob("t.*.exr")) == ["t.0100.exr", "t.0101.exr", "t.0102.exr"]
    for step_index in range(SHAPE[0]):
        parts = exr.read_parts(tmp_path / f"t.{100 + step_index:04d}.exr")
        assert [p.name for p in parts] == [exr.part_name(k) for k in range(SHAPE[1])]
        for k, part in enumerate(parts):
            assert np.array_equal(part.pixels, expected[step_index, k])
            assert part.attribute("timeIndex") == step_index
            assert part.attribute("frame") == 100 + step_index
            assert part.attribute("timeCoordinate") == pytest.approx(ORIGIN[3] + step_index * STEP[3])
            recipe = json.loads(part.attribute("parameters"))
            assert recipe["shape"] == list(SHAPE) and recipe["step"] == list(STEP)


@pytest.mark.parametrize("extra, message", [
    (("--shape", "2", "2", "2", "2", "2", "--output", "v.npy"), "--shape must have 1 to 4 entries"),
    (("--shape", "2", "2", "2", "2", "--output", "v.exr"), "one EXR file per time step"),
    (("--shape", "2", "2", "2", "2", "--axis", "y", "--output", "f.####.exr"), "one file per time step"),
    (("--shape", "2", "2", "2", "2", "--resume", "--output", "f.####.exr"), "not available for 4D"),
    (("--shape", "2", "2", "2", "2", "--origin", "0", "0", "0", "--output", "v.npy"), "--origin must have 4 values"),
])
def test_generate_4d_bad_input(tmp_path, extra, message):
    done = run("generate", *extra, cwd=tmp_path, check_status=2)
    assert message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("shape", [(9, 2, 3, 10), (9, 3, 10)], ids=("4D", "3D"))
def test_generate_loop_frame_n_equals_frame_0(tmp_path, shape):
    run("generate", "--shape", *shape, "--step", "1/4", "--octaves", "2", "--loop", "8", "--period", "5",
        "--output", tmp_path / "loop.npy")
    volume = np.load(tmp_path / "loop.npy")
    assert np.array_equal(volume[8], volume[0])
    expected = pn.Noise(octaves=2, period=(5,) * (len(shape) - 1) + (2,)).grid(shape, step=0.25)
    assert np.array_equal(volume, expected)


@pytest.mark.parametrize("extra, message", [
    (("--shape", "9", "10", "--loop", "8"), "--loop makes the slowest axis of a 3D or 4D grid loop"),
    (("--shape", "9", "2", "10", "--step", "0.1", "--loop", "24"), "frames * step a whole number"),
    (("--shape", "9", "2", "10", "--step", "0.25", "--loop", "8", "--period", "2", "3", "4"),
     "--period with --loop takes one value or 2"),
])
def test_generate_loop_bad_input(tmp_path, extra, message):
    done = run("generate", *extra, "--output", "v.npy", cwd=tmp_path, check_status=2)
    assert message in done.stderr
