"""The ``.npy`` writer: one file, written slab by slab (volumes larger than memory work), atomic, resumable.

The grid is cut into slabs (:class:`~.npy_records.Layout`: z slices of a 3D grid, or
contiguous runs of at most 16 MiB), computed several consecutive slabs a launch (up to
:data:`~.pipeline.BATCH_BYTES`) and written with ``os.pwrite`` into a temporary file whose space was
reserved first (:mod:`.space`), so a full disk is an error before any noise is computed,
never a crash. A thread checksums and writes each batch while the next one is computed
(:mod:`.pipeline`). The file is renamed to its final name only
when complete (as :mod:`.atomic` does). Beside it, ``<name>.json``
(:mod:`.npy_records`) records the parameters and the CRC-32 of every slab; while it is
being written, ``.<name>.partial.json`` records the slabs done so far. ``resume=True``
keeps a complete file only if that record holds exactly this run's parameters and the
file's data has its checksums, and finishes an interrupted temporary file, keeping the
slabs whose data has the checksums recorded. The output's lock (:mod:`.locks`) is held
for the run: one writer at a time, and whatever temporary files it finds are stale.
"""

from __future__ import annotations

import io
import math
import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import checks
from ..regions import Region
from ..value_bounds import ValuesOverflow
from . import atomic, locks, space
from .atomic import check_folder_writable, check_writable
from .errors import IncompleteOutput
from .domain import check_domain
from ..field import Field, field_of, fitted
from .npy_records import (Layout, Record, crc, final_record_path, partial_record_path, read_record,
                          record_temporaries, verify, write_record)
from .pipeline import WriterThread, batch_length, settled, store_threads
from .progress import progress_bar
from .summary import ValueRange, Written, human_bytes

if TYPE_CHECKING:
    from ..curl import CurlNoise
    from ..noise import Noise

__all__ = ["write", "check", "RECORD_SECONDS"]

#: How often (seconds) a run writes down the slabs it has done, for a resume after a kill.
RECORD_SECONDS = 1.0


def _dims(shape) -> str:
    return "x".join(map(str, shape))


