"""Faults in the middle of an export, and the exit statuses of ``pyperlin-cl``.

``pyperlin-cl generate`` runs as users run it (its console script, a separate process) and is
killed with SIGINT, SIGTERM or SIGKILL at points of its progress drawn from a seeded random
generator: after the n-th EXR frame, the n-th Zarr chunk or the n-th .npy slice can be seen on
disk. After every kill, each file under a final name must hold exactly its part of
``Noise.grid``; the next run, with ``--resume``, is killed again, and so on; a last ``--resume``
finishes the job, and its files must equal those of a clean run byte for byte.
"""

from __future__ import annotations

import re
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import cli, regions
from pyperlin_cl.io import exr
from pyperlin_cl.io import zarr as zarr_io
from pyperlin_cl.io import npy_records
from pyperlin_cl.io.atomic import partial_files
from pyperlin_cl.io.locks import lock_path
from pyperlin_cl.io.frames import FramePattern

from cli_process import run, start
from faults import failing_launch, file_size_limit, interrupted_folder_sync, out_of_resources, signal_when

SHAPE = (48, 256, 256)          # 48 slices; each takes long enough (8 octaves) for a kill to land mid-run
OPTIONS = ("--octaves", "8", "--seed", "5", "--shape", *SHAPE)
STEP = 1 / 32                   # the CLI's default step
#: The signals of one chain of kills, in order: each twice, every kill followed by ``--resume``.
KILLS = (signal.SIGINT, signal.SIGKILL, signal.SIGTERM, signal.SIGKILL, signal.SIGINT, signal.SIGTERM)
SEED = 20261212


@pytest.fixture(scope="module")
def expected() -> np.ndarray:
    return pn.Noise(octaves=8, seed=5).grid(SHAPE, step=STEP)


class ExrSequence:
    """EXR frames n.0001.exr ... (frame f is z slice f - 1); progress is frames on disk."""

    name, options, units = "n.####.exr", (), SHAPE[0]
    resumed = "wrote {todo} of {units} frames"      # what the finishing --resume says

    def __init__(self, folder: Path) -> None:
        self.output = folder / self.name
        self.pattern = FramePattern.parse(str(self.output))

    def kept(self) -> int:
        """Units a resumed run keeps."""
        return len(self.pattern.existing_frames())

    def written(self) -> int:
        """Units on disk before a run starts: its kill point lies beyond them."""
        return self.kept()

    def reached(self, target: int, before: set) -> bool:
        return len(self.pattern.existing_frames()) >= target

    def leftovers(self) -> list[Path]:
        """Temporary files (a killed run's, or one in progress)."""
        return [p for p in self.output.parent.iterdir() if p.suffix == ".partial"]

    def stale(self) -> list[Path]:
        """What a run that caught its signal must not leave: temporary files no resume uses."""
        return self.leftovers()

    def check(self, expected: np.ndarray) -> None:
        frames = self.pattern.existing_frames()
        assert frames == list(range(1, len(frames) + 1))      # written in order, none skipped
        for frame in frames:
            (part,) = exr.read_parts(self.pattern.path(frame))
            np.testing.assert_array_equal(part.pixels, expected[frame - 1])
        names = {self.pattern.path(f).name for f in frames} | {lock_path(self.output).name}
        assert all(p.name in names or p.suffix == ".partial" for p in self.output.parent.iterdir())

    def complete(self) -> bool:
        return len(self.pattern.existing_frames()) == self.units

    def files(self) -> dict[str, bytes]:
        return {p.name: p.read_bytes() for p in sorted(self.output.parent.iterdir())}


