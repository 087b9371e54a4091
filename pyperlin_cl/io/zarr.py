"""Volumes beyond one machine's memory: noise written chunk by chunk to a Zarr v3 store, through Dask.

* :func:`to_zarr` -- a Zarr v3 store (a group that ``xarray.open_zarr`` and OME-Zarr readers
  open: the field's array (``noise`` for the value), coordinate arrays x, y, z and OME-NGFF metadata;
  :mod:`.zarr_layout`), one task per chunk (compute, then store that chunk),
  handed to the scheduler a bounded number at a time (:mod:`.task_window`), so memory,
  and the time before the first chunk is stored, stay the same whatever the volume size.
  The data array's attributes record every noise parameter, the grid's origin, step and shape.
  It returns a :class:`ZarrWrite`; :func:`write` is the same write reporting a
  :class:`~pyperlin_cl.io.summary.Written`, as the other writers do.
* Resuming: every chunk ends with a CRC-32C checksum, and the local store writes each
  chunk as one whole object (a temporary file renamed over its key). A resumed write reads
  back every chunk whose key exists (in the chunk tasks, on the workers), keeps those that
  decode whole, and computes the missing and damaged ones (:mod:`.zarr_chunks`).
* One writer at a time: the store's lock (:mod:`.locks`) is held for the write, and the
  store records the token of the write in progress, which every chunk task checks before
  it stores its chunk.

Chunks are :func:`pyperlin_cl.regions.chunk_region` boxes of the grid, each computed by
:meth:`Noise.grid_region` (global sample indices), so the store equals :meth:`Noise.grid`
bit for bit at any chunk shape.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import secrets
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

try:
    import zarr
except ImportError as error:  # pragma: no cover - exercised only without the extra
    raise ImportError(f"pyperlin_cl.io.zarr needs dask and zarr ({error}): "
                      "pip install 'pyperlin-cl[scale]'") from error

from .. import checks
from ..version import __version__
from ..regions import chunk_counts
from ..value_bounds import ValuesOverflow
from . import locks
from .chunk_source import DEFAULT_CHUNKS, GridSpec
from .dask import check_scheduler, resolve_scheduler
from .field_source import FieldSource
from ..field import UNITS, Field, field_of, fitted
from .errors import IncompleteOutput
from .progress import progress_bar
from .summary import Written
from .task_window import run_windowed
from .zarr_chunks import ATTRIBUTE_KEY, KEPT, REPAIRED, ChunkJob, store_chunk
from .domain import Domain, check_domain
from .zarr_layout import DATA_ARRAY, StoreTarget, consolidate, noise_array_of, open_noise_array, write_coordinates
from .zarr_store import (COMPRESSORS, DEFAULT_COMPRESSOR, check_resumable, chunk_key, chunk_shape,
                         compressor_codecs, create_store, missing_chunks, prepare_store, store_attributes)

if TYPE_CHECKING:                   # io builds on noise; noise reaches io only through its methods
    from ..curl import CurlNoise
    from ..noise import Noise

__all__ = ["write", "check", "to_zarr", "ZarrWrite", "missing_chunks", "chunk_shape", "compressor_codecs",
           "prepare_store", "open_noise_array", "noise_array_of", "chunk_key", "COMPRESSORS", "DEFAULT_COMPRESSOR",
           "DEFAULT_CHUNKS", "ATTRIBUTE_KEY", "DATA_ARRAY"]


@dataclass(frozen=True)
class ZarrWrite:
    """What :func:`to_zarr` did. ``chunks_written`` counts the chunks stored this run, of which
    ``chunks_repaired`` replaced damaged ones; ``chunk_seconds`` is the sum of the chunk tasks'
    own times (reading back, computing, storing), against which ``seconds`` shows the overhead.
    ``path`` is the local folder (None for a store object that is not one); ``store`` what was written to."""

    path: Path | None
    shape: tuple[int, ...]
    chunks: tuple[int, ...]
    dtype: np.dtype
    chunks_total: int
    chunks_written: int
    seconds: float
    chunks_repaired: int = 0
    chunk_seconds: float = 0.0
    store: object = None

    def stored_bytes(self) -> int:
        """Bytes the store takes now."""
        return StoreTarget.of(self.store if self.store is not None else self.path).stored_bytes()

    def open(self) -> "zarr.Array":
        """The written samples' array, read-only."""
        return open_noise_array(self.store if self.store is not None else self.path)


