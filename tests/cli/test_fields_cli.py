"""``pyperlin-cl generate --derivatives`` / ``--curl`` end to end, ``preview --component``, and the
errors that name the option."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.cli import EXIT_USAGE, main
from pyperlin_cl.io import exr, npy_records

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
GRID = ["--step", "1/8", "--origin", "0.5", "--octaves", "3"]


def _error(capsys) -> str:
    return capsys.readouterr().err.strip()


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("shape", [(9,), (6, 7), (3, 6, 7)], ids=["1d", "2d", "3d"])
def test_generate_derivatives_npy(tmp_path, order, shape):
    path = tmp_path / "d.npy"
    assert main(["generate", "--shape", *map(str, shape), *GRID, "--derivatives", str(order), "--quiet",
                 "--output", str(path)]) == 0
    record = json.loads(npy_records.final_record_path(path).read_text())
    # the implementation the command chose (the device's default, which has every order)
    expected = pn.Noise(octaves=3, impl=record["noise"]["impl"]).grid(shape, 0.5, 1 / 8, derivatives=order)
    np.testing.assert_array_equal(np.load(path), expected, strict=True)
    assert record["noise"]["components"] == list(pn.Noise().components(order, len(shape)))


def test_generate_picks_an_implementation_that_has_derivatives(tmp_path):
    """The default device's default implementation may lack derivatives: the record says which
    implementation computed the file, and that one has the order (its engine says so)."""
    path = tmp_path / "d.npy"
    assert main(["generate", "--shape", "2", "5", "6", "--derivatives", "2", "--quiet", "--output", str(path)]) == 0
    impl = json.loads(npy_records.final_record_path(path).read_text())["noise"]["impl"]
    noise = pn.Noise(impl=impl)
    assert 2 in noise.engine.DERIVATIVE_ORDERS
    np.testing.assert_array_equal(np.load(path), noise.grid((2, 5, 6), derivatives=2), strict=True)


def test_generate_curl_as_an_exr_sequence_with_velocity_layers(tmp_path):
    pattern = tmp_path / "v.####.exr"
    assert main(["generate", "--shape", "2", "6", "7", *GRID, "--curl", "--seed", "3", "--quiet",
                 "--output", str(pattern)]) == 0
    expected = pn.CurlNoise(seed=3, octaves=3).grid((2, 6, 7), 0.5, 1 / 8)
    for index in range(2):
        (part,) = exr.read_parts(tmp_path / f"v.{index + 1:04d}.exr")
        assert sorted(part.channels) == ["velocity.X", "velocity.Y", "velocity.Z"]
        assert part.attribute("components") == "vx vy vz" and part.attribute("field") == "curl"
        for c, axis in enumerate("XYZ"):
            np.testing.assert_array_equal(part.channels[f"velocity.{axis}"], expected[c, index])


def test_generate_gradient_as_rgb_for_colour_only_tools(tmp_path):
    path = tmp_path / "g.exr"
    assert main(["generate", "--shape", "6", "7", "--derivatives", "1", "--vector-channels", "rgb", "--quiet",
                 "--output", str(path)]) == 0
    (part,) = exr.read_parts(path)
    assert sorted(part.channels) == ["G", "R", "value"]
    expected = pn.Noise().grid((6, 7), derivatives=1)
    np.testing.assert_array_equal(part.channels["R"], expected[1])
    np.testing.assert_array_equal(part.channels["G"], expected[2])


def test_generate_curl_zarr_and_preview_a_component(tmp_path, capsys):
    pytest.importorskip("zarr")
    from pyperlin_cl.io.zarr import open_noise_array

    store = tmp_path / "v.zarr"
    assert main(["generate", "--shape", "3", "6", "7", "--curl", "--chunks", "4", "--scheduler", "sync", "--quiet",
                 "--output", str(store)]) == 0
    np.testing.assert_array_equal(open_noise_array(store)[...], pn.CurlNoise().grid((3, 6, 7), 0.0, 1 / 32),
                                  strict=True)
    png = tmp_path / "vz.png"
    assert main(["preview", str(store), "--component", "vz", "--output", str(png)]) == 0
    assert png.read_bytes()[:8] == PNG_MAGIC
    assert "v.zarr [vz]" in capsys.readouterr().out
    assert main(["preview", str(store), "--component", "dx", "--force", "--output", str(png)]) == EXIT_USAGE
    assert _error(capsys) == ("pyperlin-cl: error: --component dx: v.zarr holds the components vx, vy, vz")


def test_preview_defaults_to_the_value_of_a_derivative_file(tmp_path, capsys):
    path = tmp_path / "d.npy"
    assert main(["generate", "--shape", "3", "6", "7", "--derivatives", "1", "--quiet", "--output", str(path)]) == 0
    assert main(["preview", str(path), "--output", str(tmp_path / "p.png")]) == 0
    assert "d.npy [value]" in capsys.readouterr().out
    plain = tmp_path / "plain.npy"
    assert main(["generate", "--shape", "3", "6", "7", "--quiet", "--output", str(plain)]) == 0
    assert main(["preview", str(plain), "--component", "dx", "--output", str(tmp_path / "q.png")]) == EXIT_USAGE
    assert "--component dx: plain.npy holds one value a sample" in _error(capsys)


@pytest.mark.parametrize("options, message", [
    (["--shape", "4", "4", "--derivatives", "3", "--output", "a.npy"],
     "--derivatives must be 0 (the value), 1 (and the gradient) or 2 (and the Hessian), got 3"),
    (["--shape", "4", "4", "--curl", "--derivatives", "1", "--output", "a.npy"], "give --curl or --derivatives"),
    (["--shape", "16", "--curl", "--output", "a.npy"], "--curl needs a 2D, 3D or 4D --shape"),
    (["--shape", "4", "4", "4", "--curl", "--atlas", "--output", "a.exr"], "--atlas tiles the slices of one component"),
    (["--shape", "4", "4", "--derivatives", "1", "--atlas", "--output", "a.exr"], "--atlas tiles the slices"),
    (["--shape", "4", "4", "--vector-channels", "rgb", "--output", "a.npy"],
     "--vector-channels does not apply to npy output"),
    (["--shape", "4", "4", "--vector-channels", "rgb", "--output", "a.exr"],
     "--vector-channels applies to --derivatives or --curl"),
    (["--shape", "4", "4", "--curl", "--remap", "0..1", "--output", "a.npy"], "--remap maps values, not velocities"),
    (["--shape", "2", "4", "4", "--derivatives", "1", "--channel", "R", "--output", "a.####.exr"],
     "--channel R names the channel of one value"),
])
def test_bad_field_options_name_the_option_and_write_nothing(tmp_path, monkeypatch, capsys, options, message):
    monkeypatch.chdir(tmp_path)
    assert main(["generate", "--quiet", *options]) == EXIT_USAGE
    assert message in _error(capsys)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("field", [["--curl", "--seed", "3"], ["--derivatives", "2", "--fractal", "turbulence"]],
                         ids=["curl", "derivatives"])
def test_a_field_is_rebuilt_from_its_exr_header(tmp_path, field):
    from pyperlin_cl.rebuild import field_from_exr

    path = tmp_path / "f.exr"
    assert main(["generate", "--shape", "3", "6", "7", *GRID, *field, "--multipart", "--quiet",
                 "--output", str(path)]) == 0
    parts = exr.read_parts(path)
    rebuilt = field_from_exr(parts[0])
    assert rebuilt.shape == (3, 6, 7)
    values = rebuilt.grid()
    names = parts[0].attribute("components").split()
    channels = parts[0].attribute("channels").split()
    assert len(values) == len(names)
    for index, part in enumerate(parts):
        for c, channel in enumerate(channels):
            np.testing.assert_array_equal(part.channels[channel], values[c, index].astype(np.float32))
    if field[0] == "--curl":
        with pytest.raises(ValueError, match="field_from_exr"):
            exr.noise_from_header(parts[0])


@pytest.mark.parametrize("suffix", [".npy", ".zarr"])
def test_a_field_is_rebuilt_from_its_npy_record_or_zarr_attributes(tmp_path, suffix):
    from pyperlin_cl.rebuild import field_from_recipe

    if suffix == ".zarr":
        zarr = pytest.importorskip("zarr")
    path = tmp_path / f"f{suffix}"
    assert main(["generate", "--shape", "3", "6", "7", *GRID, "--curl", "--seed", "5", "--quiet",
                 "--output", str(path)]) == 0
    if suffix == ".npy":
        recipe, written = json.loads(npy_records.final_record_path(path).read_text()), np.load(path)
    else:
        array = zarr.open_group(str(path), mode="r")["velocity"]
        recipe, written = dict(array.attrs)["pyperlin_cl"], array[...]
    rebuilt = field_from_recipe(recipe)
    assert rebuilt.shape == (3, 6, 7) and rebuilt.step == (0.125, 0.125, 0.125)
    np.testing.assert_array_equal(rebuilt.grid(), written, strict=True)


RIDGED = ["--fractal", "ridged", "--offset", "0.9", "--ridge-gain", "1.5"]


@pytest.mark.parametrize("order", [1, 2])
def test_generate_ridged_derivatives_npy(tmp_path, order):
    path = tmp_path / "r.npy"
    assert main(["generate", "--shape", "3", "6", "7", *GRID, *RIDGED, "--derivatives", str(order), "--quiet",
                 "--output", str(path)]) == 0
    record = json.loads(npy_records.final_record_path(path).read_text())
    noise = pn.Noise(octaves=3, fractal="ridged", offset=0.9, ridge_gain=1.5, impl=record["noise"]["impl"])
    np.testing.assert_array_equal(np.load(path), noise.grid((3, 6, 7), 0.5, 1 / 8, derivatives=order), strict=True)
    assert record["noise"]["components"] == list(noise.components(order, 3))


def test_generate_ridged_curl_npy(tmp_path):
    path = tmp_path / "v.npy"
    assert main(["generate", "--shape", "3", "6", "7", *GRID, *RIDGED, "--curl", "--seed", "5", "--quiet",
                 "--output", str(path)]) == 0
    potentials = json.loads(npy_records.final_record_path(path).read_text())["noise"]["curl"]["potentials"]
    assert [(p["fractal"], p["offset"], p["ridge_gain"]) for p in potentials] == [("ridged", 0.9, 1.5)] * 3
    expected = pn.CurlNoise(seed=5, octaves=3, fractal="ridged", offset=0.9, ridge_gain=1.5, impl=potentials[0]["impl"])
    np.testing.assert_array_equal(np.load(path), expected.grid((3, 6, 7), 0.5, 1 / 8), strict=True)


def test_summary_of_a_2d_field_sequence_gives_the_frames_size(tmp_path, capsys):
    """A frame of a 2D grid is one row of it: the summary gives the size each frame has."""
    pattern = tmp_path / "g.####.exr"
    assert main(["generate", "--shape", "6", "7", "--derivatives", "1", "--output", str(pattern)]) == 0
    (part,) = exr.read_parts(tmp_path / "g.0001.exr")
    height, width = part.channels["value"].shape
    assert (height, width) == (1, 7)
    assert f"6 frames [1..6], y slices {width}x{height}" in capsys.readouterr().out
