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