@dataclass
class _Tally:
    """Chunks done so far, by outcome, and the seconds the tasks took."""

    started: bool = False       # the store exists and chunk tasks are being handed out
    created: bool = False       # by this run (not resumed): removed again when its values overflow
    stored: int = 0
    repaired: int = 0
    kept: int = 0
    seconds: float = 0.0


def _remove_partial_files(target: StoreTarget) -> None:
    """Delete the temporary files a killed writer can leave in a local store (never a chunk key);
    the lock is ours."""
    if target.folder is not None:
        for stale in target.folder.rglob("*.partial"):
            stale.unlink(missing_ok=True)


def _lock(target: StoreTarget):
    """The store's lock for a local folder; a store object that is no local folder has none."""
    return locks.hold(target.folder, parameter="store") if target.folder is not None else contextlib.nullcontext()


def check(store, shape, dtype="float32", *, chunks=None, compressor=None, scheduler=None,
          resume: bool = False, overwrite: bool = False, derivatives: int = 0, domain=None) -> None:
    """The errors :func:`to_zarr` raises for its target and options, found before any noise is computed."""
    checks.derivatives(derivatives)
    target = StoreTarget.of(store)
    shape = checks.shape(shape)
    check_domain(domain, len(shape))
    chunk_shape(chunks, shape, checks.dtype(dtype))
    compressor_codecs(compressor)
    check_scheduler(scheduler)
    prepare_store(target, resume=checks.boolean("resume", resume), overwrite=checks.boolean("overwrite", overwrite))


def to_zarr(noise: "Noise | CurlNoise", store, shape, origin=0.0, step=checks.DEFAULT_STEP, *, chunks=None,
            compressor=None, scheduler=None, resume: bool = False, overwrite: bool = False, progress: bool = True,
            derivatives: int = 0, domain=None) -> ZarrWrite:
    """Write ``noise.grid(shape, origin, step)`` to a Zarr v3 store, chunk by chunk.

    ``store``: a folder path (``vol.zarr``) or a zarr store object (``zarr.storage.LocalStore``,
    ``FsspecStore``, ``MemoryStore``; only a local folder is locked against a second writer, and
    the workers of a cluster must reach the store: a ``MemoryStore`` serves local threads only).
    The store is a group (:mod:`.zarr_layout`): the field's array (``noise`` for the value;
    ``gradient``, ``hessian``, ``velocity``, ``potential`` for fields), coordinate arrays ``x``,
    ``y``, ``z`` (lattice units, or ``domain``'s) and OME-NGFF metadata, consolidated, so
    ``xarray.open_zarr(path)``, napari and OME-Zarr readers open it; :func:`open_noise_array`
    gives the samples' array. ``domain``: physical coordinates, a (lo, hi) pair for every axis
    or one per axis, x first (:mod:`.domain`), recorded in the coordinate arrays and attributes.

    ``chunks``: one size per axis (an int for all; cut to the grid, at most 1 GiB a chunk);
    None: :data:`DEFAULT_CHUNKS`, or the stored chunks when resuming. ``compressor``: a name
    in :data:`COMPRESSORS` (default blosc: LZ4 with byte shuffle) or a zarr codec; None keeps
    the stored one when resuming. A CRC-32C checksum follows it in every chunk.
    ``scheduler``: see :func:`~pyperlin_cl.io.dask.resolve_scheduler`. ``resume``: finish
    an interrupted write of the same noise and grid, keeping the stored chunks that read back
    whole and computing the others; ``overwrite``: replace an existing store. ``progress``: a
    tqdm bar of chunks (stderr). The store's ``pyperlin_cl`` attribute records the noise
    parameters, shape, origin and step (on the field's array), and ``complete`` (False until every chunk is stored).
    Chunks not written read as NaN. A path must be on a filesystem every worker sees.
    Another run writing the same store raises :class:`~.errors.OutputBusy`.

    ``derivatives`` 1 or 2, or a :class:`~pyperlin_cl.curl.CurlNoise` (or its ``staggered()`` or
    ``potential()``) for ``noise``: the array gets a leading ``component`` axis (one component a
    chunk; ``chunks`` are the grid's axes) with the coordinate ``component`` (vx, vy, vz; value,
    dx, ...), its attribute ``components`` lists them, and the OME metadata calls that axis a
    channel axis; a chunk task computes every component of its box once.
    """
    return _locked_write(noise, store, shape, origin, step, chunks, compressor, scheduler, resume, overwrite,
                         progress, _Tally(), derivatives, domain)


