"""Zarr stores open in the readers people use: xarray (with coordinates), OME-Zarr readers (napari's), and
zarr store objects; stores of the earlier bare-array layout are still read, and not resumed."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import zarr
import zarr.storage

import pyperlin_cl as pn
from pyperlin_cl.io import dask as dask_io
from pyperlin_cl.io import zarr as zarr_io

xr = pytest.importorskip("xarray")   # in the test extra; skipped only where the extra is not installed

ORIGIN = (0.25, -1.5, 3.125)            # x, y, z
STEP = (0.1, 0.15, 0.2)                 # steps that are not binary fractions
SHAPES = {1: (11,), 2: (5, 7), 3: (4, 5, 6)}
NAMES = {1: ("x",), 2: ("y", "x"), 3: ("z", "y", "x")}


def _write(noise, store, dim, **options):
    origin, step = ORIGIN[:dim], STEP[:dim]
    noise.to_zarr(store, SHAPES[dim], origin, step, chunks=2, scheduler="sync", progress=False, **options)
    return noise.grid(SHAPES[dim], origin=origin, step=step)


def _expected_coordinate(name: str, dim: int) -> np.ndarray:
    """origin + i * step along the axis ``name``, in float64 (the kernels' sum), formed here one by one."""
    xyz = "xyz".index(name)
    count = SHAPES[dim][NAMES[dim].index(name)]
    return np.array([ORIGIN[xyz] + i * STEP[xyz] for i in range(count)])


CASES = [("improved", dim, dtype) for dim in (1, 2, 3) for dtype in ("float32", "float64")] + [("original", 3, "float32")]


@pytest.mark.parametrize("variant, dim, dtype", CASES, ids=lambda v: str(v))
def test_xarray_opens_the_store_with_coordinates(tmp_path, variant, dim, dtype):
    noise = pn.Noise(variant, octaves=2, dtype=dtype)
    path = tmp_path / "v.zarr"
    expected = _write(noise, path, dim)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # no fallback warning with consolidated=False
        dataset = xr.open_zarr(path, consolidated=False)
    data = dataset["noise"]
    assert data.dims == NAMES[dim] and data.dtype == np.dtype(dtype)
    np.testing.assert_array_equal(data.values, expected)
    for name in NAMES[dim]:
        np.testing.assert_array_equal(dataset[name].values, _expected_coordinate(name, dim))
        assert dataset[name].attrs["units"] == "lattice cells"
    recorded = data.attrs["pyperlin_cl"]
    assert recorded["complete"] is True and recorded["shape"] == list(SHAPES[dim])
    assert pn.Noise.from_parameters(recorded["noise"]).parameters() == noise.parameters()
    # one sample picked by coordinate, as xarray users do
    point = {name: dataset[name].values[-1] for name in NAMES[dim]}
    assert float(data.sel(point).values) == expected[(-1,) * dim]


def test_xarray_opens_it_with_its_defaults_too(tmp_path):
    path = tmp_path / "v.zarr"
    expected = _write(pn.Noise(), path, 3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # "no consolidated metadata": Zarr v3 defines none
        np.testing.assert_array_equal(xr.open_zarr(path)["noise"].values, expected)


@pytest.mark.parametrize("dim", [2, 3])
def test_ome_zarr_readers_find_one_scale_level(tmp_path, dim):
    reader = pytest.importorskip("ome_zarr.reader")
    parse_url = pytest.importorskip("ome_zarr.io").parse_url
    path = tmp_path / "v.zarr"
    expected = _write(pn.Noise(seed=3), path, dim)
    nodes = list(reader.Reader(parse_url(str(path)))())
    assert nodes, "the OME-Zarr reader found no image"
    image = nodes[0]
    assert len(image.data) == 1
    np.testing.assert_array_equal(np.asarray(image.data[0]), expected)
    assert [axis["name"] for axis in image.metadata["axes"]] == list(NAMES[dim])
    (transforms,) = image.metadata["coordinateTransformations"]
    by_type = {t["type"]: t for t in transforms}
    assert by_type["scale"]["scale"] == list(reversed(STEP[:dim]))
    assert by_type["translation"]["translation"] == list(reversed(ORIGIN[:dim]))


def test_the_group_metadata_validates_as_ome_ngff_05(tmp_path):
    image_model = pytest.importorskip("ome_zarr_models.v05.image")
    path = tmp_path / "v.zarr"
    _write(pn.Noise(), path, 3)
    image = image_model.Image.from_zarr(zarr.open_group(str(path), mode="r"))
    assert image.attributes.ome.version == "0.5"


@pytest.mark.parametrize("kind", ["memory", "local"])
def test_to_zarr_takes_store_objects_and_resumes_in_them(tmp_path, kind):
    store = zarr.storage.MemoryStore() if kind == "memory" else zarr.storage.LocalStore(str(tmp_path / "s.zarr"))
    noise = pn.Noise(seed=4)
    expected = _write(noise, store, 3)
    np.testing.assert_array_equal(zarr_io.open_noise_array(store)[...], expected)
    np.testing.assert_array_equal(xr.open_zarr(store, consolidated=False)["noise"].values, expected)
    assert zarr_io.missing_chunks(store) == []
    again = noise.to_zarr(store, SHAPES[3], ORIGIN, STEP, chunks=2, resume=True, scheduler="threads",
                          progress=False)
    assert again.chunks_written == 0 and again.chunks_total == 2 * 3 * 3
    with pytest.raises(FileExistsError, match="exists"):
        _write(noise, store, 3)
    if kind == "local":
        assert again.path == tmp_path / "s.zarr"


def test_a_store_object_that_is_not_a_store_is_a_type_error(tmp_path):
    with pytest.raises(TypeError, match="zarr store object"):
        pn.Noise().to_zarr({"not": "a store"}, (2, 2), progress=False)


def _bare_array_store(path, noise, shape):
    """A store in the layout of earlier versions: one array at the root (built here by hand)."""
    values = noise.grid(shape, step=1 / 32)
    array = zarr.create_array(store=str(path), shape=shape, chunks=(2,) * len(shape), dtype="float32",
                              fill_value=np.nan, dimension_names=NAMES[len(shape)],
                              attributes={"pyperlin_cl": {"noise": noise.parameters(), "complete": True}})
    array[...] = values
    return values


def test_bare_array_stores_of_earlier_versions_are_read_and_not_resumed(tmp_path):
    noise, path = pn.Noise(), tmp_path / "old.zarr"
    values = _bare_array_store(path, noise, (4, 4, 4))
    np.testing.assert_array_equal(zarr_io.open_noise_array(path)[...], values)
    slices = dict(dask_io.iter_slices(zarr_io.open_noise_array(path), axis=0))
    np.testing.assert_array_equal(slices[3], values[3])
    with pytest.raises(ValueError, match="bare Zarr array .* use overwrite=True"):
        noise.to_zarr(path, (4, 4, 4), step=1 / 32, resume=True, scheduler="sync", progress=False)
    noise.to_zarr(path, (4, 4, 4), step=1 / 32, overwrite=True, chunks=2, scheduler="sync", progress=False)
    assert isinstance(zarr.open(str(path), mode="r"), zarr.Group)
    assert not (path / "c").exists()                    # the old array's chunks are gone
    np.testing.assert_array_equal(xr.open_zarr(path, consolidated=False)["noise"].values, values)


def test_iter_slices_reads_the_group(tmp_path):
    path = tmp_path / "v.zarr"
    expected = _write(pn.Noise(), path, 3)
    group = zarr.open_group(str(path), mode="r")
    for index, plane in dask_io.iter_slices(group, axis=2):
        np.testing.assert_array_equal(plane, expected[:, :, index])


def test_a_group_without_the_noise_array_is_not_resumed_or_read(tmp_path):
    path = tmp_path / "other.zarr"
    zarr.create_group(store=str(path)).create_array("data", shape=(2,), dtype="float32")
    with pytest.raises(ValueError, match="without a field array"):
        pn.Noise().to_zarr(path, (2,), resume=True, scheduler="sync", progress=False)
    with pytest.raises(ValueError, match="none of the arrays noise, gradient"):
        zarr_io.open_noise_array(path)


def test_volumes_for_previews_read_both_layouts_a_slice_at_a_time(tmp_path):
    from pyperlin_cl.io.volumes import open_volume

    path, old = tmp_path / "v.zarr", tmp_path / "old.zarr"
    expected = _write(pn.Noise(), path, 3)
    for store, values in ((path, expected), (old, _bare_array_store(old, pn.Noise(), (4, 4, 4)))):
        volume = open_volume(store)
        assert volume.shape == values.shape
        np.testing.assert_array_equal(volume.slice("z", 2), values[2])
        np.testing.assert_array_equal(volume.slice("x", 1), values[:, :, 1])


def test_preview_draws_a_slice_of_a_store(tmp_path):
    from pyperlin_cl.cli import main

    path = tmp_path / "v.zarr"
    _write(pn.Noise(), path, 3)
    assert main(["preview", str(path), "--quiet", "--output", str(tmp_path / "v.png")]) == 0
    assert (tmp_path / "v.png").stat().st_size > 0
