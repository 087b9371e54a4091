"""VTK ImageData (.vti) files, read back with VTK: spacing = step, origin = origin, values equal to the grid."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.cli import EXIT_USAGE, main
from pyperlin_cl.io.atomic import partial_files

vti = pytest.importorskip("pyperlin_cl.io.vti", reason="the vtk extra (in the test extra) is not installed")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataReader  # noqa: E402

ORIGIN = (0.25, -1.5, 3.125)            # x, y, z
STEP = (0.1, 0.15, 0.2)
SHAPES = {1: (9,), 2: (5, 7), 3: (4, 5, 6)}


def _read(path):
    reader = vtkXMLImageDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("variant", ["improved", "original"])
def test_vti_reads_back_equal_to_the_grid(tmp_path, variant, dim, dtype):
    noise = pn.Noise(variant, octaves=3, dtype=dtype)
    shape, origin, step = SHAPES[dim], ORIGIN[:dim], STEP[:dim]
    path = tmp_path / "v.vti"
    written = vti.write(path, noise, shape, origin, step, progress=False)
    image = _read(path)
    assert image.GetDimensions() == tuple(reversed(shape)) + (1,) * (3 - dim)
    assert image.GetSpacing() == step + (1.0,) * (3 - dim)
    assert image.GetOrigin() == origin + (0.0,) * (3 - dim)
    values = vtk_to_numpy(image.GetPointData().GetArray("noise"))
    assert values.dtype == np.dtype(dtype)
    np.testing.assert_array_equal(values.reshape(shape), noise.grid(shape, origin=origin, step=step))
    # point (i, j, k) is at origin + index * step: the sample of that index
    last = image.GetPoint(image.GetNumberOfPoints() - 1)
    assert np.allclose(last[:dim], [o + (n - 1) * s for o, n, s in zip(origin, reversed(shape), step)])
    recipe = json.loads(image.GetFieldData().GetAbstractArray(vti.RECIPE_FIELD).GetValue(0))
    assert recipe["shape"] == list(shape) and recipe["step"] == list(step)
    assert pn.Noise.from_parameters(recipe["noise"]).parameters() == noise.parameters()
    assert written.samples == int(np.prod(shape)) and not partial_files(path)


def test_cli_writes_vti_with_the_array_name(tmp_path):
    path = tmp_path / "v.vti"
    assert main(["generate", "--quiet", "--shape", "3", "4", "5", "--channel", "density", "--output", str(path)]) == 0
    image = _read(path)
    values = vtk_to_numpy(image.GetPointData().GetArray("density")).reshape(3, 4, 5)
    np.testing.assert_array_equal(values, pn.Noise().grid((3, 4, 5), step=1 / 32))
    assert image.GetSpacing() == (1 / 32,) * 3


@pytest.mark.parametrize("extra, words", [([], "exists (use --force"), (["--resume"], "--resume does not apply"),
                                          (["--half"], "--half does not apply")])
def test_cli_vti_bad_usage(tmp_path, capsys, extra, words):
    path = tmp_path / "v.vti"
    path.write_bytes(b"mine")
    assert main(["generate", "--shape", "2", "2", "--output", str(path), *extra]) == EXIT_USAGE
    assert words in capsys.readouterr().err
    assert path.read_bytes() == b"mine"


def test_vti_negative_step_keeps_a_positive_spacing(tmp_path):
    """ParaView expects a positive spacing: an axis of negative step is stored last sample first,
    and every point of the image still holds the sample computed at its coordinates."""
    noise = pn.Noise(octaves=3)
    shape, origin, step = SHAPES[3], ORIGIN, (-0.1, 0.15, -0.2)
    path = tmp_path / "n.vti"
    vti.write(path, noise, shape, origin, step, progress=False)
    image = _read(path)
    assert image.GetSpacing() == (0.1, 0.15, 0.2)
    assert np.allclose(image.GetOrigin(), (0.25 + 5 * -0.1, -1.5, 3.125 + 3 * -0.2))
    values = vtk_to_numpy(image.GetPointData().GetArray("noise"))
    grid = noise.grid(shape, origin=origin, step=step)
    np.testing.assert_array_equal(values.reshape(shape), grid[::-1, :, ::-1])
    for point in (0, 7, image.GetNumberOfPoints() - 1):         # each point's coordinates -> its sample
        x, y, z = image.GetPoint(point)
        i, j, k = (round((c - o) / s) for c, o, s in zip((x, y, z), origin, step))
        assert values[point] == grid[k, j, i]


def test_vti_negative_step_of_a_gradient_field(tmp_path):
    noise = pn.Noise(octaves=3)
    shape, step = SHAPES[2], (0.1, -0.15)
    path = tmp_path / "g.vti"
    vti.write(path, noise, shape, ORIGIN[:2], step, progress=False, derivatives=1)
    image = _read(path)
    assert image.GetSpacing()[:2] == (0.1, 0.15)
    expected = noise.grid(shape, ORIGIN[:2], step, derivatives=1)[:, ::-1, :]
    np.testing.assert_array_equal(vtk_to_numpy(image.GetPointData().GetArray("value")).reshape(shape), expected[0])
    gradient = vtk_to_numpy(image.GetPointData().GetArray("gradient"))
    np.testing.assert_array_equal(gradient[:, 1].reshape(shape), expected[2])   # dy itself: per lattice unit


def test_vti_refuses_4d_naming_the_formats_that_hold_it(tmp_path, capsys):
    with pytest.raises(ValueError, match=r"1 to 3 axes for a \.vti file .* \.npy, \.zarr .*\.####\.exr"):
        vti.check(tmp_path / "v.vti", (2, 3, 4, 5))
    path = tmp_path / "v.vti"
    assert main(["generate", "--shape", "2", "2", "2", "2", "--output", str(path)]) == EXIT_USAGE
    error = capsys.readouterr().err
    assert "--shape must have 1 to 3 axes for a .vti file" in error and "SetDimensions" not in error
    assert not path.exists() and not partial_files(path)
