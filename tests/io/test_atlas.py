"""Atlas (flipbook / pseudo-volume) EXR images: read back by OpenImageIO, tile by tile equal to the z slices."""

from __future__ import annotations

import json

import numpy as np
import OpenImageIO as oiio
import pytest

import pyperlin_cl as pn
from pyperlin_cl.cli import EXIT_USAGE, main
from pyperlin_cl.io import atlas
from pyperlin_cl.io.atomic import partial_files

ORIGIN = (0.25, -1.5, 3.125)            # x, y, z
STEP = (0.1, 0.15, 0.2)                 # steps that are not binary fractions


def _read(path):
    image = oiio.ImageInput.open(str(path))
    assert image is not None, oiio.geterror()
    try:
        spec = image.spec()
        pixels = image.read_image(0, 0, 0, spec.nchannels, "float")
        return pixels[:, :, 0], spec, {a.name: a.value for a in spec.extra_attribs}
    finally:
        image.close()


def _tiles(image: np.ndarray, columns: int, rows: int, height: int, width: int) -> list[np.ndarray]:
    """The tiles of ``image``, read in row-major order from the top-left (written here, not taken
    from the module under test)."""
    return [image[r * height:(r + 1) * height, c * width:(c + 1) * width] for r in range(rows) for c in range(columns)]


# (shape nz ny nx, tiles asked for, columns and rows expected): "auto" is ceil(sqrt(nz)) columns.
LAYOUTS = [
    ((4, 6, 10), "auto", (2, 2)),
    ((5, 6, 10), "auto", (3, 2)),       # one tile unfilled
    ((10, 3, 7), "auto", (4, 3)),       # two unfilled
    ((1, 5, 9), "auto", (1, 1)),
    ((6, 6, 10), "4x2", (4, 2)),
    ((6, 4, 5), "1x6", (1, 6)),
    ((3, 4, 5), (5, 1), (5, 1)),
]


@pytest.mark.parametrize("half", (False, True), ids=("float32", "half"))
@pytest.mark.parametrize("shape, tiles, expected", LAYOUTS, ids=lambda v: str(v).replace(" ", ""))
@pytest.mark.parametrize("variant", ["improved", "original"])
def test_atlas_tiles_equal_the_z_slices(tmp_path, variant, shape, tiles, expected, half):
    noise = pn.Noise(variant, octaves=2)
    path = tmp_path / "atlas.exr"
    atlas.write_atlas(path, noise, shape, ORIGIN, STEP, tiles=tiles, half=half, progress=False)
    image, spec, attributes = _read(path)
    nz, ny, nx = shape
    columns, rows = expected
    assert (spec.width, spec.height) == (columns * nx, rows * ny)
    volume = noise.grid(shape, origin=ORIGIN, step=STEP)
    if half:
        volume = volume.astype(np.float16).astype(np.float32)
    tiles_read = _tiles(image, columns, rows, ny, nx)
    for k in range(nz):
        np.testing.assert_array_equal(tiles_read[k], volume[k], err_msg=f"tile {k}")
    for k in range(nz, columns * rows):
        assert not tiles_read[k].any(), f"unfilled tile {k} holds values"
    header = {key.removeprefix("pyperlin:"): value for key, value in attributes.items()
              if key.startswith("pyperlin:atlas")}
    assert (header["atlasTilesX"], header["atlasTilesY"]) == (columns, rows)
    assert (header["atlasTileWidth"], header["atlasTileHeight"]) == (nx, ny)
    assert header["atlasSlices"] == nz and header["atlasEmptyTiles"] == columns * rows - nz
    assert header["atlasFill"] == 0.0
    exact = json.loads(header["atlasLayout"])
    z = [ORIGIN[2] + k * STEP[2] for k in range(nz)]
    assert exact["z"] == z and exact["zOrigin"] == ORIGIN[2] and exact["zStep"] == STEP[2]
    np.testing.assert_allclose(np.atleast_1d(header["atlasZ"]), z, rtol=1e-7)
    assert json.loads(attributes["pyperlin:parameters"])["shape"] == list(shape)
    assert not partial_files(path)


def test_cli_atlas_auto_and_explicit(tmp_path, capsys):
    noise = pn.Noise()
    expected = noise.grid((5, 4, 6), step=1 / 32)
    for option, columns in ((["--atlas"], 3), (["--atlas", "5x1"], 5)):
        path = tmp_path / f"a{columns}.exr"
        assert main(["generate", "--shape", "5", "4", "6", *option, "--channel", "R", "--output", str(path)]) == 0
        image, spec, _ = _read(path)
        assert spec.channelnames == ("R",) and spec.width == columns * 6
        for k, tile in enumerate(_tiles(image, columns, -(-5 // columns), 4, 6)[:5]):
            np.testing.assert_array_equal(tile, expected[k])
    assert "atlas 5x1 tiles of 6x4, 5 z slices" in capsys.readouterr().out


@pytest.mark.parametrize("argv, words", [
    (["--shape", "5", "4", "6", "--atlas", "2x2"], "atlas 2x2 has 4 tiles for 5 z slices"),
    (["--shape", "5", "4", "6", "--atlas", "two"], "COLUMNSxROWS"),
    (["--shape", "4", "6", "--atlas"], "3D grid"),
    (["--shape", "5", "4", "6", "--atlas", "--resume"], "--resume does not apply to atlas output"),
    (["--shape", "5", "4", "6", "--atlas", "--axis", "y"], "--axis does not apply to atlas output"),
], ids=("too-few-tiles", "not-a-layout", "2d-grid", "resume", "axis"))
def test_cli_atlas_bad_usage(tmp_path, capsys, argv, words):
    path = tmp_path / "a.exr"
    assert main(["generate", *argv, "--output", str(path)]) == EXIT_USAGE
    assert words in capsys.readouterr().err
    assert not path.exists()


def test_atlas_needs_an_exr_image(tmp_path, capsys):
    assert main(["generate", "--shape", "2", "2", "2", "--atlas", "--output", str(tmp_path / "a.npy")]) == EXIT_USAGE
    assert "--atlas writes one .exr image" in capsys.readouterr().err
    with pytest.raises(ValueError, match="drop the frame field"):
        atlas.check(tmp_path / "a.####.exr", (2, 2, 2))


def test_an_existing_atlas_is_kept_without_overwrite(tmp_path):
    path = tmp_path / "a.exr"
    path.write_bytes(b"mine")
    with pytest.raises(FileExistsError, match="overwrite=True"):
        atlas.write_atlas(path, pn.Noise(), (2, 2, 2), progress=False)
    assert path.read_bytes() == b"mine"


def test_a_failed_atlas_leaves_no_file(tmp_path, monkeypatch):
    calls = []
    real = pn.Noise.grid_region

    def fail_on_the_second_row(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise RuntimeError("device lost")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(pn.Noise, "grid_region", fail_on_the_second_row)
    path = tmp_path / "a.exr"
    with pytest.raises(RuntimeError, match="device lost"):
        atlas.write_atlas(path, pn.Noise(), (9, 2, 2), tiles="3x3", progress=False)
    assert len(calls) == 2                   # computed a row of tiles at a time
    assert not path.exists() and not partial_files(path)