def _locked_write(noise: "Noise | CurlNoise", store, shape, origin, step, chunks, compressor, scheduler, resume: bool,
                  overwrite: bool, progress: bool, tally: _Tally, derivatives: int = 0, domain=None) -> ZarrWrite:
    target = StoreTarget.of(store)
    field = field_of(noise, len(checks.shape(shape)), derivatives, domain, grid=(shape, step))
    options = dict(chunks=chunks, compressor=compressor, scheduler=scheduler, resume=resume, overwrite=overwrite)
    check(target.store, shape, field.dtype, **options)
    grid = GridSpec.make(field.noise, shape, origin, step)
    field = field_of(fitted(noise, grid.shape, grid.origin, grid.step), len(grid.shape), derivatives, domain,
                     grid=(grid.shape, grid.step))
    domain = field.domain
    with _lock(target):
        check(target.store, shape, field.dtype, **options)      # again, now that no one else writes
        return _write_store(field, target, grid, chunks, compressor, scheduler, resume, overwrite, progress, tally,
                            domain)


def _write_store(field: Field, target: StoreTarget, grid: GridSpec, chunks, compressor, scheduler, resume: bool,
                 overwrite: bool, progress: bool, tally: _Tally, domain: Domain | None = None) -> ZarrWrite:
    names = () if field.components is None else field.names
    leading = () if field.components is None else (1,)
    wanted_chunks = None if chunks is None else chunk_shape(chunks, grid.shape, field.dtype)
    codecs = None if compressor is None else compressor_codecs(compressor)
    expected = store_attributes(field.parameters(), grid, names,
                                None if domain is None else domain.record(grid.shape, grid.step))
    resuming = prepare_store(target, resume=resume, overwrite=overwrite)
    run = secrets.token_hex(8)
    chosen = resolve_scheduler(scheduler)         # connects to a cluster before the store is touched
    try:
        if resuming:
            group = zarr.open_group(store=target.store, mode="r+", use_consolidated=False)
            array = noise_array_of(group)             # an earlier version's store keeps its array's name
            check_resumable(target.label, array, expected, None if wanted_chunks is None else (*leading, *wanted_chunks),
                            codecs, field.dtype)
            _remove_partial_files(target)
            write_coordinates(group, grid, domain)
            array.update_attributes({ATTRIBUTE_KEY: {**dict(array.attrs)[ATTRIBUTE_KEY], "complete": False,
                                                     "run": run}})
            consolidate(target)
        else:
            attributes = {**expected, "complete": False, "writer": f"pyperlin-cl {__version__}", "run": run}
            array = create_store(target, grid, wanted_chunks or chunk_shape(None, grid.shape), field.dtype,
                                 codecs if codecs is not None else compressor_codecs(None), attributes, overwrite,
                                 names, field.variable, domain, field.parameters().get("units", UNITS))
            consolidate(target)
        chunks = tuple(array.chunks)[len(leading):]
        counts = chunk_counts(grid.shape, chunks)
        total = math.prod(counts) if all(grid.shape) else 0
        job = ChunkJob(FieldSource(field.source, field.order if field.kind == "derivatives" else 0), grid,
                       target.store, chunks, run, verify=resuming, components=field.components,
                       array=array.basename)
        tally.started = True
        start = time.perf_counter()
        with progress_bar(total, "chunk", quiet=not progress, description="chunks") as bar:
            def done(result) -> None:
                outcome, seconds = result
                tally.seconds += seconds
                if outcome == KEPT:
                    tally.kept += 1
                else:
                    tally.stored += 1
                    tally.repaired += outcome == REPAIRED
                bar.update(1)

            coords = itertools.product(*map(range, counts)) if total else iter(())
            tally.created = not resuming
            try:
                run_windowed(store_chunk, coords, chosen, done, args=(job,))
            except ValuesOverflow:
                # values no rerun can store: a store this run began is not left half written
                if tally.created and target.folder is not None:
                    shutil.rmtree(target.folder, ignore_errors=True)
                raise
        seconds = time.perf_counter() - start
    finally:
        chosen.close()
    final = {key: value for key, value in dict(array.attrs)[ATTRIBUTE_KEY].items() if key != "run"}
    array.update_attributes({ATTRIBUTE_KEY: {**final, "complete": True}})
    consolidate(target)
    return ZarrWrite(target.folder, field.file_shape(grid.shape), (*leading, *chunks), field.dtype, total,
                     tally.stored, seconds, tally.repaired, tally.seconds, target.store)


