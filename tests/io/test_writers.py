"""The output writers called from Python, without the command line: each file equals ``Noise.grid``
bit for bit, resuming keeps what is complete, and errors name the Python parameter.

The command line's own tests (test_cli.py) check the same outputs through ``pyperlin-cl``; the
last tests here check that it tells those errors in its option names.
"""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import cli
from pyperlin_cl.cli.errors import option_message
from pyperlin_cl.io import exr, npy
from pyperlin_cl.io.atomic import partial_files
from pyperlin_cl.io.errors import IncompleteOutput
from pyperlin_cl.io.frames import FramePattern
from pyperlin_cl.io.slices import AXES, array_axis

from faults import failing_launch

SHAPE = (5, 6, 7)                       # nz, ny, nx
ORIGIN = (0.3, -7.1, 1000.0)            # x, y, z: sums that round differently from a shifted origin
STEP = (0.037, 0.1, 1 / 3)


@pytest.fixture(scope="module")
def noise() -> pn.Noise:
    return pn.Noise("original", seed=9, octaves=2)


@pytest.fixture(scope="module")
def whole(noise) -> np.ndarray:
    return noise.grid(SHAPE, ORIGIN, STEP)


# --- .npy -----------------------------------------------------------------------------------------

def test_npy_write_equals_grid_and_resume_keeps_it(tmp_path, noise, whole):
    path = tmp_path / "v.npy"
    written = npy.write(path, noise, SHAPE, ORIGIN, STEP, progress=False)
    np.testing.assert_array_equal(np.load(path), whole, strict=True)
    assert written.samples == whole.size and written.nbytes == path.stat().st_size
    assert (written.values.low, written.values.high) == (float(whole.min()), float(whole.max()))
    before = path.stat().st_mtime_ns, path.read_bytes()
    leftover = tmp_path / ".v.npy.0123abcd.partial"     # what a killed run leaves
    leftover.write_bytes(b"torn")
    kept = npy.write(path, noise, SHAPE, ORIGIN, STEP, resume=True, progress=False)
    assert kept.samples == 0 and "is complete" in kept.description
    assert not leftover.exists() and (path.stat().st_mtime_ns, path.read_bytes()) == before
    with pytest.raises(ValueError, match=r"^resume=True: .* was written with noise seed=9, this run has seed=10; "
                                         "use overwrite=True"):
        npy.write(path, pn.Noise("original", seed=10, octaves=2), SHAPE, ORIGIN, STEP, resume=True)
    assert path.read_bytes() == before[1]


@pytest.mark.parametrize("shape", [(6, 7), (13,)], ids=("2D", "1D"))
def test_npy_write_2d_and_1d(tmp_path, noise, shape):
    dim = len(shape)
    npy.write(tmp_path / "v.npy", noise, shape, ORIGIN[:dim], STEP[:dim], progress=False)
    np.testing.assert_array_equal(np.load(tmp_path / "v.npy"), noise.grid(shape, ORIGIN[:dim], STEP[:dim]))


def test_npy_resume_without_a_file_writes_it(tmp_path, noise, whole):
    npy.write(tmp_path / "v.npy", noise, SHAPE, ORIGIN, STEP, resume=True, progress=False)
    np.testing.assert_array_equal(np.load(tmp_path / "v.npy"), whole)


def test_npy_errors_name_the_parameters(tmp_path, noise):
    path = tmp_path / "v.npy"
    path.write_bytes(b"old")
    with pytest.raises(FileExistsError, match=r"use overwrite=True"):
        npy.write(path, noise, SHAPE, ORIGIN, STEP)
    with pytest.raises(ValueError, match=r"give either resume=True or overwrite=True, not both"):
        npy.write(path, noise, SHAPE, resume=True, overwrite=True)
    with pytest.raises(ValueError, match=r"^step must have 3 values"):
        npy.write(tmp_path / "w.npy", noise, SHAPE, ORIGIN, (0.1, 0.2))
    with pytest.raises(TypeError, match=r"^path must be a file name"):
        npy.write(3, noise, SHAPE)
    assert path.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == ["v.npy"]


