"""The command line's defaults and conveniences end to end: parent folders, the summary line,
--tileable and period warnings, --remap, previews of Zarr stores and 4D data, complete --help."""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.cli import EXIT_USAGE, main
from pyperlin_cl.cli.parsing import build_parser
from pyperlin_cl.io import exr

from cli_process import run

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_readme_example_creates_its_folders(tmp_path):
    """README: ``--output slices/noise.####.exr`` in a folder without slices/ (and deeper
    folders for the other formats): the folders are made, the output equals the grid."""
    shape = (3, 16, 24)
    run("generate", "--shape", *shape, "--step", "1/64", "--octaves", "5", "--output", "slices/noise.####.exr",
        cwd=tmp_path)
    expected = pn.Noise(octaves=5).grid(shape, step=1 / 64)
    for index in range(shape[0]):
        pixels = exr.read_parts(tmp_path / "slices" / f"noise.{index + 1:04d}.exr")[0].pixels
        np.testing.assert_array_equal(pixels, expected[index])
    run("generate", "--shape", *shape, "--quiet", "--output", "a/b/vol.npy", cwd=tmp_path)
    np.testing.assert_array_equal(np.load(tmp_path / "a" / "b" / "vol.npy"), pn.Noise().grid(shape))
    run("generate", "--shape", *shape, "--quiet", "--output", "c/d/vol.zarr", cwd=tmp_path)
    assert (tmp_path / "c" / "d" / "vol.zarr").is_dir()
    run("preview", "a/b/vol.npy", "--quiet", "--output", "e/f/p.png", cwd=tmp_path)
    assert (tmp_path / "e" / "f" / "p.png").read_bytes()[:8] == PNG_MAGIC


def test_default_step_is_the_apis(tmp_path):
    run("generate", "--shape", 4, 8, 16, "--quiet", "--output", tmp_path / "v.npy")
    np.testing.assert_array_equal(np.load(tmp_path / "v.npy"), pn.Noise().grid((4, 8, 16)))


def test_summary_line_splits_build_writing_and_kernels(tmp_path):
    done = run("generate", "--shape", 8, 32, 32, "--output", tmp_path / "v.npy")
    line = done.stdout.strip()
    found = re.search(r"; ([0-9.]+) s generating and writing \(([0-9.]+) Msamples/s\), of which kernels "
                      r"([0-9.e-]+) s \(([0-9.]+) Msamples/s\), after ([0-9.]+) s building the program, on ", line)
    assert found, line
    writing, kernels = float(found.group(1)), float(found.group(3))
    assert 0 < kernels <= writing + 0.005
    assert float(found.group(4)) >= float(found.group(2))


def test_tileable_output_tiles(tmp_path):
    run("generate", "--shape", 32, 64, 96, "--octaves", "3", "--tileable", "--quiet", "--output", tmp_path / "t.npy")
    tile = np.load(tmp_path / "t.npy")
    doubled = pn.Noise(octaves=3, period=(3, 2, 1)).grid((64, 128, 192))
    np.testing.assert_array_equal(doubled[32:, 64:, 96:], tile)
    np.testing.assert_array_equal(doubled[:32, :64, :96], tile)


@pytest.mark.parametrize("argv, message", [
    (["--shape", 4, 64, 64, "--tileable"], "--tileable needs a whole number of cells along each axis; along z "
                                           "the grid spans 0.125 cells"),
    (["--shape", 64, 64, "--tileable", "--octaves", 3, "--lacunarity", "2.5"], "--lacunarity 2.5 breaks the period"),
    (["--shape", 64, 64, "--tileable", "--period", 2], "give --period or --tileable"),
])
def test_tileable_refusals(tmp_path, argv, message):
    done = run("generate", *argv, "--output", tmp_path / "t.npy", check_status=2)
    assert message in done.stderr and done.stderr.count("\n") == 1
    assert not (tmp_path / "t.npy").exists()


def test_period_that_does_not_divide_the_grid_warns(tmp_path):
    """The seam of ``--period 8`` over a 4-cell-deep z: one warning line naming the axis."""
    done = run("generate", "--shape", 128, 8, 8, "--step", 1, 1, "1/32", "--period", 8, "--quiet",
               "--output", tmp_path / "p.npy")
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("pyperlin-cl: warning: --period 8 does not divide")
    assert "(z: 4 cells, period 8)" in lines[0]                  # x and y span one period each
    done = run("generate", "--shape", 4, 64, 64, "--octaves", 2, "--lacunarity", "2.3", "--period", "2", "2", "1",
               "--step", "1/32", "1/32", "1/4", "--quiet", "--output", tmp_path / "q.npy")
    assert done.stderr.splitlines() == [line for line in done.stderr.splitlines() if "warning" in line]
    assert "lacunarity 2.3: the fractal sum does not repeat" in done.stderr
    quiet = run("generate", "--shape", 32, 64, 64, "--period", 2, 2, 1, "--quiet", "--output", tmp_path / "r.npy")
    assert quiet.stderr == ""                                    # whole periods: nothing to say


