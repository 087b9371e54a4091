"""Chunked volumes: Dask arrays and Zarr stores of noise equal Noise.grid bit for bit.

The expected values always come from ``Noise.grid`` on the whole volume in this process;
the distributed tests run on a real LocalCluster of two worker processes.
"""

from __future__ import annotations

import json
import pickle

import sys

import dask.array as da
import numpy as np
import pytest
import zarr
from distributed import Client, LocalCluster

import pyperlin_cl as pn
from pyperlin_cl import cli
from pyperlin_cl.io import dask as dask_io
from pyperlin_cl.io import zarr as zarr_io
from pyperlin_cl.io.zarr import open_noise_array
from pyperlin_cl.variants import ALL_VARIANTS

# Origins and steps whose float64 sums round differently when a block's origin is shifted.
ORIGIN = (0.3, -7.1, 1000.0)
STEP = (0.037, 0.1, 1 / 3)
SHAPES = {1: (53,), 2: (17, 23), 3: (11, 13, 15)}
CHUNKS = {1: (10,), 2: (5, 7), 3: (4, 5, 6)}          # none of these divide the shape


def _axes(dim):
    return ORIGIN[:dim], STEP[:dim]


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster:
        with Client(cluster) as c:
            yield c


def _worker_builds(client) -> dict:
    return client.run(lambda: dask_io.WORKER_NOISE.builds)


def _chunk_files(path):
    return {p.relative_to(path): (p.stat().st_ino, p.stat().st_mtime_ns)
            for p in (path / "noise" / "c").rglob("*") if p.is_file()}


# --- blocks are computed by global index -------------------------------------------------