class NpyFile(ExrSequence):
    """One .npy, written slice by slice into a temporary file; progress is slices in that file.

    An interrupted run keeps its temporary file and the record of the slices done in it
    (``.v.npy.partial.json``); ``--resume`` keeps the slices whose data has the recorded
    checksums and computes the others.
    """

    name, resumed = "v.npy", "wrote {output} (48x256x256 float32"

    def _record(self):
        return npy_records.read_record(npy_records.partial_record_path(self.output))

    def kept(self) -> int:
        record = self._record()
        if record is None or record.data is None or not (self.output.parent / record.data).exists():
            return 0
        good, _ = npy_records.verify(self.output.parent / record.data, record)
        return len(good)

    def written(self) -> int:
        """Slices with values in the temporary file a resume continues (recorded or not: a run killed
        between two records wrote more than it recorded), so that a kill point lies beyond them."""
        record = self._record()
        if record is None or record.data is None or not (self.output.parent / record.data).exists():
            return 0
        stored = np.load(self.output.parent / record.data, mmap_mode="r")
        filled = [bool(np.any(stored[k])) for k in range(len(stored))]
        return len(filled) - filled[::-1].index(True) if any(filled) else 0

    def reached(self, target: int, before: set) -> bool:
        """Slice ``target - 1`` of a temporary file holds values (slices are written in order)."""
        for temporary in partial_files(self.output):
            try:
                if np.any(np.load(temporary, mmap_mode="r")[target - 1]):
                    return True
            except (ValueError, OSError, EOFError):   # the header is not written yet, or renamed meanwhile
                pass
        return False

    def leftovers(self) -> list[Path]:
        return partial_files(self.output)

    def stale(self) -> list[Path]:
        record = self._record()
        kept = None if record is None or record.data is None else self.output.parent / record.data
        return [p for p in self.leftovers() if p != kept]

    def check(self, expected: np.ndarray) -> None:
        if self.output.exists():                               # only ever the whole grid
            np.testing.assert_array_equal(np.load(self.output), expected)
        record = self._record()
        if record is not None and record.data is not None:     # the slices it records, where they verify
            good, _ = npy_records.verify(self.output.parent / record.data, record)
            stored = np.load(self.output.parent / record.data, mmap_mode="r")
            for index in good:
                np.testing.assert_array_equal(stored[index], expected[index])
        allowed = {self.output, npy_records.final_record_path(self.output),
                   npy_records.partial_record_path(self.output), lock_path(self.output)}
        assert all(p in allowed or p.suffix == ".partial" for p in self.output.parent.iterdir())

    def complete(self) -> bool:
        return self.output.exists()


class ZarrStore(ExrSequence):
    """A Zarr store of one-slice chunks; progress is chunk keys on disk."""

    name, options = "v.zarr", ("--chunks", 1, SHAPE[1], SHAPE[2])
    resumed = "{todo} of {units} chunks this run"

    def _keys(self) -> list[Path]:
        chunks = self.output / "noise" / "c"
        return [p for p in chunks.rglob("*") if p.is_file() and p.suffix != ".partial"] if chunks.is_dir() else []

    def kept(self) -> int:
        return len(self._keys())

    def reached(self, target: int, before: set) -> bool:
        return len(self._keys()) >= target

    def leftovers(self) -> list[Path]:
        return list(self.output.rglob("*.partial"))

    def _array(self):
        return zarr_io.open_noise_array(self.output, mode="r")

    def check(self, expected: np.ndarray) -> None:
        array = self._array()
        missing = set(zarr_io.missing_chunks(self.output, array))
        assert missing, "a killed run cannot have stored every chunk"
        assert array.attrs["pyperlin_cl"]["complete"] is False
        assert len(self._keys()) == np.prod(regions.chunk_counts(array.shape, array.chunks)) - len(missing)
        for coords in np.ndindex(*regions.chunk_counts(array.shape, array.chunks)):
            if coords not in missing:
                region = regions.chunk_region(coords, array.shape, array.chunks).slices
                np.testing.assert_array_equal(array[region], expected[region])

    def complete(self) -> bool:
        return self._array().attrs["pyperlin_cl"]["complete"] is True

    def files(self) -> dict[str, bytes]:
        return {str(p.relative_to(self.output)): p.read_bytes() for p in sorted(self.output.rglob("*"))
                if p.is_file()}


def _generate(kind, *extra):
    return (*map(str, OPTIONS), *map(str, kind.options), *extra, "--output", str(kind.output))


def _seconds_per_unit(clean) -> float:
    """Run ``clean``'s export to the end; the seconds one frame, slice or chunk took in it."""
    process = start("generate", *_generate(clean))
    while not clean.reached(1, set()):
        assert process.poll() is None, process.communicate()
        time.sleep(0.001)
    first = time.monotonic()
    _, stderr = process.communicate(timeout=300)
    assert process.returncode == 0, stderr
    return (time.monotonic() - first) / (clean.units - 1)


