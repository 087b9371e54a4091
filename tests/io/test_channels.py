"""EXR channel names: the presets readers look for, and stacks of components (vector fields) as named channels."""

from __future__ import annotations

import numpy as np
import OpenImageIO as oiio
import pytest

import pyperlin_cl as pn
from pyperlin_cl.cli import build_parser, main
from pyperlin_cl.io import exr
from pyperlin_cl.io.atomic import partial_files

STEP = (0.1, 0.15, 0.2)


def _channels(path) -> dict[str, np.ndarray]:
    image = oiio.ImageInput.open(str(path))
    assert image is not None, oiio.geterror()
    try:
        spec = image.spec()
        pixels = image.read_image(0, 0, 0, spec.nchannels, "float")
        return {name: pixels[:, :, c] for c, name in enumerate(spec.channelnames)}
    finally:
        image.close()


@pytest.mark.parametrize("half", (False, True), ids=("float32", "half"))
@pytest.mark.parametrize("channel", ["Y", "R", "density"])
def test_channel_presets_name_the_one_channel(tmp_path, channel, half):
    path = tmp_path / "n.####.exr"
    argv = ["generate", "--quiet", "--shape", "2", "5", "7", "--channel", channel, "--output", str(path)]
    assert main(argv + (["--half"] if half else [])) == 0
    volume = pn.Noise().grid((2, 5, 7), step=1 / 32)
    for k in range(2):
        found = _channels(tmp_path / f"n.{k + 1:04d}.exr")
        assert list(found) == [channel]
        expected = volume[k].astype(np.float16).astype(np.float32) if half else volume[k]
        np.testing.assert_array_equal(found[channel], expected)


def test_channel_presets_are_in_the_help(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["generate", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for name in exr.CHANNEL_PRESETS:
        assert f"{name}: " in text


def _stack(shape, count=3):
    """Components built from grids of different seeds (stand-ins for a vector field)."""
    return np.stack([pn.Noise(seed=seed).grid(shape, step=STEP[:len(shape)]) for seed in range(1, count + 1)])


@pytest.mark.parametrize("layer, names", [(None, ("R", "G", "B")),
                                          ("velocity", ("velocity.X", "velocity.Y", "velocity.Z"))])
def test_a_stack_of_components_is_one_image_with_named_channels(tmp_path, layer, names):
    stack = _stack((5, 7))
    channels = exr.component_channels(3, layer)
    assert channels == names
    path = tmp_path / "v.exr"
    written = exr.write_components(path, stack, channels, pn.Noise(seed=1), step=STEP[:2])
    found = _channels(path)
    assert sorted(found) == sorted(names)
    for c, name in enumerate(names):
        np.testing.assert_array_equal(found[name], stack[c])
    assert written.samples == 35 and not partial_files(path)
    header = exr.read_parts(path)[0]
    assert header.attribute("components") == " ".join(names)
    assert header.attribute("parameters") is not None


def test_a_3d_stack_is_a_sequence_of_z_slices(tmp_path):
    stack = _stack((3, 4, 6), count=4)
    channels = ("value", "grad.X", "grad.Y", "grad.Z")
    exr.write_components(tmp_path / "d.####.exr", stack, channels, first_frame=10, half=True)
    for k in range(3):
        found = _channels(tmp_path / f"d.{10 + k:04d}.exr")
        for c, name in enumerate(channels):
            np.testing.assert_array_equal(found[name], stack[c, k].astype(np.float16).astype(np.float32))


@pytest.mark.parametrize("count, layer, error", [(0, None, ValueError), (5, None, ValueError),
                                                 (3, "", ValueError), (3, "v.", ValueError)])
def test_component_channels_rejects(count, layer, error):
    with pytest.raises(error, match="count|layer"):
        exr.component_channels(count, layer)


@pytest.mark.parametrize("stack_shape, channels, path, words", [
    ((3, 4, 5), ("R", "G"), "v.exr", "name each of the 3 components"),
    ((2, 4, 5), ("R", "R"), "v.exr", "distinct"),
    ((2, 3, 4, 5), ("R", "G"), "v.exr", "frame pattern"),
    ((2, 4, 5), ("R", "G"), "v.####.exr", "frame pattern"),
    ((4, 5), ("R",), "v.exr", "shape"),
])
def test_write_components_rejects(tmp_path, stack_shape, channels, path, words):
    with pytest.raises(ValueError, match=words):
        exr.write_components(tmp_path / path, np.zeros(stack_shape, np.float32), channels)
    assert list(tmp_path.iterdir()) == []