def check(path: "str | os.PathLike", shape, dtype="float32", *, derivatives: int = 0, resume: bool = False,
          overwrite: bool = False, domain=None) -> None:
    """The errors :func:`write` raises for its target and options, found before any noise is computed."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file name, got {type(path).__name__}")
    checks.derivatives(derivatives)
    check_domain(domain, len(checks.shape(shape)))
    checks.dtype(dtype)
    resume, overwrite = checks.boolean("resume", resume), checks.boolean("overwrite", overwrite)
    output = Path(path)
    if resume:
        if overwrite:
            raise ValueError("give either resume=True or overwrite=True, not both")
        if output.is_dir():
            raise IsADirectoryError(f"{output} is a folder, not a file name")
        check_folder_writable(output.parent)
    else:
        check_writable(output, overwrite)


def write(path: "str | os.PathLike", noise: "Noise | CurlNoise", shape, origin=0.0, step=checks.DEFAULT_STEP, *,
          derivatives: int = 0, resume: bool = False, overwrite: bool = False, progress: bool = True,
          domain=None) -> Written:
    """Write ``noise.grid(shape, origin, step)`` to the ``.npy`` file ``path``, bitwise equal to it.

    ``derivatives`` 1 or 2, or a :class:`~pyperlin_cl.curl.CurlNoise` for ``noise``: every
    component, the component axis first, as ``grid(..., derivatives=)`` / ``CurlNoise.grid``
    return them (shape (components,) + shape); the record names the components. Each slab of
    the grid is computed once for all its components, each component written where its
    volume lies, so memory stays bounded as for the value alone.

    An existing file is refused unless ``overwrite`` (it stays until the new one is complete)
    or ``resume``: then a file there is kept if its record (``<name>.json``) holds this run's
    parameters and its data has the recorded checksums (a ValueError otherwise), and an
    interrupted run's temporary file is finished, keeping the slabs that verify.
    ``progress``: a bar of slabs on stderr (on a terminal). Another run writing ``path``
    raises :class:`~.errors.OutputBusy`; a run stopped by an interrupt or a failure raises
    :class:`IncompleteOutput` saying what is on disk. ``domain``: physical coordinates, a (lo, hi)
    pair for every axis or one per axis (:mod:`.domain`), recorded in the record.
    """
    field = field_of(noise, len(checks.shape(shape)), derivatives, domain, grid=(shape, step))
    check(path, shape, field.dtype, resume=resume, overwrite=overwrite)
    shape, origin, step = field.noise.check_grid(shape, origin, step)
    field = field_of(fitted(noise, shape, origin, step), len(shape), derivatives, domain, grid=(shape, step))
    output = Path(path)
    with locks.hold(output):
        check(path, shape, field.dtype, resume=resume, overwrite=overwrite)   # again, now that no one else writes
        header = _header(field.file_shape(shape), field.dtype)
        layout = Layout.make(shape, field.dtype, len(header), field.components)
        record = Record.new(field.parameters(), layout.shape, origin, step, layout,
                            None if field.domain is None else field.domain.record(shape, step))
        if resume and output.exists():
            return _keep(output, record, field)
        partial = _resumable(output, record) if resume else None
        _remove_stale(output, keep=partial)
        return _write_file(output, field, origin, step, record, header, partial, progress)


def _header(shape, dtype: np.dtype) -> bytes:
    """The ``.npy`` header (format 1.0, as ``numpy.save`` writes it) of a C-ordered array."""
    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(buffer, {"descr": np.lib.format.dtype_to_descr(dtype),
                                                  "fortran_order": False, "shape": tuple(shape)})
    return buffer.getvalue()


# --- what an earlier run left -----------------------------------------------------------------

def _remove_stale(output: Path, keep: Path | None) -> None:
    """Delete the temporary files and records of runs no longer alive (the lock is ours), except ``keep``."""
    stale = [p for p in atomic.partial_files(output) if p != keep] + record_temporaries(output)
    if keep is None:
        stale.append(partial_record_path(output))
    atomic.remove_files(stale)


def _keep(output: Path, record: Record, field: Field) -> Written:
    """Resume over a file that exists: it stays only if its record and checksums say it is this run's."""
    final = final_record_path(output)
    stored = read_record(final)
    if stored is None:
        problem = f"has no record of the parameters it was written with ({final.name} is missing or unreadable)"
    else:
        problem = record.difference(stored)
        problem = None if problem is None else f"was written with {problem}"
    if problem is None:
        good, damage = verify(output, stored)
        if damage is None and not stored.complete:
            damage = "is not complete according to its record"
        if damage is not None:
            raise ValueError(f"resume=True: {output} {damage} (it was changed or damaged after it was written); "
                             "use overwrite=True to rewrite it")
    elif not _recover_record(output, record):
        raise ValueError(f"resume=True: {output} {problem}; use overwrite=True to rewrite it")
    _remove_stale(output, keep=None)
    return Written(f"{output} is complete ({_dims(record.layout.shape)} {field.dtype.name}; {final.name} holds "
                   f"this run's parameters and the checksums of its {record.layout.count} slabs, which its data "
                   "matches)", 0, 0)


def _recover_record(output: Path, record: Record) -> bool:
    """A run stopped after renaming its complete file and before writing ``<name>.json``: its
    partial record still holds this run's parameters and every checksum. Write the final record
    from it when the file matches; False when there is no such record or the file does not match."""
    found = read_record(partial_record_path(output))
    if found is None or not found.complete or record.difference(found) is not None:
        return False
    good, damage = verify(output, found)
    if damage is not None or len(good) != found.layout.count:
        return False
    found.data = None
    write_record(final_record_path(output), found, durable=True)
    partial_record_path(output).unlink(missing_ok=True)
    atomic.fsync_folder(output.parent)
    return True


def _resumable(output: Path, record: Record) -> Path | None:
    """The temporary file of an interrupted run of this grid that ``record`` can continue, with the
    checksums of its slabs that verify copied into ``record``; None when there is none."""
    found = read_record(partial_record_path(output))
    if found is None or found.data is None or record.difference(found) is not None:
        return None
    data = output.parent / found.data
    if data not in atomic.partial_files(output):
        return None
    good, _ = verify(data, found)
    if not good:
        return None
    for index in good:
        record.checksums[index] = found.checksums[index]
    return data


# --- writing ------------------------------------------------------------------------------------

