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


def _expected_fields(order, dtype="float32"):
    noise = pn.Noise("quintic+random", seed=11, octaves=2, period=(4, 5, 6, 3), dtype=dtype)
    return noise.grid(SHAPE, origin=ORIGIN, step=STEP, derivatives=order)


FIELD_NAMES = pn.Noise().components(2, dim=4)


@pytest.mark.parametrize("order", [1, 2])
def test_generate_4d_derivatives_npy_has_the_components_first(tmp_path, order):
    from pyperlin_cl.io import npy_records
    path = tmp_path / "d.npy"
    run("generate", *ARGS, "--derivatives", order, "--output", path)
    volume = np.load(path)
    assert volume.shape == (5 if order == 1 else 15, *SHAPE)
    assert np.array_equal(volume, _expected_fields(order))
    record = json.loads(npy_records.final_record_path(path).read_text())
    assert record["noise"]["components"] == list(FIELD_NAMES[:len(volume)])


def test_generate_4d_derivatives_zarr_has_component_w_z_y_x(tmp_path):
    zarr = pytest.importorskip("zarr")
    run("generate", *ARGS, "--derivatives", "2", "--chunks", "2", "1", "3", "4", "--output", tmp_path / "d.zarr")
    array = zarr.open_group(tmp_path / "d.zarr", mode="r")["hessian"]          # value, gradient and Hessian
    assert array.metadata.dimension_names == ("component", "w", "z", "y", "x")
    assert array.attrs["components"] == list(FIELD_NAMES)
    assert array.attrs["pyperlin_cl"]["layout"].startswith("C order [component, w, z, y, x]")
    assert np.array_equal(array[...], _expected_fields(2))


def test_generate_4d_derivatives_exr_has_a_w_gradient_channel(tmp_path):
    done = run("generate", *ARGS, "--derivatives", "2", "--output", tmp_path / "d.####.exr")
    assert "gradient.W" in done.stdout
    expected = _expected_fields(2)
    channels = {"value": 0, **{f"gradient.{a}": 1 + i for i, a in enumerate("XYZW")},
                **{f"hessian.{n[1:].upper()}": 5 + i for i, n in enumerate(FIELD_NAMES[5:])}}
    assert "hessian.ZW" in channels and "hessian.WW" in channels
    for step_index in range(SHAPE[0]):
        parts = exr.read_parts(tmp_path / f"d.{step_index + 1:04d}.exr")
        assert len(parts) == SHAPE[1]
        for k, part in enumerate(parts):
            assert sorted(part.channels) == sorted(channels)
            for name, c in channels.items():
                assert np.array_equal(part.channels[name], expected[c, step_index, k])
            assert part.attribute("components") == " ".join(FIELD_NAMES)
            assert part.attribute("derivatives") == 2 and part.attribute("timeIndex") == step_index
            recipe = json.loads(part.attribute("parameters"))
            assert recipe["shape"] == list(SHAPE) and recipe["noise"]["components"] == list(FIELD_NAMES)


def test_generate_4d_gradient_refuses_rgb(tmp_path):
    done = run("generate", "--shape", "2", "2", "2", "2", "--derivatives", "1", "--vector-channels", "rgb",
               "--output", "d.####.exr", cwd=tmp_path, check_status=2)
    assert "--vector-channels layers" in done.stderr and "dw" in done.stderr
    assert not list(tmp_path.glob("*.exr"))


def test_generate_4d_ridged_loop_frame_n_equals_frame_0(tmp_path):
    shape = (9, 2, 3, 10)
    run("generate", "--shape", *shape, "--step", "1/4", "--octaves", "3", "--fractal", "ridged", "--offset", "0.9",
        "--ridge-gain", "1.7", "--loop", "8", "--output", tmp_path / "loop.npy")
    volume = np.load(tmp_path / "loop.npy")
    assert np.array_equal(volume[8], volume[0]) and not np.array_equal(volume[1], volume[0])
    noise = pn.Noise(octaves=3, fractal="ridged", offset=0.9, ridge_gain=1.7, period=(None, None, None, 2))
    assert np.array_equal(volume, noise.grid(shape, step=0.25))
