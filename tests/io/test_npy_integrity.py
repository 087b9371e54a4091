"""The ``.npy`` writer keeps only what this run's parameters would have written.

A full disk is one line and status 1 with nothing left (injected ENOSPC, a file system that
cannot reserve space, and a real 20 MiB tmpfs where one can be mounted); ``--resume`` tells
every other noise and grid apart by the record beside the file, even where recomputed samples
fall on lattice points (where every noise is 0), and finds a changed region by its checksum;
an interrupted run's slabs are kept only where they verify; later runs remove the temporary
files of killed runs; shapes too large for numpy are refused by name.
"""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import cli
from pyperlin_cl.io import npy, npy_records
from pyperlin_cl.io.atomic import partial_files
from pyperlin_cl.io.errors import IncompleteOutput

from cli_process import run, start
from faults import failing_launch, full_disk, no_fallocate, signal_when, small_filesystem

STEP = 1 / 32                   # the CLI's default step


def _cli(*argv) -> int:
    return cli.main(["generate", "--quiet", *map(str, argv)])


def _only_line(capsys) -> str:
    (line,) = capsys.readouterr().err.splitlines()
    return line


# --- a full disk -------------------------------------------------------------------------------------

def test_full_disk_is_one_line_status_1_and_leaves_nothing(tmp_path, monkeypatch, capsys):
    """No room for the file (simulated ENOSPC): status 1, one line, no file and no temporary file;
    --resume meets the same full disk the same way."""
    full_disk(monkeypatch)
    output = tmp_path / "v.npy"
    for extra in ((), ("--resume",)):
        assert _cli("--shape", 8, 32, 32, *extra, "--output", output) == cli.EXIT_FAILURE
        line = _only_line(capsys)
        assert line.startswith("pyperlin-cl: error: failed ([Errno 28] No space left on device"), line
        assert "v.npy was not written (no file is left under that name)" in line, line
        assert list(tmp_path.iterdir()) == []


def test_full_disk_without_space_reservation_reports_and_resume_finishes(tmp_path, monkeypatch, capsys):
    """A file system that cannot reserve space fills up mid-write: the write fails with ENOSPC (not
    SIGBUS), nothing is under the final name, the slices that fit are kept, and --resume (with room
    again) computes only the others."""
    output = tmp_path / "v.npy"
    no_fallocate(monkeypatch, room=3 * 32 * 32 * 4 + 200)    # the header and 3 slices fit
    assert _cli("--shape", 8, 32, 32, "--output", output) == cli.EXIT_FAILURE
    line = _only_line(capsys)
    assert "No space left on device" in line and "the 3 of 8 slabs done are kept" in line, line
    assert not output.exists()
    monkeypatch.undo()
    assert cli.main(["generate", "--shape", "8", "32", "32", "--resume", "--output", str(output)]) == 0
    assert "5 of 8 slabs this run, 3 kept" in capsys.readouterr().out
    np.testing.assert_array_equal(np.load(output), pn.Noise().grid((8, 32, 32), step=STEP))


def test_a_real_full_disk_is_status_1_not_a_crash(tmp_path):
    """64 MiB on a 20 MiB tmpfs, as users run it: status 1 and one line (the memory map this
    replaced died by SIGBUS, status 135, and left a 64 MiB temporary file), twice."""
    small = tmp_path / "small"
    small.mkdir()
    with small_filesystem(small, "20m"):
        for extra in ((), ("--resume",)):
            done = run("generate", "--shape", 64, 512, 512, "--seed", 5, *extra, "--output", small / "v.npy",
                       check_status=None)
            assert done.returncode == cli.EXIT_FAILURE, (done.returncode, done.stderr)
            (line,) = done.stderr.splitlines()
            assert "No space left on device" in line and "was not written" in line, line
            assert list(small.iterdir()) == []


# --- resume tells other noise apart -------------------------------------------------------------

LATTICE_CASES = {   # grids whose corner and centre samples all lie on lattice points, where noise is 0
    "seed": (dict(seed=1), dict(seed=2), (65, 65, 65), STEP, 0.0),
    "variant-octaves": (dict(seed=1), dict(variant="original", octaves=4), (65, 65, 65), STEP, 0.0),
    "origin": (dict(seed=1), dict(seed=1), (65, 65, 65), STEP, 7.0),
    "2D": (dict(seed=1), dict(seed=2), (513, 513), 1 / 64, 0.0),
}