def write(path, noise: "Noise | CurlNoise", shape, origin=0.0, step=checks.DEFAULT_STEP, *, chunks=None,
          compressor=None, scheduler=None, resume: bool = False, overwrite: bool = False, progress: bool = True,
          derivatives: int = 0, domain=None) -> Written:
    """:func:`to_zarr` with the writers' argument order, reporting what it wrote as a ``Written``.

    An interrupt raises :class:`IncompleteOutput` (the chunks stored are whole and kept).
    """
    tally = _Tally()
    try:
        result = _locked_write(noise, path, shape, origin, step, chunks, compressor, scheduler, resume, overwrite,
                               progress, tally, derivatives, domain)
    except KeyboardInterrupt as error:
        raise IncompleteOutput(f"interrupted before {path} was complete ({tally.stored} chunks stored this run; "
                               "the chunks stored are whole and kept, its 'complete' attribute stays false); "
                               "rerun with resume=True to write the missing chunks", interrupted=True) from error
    except ValuesOverflow as error:
        kept = ("the store this run began is removed" if tally.created else
                "the chunks stored are whole and kept, its 'complete' attribute stays false")
        raise IncompleteOutput(f"failed ({error}) before {path} was complete; {kept}", interrupted=False) from error
    except OSError as error:
        if not tally.started:      # before the store was there to write into: the error as it is
            raise
        raise IncompleteOutput(f"failed ({error}) before {path} was complete ({tally.stored} chunks stored this "
                               "run; the chunks stored are whole and kept, its 'complete' attribute stays false); "
                               "rerun with resume=True to write the missing chunks", interrupted=False) from error
    dims = "x".join(map(str, result.shape))
    repaired = f", {result.chunks_repaired} of them replacing damaged chunks" if result.chunks_repaired else ""
    field = field_of(noise, len(checks.shape(shape)), derivatives)
    each = "" if field.components is None else f" of the grid (each {field.components} component chunks)"
    description = (f"{StoreTarget.of(result.store).label} ({dims} {result.dtype.name}, {field.describe()}, chunks "
                   f"{'x'.join(map(str, result.chunks))}, {result.chunks_written} of {result.chunks_total} "
                   f"chunks{each} this run{repaired})")
    samples = math.prod(result.shape) * result.chunks_written // max(result.chunks_total, 1)
    return Written(description, result.stored_bytes(), samples, values=None)
