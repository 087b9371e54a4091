"""Fields in files: every writer stores every component of ``Noise.grid(..., derivatives=)`` and
``CurlNoise.grid``, read back by the readers people use (numpy, zarr and xarray, OpenImageIO,
VTK), bitwise where the format keeps the dtype, with the components named in the headers."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.io import exr, npy, npy_records
from pyperlin_cl.io.atomic import partial_files
from pyperlin_cl.io.errors import IncompleteOutput
from pyperlin_cl.io.channels import exr_channels

from faults import failing_launch

STEP = 0.3
ORIGIN = (0.1, -0.4, 0.7)

#: The component names and OpenEXR channels the files must carry, spelled out (the contract, not the code).
COMPONENTS = {
    (1, 2): ("value", "dx", "dy"),
    (1, 3): ("value", "dx", "dy", "dz"),
    (2, 2): ("value", "dx", "dy", "dxx", "dyy", "dxy"),
    (2, 3): ("value", "dx", "dy", "dz", "dxx", "dyy", "dzz", "dxy", "dxz", "dyz"),
}
CHANNELS = {
    ("value", "dx", "dy", "dz", "dxx", "dyy", "dzz", "dxy", "dxz", "dyz"):
        ("value", "gradient.X", "gradient.Y", "gradient.Z", "hessian.XX", "hessian.YY", "hessian.ZZ", "hessian.XY",
         "hessian.XZ", "hessian.YZ"),
    ("vx", "vy", "vz"): ("velocity.X", "velocity.Y", "velocity.Z"),
}

SOURCES = ["derivatives1", "derivatives2", "curl"]


def _source(kind: str, queue, dtype="float32"):
    """(the object the writer gets, its derivatives= keyword, the expected field on a grid)."""
    if kind == "curl":
        curl = pn.CurlNoise("improved", seed=5, octaves=2, period=4, dtype=dtype, device=queue, impl="direct")
        return curl, 0, lambda shape, origin, step: curl.grid(shape, origin, step)
    order = int(kind[-1])
    noise = pn.Noise("original", seed=2, octaves=2, fractal="turbulence", dtype=dtype, device=queue, impl="direct")
    return noise, order, lambda shape, origin, step: noise.grid(shape, origin, step, derivatives=order)


def _names(kind: str, dim: int) -> tuple[str, ...]:
    return ("vx", "vy", "vz")[:dim] if kind == "curl" else COMPONENTS[(int(kind[-1]), dim)]


def test_exr_channels_follow_openexr_layer_naming():
    for names, channels in CHANNELS.items():
        assert exr_channels(names) == channels
    assert exr_channels(("vx", "vy", "vz"), "rgb") == ("R", "G", "B")
    assert exr_channels(("value", "dx", "dy"), "rgb") == ("value", "R", "G")
    with pytest.raises(ValueError, match="vector_channels must be one of layers, rgb"):
        exr_channels(("vx",), "xyz")


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("kind", SOURCES)
@pytest.mark.parametrize("shape", [(7, 9), (5, 6, 7)], ids=["2d", "3d"])
def test_npy_holds_every_component_first_and_its_record_names_them(tmp_path, queue, fp64, kind, shape, dtype):
    if dtype == "float64" and not fp64:
        pytest.skip("the device has no float64")
    source, derivatives, expected = _source(kind, queue, dtype)
    path = tmp_path / "f.npy"
    npy.write(path, source, shape, ORIGIN[:len(shape)], STEP, derivatives=derivatives, progress=False)
    stored = np.load(path)
    names = _names(kind, len(shape))
    assert stored.shape == (len(names), *shape)
    np.testing.assert_array_equal(stored, expected(shape, ORIGIN[:len(shape)], STEP), strict=True)
    record = json.loads(npy_records.final_record_path(path).read_text())
    assert record["noise"]["components"] == list(names)
    assert record["noise"]["units"] == "per lattice unit"
    assert record["shape"] == [len(names), *shape]


def test_npy_components_are_streamed_in_slabs_of_bounded_size(tmp_path, queue, monkeypatch):
    """A grid larger than one slab: every slab's components come from one computation, each
    written where its volume lies (a small SLAB_BYTES makes many slabs)."""
    monkeypatch.setattr(npy_records, "SLAB_BYTES", 4 * 4 * 9 * 11)     # 1 z slice of 4 components
    noise = pn.Noise(seed=9, octaves=3, device=queue, impl="direct")
    calls = []
    real = pn.Noise.grid_region

    def grid_region(self, *args, **kwargs):
        calls.append(kwargs.get("derivatives"))
        return real(self, *args, **kwargs)

    monkeypatch.setattr(pn.Noise, "grid_region", grid_region)
    shape, path = (6, 9, 11), tmp_path / "f.npy"
    npy.write(path, noise, shape, 0.0, STEP, derivatives=1, progress=False)
    assert calls == [1] * 6                                               # one call per z slice, all components
    np.testing.assert_array_equal(np.load(path), noise.grid(shape, step=STEP, derivatives=1), strict=True)
    assert len(json.loads(npy_records.final_record_path(path).read_text())["slabs"]) == 4 * 6


def test_an_interrupted_component_npy_leaves_nothing_under_its_name_and_resumes(tmp_path, queue, monkeypatch):
    monkeypatch.setattr(npy_records, "SLAB_BYTES", 4 * 4 * 8 * 8)
    noise = pn.Noise(seed=4, device=queue, impl="direct")
    shape, path = (5, 8, 8), tmp_path / "g.npy"
    failing_launch(monkeypatch, at=3, error=KeyboardInterrupt)           # 2 of 5 slabs (of 4 components) done
    with pytest.raises(IncompleteOutput, match="the 8 of 20 slabs done are kept"):
        npy.write(path, noise, shape, 0.0, STEP, derivatives=1, progress=False)
    monkeypatch.undo()
    assert not path.exists() and len(partial_files(path)) == 1
    written = npy.write(path, noise, shape, 0.0, STEP, derivatives=1, resume=True, progress=False)
    assert "12 of 20 slabs this run, 8 kept" in written.description
    np.testing.assert_array_equal(np.load(path), noise.grid(shape, step=STEP, derivatives=1), strict=True)
    with pytest.raises(ValueError, match="was written with shape \\[4, 5, 8, 8\\], this run has \\[10, 5, 8, 8\\]"):
        npy.write(path, noise, shape, 0.0, STEP, derivatives=2, resume=True, progress=False)


@pytest.mark.parametrize("kind", SOURCES)
@pytest.mark.parametrize("layout", ["image", "sequence", "multipart"])
def test_exr_has_a_channel_per_component_read_back_by_openimageio(tmp_path, queue, kind, layout):
    oiio = pytest.importorskip("OpenImageIO")
    source, derivatives, expected = _source(kind, queue)
    shape = (6, 7) if layout == "image" else (3, 6, 7)
    name = {"image": "f.exr", "sequence": "f.####.exr", "multipart": "f.exr"}[layout]
    exr.write_slices(tmp_path / name, source, shape, ORIGIN[:len(shape)], STEP, derivatives=derivatives,
                     multipart=layout == "multipart", progress=False)
    want = expected(shape, ORIGIN[:len(shape)], STEP)
    names = _names(kind, len(shape))
    channels = exr_channels(names)
    images = [(tmp_path / name, 0)] if layout == "image" else (
        [(tmp_path / f"f.{k + 1:04d}.exr", 0) for k in range(3)] if layout == "sequence" else
        [(tmp_path / name, k) for k in range(3)])
    for index, (file, part) in enumerate(images):
        found = oiio.ImageInput.open(str(file))
        assert found.seek_subimage(part, 0)
        spec = found.spec()
        pixels = found.read_image(part, 0, 0, spec.nchannels, "float")
        found.close()
        assert sorted(spec.channelnames) == sorted(channels)
        assert spec.getattribute("pyperlin:components") == " ".join(names)
        assert spec.getattribute("pyperlin:channels") == " ".join(channels)
        assert spec.getattribute("pyperlin:units") == "per lattice unit"
        assert spec.getattribute("pyperlin:derivatives") == (1 if kind == "curl" else derivatives)
        recipe = json.loads(spec.getattribute("pyperlin:parameters"))
        assert recipe["noise"]["components"] == list(names)
        plane = want if layout == "image" else want[:, index]
        for c, channel in enumerate(channels):
            np.testing.assert_array_equal(pixels[..., list(spec.channelnames).index(channel)], plane[c])


def test_exr_rgb_puts_the_velocity_into_the_colour_channels(tmp_path, queue):
    oiio = pytest.importorskip("OpenImageIO")
    curl = pn.CurlNoise(seed=1, device=queue, impl="direct")
    exr.write_slices(tmp_path / "v.exr", curl, (8, 9), 0.0, STEP, vector_channels="rgb", progress=False)
    found = oiio.ImageInput.open(str(tmp_path / "v.exr"))
    spec = found.spec()
    pixels = found.read_image(0, 0, 0, spec.nchannels, "float")
    found.close()
    assert tuple(spec.channelnames) == ("R", "G")
    expected = curl.grid((8, 9), 0.0, STEP)
    np.testing.assert_array_equal(pixels[..., 0], expected[0])
    np.testing.assert_array_equal(pixels[..., 1], expected[1])


def test_exr_refuses_a_single_channel_name_for_fields(tmp_path, queue):
    noise = pn.Noise(device=queue, impl="direct")
    with pytest.raises(ValueError, match="channel='R' names the channel of one value"):
        exr.write_slices(tmp_path / "f.exr", noise, (4, 4), derivatives=1, channel="R", progress=False)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("kind", SOURCES)
@pytest.mark.parametrize("shape", [(5, 6), (4, 5, 6)], ids=["2d", "3d"])
def test_zarr_has_a_leading_component_axis_that_xarray_opens(tmp_path, queue, kind, shape):
    zarr = pytest.importorskip("zarr")
    xarray = pytest.importorskip("xarray")
    from pyperlin_cl.io import zarr as zarr_io

    source, derivatives, expected = _source(kind, queue)
    path = tmp_path / "f.zarr"
    zarr_io.to_zarr(source, path, shape, ORIGIN[:len(shape)], STEP, chunks=3, derivatives=derivatives,
                    scheduler="sync", progress=False)
    names = _names(kind, len(shape))
    variable = {"derivatives1": "gradient", "derivatives2": "hessian", "curl": "velocity"}[kind]   # named by its field
    group = zarr.open_group(str(path), mode="r")
    assert "noise" not in group
    array = group[variable]
    assert array.shape == (len(names), *shape) and array.chunks == (1, *[min(3, n) for n in shape])
    assert array.metadata.dimension_names == ("component", *("z", "y", "x")[-len(shape):])
    assert dict(array.attrs)["components"] == list(names)
    assert dict(array.attrs)["pyperlin_cl"]["components"] == list(names)
    axes = dict(group.attrs)["ome"]["multiscales"][0]["axes"]
    assert axes[0] == {"name": "c", "type": "channel"} and [a["type"] for a in axes[1:]] == ["space"] * len(shape)
    transforms = dict(group.attrs)["ome"]["multiscales"][0]["datasets"][0]["coordinateTransformations"]
    assert all(len(t.get("scale", t.get("translation"))) == len(shape) + 1 for t in transforms)
    want = expected(shape, ORIGIN[:len(shape)], STEP)
    np.testing.assert_array_equal(array[...], want, strict=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")                   # xarray's default open: consolidated metadata, no warning
        dataset = xarray.open_zarr(str(path))
    assert list(dataset.data_vars) == [variable]
    assert dataset[variable].dims == ("component", *("z", "y", "x")[-len(shape):])
    assert list(dataset["component"].values) == list(names)
    np.testing.assert_array_equal(dataset["x"].values, ORIGIN[0] + np.arange(shape[-1]) * STEP)
    np.testing.assert_array_equal(dataset[variable].values, want)
    for c, name in enumerate(names):                     # each component by its label
        np.testing.assert_array_equal(dataset[variable].sel(component=name).values, want[c])
    assert dataset[variable].attrs["pyperlin_cl"]["complete"] is True


def test_curl_to_dask_and_a_resumed_curl_store(tmp_path, queue):
    pytest.importorskip("zarr")
    from pyperlin_cl.io import zarr as zarr_io

    curl = pn.CurlNoise("improved", seed=7, octaves=2, device=queue, impl="direct")
    shape = (4, 5, 6)
    lazy = curl.to_dask(shape, 0.2, STEP, chunks=(2, 5, 4))
    assert lazy.shape == (3, *shape) and lazy.chunks == ((1, 1, 1), (2, 2), (5,), (4, 2))
    np.testing.assert_array_equal(lazy.compute(scheduler="sync"), curl.grid(shape, 0.2, STEP), strict=True)
    path = tmp_path / "v.zarr"
    curl.to_zarr(path, shape, 0.2, STEP, chunks=2, scheduler="sync", progress=False)
    chunk = sorted(p for p in (path / "velocity").rglob("*") if p.is_file() and p.name != "zarr.json")[-1]
    chunk.write_bytes(chunk.read_bytes()[:-3])                     # one component chunk damaged
    result = zarr_io.to_zarr(curl, path, shape, 0.2, STEP, resume=True, scheduler="sync", progress=False)
    assert result.chunks_repaired == 1
    np.testing.assert_array_equal(zarr_io.open_noise_array(path)[...], curl.grid(shape, 0.2, STEP), strict=True)


@pytest.mark.parametrize("kind", SOURCES)
@pytest.mark.parametrize("shape", [(5, 6), (4, 5, 6)], ids=["2d", "3d"])
def test_vti_has_named_arrays_and_a_vector_for_paraview(tmp_path, queue, kind, shape):
    pytest.importorskip("vtkmodules")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader

    from pyperlin_cl.io import vti

    source, derivatives, expected = _source(kind, queue)
    path = tmp_path / "f.vti"
    vti.write(path, source, shape, ORIGIN[:len(shape)], STEP, derivatives=derivatives, progress=False)
    reader = vtkXMLImageDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    data = reader.GetOutput().GetPointData()
    want = expected(shape, ORIGIN[:len(shape)], STEP)
    names = _names(kind, len(shape))
    vector_name = "velocity" if kind == "curl" else "gradient"
    vectors = vtk_to_numpy(data.GetVectors())
    assert data.GetVectors().GetName() == vector_name and vectors.shape == (int(np.prod(shape)), 3)
    first = 0 if kind == "curl" else 1
    for axis in range(len(shape)):
        np.testing.assert_array_equal(vectors[:, axis], want[first + axis].reshape(-1))
    if len(shape) == 2:
        assert not vectors[:, 2].any()                             # VTK vectors have 3 components: z = 0
    if kind != "curl":
        assert data.GetScalars().GetName() == "value"
        np.testing.assert_array_equal(vtk_to_numpy(data.GetArray("value")), want[0].reshape(-1))
        for index, name in enumerate(names[1 + len(shape):], start=1 + len(shape)):
            np.testing.assert_array_equal(vtk_to_numpy(data.GetArray(name)), want[index].reshape(-1))
    field = reader.GetOutput().GetFieldData()
    assert field.GetAbstractArray("pyperlin_components").GetValue(0) == " ".join(names)


def test_writers_refuse_curl_on_a_1d_grid_and_derivatives_with_curl(tmp_path, queue):
    curl = pn.CurlNoise(device=queue, impl="direct")
    with pytest.raises(ValueError, match="curl noise is a 2D or 3D field"):
        npy.write(tmp_path / "a.npy", curl, (8,), progress=False)
    with pytest.raises(ValueError, match="derivatives must be 0 for a CurlNoise"):
        npy.write(tmp_path / "a.npy", curl, (4, 8), derivatives=1, progress=False)
    with pytest.raises(ValueError, match="derivatives must be 0 .* got 3"):
        npy.write(tmp_path / "a.npy", pn.Noise(device=queue), (4, 8), derivatives=3, progress=False)
    assert list(tmp_path.iterdir()) == []


def test_an_interrupted_field_sequence_leaves_only_complete_frames(tmp_path, queue, monkeypatch):
    noise = pn.Noise(seed=3, device=queue, impl="direct")
    shape = (3, 6, 7)
    failing_launch(monkeypatch, at=2, error=KeyboardInterrupt)              # during the second frame
    with pytest.raises(IncompleteOutput, match=r"after writing 1 of 3 frames; .* is missing frames 2-3"):
        exr.write_slices(tmp_path / "f.####.exr", noise, shape, 0.0, STEP, derivatives=1, progress=False)
    monkeypatch.undo()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.0001.exr"]     # no temporary file left
    (part,) = exr.read_parts(tmp_path / "f.0001.exr")
    expected = noise.grid(shape, 0.0, STEP, derivatives=1)
    np.testing.assert_array_equal(part.channels["gradient.Y"], expected[2, 0])
    written = exr.write_slices(tmp_path / "f.####.exr", noise, shape, 0.0, STEP, derivatives=1, resume=True,
                               progress=False)
    assert "2 of 3 frames" in written.description
    for index in range(3):
        (part,) = exr.read_parts(tmp_path / f"f.{index + 1:04d}.exr")
        for c, channel in enumerate(("value", "gradient.X", "gradient.Y", "gradient.Z")):
            np.testing.assert_array_equal(part.channels[channel], expected[c, index])
    with pytest.raises(ValueError, match="f.0001.exr was written with other noise, grid or components"):
        exr.write_slices(tmp_path / "f.####.exr", noise, shape, 0.0, STEP, derivatives=2, resume=True,
                         progress=False)


def test_a_resumed_field_sequence_writes_a_damaged_frame_again(tmp_path, queue):
    curl = pn.CurlNoise(seed=2, device=queue, impl="direct")
    shape = (3, 6, 7)
    exr.write_slices(tmp_path / "v.####.exr", curl, shape, 0.0, STEP, progress=False)
    damaged = tmp_path / "v.0002.exr"
    damaged.write_bytes(damaged.read_bytes()[:-40])
    written = exr.write_slices(tmp_path / "v.####.exr", curl, shape, 0.0, STEP, resume=True, progress=False)
    assert "1 of 3 frames" in written.description
    (part,) = exr.read_parts(damaged)
    np.testing.assert_array_equal(part.channels["velocity.Z"], curl.grid(shape, 0.0, STEP)[2, 1])
