"""4D for game engines: a volume atlas per time step, a flipbook of one z slice over time, space
that tiles while time loops; and previews of 4D EXR files and of atlases (tile grid, labels, remap)."""

from __future__ import annotations

import json

import numpy as np
import OpenImageIO as oiio
import pytest
from matplotlib.figure import Figure

import pyperlin_cl as pn
from pyperlin_cl import reference
from pyperlin_cl.io import atlas
from pyperlin_cl.io.volumes import open_volume
from pyperlin_cl.study.preview import colour_bar_label, draw_atlas_tiles

from cli_process import run

SHAPE = (3, 5, 4, 6)                   # nw, nz, ny, nx
STEP = 1 / 32


def _read(path):
    """Pixels and attributes through OpenImageIO (not this package's reader)."""
    image = oiio.ImageInput.open(str(path))
    assert image is not None, oiio.geterror()
    try:
        spec = image.spec()
        return image.read_image(0, 0, 0, 1, "float")[:, :, 0], {a.name: a.value for a in spec.extra_attribs}
    finally:
        image.close()


def _tile(image, k, columns, height, width):
    r, c = divmod(k, columns)
    return image[r * height:(r + 1) * height, c * width:(c + 1) * width]


def test_a_volume_atlas_per_time_step(tmp_path):
    noise = pn.Noise(octaves=2)
    expected = noise.grid(SHAPE, step=STEP)
    done = run("generate", "--shape", *SHAPE, "--octaves", 2, "--atlas", "--first-frame", 1001,
               "--output", tmp_path / "a.####.exr")
    assert "3 time steps, each an atlas 3x2 tiles of 6x4, 5 z slices" in done.stdout
    for t in range(SHAPE[0]):
        image, header = _read(tmp_path / f"a.{1001 + t:04d}.exr")
        assert image.shape == (2 * 4, 3 * 6)
        for k in range(SHAPE[1]):
            np.testing.assert_array_equal(_tile(image, k, 3, 4, 6), expected[t, k])
        assert not _tile(image, 5, 3, 4, 6).any()                       # the unfilled tile
        assert header["pyperlin:timeIndex"] == t and header["pyperlin:frame"] == 1001 + t
        assert header["pyperlin:timeCoordinate"] == pytest.approx(t * STEP)
        assert json.loads(header["pyperlin:parameters"])["shape"] == list(SHAPE)
        assert json.loads(header["pyperlin:atlasLayout"])["axis"] == "z"


def test_a_flipbook_of_one_z_slice_over_time(tmp_path):
    shape = (7, 1, 4, 6)
    noise = pn.Noise(octaves=2)
    expected = noise.grid(shape, origin=(0, 0, 0.5, 0), step=STEP)
    atlas.write_atlas(tmp_path / "f.exr", noise, shape, origin=(0, 0, 0.5, 0), step=STEP, tiles="4x2", progress=False)
    image, header = _read(tmp_path / "f.exr")
    for t in range(7):
        np.testing.assert_array_equal(_tile(image, t, 4, 4, 6), expected[t, 0])
    layout = json.loads(header["pyperlin:atlasLayout"])
    assert layout["axis"] == "w" and layout["slices"] == 7 and layout["z"] == 0.5
    assert layout["w"] == [t * STEP for t in range(7)]
    with pytest.raises(ValueError, match="one atlas per time step"):
        atlas.check(tmp_path / "g.exr", SHAPE)
    with pytest.raises(ValueError, match="drop the frame field"):
        atlas.check(tmp_path / "g.####.exr", SHAPE[1:])


def test_tileable_and_loop_combine(tmp_path):
    """Space tiles (the last sample continues into the first) and time loops (frame N = frame 0)."""
    shape, frames = (8, 4, 8, 16), 8        # time 8 x 1/4 = 2 cells; z 1, y 2, x 4 cells
    done = run("generate", "--shape", *shape, "--step", "1/4", "--octaves", 2, "--tileable", "--loop", frames,
               "--output", tmp_path / "t.npy")
    assert done.returncode == 0
    volume = np.load(tmp_path / "t.npy")
    recorded = json.loads((tmp_path / "t.npy.json").read_text())["noise"]
    assert recorded["period"] == [4, 2, 1, 2]                      # x y z from the extent, w the loop's
    noise = pn.Noise.from_parameters(recorded)
    # one sample more along every axis: the extra sample equals the first (tiles, loops) bit for bit
    bigger = noise.grid(tuple(n + 1 for n in shape), step=0.25)
    np.testing.assert_array_equal(bigger[:-1, :-1, :-1, :-1], volume)
    np.testing.assert_array_equal(bigger[frames, :-1, :-1, :-1], volume[0])       # loops in time
    np.testing.assert_array_equal(bigger[:-1, shape[1], :-1, :-1], volume[:, 0])  # z tiles
    np.testing.assert_array_equal(bigger[:-1, :-1, shape[2], :-1], volume[:, :, 0])
    np.testing.assert_array_equal(bigger[:-1, :-1, :-1, shape[3]], volume[..., 0])
    # and against the reference with those periods, at a few samples
    for index in ((0, 0, 0, 0), (3, 1, 5, 11), (7, 3, 7, 15)):
        point = [0.25 * i for i in reversed(index)]
        value = reference.fractal(point, noise.variant, noise.tables, octaves=2, period=(4, 2, 1, 2))
        assert abs(float(volume[index]) - value) < 1e-5
    refused = run("generate", "--shape", *shape, "--step", "1/4", "--tileable", "--loop", frames, "--period", 3,
                  "--output", tmp_path / "r.npy", check_status=2)
    assert "give --period or --tileable" in refused.stderr


def test_preview_of_4d_exr_files_and_sequences(tmp_path):
    run("generate", "--shape", 3, 2, 16, 16, "--quiet", "--output", tmp_path / "p.####.exr")
    done = run("preview", tmp_path / "p.0002.exr", "--output", tmp_path / "one.png")
    assert "of p.0002.exr, time step 1" in done.stdout
    volume = open_volume(tmp_path / "p.0002.exr")
    np.testing.assert_array_equal(np.asarray(volume.values), pn.Noise().grid((3, 2, 16, 16))[1])
    done = run("preview", tmp_path / "p.####.exr", "--w", 2, "--output", tmp_path / "all.png")
    assert "(frame 3)" in done.stdout
    volume = open_volume(str(tmp_path / "p.####.exr"))
    np.testing.assert_array_equal(np.asarray(volume.values), pn.Noise().grid((3, 2, 16, 16)))


def test_atlas_preview_draws_the_tiles_and_names_the_remap(tmp_path):
    run("generate", "--shape", 5, 4, 6, "--atlas", "--remap", "0..1", "--remap-by", "fit", "--quiet",
        "--output", tmp_path / "a.exr")
    volume = open_volume(tmp_path / "a.exr")
    assert volume.atlas["tilesX"] == 3 and volume.origin is None        # no lattice axes for an atlas
    assert colour_bar_label(volume).startswith("value: remap fit 0..1 from [")
    assert volume.remap_range == (0.0, 1.0)
    ax = Figure().add_subplot()
    draw_atlas_tiles(ax, volume.atlas)
    assert len(ax.lines) == (3 - 1) + (2 - 1)                          # the tile grid
    assert [t.get_text().split("\n")[0] for t in ax.texts] == ["0", "1", "2", "3", "4"]
    done = run("preview", tmp_path / "a.exr", "--output", tmp_path / "a.png")
    assert "the grid of a.exr" in done.stdout
    signed = open_volume(tmp_path / "a.exr")
    signed.remap = None
    assert colour_bar_label(signed) == "noise value"
