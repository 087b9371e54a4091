"""EXR slices written by ``pyperlin-cl generate``, read back by OpenImageIO and by the OpenEXR bindings."""

from __future__ import annotations

import json

import numpy as np
import OpenEXR
import OpenImageIO as oiio
import pytest

import pyperlin_cl as pn
from pyperlin_cl import __version__
from pyperlin_cl.cli import main
from pyperlin_cl.io import exr
from pyperlin_cl.io.frames import FramePattern
from pyperlin_cl.io.slices import AXES, array_axis

SHAPE = (6, 8, 10)                      # nz, ny, nx
ORIGIN = (0.25, -1.5, 3.125)            # x, y, z
STEP = (0.1, 0.15, 0.2)                 # steps that are not binary fractions
LOSSLESS = {"float32": sorted(set(exr.COMPRESSIONS) - exr.LOSSY["float32"]),
            "float16": sorted(set(exr.COMPRESSIONS) - exr.LOSSY["float16"])}


def _grid_args(shape=SHAPE, origin=ORIGIN, step=STEP) -> list[str]:
    return (["--shape", *map(str, shape), "--origin", *map(repr, origin), "--step", *map(repr, step)])


def _generate(*args: str) -> None:
    assert main(["generate", "--quiet", *args]) == 0


def _expected_slices(noise: pn.Noise, axis: str, shape=SHAPE, origin=ORIGIN, step=STEP) -> list[np.ndarray]:
    volume = noise.grid(shape, origin=origin, step=step)
    numpy_axis = array_axis(axis, len(shape))
    return [np.take(volume, i, axis=numpy_axis) for i in range(shape[numpy_axis])]


def _oiio_read(path, subimage: int = 0):
    image = oiio.ImageInput.open(str(path))
    assert image is not None, oiio.geterror()
    try:
        assert image.seek_subimage(subimage, 0)
        spec = image.spec()
        pixels = image.read_image(subimage, 0, 0, spec.nchannels, "float")
        attributes = {a.name: a.value for a in spec.extra_attribs}
        return pixels, spec, attributes, image.spec().get_int_attribute("oiio:subimages")
    finally:
        image.close()


def _openexr_read(path):
    return OpenEXR.File(str(path), separate_channels=True)


@pytest.mark.parametrize("half", (False, True), ids=("float32", "half"))
@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("variant", pn.ALL_VARIANTS, ids=lambda v: v.name)
def test_sequence_pixels_equal_the_grid(tmp_path, variant, axis, half):
    pattern = str(tmp_path / "noise.####.exr")
    _generate("--variant", f"{variant.fade}+{variant.gradients}", "--octaves", "3", "--axis", axis,
              *(["--half"] if half else []), *_grid_args(), "--output", pattern)
    expected = _expected_slices(pn.Noise(variant, octaves=3), axis)
    frames = FramePattern.parse(pattern)
    assert frames.existing_frames() == list(range(1, len(expected) + 1))
    for index, values in enumerate(expected):
        want = values.astype(np.float16) if half else values
        path = frames.path(index + 1)
        part = _openexr_read(path).parts[0]
        got = part.channels["Y"].pixels
        assert got.dtype == (np.float16 if half else np.float32)
        np.testing.assert_array_equal(got, want)
        pixels, spec, _, _ = _oiio_read(path)
        assert (spec.width, spec.height, spec.nchannels) == (values.shape[1], values.shape[0], 1)
        assert spec.format == ("half" if half else "float")
        np.testing.assert_array_equal(pixels[:, :, 0], want.astype(np.float32))