@pytest.mark.parametrize("case", LATTICE_CASES)
def test_resume_refuses_other_noise_where_samples_fall_on_lattice_points(tmp_path, case):
    written, other, shape, step, origin = LATTICE_CASES[case]
    path = tmp_path / "v.npy"
    npy.write(path, pn.Noise(**written), shape, 0.0, step, progress=False)
    before = path.read_bytes()
    with pytest.raises(ValueError, match=r"^resume=True: .*v\.npy was written with .*use overwrite=True"):
        npy.write(path, pn.Noise(**other), shape, origin, step, resume=True, progress=False)
    assert path.read_bytes() == before


def test_resume_refuses_a_file_changed_after_it_was_written(tmp_path):
    """A zeroed middle region (every sample the old check recomputed was untouched) is found by
    its slab checksum; a file without its record is not called complete either."""
    noise, shape, path = pn.Noise(seed=3), (40, 16, 16), tmp_path / "v.npy"
    npy.write(path, noise, shape, 0.0, STEP, progress=False)
    stored = np.load(path, mmap_mode="r+")
    stored[17:19, 3:12] = 0
    stored.flush()
    del stored
    with pytest.raises(ValueError, match=r"slab 17 \(z slice 17\) does not match the checksum its record holds"):
        npy.write(path, noise, shape, 0.0, STEP, resume=True, progress=False)
    npy_records.final_record_path(path).unlink()
    with pytest.raises(ValueError, match=r"has no record of the parameters it was written with \(v\.npy\.json"):
        npy.write(path, noise, shape, 0.0, STEP, resume=True, progress=False)


def test_record_holds_the_parameters_and_a_checksum_per_slab(tmp_path):
    noise, path = pn.Noise(seed=4, octaves=2), tmp_path / "v.npy"
    npy.write(path, noise, (3, 5, 6), (0.5, 1, 2), STEP, progress=False)
    record = json.loads(npy_records.final_record_path(path).read_text())
    assert record["noise"] == json.loads(json.dumps(noise.parameters()))
    assert (record["shape"], record["origin"], record["dtype"]) == ([3, 5, 6], [0.5, 1.0, 2.0], "float32")
    assert record["complete"] is True and len(record["slabs"]) == 3 and None not in record["slabs"]


def test_resume_of_an_interrupted_run_computes_again_a_slab_that_does_not_verify(tmp_path, monkeypatch):
    noise, shape, path = pn.Noise(seed=6), (6, 16, 16), tmp_path / "v.npy"
    failing_launch(monkeypatch, at=5, error=KeyboardInterrupt)      # 4 slices done
    with pytest.raises(IncompleteOutput, match="the 4 of 6 slabs done are kept"):
        npy.write(path, noise, shape, 0.0, STEP, progress=False)
    monkeypatch.undo()
    (temporary,) = partial_files(path)
    kept = np.load(temporary, mmap_mode="r+")
    kept[1] = 0.25                                                # slice 1 damaged after it was recorded
    kept.flush()
    del kept
    written = npy.write(path, noise, shape, 0.0, STEP, resume=True, progress=False)
    assert "3 of 6 slabs this run, 3 kept" in written.description
    np.testing.assert_array_equal(np.load(path), noise.grid(shape, step=STEP), strict=True)


def test_resume_does_not_continue_a_temporary_file_of_other_parameters(tmp_path, monkeypatch):
    shape, path = (6, 16, 16), tmp_path / "v.npy"
    failing_launch(monkeypatch, at=4, error=KeyboardInterrupt)
    with pytest.raises(IncompleteOutput):
        npy.write(path, pn.Noise(seed=1), shape, 0.0, STEP, progress=False)
    monkeypatch.undo()
    written = npy.write(path, pn.Noise(seed=2), shape, 0.0, STEP, resume=True, progress=False)
    assert "kept" not in written.description
    np.testing.assert_array_equal(np.load(path), pn.Noise(seed=2).grid(shape, step=STEP))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.npy", "v.npy.json"]


