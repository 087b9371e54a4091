"""OpenVDB output: written through xuvdb, read back by tinyvdb (an independent reader of the format)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import tinyvdb

import pyperlin_cl as pn
from pyperlin_cl.io import vdb

from cli_process import run

SHAPE = (5, 6, 7)                                  # nz, ny, nx
ORIGIN = (0.5, -1.0, 2.0)                          # x, y, z
STEP = (1 / 16, 1 / 8, 1 / 4)


def _read(path):
    """(name, type, transform, metadata, values as [z, y, x]) of the file's one grid, by tinyvdb."""
    file = tinyvdb.open(str(path))
    try:
        file.read_grids()
        assert file.grid_count == 1
        grid = file.grid(0)
        sparse = grid.to_sparse()
        coords = np.frombuffer(sparse["coords"], np.int32).reshape(-1, 3)
        values = np.frombuffer(sparse["values"], np.float32)
        box = coords.max(axis=0) + 1
        dense = np.full(tuple(reversed(box.tolist())), np.nan, np.float32)
        dense[coords[:, 2], coords[:, 1], coords[:, 0]] = values          # VDB (i, j, k) is (x, y, z)
        return file.grid_name(0), file.grid_type_name(0), grid.transform, dict(grid.metadata), dense
    finally:
        file.close()


def test_vdb_holds_the_grid_its_transform_and_recipe(tmp_path):
    noise = pn.Noise(octaves=3, remap=pn.Remap.fit(0, 1))
    done = vdb.write(tmp_path / "v.vdb", noise, SHAPE, ORIGIN, STEP, progress=False)
    assert "OpenVDB grid 'density', 7x6x5 voxels" in done.description
    name, kind, transform, metadata, values = _read(tmp_path / "v.vdb")
    assert (name, kind) == ("density", "Tree_float_5_4_3")
    np.testing.assert_array_equal(values, noise.grid(SHAPE, ORIGIN, STEP))          # every voxel, active
    assert transform["voxel_size"] == pytest.approx(STEP) and transform["translation"] == pytest.approx(ORIGIN)
    assert metadata["class"] == "fog volume"                                          # remapped onto 0..1
    recorded = json.loads(metadata["pyperlin:parameters"])
    assert recorded["shape"] == list(SHAPE) and recorded["noise"]["remap"]["map"] == "fit"
    assert metadata["pyperlin:remapMap"] == "fit"
    rebuilt = pn.Noise.from_parameters(recorded["noise"])
    np.testing.assert_array_equal(rebuilt.grid(SHAPE, ORIGIN, STEP), values)


def test_cli_vdb_and_refusals(tmp_path):
    run("generate", "--shape", *SHAPE, "--octaves", 3, "--channel", "noise", "--quiet", "--output", tmp_path / "c.vdb")
    name, _, _, metadata, values = _read(tmp_path / "c.vdb")
    assert name == "noise" and metadata["class"] == "unknown"                         # signed values
    np.testing.assert_array_equal(values, pn.Noise(octaves=3).grid(SHAPE))
    bad = run("generate", "--shape", 2, 4, 4, 4, "--output", tmp_path / "b.vdb", check_status=2)
    assert "holds 3D grids" in bad.stderr and not (tmp_path / "b.vdb").exists()
    with pytest.raises(ValueError, match="step must be positive"):
        vdb.check(tmp_path / "b.vdb", SHAPE, step=(0.25, -0.25, 0.25))
    with pytest.raises(FileExistsError):
        vdb.check(tmp_path / "c.vdb", SHAPE)