def _write_file(output: Path, field: Field, origin, step, record: Record, header: bytes, partial: Path | None,
                progress: bool) -> Written:
    layout = record.layout
    replaced = output.exists()           # when overwriting: the file there before stays until the rename
    kept = record.done
    values = ValueRange()
    temporary, handle, inode = partial, None, None
    try:
        if temporary is None:
            # The name is chosen first and the file created inside the try: an interrupt landing
            # just after the creation still removes it.
            temporary = atomic.temporary_name(output)
            handle = os.open(temporary, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o666)
            space.write_at(handle, header, 0)
            os.ftruncate(handle, layout.offset + layout.nbytes)
        else:
            handle = os.open(temporary, os.O_RDWR)
            _values_of_kept(temporary, record, values)
        inode = os.fstat(handle).st_ino
        record.data = temporary.name
        space.reserve(handle, 0, layout.offset + layout.nbytes)
        write_record(partial_record_path(output), record)
        computed = _fill(handle, field, origin, step, record, values, output, progress)
        os.fsync(handle)
        write_record(partial_record_path(output), record)     # complete: what recovers a stop after the rename
        closing, handle = handle, None
        os.close(closing)
        os.replace(temporary, output)
        done = Record(record.grid, layout, record.checksums)
        write_record(final_record_path(output), done, durable=True)
        partial_record_path(output).unlink(missing_ok=True)
        atomic.fsync_folder(output.parent)
    except (KeyboardInterrupt, OSError, MemoryError, RuntimeError) as error:   # after the checks: a fault
        if handle is not None:
            os.close(handle)
        raise _stopped(error, output, temporary, inode, record, replaced) from error
    this_run = "" if not kept else (f", {layout.count - kept} of {layout.count} slabs this run, {kept} kept "
                                    "from an interrupted run")
    return Written(f"{output} ({_dims(layout.shape)} {field.dtype.name}, {field.describe()}{this_run})",
                   output.stat().st_size, computed, values)


def _values_of_kept(temporary: Path, record: Record, values: ValueRange) -> None:
    """Fold the kept slabs of ``temporary`` into ``values`` (the summary's range covers the whole file)."""
    stored = np.load(temporary, mmap_mode="r", allow_pickle=False).reshape(-1)
    layout = record.layout
    for index, slab in enumerate(layout.slabs()):
        if record.checksums[index] is not None:
            start = (layout.byte_offset(slab) - layout.offset) // layout.dtype.itemsize
            values.update(np.asarray(stored[start:start + slab.size]))
    del stored


def _fill(handle: int, field: Field, origin, step, record: Record, values: ValueRange, output: Path,
          progress: bool) -> int:
    """Compute and write every slab ``record`` has no checksum for, recording them as they are done;
    returns how many samples were computed. With components, each slab of the grid is computed
    once and each component's part written into that component's volume.

    Consecutive slabs are computed together, several in one launch (:func:`_batches`), into
    one of two buffers, while a thread (:class:`~.pipeline.WriterThread`) has the batch before
    checksummed, written and folded into ``values`` slab by slab (by a few threads at once:
    zlib's CRC, ``os.pwrite`` and numpy's min and max release the GIL), records them and
    writes the record every :data:`RECORD_SECONDS`. On an error the slabs computed before it
    are written before this returns (the thread is drained), and every slab on disk is in
    the record."""
    layout, count = record.layout, field.components
    per = count or 1
    grid_shape = layout.shape if count is None else layout.shape[1:]
    block_shape = layout.block if count is None else layout.block[1:]
    per_component = layout.count // per
    indices = [[c * per_component + s for c in range(per)] for s in range(per_component)]   # a slab's, per component
    todo = [(s, slab) for s, slab in enumerate(layout.grid_slabs(count))
            if any(record.checksums[i] is None for i in indices[s])]
    batches = _batches(todo, per * math.prod(block_shape) * layout.dtype.itemsize)
    largest = max((region.size for region, _ in batches), default=0)
    buffers = [np.empty(per * largest, dtype=layout.dtype) for _ in range(min(2, len(batches)))]
    unit = "slice" if len(grid_shape) == 3 and block_shape[1:] == grid_shape[1:] else "slab"
    tally = {"recorded": time.monotonic(), "computed": 0}

    def store(where: Region, piece: np.ndarray) -> tuple[int, ValueRange]:     # in a thread of the pool
        piece = np.ascontiguousarray(piece)        # a view: slabs are contiguous runs of the batch
        offset, found = layout.byte_offset(where), ValueRange()
        checksum = crc(piece)
        space.write_at(handle, piece, offset)
        space.write_back(handle, offset, piece.nbytes)
        found.update(piece)
        return checksum, found

    def write(job) -> None:                      # in the writer thread, one batch after the other
        region, members, block = job
        pieces = []                              # (record index, slab of the file, its store), in file order
        try:
            for s, slab in members:
                within = slab.within(region)
                parts = [(slab, block[within])] if count is None else [
                    (Region((c, *slab.start), (1, *slab.shape)), block[(c, *within)]) for c in range(count)]
                pieces += [(index, where, pool.submit(store, where, piece))
                           for index, (where, piece) in zip(indices[s], parts) if record.checksums[index] is None]
        finally:
            results, failure = settled([stored for _, _, stored in pieces])     # none left in flight
            for (index, where, _), result in zip(pieces, results):
                if result is not None:           # on disk: recorded, after a failure too
                    record.checksums[index], found = result
                    values.merge(found)
                    tally["computed"] += where.size
        bar.update(len(members))
        if failure is not None:
            raise failure
        if time.monotonic() - tally["recorded"] >= RECORD_SECONDS:
            write_record(partial_record_path(output), record)
            tally["recorded"] = time.monotonic()

    with progress_bar(len(todo), unit, not progress, output.name) as bar, \
            ThreadPoolExecutor(store_threads(), thread_name_prefix="pyperlin-npy-store") as pool:
        with WriterThread(write, buffers, name="pyperlin-npy-writer") as writer:
            for region, members in batches:
                buffer = writer.buffer()
                block = buffer[:per * region.size].reshape(field.file_shape(region.shape))
                field.region(grid_shape, region.slices, origin, step, out=block)
                writer.put((region, members, block), buffer)
    return tally["computed"]