class _LateKill(Exception):
    """A kill point that came after its run had finished: a busy machine's timing, not a fault."""


def _end(process) -> None:
    """End a run left stopped (SIGSTOP) at a kill point that came too late."""
    if process.poll() is None:
        process.kill()
        process.send_signal(signal.SIGCONT)
    process.communicate()


def _kill_chain(killed, expected: np.ndarray, unit_seconds: float, points, delays) -> list:
    """Start ``killed``'s export and kill it at each of KILLS in turn (resuming between), checking
    what each kill leaves; the kills that landed. Raises :class:`_LateKill` where a kill point came
    after its run had written everything (or ended cleanly first)."""
    landed = []
    for kill, how in enumerate(KILLS):
        floor = killed.written()
        # a point in the first part of what is left, so that later kills in the chain still land mid-run
        span = max(1, (killed.units - floor) // (2 * (len(KILLS) - kill)))
        target = floor + 1 + int(points.integers(0, span))
        before = set(killed.leftovers())
        process = start("generate", *_generate(killed, *(("--resume",) if kill else ())))
        # the kill lands a random part of a unit after the target-th one is seen, anywhere in
        # computing or writing the next
        delay = float(delays.uniform(0, unit_seconds))
        try:
            status, stderr = signal_when(process, lambda: killed.reached(target, before), how, delay,
                                         unfinished=lambda: not killed.complete())
        except AssertionError as error:
            late = "had written all of its output" in str(error) or process.returncode == 0
            _end(process)
            if late:
                raise _LateKill(f"kill {kill} ({how.name}) at unit {target} + {delay:.3f} s came after the run "
                                f"had finished") from error
            raise
        if status == 0 and killed.complete():
            # the signal came as the last units were being committed (stopped there, the output
            # was one rename short): the run finished whole, nothing to resume; start afresh
            raise _LateKill(f"kill {kill} ({how.name}) at unit {target} + {delay:.3f} s met a run finishing")
        landed.append((how.name, target, round(delay, 3), killed.kept()))
        if how == signal.SIGKILL:
            assert status == -signal.SIGKILL
        else:
            assert status == cli.EXIT_INTERRUPTED, stderr
            (line,) = stderr.splitlines()
            assert line.startswith("pyperlin-cl: error: interrupted") and "rerun" in line, line
            assert not killed.stale()                          # a signal it can catch: no stale temporary file
        assert not killed.complete(), landed
        killed.check(expected)
    return landed


@pytest.mark.slow
@pytest.mark.parametrize("number, kind", list(enumerate((ExrSequence, NpyFile, ZarrStore))), ids=("exr", "npy", "zarr"))
def test_killed_export_loses_nothing_and_resume_equals_a_clean_run(tmp_path, number, kind, expected):
    (tmp_path / "clean").mkdir()
    clean = kind(tmp_path / "clean")
    unit_seconds = _seconds_per_unit(clean)
    points, delays = np.random.default_rng([SEED, number]).spawn(2)
    # a kill point must fall inside the run it interrupts; on a busy machine one may come after a
    # run's last unit (the writers compute ahead of the disk): then the chain starts again afresh
    late = []
    for attempt in range(3):
        (tmp_path / f"killed{attempt}").mkdir()
        killed = kind(tmp_path / f"killed{attempt}")
        try:
            landed = _kill_chain(killed, expected, unit_seconds, points, delays)
            break
        except _LateKill as error:
            late.append(str(error))
    else:
        pytest.fail(f"every kill chain had a kill point after its run had finished: {late}")

    kept = killed.kept()
    done = run("generate", *_generate(killed, "--resume"))
    said = kind.resumed.format(todo=kind.units - kept, units=kind.units, output=killed.output)
    if kind is NpyFile and kept == kind.units:   # the last kill came after the last slice, before the rename:
        said = said.replace("wrote ", "nothing to write: ", 1)    # the resume computes nothing, renames the file
    assert said in done.stdout, (done.stdout, landed)
    if kind is NpyFile and kept:                                   # the slices kept were not computed again
        assert f"{kind.units - kept} of {kind.units} slabs this run, {kept} kept" in done.stdout
    assert not killed.leftovers()
    assert killed.complete()
    resumed, fresh = killed.files(), clean.files()
    assert resumed.keys() == fresh.keys()
    for name in fresh:
        assert resumed[name] == fresh[name], (name, landed)
    if kind is not NpyFile:                                        # EXR frames and Zarr chunks: only the rest
        assert killed.kept() == kind.units
    assert not lock_path(killed.output).exists()


# --- exit statuses ------------------------------------------------------------------------------

#: Each exit status and a word of its documented meaning.
STATUSES = {0: "done", cli.EXIT_FAILURE: "failed", cli.EXIT_USAGE: "bad usage", cli.EXIT_INTERRUPTED: "interrupted"}


def test_exit_statuses_are_documented():
    docs = (Path(__file__).parents[2] / "docs" / "cli.md").read_text()
    for where, text in (("pyperlin-cl --help", run("--help").stdout),
                        ("pyperlin-cl generate --help", run("generate", "--help").stdout), ("docs/cli.md", docs)):
        for status, meaning in STATUSES.items():
            assert re.search(rf"^\W*{status}\W+[^\n]*\b{meaning}", text, re.MULTILINE), (where, status)


@pytest.mark.parametrize("status", STATUSES, ids=lambda s: f"{s}-{STATUSES[s].replace(' ', '-')}")
def test_exit_status(tmp_path, status):
    output = tmp_path / "v.npy"
    if status == 0:
        done = run("generate", "--shape", 4, 5, 6, "--output", output, check_status=0)
        np.testing.assert_array_equal(np.load(output), pn.Noise().grid((4, 5, 6), step=STEP))
        return
    if status == cli.EXIT_FAILURE:   # 256 MiB to write where files may hold 64 MiB: a full disk
        done = run("generate", "--shape", 64, 1024, 1024, "--output", output, check_status=None,
                   preexec_fn=file_size_limit(64 << 20))
        expected = "failed ([Errno 27] File too large): "
    elif status == cli.EXIT_USAGE:
        done = run("generate", "--shape", 0, 5, 6, "--output", output, check_status=None)
        expected = "--shape takes 1 to 4 positive sizes"
    else:
        npy = NpyFile(tmp_path)
        status_seen, stderr = signal_when(start("generate", *_generate(npy)), lambda: npy.reached(3, set()),
                                          signal.SIGINT)
        done = subprocess.CompletedProcess([], status_seen, "", stderr)
        expected = "interrupted: "
    assert done.returncode == status, done.stderr
    (line,) = done.stderr.splitlines()
    assert line.startswith("pyperlin-cl: error: ") and expected in line, line
    if status == cli.EXIT_INTERRUPTED:      # nothing under the final name; the slices done, kept for --resume
        (temporary,) = partial_files(output)
        assert sorted(tmp_path.iterdir()) == sorted([temporary, npy_records.partial_record_path(output)])
        assert f"kept in {temporary.name}" in line and "--resume" in line, line
    else:
        assert not list(tmp_path.iterdir())                    # nothing left, not even a temporary file


def test_signal_after_the_command_returned_is_one_line_and_status_130(tmp_path, monkeypatch, capsys):
    """A SIGINT landing while the SIGTERM handler is restored, after the file was written:
    one line and status 130, never a traceback; the file is complete under its name."""
    real = signal.signal

    def restore_then_interrupt(signum, handler):
        previous = real(signum, handler)
        if signum == signal.SIGTERM and handler is not cli._on_sigterm:     # the restore in main's teardown
            raise KeyboardInterrupt
        return previous

    output = tmp_path / "v.npy"
    monkeypatch.setattr(signal, "signal", restore_then_interrupt)
    try:
        status = cli.main(["generate", "--shape", "4", "5", "6", "--quiet", "--output", str(output)])
    except KeyboardInterrupt:
        pytest.fail("the interrupt escaped pyperlin-cl's main (a traceback for the user)")
    monkeypatch.undo()
    assert status == cli.EXIT_INTERRUPTED
    assert capsys.readouterr().err.splitlines() == [cli.INTERRUPTED_LINE]
    np.testing.assert_array_equal(np.load(output), pn.Noise().grid((4, 5, 6), step=STEP))


def test_npy_interrupted_after_its_rename_says_it_is_complete(tmp_path, monkeypatch, capsys):
    """Ctrl-C while the folder is synced, after the temporary file was renamed: the line says
    the file is complete (it is), not that it was not written."""
    output = tmp_path / "v.npy"
    interrupted_folder_sync(monkeypatch, at=1)
    assert cli.main(["generate", "--shape", "3", "8", "8", "--output", str(output)]) == cli.EXIT_INTERRUPTED
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("pyperlin-cl: error: interrupted after ") and f"{output} was complete" in line, line
    np.testing.assert_array_equal(np.load(output), pn.Noise().grid((3, 8, 8), step=STEP))
    assert sorted(tmp_path.iterdir()) == [output, npy_records.final_record_path(output)]


def test_sequence_interrupted_after_its_last_rename_says_it_is_complete(tmp_path, monkeypatch, capsys):
    """Ctrl-C while the folder is synced after the last frame's rename: all frames are complete
    and the line says so, instead of listing no missing frames."""
    interrupted_folder_sync(monkeypatch, at=3)
    pattern = tmp_path / "n.####.exr"
    assert cli.main(["generate", "--shape", "3", "8", "8", "--output", str(pattern)]) == cli.EXIT_INTERRUPTED
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("pyperlin-cl: error: interrupted after the last frame was written; all 3 frames"), line
    expected = pn.Noise().grid((3, 8, 8), step=STEP)
    for frame in range(3):
        np.testing.assert_array_equal(exr.read_parts(tmp_path / f"n.{frame + 1:04d}.exr")[0].pixels, expected[frame])


def test_npy_interrupted_with_force_keeps_the_file_there_before(tmp_path, monkeypatch, capsys):
    """--force over an existing file, interrupted mid-run: the old file is untouched and the
    line says so (not that no file is left)."""
    output = tmp_path / "v.npy"
    np.save(output, np.arange(6.0))
    before = output.read_bytes()
    failing_launch(monkeypatch, at=2, error=KeyboardInterrupt)
    argv = ["generate", "--shape", "3", "8", "8", "--force", "--output", str(output)]
    assert cli.main(argv) == cli.EXIT_INTERRUPTED
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("pyperlin-cl: error: interrupted: ") and "the file there before is unchanged" in line, line
    assert output.read_bytes() == before and sorted(tmp_path.iterdir()) == [output]


@pytest.mark.parametrize("output", ("v.npy", "n.####.exr", "v.zarr"))
def test_device_failure_mid_run_exits_1_and_resume_finishes(tmp_path, monkeypatch, capsys, output):
    """The device cannot run the 4th kernel launch (simulated driver status): one line, status 1,
    only complete files left; ``--resume`` then writes the rest."""
    zarr_options = ["--chunks", "1", "16", "16", "--scheduler", "sync"] if output.endswith(".zarr") else []
    argv = ["generate", "--shape", "6", "16", "16", *zarr_options, "--output", str(tmp_path / output)]
    failing_launch(monkeypatch, at=4, error=out_of_resources)
    assert cli.main(argv) == cli.EXIT_FAILURE
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("pyperlin-cl: error: ") and "OUT_OF_RESOURCES" in line, line
    expected = pn.Noise().grid((6, 16, 16), step=STEP)
    left = sorted(p.name for p in tmp_path.iterdir())
    if output == "v.npy":       # nothing under the final name; the 3 slices done are kept for --resume
        (temporary,) = partial_files(tmp_path / output)
        assert left == sorted([temporary.name, ".v.npy.partial.json"]) and "v.npy was not written" in line
        assert "the 3 of 6 slabs done are kept" in line and "--resume" in line, line
    elif output == "v.zarr":
        store = ZarrStore(tmp_path)
        store.check(expected)
        assert store.kept() == 3
    else:
        assert left == ["n.0001.exr", "n.0002.exr", "n.0003.exr"] and "--resume" in line
    monkeypatch.undo()
    assert cli.main(argv + ["--resume"]) == 0
    written = (np.load(tmp_path / output) if output == "v.npy" else
               ZarrStore(tmp_path)._array()[...] if output == "v.zarr" else
               np.stack([exr.read_parts(tmp_path / f"n.{f:04d}.exr")[0].pixels for f in range(1, 7)]))
    np.testing.assert_array_equal(written, expected)