@pytest.mark.parametrize("half", (False, True), ids=("float32", "half"))
@pytest.mark.parametrize("compression", sorted(exr.COMPRESSIONS))
def test_compression_channel_and_attributes_as_requested(tmp_path, compression, half):
    pattern = str(tmp_path / "slice.%04d.exr")
    _generate("--variant", "original", "--seed", "7", "--octaves", "3", "--lacunarity", "2.5", "--gain", "0.4",
              "--fractal", "turbulence", "--period", "4", "3", "5", "--compression", compression,
              "--channel", "density", "--first-frame", "1001", *(["--half"] if half else []),
              *_grid_args((3, 20, 24)), "--output", pattern)
    noise = pn.Noise("original", seed=7, octaves=3, lacunarity=2.5, gain=0.4, fractal="turbulence", period=(4, 3, 5))
    expected = _expected_slices(noise, "z", shape=(3, 20, 24))
    kind = "float16" if half else "float32"
    for index, values in enumerate(expected):
        path = tmp_path / f"slice.{1001 + index:04d}.exr"
        pixels, spec, attributes, _ = _oiio_read(path)
        assert (spec.width, spec.height) == (24, 20)
        assert spec.channelnames == ("density",)
        assert spec.get_string_attribute("compression") == compression
        assert spec.format == ("half" if half else "float")
        want = values.astype(np.float16).astype(np.float32) if half else values
        if compression in LOSSLESS[kind]:
            np.testing.assert_array_equal(pixels[:, :, 0], want)
        else:  # lossy methods: close, not equal (the help says which these are)
            assert np.max(np.abs(pixels[:, :, 0] - want)) < 0.05 * float(np.ptp(values))
        assert attributes["pyperlin:variant"] == "original"
        assert attributes["pyperlin:fade"] == "cubic"
        assert attributes["pyperlin:gradients"] == "random"
        assert attributes["pyperlin:seed"] == "7"
        assert attributes["pyperlin:tables"] == "seed=7"
        assert attributes["pyperlin:octaves"] == 3
        assert attributes["pyperlin:lacunarity"] == 2.5
        assert attributes["pyperlin:gain"] == pytest.approx(0.4, rel=1e-7)   # EXR float attributes are 32-bit
        assert attributes["pyperlin:fractal"] == "turbulence"
        assert attributes["pyperlin:period"] == "4 3 5"
        assert tuple(attributes["pyperlin:origin"]) == ORIGIN
        assert tuple(attributes["pyperlin:step"]) == STEP
        assert attributes["pyperlin:shape"] == "3 20 24"
        assert attributes["pyperlin:dtype"] == kind                 # the stored pixel type
        assert attributes["pyperlin:sourceDtype"] == "float32"      # the type the noise was computed in
        assert attributes["pyperlin:sliceAxis"] == "z"
        assert attributes["pyperlin:sliceIndex"] == index
        assert attributes["pyperlin:frame"] == 1001 + index
        assert attributes["pyperlin:sliceCoordinate"] == pytest.approx(ORIGIN[2] + index * STEP[2], rel=1e-7)
        assert tuple(attributes["pyperlin:sliceOrigin"]) == (ORIGIN[0], ORIGIN[1], ORIGIN[2] + index * STEP[2])
        assert attributes["pyperlin:version"] == __version__
        header = _openexr_read(path).parts[0].header
        assert exr.compression_name(header["compression"]) == compression
        assert header["pyperlin:octaves"] == 3


@pytest.mark.parametrize("axis", AXES)
def test_header_recipe_rebuilds_the_noise_exactly(tmp_path, axis):
    pattern = str(tmp_path / "n.####.exr")
    _generate("--variant", "cubic+edges", "--seed", str(2**63 + 5), "--octaves", "2", "--period", "3",
              "--axis", axis, *_grid_args(), "--output", pattern)
    for path in sorted(tmp_path.glob("n.*.exr")):
        part = exr.read_parts(path)[0]
        recipe = exr.read_recipe(part)
        assert recipe["shape"] == list(SHAPE) and recipe["origin"] == list(ORIGIN)
        rebuilt = exr.noise_from_header(part)
        assert rebuilt.parameters() == pn.Noise("cubic+edges", seed=2**63 + 5, octaves=2, period=3).parameters()
        index = part.attribute("sliceIndex")
        again = _expected_slices(rebuilt, axis, recipe["shape"], recipe["origin"], recipe["step"])[index]
        np.testing.assert_array_equal(part.pixels, again)
        assert json.loads(part.attribute("parameters"))["noise"]["seed"] == 2**63 + 5


@pytest.mark.parametrize("half", (False, True), ids=("float32", "half"))
def test_multipart_has_one_part_per_slice(tmp_path, half):
    path = tmp_path / "vol.exr"
    _generate("--multipart", "--axis", "y", "--compression", "piz", *(["--half"] if half else []),
              *_grid_args(), "--output", str(path))
    expected = _expected_slices(pn.Noise(), "y")
    parts = _openexr_read(path).parts
    assert [p.name() for p in parts] == [exr.part_name(i) for i in range(len(expected))]
    for index, values in enumerate(expected):
        want = values.astype(np.float16) if half else values
        np.testing.assert_array_equal(parts[index].channels["Y"].pixels, want)
        assert parts[index].header["pyperlin:sliceIndex"] == index
        pixels, spec, attributes, subimages = _oiio_read(path, index)
        assert subimages == len(expected)
        assert spec.get_string_attribute("compression") == "piz"
        assert attributes["pyperlin:sliceAxis"] == "y"
        np.testing.assert_array_equal(pixels[:, :, 0], want.astype(np.float32))


@pytest.mark.parametrize("shape", [(12, 20), (17,), (1, 9, 11)], ids=("2D", "1D", "one-slice-3D"))
def test_single_image(tmp_path, shape):
    path = tmp_path / "image.exr"
    origin, step = ORIGIN[:len(shape)], STEP[:len(shape)]
    _generate(*_grid_args(shape, origin, step), "--output", str(path))
    values = pn.Noise().grid(shape, origin=origin, step=step)
    pixels, spec, attributes, _ = _oiio_read(path)
    image = values.reshape(-1, shape[-1])
    assert (spec.height, spec.width) == image.shape
    np.testing.assert_array_equal(pixels[:, :, 0], image)
    assert attributes["pyperlin:shape"] == " ".join(map(str, shape))


def test_slice_format_rejects_bad_values():
    with pytest.raises(ValueError, match="compression must be one of"):
        exr.SliceFormat(compression="jpeg")
    with pytest.raises(ValueError, match="channel must be a non-empty name"):
        exr.SliceFormat(channel="")
    for name, member in exr.COMPRESSIONS.items():
        assert exr.compression_name(member) == name