@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_grid_region_equals_grid(variant, dim, dtype):
    noise = pn.Noise(variant, dtype=dtype, octaves=2)
    shape = SHAPES[dim]
    origin, step = _axes(dim)
    whole = noise.grid(shape, origin, step)
    regions = [tuple(slice(n // 3, n - 1) for n in shape), tuple(slice(0, n) for n in shape),
               tuple(slice(n - 1, n) for n in shape), tuple(slice(2, 2) for _ in shape)]
    for region in regions:
        part = noise.grid_region(shape, region, origin, step)
        assert part.dtype == whole.dtype
        np.testing.assert_array_equal(part, whole[region], strict=True)


def test_shifted_origin_would_not_be_bitwise():
    # Shows the block tests can fail: a block computed from a shifted origin rounds differently.
    noise = pn.Noise("improved", dtype="float64")
    shape, region = (9, 10, 11), (slice(2, 7), slice(3, 10), slice(5, 11))
    whole = noise.grid(shape, ORIGIN, STEP)
    shifted = tuple(o + r.start * s for o, r, s in zip(ORIGIN, reversed(region), STEP))
    naive = noise.grid((5, 7, 6), origin=shifted, step=STEP)
    assert not np.array_equal(naive, whole[region])
    np.testing.assert_array_equal(noise.grid_region(shape, region, ORIGIN, STEP), whole[region])


@pytest.mark.parametrize("region, error, words", [
    ((slice(0, 3),), ValueError, "2 slices"),
    ((slice(0, 3), slice(0, 12)), ValueError, "within 0:11"),
    ((slice(0, 3), slice(0, 4, 2)), ValueError, "step 1"),
    ((slice(0, 3), 4), TypeError, "region[1] must be a slice"),
    ("x", TypeError, "region must be a tuple"),
])
def test_grid_region_rejects_bad_regions(region, error, words):
    with pytest.raises(error) as info:
        pn.Noise().grid_region((10, 11), region)
    assert words in str(info.value)


@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_to_dask_blocks_equal_grid(variant, dim, dtype):
    noise = pn.Noise(variant, dtype=dtype, seed=11, period=(5, 7, 9))
    shape = SHAPES[dim]
    origin, step = _axes(dim)
    volume = noise.to_dask(shape, origin, step, chunks=CHUNKS[dim])
    assert volume.shape == shape and volume.dtype == noise.dtype
    assert volume.chunks == da.core.normalize_chunks(CHUNKS[dim], shape)
    whole = noise.grid(shape, origin, step)
    np.testing.assert_array_equal(volume.compute(scheduler="sync"), whole, strict=True)
    last = tuple(n - 1 for n in volume.numblocks)        # the clipped edge block alone
    region = tuple(slice(sum(c[:-1]), n) for c, n in zip(volume.chunks, shape))
    np.testing.assert_array_equal(volume.blocks[last].compute(scheduler="sync"), whole[region])


def test_to_dask_threads_share_one_noise():
    noise = pn.Noise("improved", octaves=3)
    shape = (24, 20, 36)
    volume = noise.to_dask(shape, ORIGIN, STEP, chunks=(5, 4, 7))
    np.testing.assert_array_equal(volume.compute(scheduler="threads", num_workers=4),
                                  noise.grid(shape, ORIGIN, STEP))


def test_to_dask_rejects_bad_chunks():
    with pytest.raises(ValueError, match="chunks"):
        pn.Noise().to_dask((10, 10), chunks=(3, 3, 3))


# --- what a task carries, and the per-process cache ------------------------------------------

def test_source_pickles_parameters_not_a_context():
    noise = pn.Noise("original", seed=5, octaves=2)
    source = dask_io.NoiseSource(noise)
    assert source.noise() is noise                        # in-process: the user's own object
    payload = pickle.dumps(source)
    assert len(payload) < 4096
    cache = dask_io.WORKER_NOISE
    cache.clear()
    copy = pickle.loads(payload)
    rebuilt = copy.noise()
    assert rebuilt is not noise and rebuilt is copy.noise() and len(cache) == 1
    np.testing.assert_array_equal(rebuilt.grid((8, 9), ORIGIN[:2], STEP[:2]), noise.grid((8, 9), ORIGIN[:2], STEP[:2]))
    dask_io.clear_worker_noise_cache()
    assert len(cache) == 0


def test_noise_cache_reuses_and_evicts():
    cache = dask_io.NoiseCache(maxsize=2)
    a = pn.Noise(seed=1).parameters()
    first = cache.get(a, kind=pn.Noise)
    assert cache.get(dict(a), kind=pn.Noise) is first and cache.builds == 1
    cache.get(pn.Noise(seed=2).parameters(), kind=pn.Noise)
    cache.get(pn.Noise(seed=3).parameters(), kind=pn.Noise)
    assert len(cache) == 2 and cache.builds == 3
    assert cache.get(a, kind=pn.Noise) is not first                      # evicted, rebuilt
    cache.clear()
    assert len(cache) == 0


# --- on a cluster of two worker processes --------------------------------------------------------

def test_to_dask_on_cluster_builds_once_per_worker(client):
    noise = pn.Noise("improved", seed=101, octaves=2)
    shape = (11, 13, 15)
    volume = noise.to_dask(shape, ORIGIN, STEP, chunks=(3, 4, 5))        # 4*4*3 = 48 blocks
    before = _worker_builds(client)
    np.testing.assert_array_equal(client.compute(volume).result(), noise.grid(shape, ORIGIN, STEP))
    np.testing.assert_array_equal(client.compute(volume + 0).result(), noise.grid(shape, ORIGIN, STEP))
    after = _worker_builds(client)
    built = {w: after[w] - before.get(w, 0) for w in after}
    assert sum(built.values()) >= 1 and all(b <= 1 for b in built.values()), built


@pytest.mark.parametrize("shape, chunks", [((12, 10, 14), (4, 5, 7)), ((11, 13, 15), (4, 5, 6)),
                                           ((29, 31), (8, 9))])
def test_to_zarr_on_cluster_reads_back_equal(client, tmp_path, shape, chunks):
    noise = pn.Noise("original", seed=7, octaves=3, gain=0.6)
    origin, step = _axes(len(shape))
    path = tmp_path / "vol.zarr"
    before = _worker_builds(client)
    result = noise.to_zarr(path, shape, origin, step, chunks=chunks, progress=False)   # the active client
    assert sum(_worker_builds(client).values()) >= sum(before.values())
    array = open_noise_array(path, mode="r")
    assert json.loads((path / "zarr.json").read_text())["zarr_format"] == 3
    assert array.chunks == chunks and result.chunks_written == result.chunks_total == int(
        np.prod([-(-n // c) for n, c in zip(shape, chunks)]))
    whole = noise.grid(shape, origin, step)
    np.testing.assert_array_equal(array[...], whole, strict=True)
    recorded = array.attrs["pyperlin_cl"]
    assert recorded["complete"] is True
    assert recorded["shape"] == list(shape) and recorded["origin"] == list(origin) and recorded["step"] == list(step)
    assert recorded["noise"] == json.loads(json.dumps(noise.parameters()))
    again = pn.Noise.from_parameters(recorded["noise"])
    np.testing.assert_array_equal(again.grid(recorded["shape"], recorded["origin"], recorded["step"]), whole)


def test_to_zarr_uses_active_client(client, tmp_path):
    noise = pn.Noise("improved", seed=202)              # parameters no worker has seen yet
    before = _worker_builds(client)
    noise.to_zarr(tmp_path / "v.zarr", (6, 7, 8), chunks=3, progress=False)
    assert sum(_worker_builds(client).values()) > sum(before.values())


def test_resume_on_cluster_writes_only_missing_chunks(client, tmp_path):
    noise = pn.Noise("improved", seed=7, octaves=2)
    shape, chunks = (11, 13, 15), (4, 5, 6)
    path = tmp_path / "vol.zarr"
    noise.to_zarr(path, shape, ORIGIN, STEP, chunks=chunks, scheduler=client, progress=False)
    files = _chunk_files(path)
    assert len(files) == 27
    removed = sorted(files)[::7]
    for key in removed:                                    # the state of an interrupted write
        (path / key).unlink()
    (path / removed[0]).with_suffix(".0123abcd.partial").write_bytes(b"torn")
    array = open_noise_array(path, mode="r+")
    array.update_attributes({"pyperlin_cl": {**array.attrs["pyperlin_cl"], "complete": False}})
    assert np.isnan(array[...]).any()                      # unwritten chunks read as NaN

    result = noise.to_zarr(path, shape, ORIGIN, STEP, resume=True, scheduler=client, progress=False)
    assert (result.chunks_written, result.chunks_total) == (len(removed), 27)
    now = _chunk_files(path)
    assert set(now) == set(files)
    for key, stamp in files.items():
        if key in removed:
            assert now[key] != stamp
        else:
            assert now[key] == stamp, f"chunk {key} was rewritten"
    assert not list(path.rglob("*.partial"))
    array = open_noise_array(path, mode="r")
    assert array.attrs["pyperlin_cl"]["complete"] is True
    np.testing.assert_array_equal(array[...], noise.grid(shape, ORIGIN, STEP))


def test_cli_writes_zarr_on_cluster_address(client, tmp_path, capsys):
    path = tmp_path / "cli.zarr"
    argv = ["generate", "--shape", "9", "10", "11", "--seed", "3", "--output", str(path), "--chunks", "4",
            "--scheduler", client.scheduler.address]
    assert cli.main(argv) == 0
    np.testing.assert_array_equal(open_noise_array(path, mode="r")[...],
                                  pn.Noise(seed=3).grid((9, 10, 11), step=1 / 32))
    assert "27 of 27 chunks" in capsys.readouterr().out


# --- resuming after a real failure, on the local scheduler -------------------------------------------

def test_resume_after_failure_computes_only_missing_chunks(tmp_path, monkeypatch):
    noise = pn.Noise("improved", octaves=2)
    shape, chunks = (10, 9, 8), (3, 4, 5)                  # 4 * 3 * 2 = 24 chunks
    path = tmp_path / "vol.zarr"
    original = pn.Noise.grid_region
    calls = []

    def failing(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 6:
            raise RuntimeError("device lost")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(pn.Noise, "grid_region", failing)
    with pytest.raises(RuntimeError, match="device lost"):
        noise.to_zarr(path, shape, ORIGIN, STEP, chunks=chunks, scheduler="sync", progress=False)
    assert len(zarr_io.missing_chunks(path)) == 24 - 5
    assert open_noise_array(path, mode="r").attrs["pyperlin_cl"]["complete"] is False
    with pytest.raises(FileExistsError, match="resume"):
        noise.to_zarr(path, shape, ORIGIN, STEP, chunks=chunks, scheduler="sync", progress=False)

    def counting(self, *args, **kwargs):
        calls.append(1)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(pn.Noise, "grid_region", counting)
    calls.clear()
    result = noise.to_zarr(path, shape, ORIGIN, STEP, resume=True, scheduler="sync", progress=False)
    assert len(calls) == result.chunks_written == 24 - 5
    np.testing.assert_array_equal(result.open()[...], noise.grid(shape, ORIGIN, STEP))
    calls.clear()
    assert noise.to_zarr(path, shape, ORIGIN, STEP, resume=True, scheduler="sync", progress=False).chunks_written == 0
    assert not calls


@pytest.mark.parametrize("change, words", [
    (dict(seed=8), "seed"), (dict(step=0.5), "step"), (dict(origin=1.0), "origin"),
    (dict(shape=(10, 9, 9)), "shape"), (dict(chunks=(3, 3, 3)), "chunks"), (dict(octaves=3), "octaves"),
    (dict(compressor="none"), "compressed"), (dict(dtype="float64"), "dtype"),
])
def test_resume_refuses_a_different_volume(tmp_path, change, words):
    path = tmp_path / "vol.zarr"
    base = dict(seed=7, octaves=2, dtype="float32")
    pn.Noise(**base).to_zarr(path, (10, 9, 8), 0.25, 0.125, chunks=(3, 4, 5), scheduler="sync", progress=False)
    noise_args = {**base, **{k: v for k, v in change.items() if k in base}}
    grid = dict(shape=(10, 9, 8), origin=0.25, step=0.125)
    grid.update({k: v for k, v in change.items() if k in grid})
    extra = {k: v for k, v in change.items() if k in ("chunks", "compressor")}
    with pytest.raises(ValueError, match=words):
        pn.Noise(**noise_args).to_zarr(path, grid["shape"], grid["origin"], grid["step"], resume=True,
                                       scheduler="sync", progress=False, **extra)


# --- bad input ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, error, words", [
    (dict(chunks=(4, 4)), ValueError, "chunks must have 3"),
    (dict(chunks=((4, 4, 2), 5, 5)), ValueError, "regular"),
    (dict(chunks=0), ValueError, "chunks[0]"),
    (dict(chunks="big"), TypeError, "chunks"),
    (dict(compressor="lzma"), ValueError, "compressor must be one of"),
    (dict(compressor=3), TypeError, "compressor"),
    (dict(scheduler=3.5), TypeError, "scheduler"),
    (dict(resume=True, overwrite=True), ValueError, "give either resume=True or overwrite=True, not both"),
])
def test_bad_arguments_leave_no_store(tmp_path, kwargs, error, words):
    path = tmp_path / "vol.zarr"
    with pytest.raises(error) as info:
        pn.Noise().to_zarr(path, (10, 10, 10), progress=False, **kwargs)
    assert words in str(info.value)
    assert not path.exists()


def test_store_target_checks(tmp_path):
    noise = pn.Noise()
    (tmp_path / "a-file").write_text("x")
    with pytest.raises(NotADirectoryError, match="cannot create folder .*a-file is a file"):
        noise.to_zarr(tmp_path / "a-file" / "v.zarr", (4, 4), scheduler="sync", progress=False)
    nested = noise.to_zarr(tmp_path / "no" / "such" / "v.zarr", (4, 4), scheduler="sync", progress=False)
    np.testing.assert_array_equal(nested.open()[...], noise.grid((4, 4)))
    other = tmp_path / "data"
    other.mkdir()
    (other / "keep.txt").write_text("precious")
    for flags in (dict(overwrite=True), dict(resume=True), {}):
        with pytest.raises(FileExistsError, match="not a Zarr store"):
            noise.to_zarr(other, (4, 4), scheduler="sync", progress=False, **flags)
    assert (other / "keep.txt").read_text() == "precious"
    with pytest.raises(TypeError, match="store must be a path"):
        noise.to_zarr({}, (4, 4))
    path = tmp_path / "v.zarr"
    noise.to_zarr(path, (4, 4), scheduler="sync", progress=False)
    replaced = pn.Noise(seed=1).to_zarr(path, (5, 6), overwrite=True, scheduler="sync", progress=False)
    np.testing.assert_array_equal(replaced.open()[...], pn.Noise(seed=1).grid((5, 6)))


@pytest.mark.parametrize("compressor", zarr_io.COMPRESSORS)
def test_compressors_round_trip(tmp_path, compressor):
    noise = pn.Noise("original", dtype="float64", octaves=2)
    path = tmp_path / "v.zarr"
    result = noise.to_zarr(path, (9, 10, 11), ORIGIN, STEP, chunks=4, compressor=compressor,
                           scheduler="threads", progress=False)
    array = result.open()
    names = [type(codec).__name__ for codec in array.compressors]      # the compressor, then a checksum
    assert len(names) == (1 if compressor == "none" else 2) and names[-1] == "Crc32cCodec"
    np.testing.assert_array_equal(array[...], noise.grid((9, 10, 11), ORIGIN, STEP))


def test_progress_bar_counts_chunks_on_a_terminal(tmp_path, monkeypatch):
    import io

    from pyperlin_cl.io import progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    bars = []

    def recording_bar(*args, **kwargs):
        bars.append(progress.progress_bar(*args, **kwargs))
        return bars[-1]

    monkeypatch.setattr(progress, "SHOW_AFTER_SECONDS", 0.0)
    monkeypatch.setattr(sys, "stderr", Terminal())
    monkeypatch.setattr(zarr_io, "progress_bar", recording_bar)
    pn.Noise().to_zarr(tmp_path / "v.zarr", (6, 6, 6), chunks=(2, 3, 6), scheduler="sync")
    (bar,) = bars
    assert bar.total == 6 and bar.n == 6
    assert "chunks" in sys.stderr.getvalue()  # it was drawn (a disabled bar writes nothing)


def test_progress_bar_is_silent_off_a_terminal(tmp_path, capsys):
    pn.Noise().to_zarr(tmp_path / "v.zarr", (6, 6, 6), chunks=(2, 3, 6), scheduler="sync")
    assert capsys.readouterr().err == ""


# --- slices for slice-sequence exporters ------------------------------------------------------------

@pytest.mark.parametrize("axis", [0, 1, 2])
def test_iter_slices_equal_grid_slices(tmp_path, axis):
    noise = pn.Noise("improved", octaves=2)
    shape = (7, 9, 11)
    whole = noise.grid(shape, ORIGIN, STEP)
    expected = [np.take(whole, k, axis=axis) for k in range(shape[axis])]
    lazy = noise.to_dask(shape, ORIGIN, STEP, chunks=(3, 4, 5))
    plane_bytes = whole.nbytes // shape[axis]
    for max_bytes in (2**20, plane_bytes):                 # whole chunk slabs, then one plane at a time
        got = list(dask_io.iter_slices(lazy, axis, max_bytes=max_bytes, scheduler="sync"))
        assert [k for k, _ in got] == list(range(shape[axis]))
        for (_, plane), want in zip(got, expected):
            assert plane.flags.c_contiguous
            np.testing.assert_array_equal(plane, want)
    stored = noise.to_zarr(tmp_path / "v.zarr", shape, ORIGIN, STEP, chunks=(3, 4, 5), scheduler="sync",
                           progress=False).open()
    for (k, plane), want in zip(dask_io.iter_slices(stored, axis), expected):
        np.testing.assert_array_equal(plane, want)


def test_iter_slices_rejects_bad_input():
    with pytest.raises(ValueError, match="3D volume"):
        next(dask_io.iter_slices(da.zeros((4, 4))))
    with pytest.raises(ValueError, match="axis"):
        next(dask_io.iter_slices(da.zeros((4, 4, 4)), axis=3))
    with pytest.raises(TypeError, match="dask or zarr"):
        next(dask_io.iter_slices(np.zeros((4, 4, 4))))


# --- the command line ---------------------------------------------------------------------------------

def test_cli_zarr_resume_and_errors(tmp_path, capsys):
    path = tmp_path / "cli.zarr"
    argv = ["generate", "--shape", "8", "9", "10", "--octaves", "2", "--output", str(path), "--chunks", "3", "4", "5",
            "--scheduler", "sync"]
    assert cli.main(argv) == 0
    expected = pn.Noise(octaves=2).grid((8, 9, 10), step=1 / 32)
    np.testing.assert_array_equal(open_noise_array(path, mode="r")[...], expected)
    capsys.readouterr()
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--resume" in err and "--force" in err
    assert cli.main(argv + ["--resume"]) == 0
    assert "0 of 18 chunks" in capsys.readouterr().out
    assert cli.main(argv + ["--force"]) == 0
    assert cli.main(argv + ["--force", "--resume"]) == 2
    assert "either --resume or --force" in capsys.readouterr().err
    assert cli.main(argv[:-6] + ["--chunks", "3", "4", "--scheduler", "sync", "--force"]) == 2
    assert "--chunks must have 3 entries" in capsys.readouterr().err
    np.testing.assert_array_equal(open_noise_array(path, mode="r")[...], expected)