def test_npy_interrupted_keeps_its_slabs_and_resume_finishes_them(tmp_path, noise, whole, monkeypatch):
    """An interrupt after 2 of 5 slices: nothing under the final name; the 2 slices stay in the
    temporary file with their record, and resume=True computes only the other 3."""
    real = pn.Noise.grid_region
    calls = []

    def interrupted(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(self, *args, **kwargs)

    monkeypatch.setattr(pn.Noise, "grid_region", interrupted)
    path = tmp_path / "v.npy"
    with pytest.raises(IncompleteOutput, match="was not written .*the 2 of 5 slabs done are kept in ") as info:
        npy.write(path, noise, SHAPE, ORIGIN, STEP, progress=False)
    assert info.value.interrupted and len(calls) == 3
    (temporary,) = partial_files(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([temporary.name, ".v.npy.partial.json"])
    monkeypatch.setattr(pn.Noise, "grid_region", lambda self, *a, **k: calls.append(1) or real(self, *a, **k))
    calls.clear()
    written = npy.write(path, noise, SHAPE, ORIGIN, STEP, resume=True, progress=False)
    assert len(calls) == 3 and "3 of 5 slabs this run, 2 kept" in written.description
    np.testing.assert_array_equal(np.load(path), whole, strict=True)
    assert (written.values.low, written.values.high) == (float(whole.min()), float(whole.max()))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.npy", "v.npy.json"]


def test_npy_run_without_resume_removes_what_an_interrupted_run_kept(tmp_path, noise, whole, monkeypatch):
    failing_launch(monkeypatch, at=3, error=KeyboardInterrupt)
    path = tmp_path / "v.npy"
    with pytest.raises(IncompleteOutput):
        npy.write(path, noise, SHAPE, ORIGIN, STEP, progress=False)
    monkeypatch.undo()
    assert partial_files(path)
    npy.write(path, noise, SHAPE, ORIGIN, STEP, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.npy", "v.npy.json"]
    np.testing.assert_array_equal(np.load(path), whole, strict=True)


# --- EXR ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("axis", AXES)
def test_exr_sequence_equals_grid_slices(tmp_path, noise, whole, axis):
    pattern = str(tmp_path / "n.####.exr")
    written = exr.write_slices(pattern, noise, SHAPE, ORIGIN, STEP, axis=axis, first_frame=10, progress=False)
    numpy_axis = array_axis(axis, 3)
    count = SHAPE[numpy_axis]
    frames = FramePattern.parse(pattern)
    assert frames.existing_frames() == list(range(10, 10 + count))
    assert written.description.startswith(f"{count} frames ")
    for index in range(count):
        (part,) = exr.read_parts(frames.path(10 + index))
        np.testing.assert_array_equal(part.pixels, np.take(whole, index, axis=numpy_axis), strict=True)
        assert part.attribute("sliceAxis") == axis and part.attribute("sliceIndex") == index


def test_exr_resume_writes_only_missing_frames(tmp_path, noise, whole):
    pattern = str(tmp_path / "n.%04d.exr")
    exr.write_slices(pattern, noise, SHAPE, ORIGIN, STEP, progress=False)
    frames = FramePattern.parse(pattern)
    kept = {f: frames.path(f).stat().st_mtime_ns for f in (1, 3, 4)}
    for frame in (2, 5):
        frames.path(frame).unlink()
    with pytest.raises(FileExistsError, match=r"has frames 1, 3-4 already \(use resume=True"):
        exr.write_slices(pattern, noise, SHAPE, ORIGIN, STEP)
    written = exr.write_slices(pattern, noise, SHAPE, ORIGIN, STEP, resume=True, progress=False)
    assert written.description.startswith("2 of 5 frames")
    assert {f: frames.path(f).stat().st_mtime_ns for f in kept} == kept
    for frame in range(1, 6):
        np.testing.assert_array_equal(exr.read_parts(frames.path(frame))[0].pixels, whole[frame - 1])
    with pytest.raises(ValueError, match=r"^resume=True: .* other noise or grid parameters"):
        exr.write_slices(pattern, pn.Noise(), SHAPE, ORIGIN, STEP, resume=True)


@pytest.mark.parametrize("half", (False, True), ids=("float32", "half"))
def test_exr_multipart_and_single_image(tmp_path, noise, whole, half):
    path = tmp_path / "vol.exr"
    exr.write_slices(path, noise, SHAPE, ORIGIN, STEP, axis="y", multipart=True, half=half, compression="piz",
                     progress=False)
    parts = exr.read_parts(path)
    assert [p.name for p in parts] == [exr.part_name(i) for i in range(SHAPE[1])]
    for index, part in enumerate(parts):
        want = whole[:, index, :]
        np.testing.assert_array_equal(part.pixels, want.astype(np.float16) if half else want, strict=True)
    image = tmp_path / "image.exr"
    exr.write_slices(image, noise, SHAPE[1:], ORIGIN[:2], STEP[:2], half=half, channel="density")
    (part,) = exr.read_parts(image)
    want = noise.grid(SHAPE[1:], ORIGIN[:2], STEP[:2])
    np.testing.assert_array_equal(part.channels["density"], want.astype(np.float16) if half else want)


@pytest.mark.parametrize("kwargs, error, words", [
    (dict(path="v.exr"), ValueError, r"^path='.*v.exr' has no frame field .* or multipart=True"),
    (dict(multipart=True), ValueError, r"^multipart=True writes one file"),
    (dict(axis="w"), ValueError, r"^axis='w': a 3D grid has axes x, y, z"),
    (dict(half="yes"), TypeError, r"^half must be True or False"),
    (dict(compression="jpeg"), ValueError, r"^compression must be one of"),
    (dict(first_frame=1.5), TypeError, r"^first_frame must be an int"),
    (dict(shape=(0, 4, 4)), ValueError, r"^shape must have positive sizes"),
])
def test_exr_errors_name_the_parameters(tmp_path, noise, kwargs, error, words):
    kwargs = {"path": "n.####.exr", "shape": SHAPE, **kwargs}
    path, shape = tmp_path / kwargs.pop("path"), kwargs.pop("shape")
    with pytest.raises(error, match=words):
        exr.write_slices(path, noise, shape, ORIGIN, STEP, **kwargs)
    with pytest.raises(ValueError, match=r"^EXR stores 16- or 32-bit floats: use dtype='float32'"):
        exr.write_slices(tmp_path / "n.####.exr", pn.Noise(dtype="float64"), SHAPE)
    assert list(tmp_path.iterdir()) == []


# --- Zarr -----------------------------------------------------------------------------------------

def test_zarr_write_equals_grid_and_resumes(tmp_path, noise, whole):
    from pyperlin_cl.io import zarr as zarr_io

    path = tmp_path / "v.zarr"
    written = zarr_io.write(path, noise, SHAPE, ORIGIN, STEP, chunks=(2, 4, 3), scheduler="sync", progress=False)
    assert "18 of 18 chunks this run" in written.description and written.values is None
    stored = zarr_io.to_zarr(noise, path, SHAPE, ORIGIN, STEP, resume=True, scheduler="sync", progress=False)
    assert stored.chunks_written == 0 and stored.chunks == (2, 4, 3)
    np.testing.assert_array_equal(stored.open()[...], whole, strict=True)
    with pytest.raises(FileExistsError, match=r"use overwrite=True to replace it, or resume=True"):
        zarr_io.write(path, noise, SHAPE, ORIGIN, STEP, scheduler="sync")
    with pytest.raises(ValueError, match=r"^chunks must have 3 entries"):
        zarr_io.check(tmp_path / "w.zarr", SHAPE, chunks=(2, 2))


# --- the command line names the options --------------------------------------------------------------

def test_cli_usage_error_names_the_option(tmp_path, capsys):
    argv = ["generate", "--shape", "4", "4", "4", "--output", str(tmp_path / "v.npy")]
    assert cli.main(argv + ["--octaves", "0"]) == cli.EXIT_USAGE
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("pyperlin-cl: error: --octaves must be a positive integer") and "64" in line, line
    (tmp_path / "v.npy").write_bytes(b"old")
    assert cli.main(argv) == cli.EXIT_USAGE
    (line,) = capsys.readouterr().err.splitlines()
    assert line.endswith("v.npy exists (use --force to overwrite)"), line
    assert (tmp_path / "v.npy").read_bytes() == b"old"


@pytest.mark.parametrize("message, told", [
    ("octaves must be a positive integer and at most 64, got 0",
     "--octaves must be a positive integer and at most 64, got 0"),
    ("step[1] must be finite, got nan", "--step (value 2) must be finite, got nan"),
    ("give either resume=True or overwrite=True, not both", "give either --resume or --force, not both"),
    ("axis='z': a 2D grid has axes x, y", "--axis z: a 2D grid has axes x, y"),
    ("path='a b.exr' has no frame field", "--output a b.exr has no frame field"),
    ("first_frame=3 is taken", "--first-frame 3 is taken"),
    ("tables='seed=7' differ", "tables='seed=7' differ"),               # not a parameter of its own
    ("folder shape does not exist", "folder shape does not exist"),     # a word, not a parameter
    ("shape exists (use force=True to overwrite)", "shape exists (use --force to overwrite)"),
])
def test_option_message(message, told):
    assert option_message(message) == told
