"""Files for solvers: the staggered (MAC) velocity and the vector potential in every writer, with
their layout recorded and rebuilt from it; stores that xarray opens as labelled vector fields
without a warning; physical coordinates (a domain) in Zarr coordinates, the .vti origin and
spacing, EXR headers and the .npy record. Read back by the libraries users read them with."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.io import exr, npy, npy_records
from pyperlin_cl.rebuild import field_from_recipe

SHAPE, STEP = (4, 16, 16), 1 / 8
#: The MAC positions, in steps from the grid point (x, y, z), as the layout must record them.
FACES = {"vx": [0.0, 0.5, 0.5], "vy": [0.5, 0.0, 0.5], "vz": [0.5, 0.5, 0.0]}
EDGES = {"psix": [0.5, 0.0, 0.0], "psiy": [0.0, 0.5, 0.0], "psiz": [0.0, 0.0, 0.5]}
TWO_PI = 2 * math.pi


def _curl(queue):
    return pn.CurlNoise("improved", seed=4, octaves=2, impl="direct", period=2, device=queue)


def _outputs(curl):
    """(name, source, names, positions, units) of the outputs a solver writes."""
    return [("staggered", curl.staggered(), ("vx", "vy", "vz"), FACES, "per lattice unit"),
            ("potential", curl.potential("staggered"), ("psix", "psiy", "psiz"), EDGES, "noise units"),
            ("nodes", curl.potential(), ("psix", "psiy", "psiz"), {n: [0.0] * 3 for n in EDGES}, "noise units")]


def test_npy_holds_each_output_and_its_record_rebuilds_it(tmp_path, queue):
    for name, source, names, positions, units in _outputs(_curl(queue)):
        path = tmp_path / f"{name}.npy"
        npy.write(path, source, SHAPE, 0.25, STEP, progress=False, domain=(0, TWO_PI))
        stored = np.load(path)
        np.testing.assert_array_equal(stored, source.grid(SHAPE, 0.25, STEP), strict=True)
        record = json.loads(npy_records.final_record_path(path).read_text())
        layout = record["noise"]["curl"]["output"]
        assert layout["positions"] == positions and record["noise"]["components"] == list(names)
        if name != "nodes":                             # period 2 over 2 cells in x and y, not over z's 0.5
            assert layout["periodic"] == {"x": True, "y": True, "z": False}
        assert record["noise"]["units"] == units
        assert record["domain"]["bounds"] == [[0.0, TWO_PI]] * 3
        assert record["domain"]["spacing"] == [TWO_PI / 16, TWO_PI / 16, TWO_PI / 4]
        np.testing.assert_array_equal(field_from_recipe(record).grid(), stored, strict=True)
    with pytest.raises(ValueError, match="domain"):        # another domain is another file: not resumed over
        npy.write(tmp_path / "staggered.npy", _curl(queue).staggered(), SHAPE, 0.25, STEP, progress=False,
                  resume=True, domain=(0, 1))


def test_zarr_stores_are_labelled_vector_fields_that_xarray_opens_without_a_warning(tmp_path, queue):
    xarray = pytest.importorskip("xarray")
    from pyperlin_cl.io import zarr as zarr_io

    curl = _curl(queue)
    for name, source, names, positions, _ in _outputs(curl) + [("value", curl.potentials[0], None, None, None)]:
        path = tmp_path / f"{name}.zarr"
        zarr_io.to_zarr(source, path, SHAPE, 0.0, STEP, chunks=8, scheduler="sync", progress=False,
                        domain=[(0, TWO_PI), (0, TWO_PI), (-1, 1)])
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            dataset = xarray.open_zarr(str(path))
        variable = "noise" if names is None else ("velocity" if name == "staggered" else "potential")
        assert list(dataset.data_vars) == [variable]
        want = source.grid(SHAPE, 0.0, STEP)
        np.testing.assert_array_equal(dataset[variable].values, want)
        np.testing.assert_allclose(dataset["x"].values, np.arange(16) * TWO_PI / 16, rtol=0, atol=1e-15)
        np.testing.assert_allclose(dataset["z"].values, -1 + np.arange(4) * 0.5, rtol=0, atol=1e-15)
        assert dataset["x"].attrs["units"] == "domain units"
        recorded = dataset[variable].attrs["pyperlin_cl"]
        assert recorded["complete"] is True and recorded["domain"]["bounds"][2] == [-1.0, 1.0]
        if names is not None:
            for c, component in enumerate(names):
                np.testing.assert_array_equal(dataset[variable].sel(component=component).values, want[c])
            assert recorded["noise"]["curl"]["output"]["positions"] == positions
        # resumed: the consolidated metadata still says what the arrays say
        zarr_io.to_zarr(source, path, SHAPE, 0.0, STEP, scheduler="sync", progress=False, resume=True,
                        domain=[(0, TWO_PI), (0, TWO_PI), (-1, 1)])
        assert xarray.open_zarr(str(path))[variable].attrs["pyperlin_cl"]["complete"] is True


def test_an_unfinished_store_opens_in_xarray_and_says_so(tmp_path, queue, monkeypatch):
    xarray = pytest.importorskip("xarray")
    from faults import failing_launch
    from pyperlin_cl.io import zarr as zarr_io
    from pyperlin_cl.io.errors import IncompleteOutput

    source = _curl(queue).staggered()
    path = tmp_path / "cut.zarr"
    failing_launch(monkeypatch, at=5, error=KeyboardInterrupt)
    with pytest.raises((IncompleteOutput, KeyboardInterrupt)):
        zarr_io.write(path, source, SHAPE, 0.0, STEP, chunks=4, scheduler="sync", progress=False)
    monkeypatch.undo()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert xarray.open_zarr(str(path))["velocity"].attrs["pyperlin_cl"]["complete"] is False
    zarr_io.write(path, source, SHAPE, 0.0, STEP, scheduler="sync", progress=False, resume=True)
    dataset = xarray.open_zarr(str(path))
    assert dataset["velocity"].attrs["pyperlin_cl"]["complete"] is True
    np.testing.assert_array_equal(dataset["velocity"].values, source.grid(SHAPE, 0.0, STEP))


def test_vti_spacing_is_the_domains_and_the_field_data_holds_the_layout(tmp_path, queue):
    pytest.importorskip("vtkmodules")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader

    from pyperlin_cl.io import vti

    for name, source, names, positions, _ in _outputs(_curl(queue))[:2]:
        path = tmp_path / f"{name}.vti"
        vti.write(path, source, SHAPE, 0.25, STEP, progress=False, domain=(0, TWO_PI))
        reader = vtkXMLImageDataReader()
        reader.SetFileName(str(path))
        reader.Update()
        image = reader.GetOutput()
        assert image.GetSpacing() == pytest.approx((TWO_PI / 16, TWO_PI / 16, TWO_PI / 4), rel=1e-15)
        assert image.GetOrigin() == (0.0, 0.0, 0.0)
        vectors = vtk_to_numpy(image.GetPointData().GetVectors())
        assert image.GetPointData().GetVectors().GetName() == ("velocity" if name == "staggered" else "potential")
        want = source.grid(SHAPE, 0.25, STEP)
        for c in range(3):
            np.testing.assert_array_equal(vectors[:, c], want[c].reshape(-1))
        fields = image.GetFieldData()
        assert json.loads(fields.GetAbstractArray("pyperlin_layout").GetValue(0))["positions"] == positions
        assert json.loads(fields.GetAbstractArray("pyperlin_domain").GetValue(0))["bounds"] == [[0.0, TWO_PI]] * 3
        recipe = json.loads(fields.GetAbstractArray("pyperlin_parameters").GetValue(0))
        assert recipe["step"] == [STEP] * 3                       # the lattice grid stays in the recipe


def test_exr_headers_carry_the_layout_and_the_domain(tmp_path, queue):
    oiio = pytest.importorskip("OpenImageIO")
    for name, source, names, positions, _ in _outputs(_curl(queue))[:2]:
        pattern = tmp_path / f"{name}.####.exr"
        exr.write_slices(pattern, source, SHAPE, 0.0, STEP, progress=False, domain=(0, TWO_PI))
        found = oiio.ImageInput.open(str(tmp_path / f"{name}.0003.exr"))
        spec = found.spec()
        pixels = found.read_image(0, 0, 0, spec.nchannels, "float")
        found.close()
        layer = "velocity" if name == "staggered" else "potential"
        assert sorted(spec.channelnames) == [f"{layer}.{axis}" for axis in "XYZ"]
        assert spec.getattribute("pyperlin:layout") == "staggered"
        assert json.loads(spec.getattribute("pyperlin:positions")) == positions
        assert spec.getattribute("pyperlin:sliceDomainCoordinate") == pytest.approx(2 * TWO_PI / 4, rel=1e-7)
        assert list(spec.getattribute("pyperlin:domainSpacing")) == pytest.approx([TWO_PI / 16] * 2 + [TWO_PI / 4])
        want = source.grid(SHAPE, 0.0, STEP)[:, 2]
        for c, axis in enumerate("XYZ"):
            np.testing.assert_array_equal(pixels[..., list(spec.channelnames).index(f"{layer}.{axis}")], want[c])
        written = exr.write_slices(pattern, source, SHAPE, 0.0, STEP, progress=False, domain=(0, TWO_PI),
                                   resume=True)
        assert "(0 of 4 frames" in written.description                 # every frame kept
        with pytest.raises(ValueError, match="written with other noise, grid or components"):
            exr.write_slices(pattern, source, SHAPE, 0.0, STEP, progress=False, domain=(0, 1), resume=True)


def test_bad_domains_are_refused_by_name(tmp_path, queue):
    curl = _curl(queue)
    for domain, message in [((1, 0), r"domain\[0\] must have finite lo < hi"), ([(0, 1)] * 2, "one per axis"),
                            ((0, math.inf), "finite"), ("0..1", "domain must be"), ([(0, "a"), (0, 1), (0, 1)],
                                                                                     r"domain\[0\] must be")]:
        with pytest.raises((ValueError, TypeError), match=message):
            npy.write(tmp_path / "bad.npy", curl.staggered(), SHAPE, 0.0, STEP, progress=False, domain=domain)
    assert list(tmp_path.iterdir()) == []


def test_stores_of_the_earlier_layout_are_read_previewed_and_resumed(tmp_path, queue):
    """A curl store as earlier versions wrote it (the field in an array named noise, no component
    coordinate, no consolidated metadata), made here from a new one by undoing those three."""
    import shutil

    from pyperlin_cl.io import zarr as zarr_io
    from pyperlin_cl.io.volumes import open_volume

    curl = _curl(queue)
    path = tmp_path / "old.zarr"
    zarr_io.to_zarr(curl, path, SHAPE, 0.0, STEP, chunks=8, scheduler="sync", progress=False)
    (path / "velocity").rename(path / "noise")
    shutil.rmtree(path / "component")
    root = json.loads((path / "zarr.json").read_text())
    del root["consolidated_metadata"]
    root["attributes"]["ome"]["multiscales"][0]["datasets"][0]["path"] = "noise"
    (path / "zarr.json").write_text(json.dumps(root))
    for chunk in sorted((path / "noise" / "c" / "2").rglob("*"))[-2:]:    # two chunks of vz lost
        if chunk.is_file():
            chunk.unlink()
    want = curl.grid(SHAPE, 0.0, STEP)
    assert np.isnan(zarr_io.open_noise_array(path)[...]).any()
    volume = open_volume(path, component="vy")
    np.testing.assert_array_equal(volume.slice("z", 1), want[1, 1])
    result = zarr_io.to_zarr(curl, path, SHAPE, 0.0, STEP, resume=True, scheduler="sync", progress=False)
    assert 0 < result.chunks_written < result.chunks_total                # the rest kept
    np.testing.assert_array_equal(zarr_io.open_noise_array(path)[...], want, strict=True)
    assert (path / "noise").is_dir() and not (path / "velocity").exists()
