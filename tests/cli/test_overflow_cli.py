"""Values the output type cannot hold: refused by name before anything is written where their
bounds are known (the value), and found block by block where they are not (derivatives, velocity),
the run then failing with no half-written file left."""

from __future__ import annotations

import numpy as np
import pytest

from pyperlin_cl.cli import EXIT_FAILURE, EXIT_USAGE, main
from pyperlin_cl.io import exr

GRID = ["--step", "1/8", "--origin", "0.5", "--octaves", "2"]       # the field tests' grid (test_fields_cli)
#: Derivatives of an octave at lacunarity 1000 times a remap's scale of about 1e38: beyond float32.
HUGE_DERIVATIVES = [*GRID, "--lacunarity", "1000", "--derivatives", "1", "--remap", "0..3e38"]
#: The same, in half pixels: the value fits 16 bits (0..1000), its derivatives do not.
HALF_DERIVATIVES = [*GRID, "--lacunarity", "1000", "--derivatives", "1", "--remap", "0..1000", "--half"]


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir())


def test_ridged_offset_beyond_float32_is_refused(tmp_path, capsys):
    """Before: ``--fractal ridged --offset 1e300`` wrote an all-inf file, exit status 0."""
    assert main(["generate", "--shape", "16", "16", "--fractal", "ridged", "--offset", "1e300",
                 "--output", str(tmp_path / "r.npy")]) == EXIT_USAGE
    error = capsys.readouterr().err
    assert "--offset must keep the ridged values" in error and "--offset 1e+300" in error
    assert "--dtype float64" in error and error.count("\n") == 1
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("shape, output", [
    (["64", "64"], "h.exr"), (["2", "8", "8"], "h.####.exr"), (["2", "8", "8"], "--multipart h.exr"),
    (["4", "8", "8"], "--atlas h.exr"), (["2", "2", "8", "8"], "h.####.exr"),
], ids=["single", "sequence", "multipart", "atlas", "4d"])
def test_half_refuses_a_remap_beyond_65504(tmp_path, capsys, shape, output):
    """Before: ``--remap 0..100000 --half`` wrote pixels of inf, exit status 0."""
    *flags, name = output.split()
    assert main(["generate", "--shape", *shape, "--remap", "0..100000", "--half", *flags,
                 "--output", str(tmp_path / name)]) == EXIT_USAGE
    error = capsys.readouterr().err
    assert "--half stores 16-bit floats, at most 65504 in magnitude, but these values reach [" in error
    assert "(the remap to [0, 100000]): leave out --half" in error
    assert _leftovers(tmp_path) == []


def test_half_takes_a_remap_up_to_65504(tmp_path):
    assert main(["generate", "--shape", "64", "64", "--remap", "0..65504", "--half", "--quiet",
                 "--output", str(tmp_path / "h.exr")]) == 0
    pixels = exr.read_parts(tmp_path / "h.exr")[0].pixels
    assert pixels.dtype == np.float16 and np.isfinite(pixels).all()


@pytest.mark.parametrize("name", ["d.npy", "d.vti", "d.zarr"])
def test_derivatives_beyond_float32_fail_with_nothing_left(tmp_path, capsys, name):
    """Derivatives have no bound known beforehand: the first block that overflows stops the run, and
    neither the file nor its temporary file, record or store is left."""
    extra = ["--chunks", "4"] if name.endswith(".zarr") else []
    assert main(["generate", "--shape", "3", "6", "7", *HUGE_DERIVATIVES, *extra, "--output",
                 str(tmp_path / name)]) == EXIT_FAILURE
    error = capsys.readouterr().err
    assert "the derivatives (value, dx, dy, dz): " in error
    assert "values of a block exceed the range of float32 (they would be stored as inf)" in error
    assert "use fewer octaves, a smaller lacunarity or remap range, or --dtype float64" in error
    assert "warning" not in error and error.count("\n") == 1
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("output", ["d.####.exr", "--multipart d.exr"], ids=["sequence", "multipart"])
def test_half_derivatives_fail_with_no_frame_of_inf(tmp_path, capsys, output):
    *flags, name = output.split()
    assert main(["generate", "--shape", "3", "6", "7", *HALF_DERIVATIVES, *flags,
                 "--output", str(tmp_path / name)]) == EXIT_FAILURE
    error = capsys.readouterr().err
    assert "--half (16-bit pixels, at most 65504 in magnitude): " in error and "leave out --half" in error
    assert _leftovers(tmp_path) == []