def test_remap_output_and_headers(tmp_path):
    run("generate", "--shape", 3, 16, 16, "--octaves", 2, "--remap", "0..1", "--quiet",
        "--output", tmp_path / "r.####.exr")
    run("generate", "--shape", 3, 16, 16, "--octaves", 2, "--remap", "0..1", "--quiet", "--output", tmp_path / "r.npy")
    expected = pn.Noise(octaves=2, remap=(0, 1)).grid((3, 16, 16))
    np.testing.assert_array_equal(np.load(tmp_path / "r.npy"), expected)
    assert json.loads((tmp_path / "r.npy.json").read_text())["noise"]["remap"] == [0.0, 1.0]
    part = exr.read_parts(tmp_path / "r.0001.exr")[0]
    np.testing.assert_array_equal(part.pixels, expected[0])
    assert part.attribute("remap") == "0.0 1.0"
    assert exr.noise_from_header(part).remap == pn.Noise(remap=(0, 1)).remap
    bad = run("generate", "--shape", 4, "--remap", "1..0", "--output", tmp_path / "b.npy", check_status=2)
    assert "--remap must be finite (lo, hi) with lo < hi" in bad.stderr


def test_preview_reads_zarr_and_4d(tmp_path):
    run("generate", "--shape", 8, 32, 48, "--origin", 0, 0, 2, "--quiet", "--chunks", 4, "--output",
        tmp_path / "v.zarr")
    done = run("preview", tmp_path / "v.zarr", "--montage", 2, "--output", tmp_path / "z.png")
    assert "slices z = 2; z = 2.219 (indices 0, 7 along z) of v.zarr" in done.stdout   # coordinates
    assert (tmp_path / "z.png").read_bytes()[:8] == PNG_MAGIC
    run("generate", "--shape", 4, 16, 16, "--first-frame", 1001, "--quiet", "--output", tmp_path / "f.####.exr")
    done = run("preview", tmp_path / "f.####.exr", "--output", tmp_path / "f.png")
    assert "slice z = 0.0625 (frame 1003) (index 2 along z)" in done.stdout
    np.save(tmp_path / "w.npy", np.random.default_rng(0).normal(size=(5, 3, 8, 8)).astype(np.float32))
    done = run("preview", tmp_path / "w.npy", "--w", 4, "--output", tmp_path / "w.png")
    assert "slice z index 1, w index 4 (index 1 along z) of w.npy" in done.stdout
    bad = run("preview", tmp_path / "w.npy", "--w", 5, "--output", tmp_path / "x.png", check_status=2)
    assert "--w 5 is outside 0..4" in bad.stderr
    from PIL import Image
    with Image.open(tmp_path / "f.png") as image:
        assert min(image.size) >= 500                            # one slice: readable as it is


def _subcommands(parser: argparse.ArgumentParser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            yield from action.choices.items()


def test_every_option_has_a_description():
    for name, command in _subcommands(build_parser()):
        for action in command._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help and action.help != argparse.SUPPRESS, (name, action.option_strings or action.dest)


@pytest.mark.parametrize("name", [".npy", "out/.zarr", ".####.exr", ".vti"])
def test_an_output_name_that_is_only_an_extension_is_refused(tmp_path, monkeypatch, capsys, name):
    """``--output .npy`` would write the hidden files ``.npy`` and ``.npy.json``."""
    monkeypatch.chdir(tmp_path)
    assert main(["generate", "--shape", "3", "4", "5", "--output", name]) == EXIT_USAGE
    error = capsys.readouterr().err
    assert f"--output {name}: the name is only an extension" in error and error.count("\n") == 1
    assert not any(tmp_path.iterdir())


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
def test_an_output_folder_that_takes_no_files_is_named(capsys):
    """/proc looks writable to root but takes no new files: the error names --output and the folder,
    not the lock file's errno."""
    assert main(["generate", "--shape", "3", "4", "5", "--output", "/proc/x.npy"]) == EXIT_USAGE
    error = capsys.readouterr().err
    assert "--output must be in a folder where files can be created, got /proc/x.npy: creating files in /proc " \
           "failed" in error
    assert "Errno" not in error and ".lock" not in error


def test_preview_of_an_interrupted_zarr_store_says_it_is_incomplete(tmp_path, capsys):
    """The chunks a stopped write never stored read as NaN holes: the title and the summary say how many."""
    store = tmp_path / "v.zarr"
    assert main(["generate", "--shape", "8", "32", "48", "--origin", "0", "0", "2", "--quiet", "--chunks", "4",
                 "--output", str(store)]) == 0
    total = 2 * 8 * 12
    chunks = sorted(p for p in (store / "noise").rglob("*") if p.is_file() and p.name != "zarr.json")
    assert len(chunks) == total
    for chunk in chunks[:5]:                   # as a write stopped before storing them leaves the store
        chunk.unlink()
    assert main(["preview", str(store), "--output", str(tmp_path / "z.png")]) == 0
    line = capsys.readouterr().out
    assert f"v.zarr (incomplete: 5 of {total} chunks missing, left blank)" in line
    assert (tmp_path / "z.png").read_bytes()[:8] == PNG_MAGIC
    # a complete store says nothing of the kind
    assert main(["generate", "--shape", "8", "32", "48", "--quiet", "--chunks", "4", "--force",
                 "--output", str(store)]) == 0
    assert main(["preview", str(store), "--force", "--output", str(tmp_path / "z.png")]) == 0
    assert "incomplete" not in capsys.readouterr().out
