"""Zarr stores hold only this run's chunks, and very large stores start at once.

Damaged chunks (truncated, overwritten) are told by their checksum and computed again by
``--resume``, which says how many; a store whose chunks cannot be verified is not resumed;
a chunk task of a write that no longer owns the store stores nothing; bad chunk sizes and
shapes leave no store behind; a read-only folder is bad usage; and a 8192³ store writes its
first chunks within seconds, in bounded memory.
"""

from __future__ import annotations

import json
import os
import time
import tracemalloc

import numpy as np
import pytest
import zarr

import pyperlin_cl as pn
from pyperlin_cl import cli
from pyperlin_cl.io.chunk_source import GridSpec, NoiseSource
from pyperlin_cl.io.zarr import chunk_key, open_noise_array
from pyperlin_cl.io.zarr_chunks import ChunkJob, StoreReplaced, store_chunk

from cli_process import run
from faults import read_only_folder

STEP = 1 / 32


def _argv(path, *extra):
    return ["generate", "--shape", "8", "8", "8", "--chunks", "2", "--quiet", *extra, "--output", str(path)]


def _chunk_file(path, coords):
    array = open_noise_array(path, mode="r")
    return path / chunk_key(array, coords)


def test_resume_recomputes_damaged_chunks_and_counts_them(tmp_path, capsys):
    path = tmp_path / "v.zarr"
    noise = pn.Noise()
    assert cli.main(_argv(path)) == 0
    truncated, overwritten = _chunk_file(path, (0, 2, 1)), _chunk_file(path, (3, 1, 0))
    os.truncate(truncated, 100)                                          # truncate -s 100: cut or padded
    overwritten.write_bytes(np.random.default_rng(1).bytes(overwritten.stat().st_size))
    argv = ["generate", "--shape", "8", "8", "8", "--chunks", "2", "--resume", "--output", str(path)]
    assert cli.main(argv) == 0
    assert "2 of 64 chunks this run, 2 of them replacing damaged chunks" in capsys.readouterr().out
    array = open_noise_array(path, mode="r")
    assert array.attrs["pyperlin_cl"]["complete"] is True
    np.testing.assert_array_equal(array[...], noise.grid((8, 8, 8), step=STEP))
    assert cli.main(argv) == 0
    assert "0 of 64 chunks this run" in capsys.readouterr().out


def test_resume_refuses_a_store_whose_chunks_cannot_be_verified(tmp_path):
    path = tmp_path / "v.zarr"
    pn.Noise().to_zarr(path, (4, 4, 4), chunks=2, scheduler="sync", progress=False)
    metadata = json.loads((path / "noise" / "zarr.json").read_text())
    metadata["codecs"] = [c for c in metadata["codecs"] if c["name"] != "crc32c"]
    (path / "noise" / "zarr.json").write_text(json.dumps(metadata))
    with pytest.raises(ValueError, match="its chunks have no checksums"):
        pn.Noise().to_zarr(path, (4, 4, 4), chunks=2, resume=True, scheduler="sync", progress=False)


def test_a_chunk_task_of_a_write_that_no_longer_owns_the_store_stores_nothing(tmp_path):
    noise, path = pn.Noise(seed=5), tmp_path / "v.zarr"
    pn.Noise(seed=6).to_zarr(path, (4, 4, 4), step=STEP, chunks=2, scheduler="sync", progress=False)
    before = _chunk_file(path, (0, 0, 0)).read_bytes()
    grid = GridSpec.make(noise, (4, 4, 4), 0.0, STEP)
    stale = ChunkJob(NoiseSource(noise), grid, str(path), (2, 2, 2), run="an-earlier-write", verify=False)
    with pytest.raises(StoreReplaced, match="replaced by another write"):
        store_chunk(stale, (0, 0, 0))
    assert _chunk_file(path, (0, 0, 0)).read_bytes() == before


@pytest.mark.parametrize("argv, words", [
    (["--shape", "4", "4", "4", "--chunks", "100000000000"], None),     # cut to the grid: a valid store
    (["--shape", "4096", "4096", "4096", "--chunks", "4096"], "--chunks must hold at most 1024 MiB each"),
    (["--shape", "2", "9223372036854775807"], "--shape must have at most 2**60 samples"),
], ids=("chunks-beyond-the-grid", "chunks-of-256-GiB", "shape-beyond-numpy"))
def test_chunks_and_shapes_are_checked_before_the_store_is_created(tmp_path, capsys, argv, words):
    path = tmp_path / "v.zarr"
    status = cli.main(["generate", *argv, "--scheduler", "sync", "--quiet", "--output", str(path)])
    if words is None:
        assert status == 0 and open_noise_array(path, mode="r").chunks == (4, 4, 4)
        return
    assert status == cli.EXIT_USAGE
    (line,) = capsys.readouterr().err.splitlines()
    assert words in line, line
    assert not path.exists()
    assert cli.main(["generate", "--shape", "4", "4", "4", "--quiet", "--output", str(path)]) == 0   # not "exists"


def test_a_read_only_folder_is_bad_usage(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    with read_only_folder(folder):
        done = run("generate", "--shape", 4, 4, 4, "--output", folder / "v.zarr", check_status=None)
        assert done.returncode == cli.EXIT_USAGE, done.stderr
        (line,) = done.stderr.splitlines()
        assert "is not writable" in line, line
        assert list(folder.iterdir()) == []


def test_a_huge_store_writes_its_first_chunks_at_once_in_bounded_memory(tmp_path, monkeypatch):
    """8192³ in 16³ chunks: 134 million chunks, never listed. The write is stopped after its
    third chunk; it got there within seconds and allocated little (every chunk task built up
    front took minutes and gigabytes)."""
    real, calls = pn.Noise.grid_region, []

    def stop_after_three(self, *args, **kwargs):
        calls.append(1)
        if len(calls) > 3:
            raise KeyboardInterrupt
        return real(self, *args, **kwargs)

    monkeypatch.setattr(pn.Noise, "grid_region", stop_after_three)
    path = tmp_path / "v.zarr"
    tracemalloc.start()
    start = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            pn.Noise().to_zarr(path, (8192,) * 3, chunks=16, scheduler="sync", progress=False)
        seconds = time.perf_counter() - start
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert seconds < 10 and peak < 64 * 2**20, (seconds, peak / 2**20)
    assert sum(1 for p in (path / "noise" / "c").rglob("*") if p.is_file()) == 3