def _batches(todo: list, slab_bytes: int) -> list[tuple[Region, list]]:
    """``todo`` (``(index, slab)`` of the grid, in file order) in batches computed by one launch
    each: runs of consecutive slabs that together make a box, as many as
    :func:`~.pipeline.batch_length` gives (``slab_bytes`` a slab, every component), so that
    there are batches to write while others are computed."""
    most = batch_length(len(todo), slab_bytes)
    batches: list[tuple[Region, list]] = []
    for s, slab in todo:
        if batches:
            region, members = batches[-1]
            joined = _joined(region, slab) if len(members) < most and members[-1][0] == s - 1 else None
            if joined is not None:
                batches[-1] = (joined, members)
                members.append((s, slab))
                continue
        batches.append((slab, [(s, slab)]))
    return batches


def _joined(first: Region, then: Region) -> Region | None:
    """The box ``first`` and ``then`` make together where ``then`` continues ``first`` along one axis."""
    differ = [k for k in range(first.ndim) if (first.start[k], first.shape[k]) != (then.start[k], then.shape[k])]
    if len(differ) != 1 or then.start[differ[0]] != first.stop[differ[0]]:
        return None
    k = differ[0]
    return Region(first.start, (*first.shape[:k], first.shape[k] + then.shape[k], *first.shape[k + 1:]))


def _stopped(error: BaseException, output: Path, temporary: Path | None, inode: int | None, record: Record,
             replaced: bool) -> IncompleteOutput:
    """The error for a run stopped by ``error``; keeps or removes its temporary file first."""
    interrupted = isinstance(error, KeyboardInterrupt)
    stopped = "interrupted" if interrupted else f"failed ({error})"
    if _holds_file(output, inode):       # the fault came after the rename (writing the record, syncing the folder)
        return IncompleteOutput(f"{stopped} after {output} was complete under its name; rerun with resume=True "
                                "to check it", interrupted=interrupted)
    left = "the file there before is unchanged" if replaced else "no file is left under that name"
    overflow = isinstance(error, ValuesOverflow)       # a rerun would overflow again: nothing is kept
    # Slices done are kept for resume=True, which continues them only where no file is in the way
    # (it never replaces a file it cannot tell is this run's): not when a file was being replaced.
    if temporary is not None and record.done and not replaced and not overflow:
        try:
            write_record(partial_record_path(output), record)
        except BaseException:
            pass
        else:
            size = human_bytes(temporary.stat().st_size) if temporary.exists() else "?"
            return IncompleteOutput(
                f"{stopped}: {output} was not written ({left}); the {record.done} of {record.layout.count} slabs "
                f"done are kept in {temporary.name} ({size}): rerun with resume=True to finish it (a run without "
                "resume=True removes it)", interrupted=interrupted)
    atomic.remove_files([p for p in (temporary, partial_record_path(output)) if p is not None])
    if overflow:
        return IncompleteOutput(f"{stopped}: {output} was not written ({left}, the temporary file removed)",
                                interrupted=False)
    advice = "make room for it and rerun" if space.is_disk_full(error) else "rerun to write it"
    return IncompleteOutput(f"{stopped}: {output} was not written ({left}); {advice}", interrupted=interrupted)


def _holds_file(path: Path, inode: int | None) -> bool:
    """Whether ``path`` is the file whose inode was ``inode`` (the temporary file, once renamed)."""
    try:
        return inode is not None and os.stat(path).st_ino == inode
    except OSError:
        return False