def test_a_stop_between_the_rename_and_the_record_is_recovered_by_resume(tmp_path, monkeypatch, capsys):
    """Interrupted after v.npy took its name, before v.npy.json was written: the line says the file
    is complete; --resume verifies it against the record of the run in progress and writes v.npy.json."""
    output = tmp_path / "v.npy"
    real = npy.write_record

    def interrupted(path, record, durable=False):
        if path == npy_records.final_record_path(output):
            raise KeyboardInterrupt
        return real(path, record, durable)

    monkeypatch.setattr(npy, "write_record", interrupted)
    assert cli.main(["generate", "--shape", "3", "8", "8", "--output", str(output)]) == cli.EXIT_INTERRUPTED
    line = _only_line(capsys)
    assert f"interrupted after {output} was complete under its name" in line, line
    assert not npy_records.final_record_path(output).exists()
    monkeypatch.undo()
    assert cli.main(["generate", "--shape", "3", "8", "8", "--resume", "--output", str(output)]) == 0
    assert capsys.readouterr().out.startswith(f"nothing to write: {output} is complete")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.npy", "v.npy.json"]
    assert cli.main(["generate", "--shape", "3", "8", "8", "--seed", "1", "--resume", "--output", str(output)]) == 2


def test_a_stop_after_the_last_slab_before_the_rename_is_finished_by_resume(tmp_path, monkeypatch, capsys):
    """Interrupted with every slab written and recorded, before the temporary file took its name:
    --resume computes nothing, keeps every slab and puts the file and its record in place."""
    output, shape = tmp_path / "v.npy", ("3", "8", "8")
    real = os.replace

    def interrupted(source, target):
        if Path(target) == output:
            raise KeyboardInterrupt
        return real(source, target)

    monkeypatch.setattr(os, "replace", interrupted)
    assert cli.main(["generate", "--shape", *shape, "--output", str(output)]) == cli.EXIT_INTERRUPTED
    assert "the 3 of 3 slabs done are kept" in _only_line(capsys)
    assert not output.exists() and len(partial_files(output)) == 1
    monkeypatch.undo()
    assert cli.main(["generate", "--shape", *shape, "--resume", "--output", str(output)]) == 0
    line = capsys.readouterr().out
    assert line.startswith(f"nothing to write: {output} (3x8x8 float32") and "0 of 3 slabs this run, 3 kept" in line, line
    np.testing.assert_array_equal(np.load(output), pn.Noise().grid((3, 8, 8), step=STEP), strict=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.npy", "v.npy.json"]


# --- what killed runs leave ----------------------------------------------------------------------

def _stale_files(folder, name):
    """What killed runs of ``name`` can leave: a temporary file and the records of a run in progress."""
    left = [folder / f".{name}.0123456789abcdef.partial", folder / f".{name}.partial.json",
            folder / f"..{name}.partial.json.4242.tmp", folder / f".{name}.json.4242.tmp"]
    for path in left:
        path.write_bytes(b"\0" * 4096)
    return left


@pytest.mark.parametrize("flags", [(), ("--force",), ("--resume",)], ids=("plain", "force", "resume"))
def test_later_runs_remove_what_killed_runs_left(tmp_path, flags):
    output = tmp_path / "v.npy"
    if flags == ("--force",):
        output.write_bytes(b"old")
    left = _stale_files(tmp_path, "v.npy")
    assert _cli("--shape", 3, 8, 8, *flags, "--output", output) == 0
    assert not any(p.exists() for p in left)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.npy", "v.npy.json"]


def test_a_run_after_a_sigkill_removes_its_temporary_file(tmp_path):
    """SIGKILL mid-write leaves the temporary file; the next plain run removes it."""
    output = tmp_path / "v.npy"
    process = start("generate", "--shape", 64, 256, 256, "--octaves", 8, "--output", output)
    status, _ = signal_when(process, lambda: bool(partial_files(output)) and _has_values(partial_files(output)[0], 2),
                            signal.SIGKILL)
    assert status == -signal.SIGKILL and partial_files(output)
    run("generate", "--shape", 4, 4, 4, "--force", "--output", output)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.npy", "v.npy.json"]


def _has_values(path, slices: int) -> bool:
    try:
        return bool(np.any(np.load(path, mmap_mode="r")[slices - 1]))
    except (ValueError, OSError, EOFError):
        return False


# --- sizes beyond numpy ----------------------------------------------------------------------------

@pytest.mark.parametrize("shape", [("99999999999999999999",), ("2", "9223372036854775807")],
                         ids=("20-digits", "2x(2**63-1)"))
def test_shapes_beyond_numpy_are_refused_by_name(tmp_path, shape):
    done = run("generate", "--shape", *shape, "--output", tmp_path / "v.npy", check_status=2)
    (line,) = done.stderr.splitlines()
    assert line.startswith("pyperlin-cl: error: --shape must ") and "Traceback" not in done.stderr, line
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match=r"^shape must have at most 2\*\*60 samples"):
        npy.check(tmp_path / "v.npy", (2, 2**63 - 1))
