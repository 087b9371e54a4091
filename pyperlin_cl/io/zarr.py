"""Volumes beyond one machine's memory: noise written chunk by chunk to a Zarr v3 store, through Dask.

* :func:`to_zarr` -- a Zarr v3 store, one task per chunk (compute, then store that chunk),
  handed to the scheduler a bounded number at a time (:mod:`.task_window`), so memory,
  and the time before the first chunk is stored, stay the same whatever the volume size.
  The array's attributes record every noise parameter, the grid's origin, step and shape.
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

import itertools
import math
import os
import secrets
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
from . import locks
from .dask import DEFAULT_CHUNKS, GridSpec, NoiseSource, check_scheduler, resolve_scheduler
from .errors import IncompleteOutput
from .progress import progress_bar
from .summary import Written
from .task_window import run_windowed
from .zarr_chunks import ATTRIBUTE_KEY, KEPT, REPAIRED, ChunkJob, store_chunk
from .zarr_store import (COMPRESSORS, DEFAULT_COMPRESSOR, check_resumable, chunk_shape, compressor_codecs,
                         create_store, missing_chunks, prepare_store, store_attributes)

if TYPE_CHECKING:                   # io builds on noise; noise reaches io only through its methods
    from ..noise import Noise

__all__ = ["write", "check", "to_zarr", "ZarrWrite", "missing_chunks", "chunk_shape", "compressor_codecs",
           "prepare_store", "COMPRESSORS", "DEFAULT_COMPRESSOR", "DEFAULT_CHUNKS", "ATTRIBUTE_KEY"]


@dataclass(frozen=True)
class ZarrWrite:
    """What :func:`to_zarr` did. ``chunks_written`` counts the chunks stored this run, of which
    ``chunks_repaired`` replaced damaged ones; ``chunk_seconds`` is the sum of the chunk tasks'
    own times (reading back, computing, storing), against which ``seconds`` shows the overhead."""

    path: Path
    shape: tuple[int, ...]
    chunks: tuple[int, ...]
    dtype: np.dtype
    chunks_total: int
    chunks_written: int
    seconds: float
    chunks_repaired: int = 0
    chunk_seconds: float = 0.0

    def stored_bytes(self) -> int:
        """Bytes the store takes on disk now."""
        return sum(p.stat().st_size for p in self.path.rglob("*") if p.is_file())

    def open(self) -> "zarr.Array":
        """The written array, read-only."""
        return zarr.open_array(str(self.path), mode="r")


@dataclass
class _Tally:
    """Chunks done so far, by outcome, and the seconds the tasks took."""

    started: bool = False       # the store exists and chunk tasks are being handed out
    stored: int = 0
    repaired: int = 0
    kept: int = 0
    seconds: float = 0.0


def _remove_partial_files(path: Path) -> None:
    """Delete the temporary files a killed writer can leave (never a chunk key); the lock is ours."""
    for stale in path.rglob("*.partial"):
        stale.unlink(missing_ok=True)


def _store_path(store) -> Path:
    if not isinstance(store, (str, os.PathLike)):
        raise TypeError(f"store must be a path to a folder (.zarr), got {type(store).__name__}")
    return Path(store).absolute()


def check(store: "str | os.PathLike", shape, dtype="float32", *, chunks=None, compressor=None, scheduler=None,
          resume: bool = False, overwrite: bool = False) -> None:
    """The errors :func:`to_zarr` raises for its target and options, found before any noise is computed."""
    path = _store_path(store)
    shape = checks.shape(shape)
    chunk_shape(chunks, shape, checks.dtype(dtype))
    compressor_codecs(compressor)
    check_scheduler(scheduler)
    prepare_store(path, resume=checks.boolean("resume", resume), overwrite=checks.boolean("overwrite", overwrite))


def to_zarr(noise: Noise, store, shape, origin=0.0, step=checks.DEFAULT_STEP, *, chunks=None, compressor=None,
            scheduler=None, resume: bool = False, overwrite: bool = False, progress: bool = True) -> ZarrWrite:
    """Write ``noise.grid(shape, origin, step)`` to a Zarr v3 store at path ``store``, chunk by chunk.

    ``chunks``: one size per axis (an int for all; cut to the grid, at most 1 GiB a chunk);
    None: :data:`DEFAULT_CHUNKS`, or the stored chunks when resuming. ``compressor``: a name
    in :data:`COMPRESSORS` (default blosc: LZ4 with byte shuffle) or a zarr codec; None keeps
    the stored one when resuming. A CRC-32C checksum follows it in every chunk.
    ``scheduler``: see :func:`~pyperlin_cl.io.dask.resolve_scheduler`. ``resume``: finish
    an interrupted write of the same noise and grid, keeping the stored chunks that read back
    whole and computing the others; ``overwrite``: replace an existing store. ``progress``: a
    tqdm bar of chunks (stderr). The store's ``pyperlin_cl`` attribute records the noise
    parameters, shape, origin and step, and ``complete`` (False until every chunk is stored).
    Chunks not written read as NaN. The path must be on a filesystem every worker sees.
    Another run writing the same store raises :class:`~.errors.OutputBusy`.
    """
    return _locked_write(noise, store, shape, origin, step, chunks, compressor, scheduler, resume, overwrite,
                         progress, _Tally())


def _locked_write(noise: Noise, store, shape, origin, step, chunks, compressor, scheduler, resume: bool,
                  overwrite: bool, progress: bool, tally: _Tally) -> ZarrWrite:
    path = _store_path(store)
    options = dict(chunks=chunks, compressor=compressor, scheduler=scheduler, resume=resume, overwrite=overwrite)
    check(path, shape, noise.dtype, **options)
    grid = GridSpec.make(noise, shape, origin, step)
    with locks.hold(path):
        check(path, shape, noise.dtype, **options)      # again, now that no one else writes
        return _write_store(noise, path, grid, chunks, compressor, scheduler, resume, overwrite, progress, tally)


def _write_store(noise: Noise, path: Path, grid: GridSpec, chunks, compressor, scheduler, resume: bool,
                 overwrite: bool, progress: bool, tally: _Tally) -> ZarrWrite:
    wanted_chunks = None if chunks is None else chunk_shape(chunks, grid.shape, noise.dtype)
    codecs = None if compressor is None else compressor_codecs(compressor)
    expected = store_attributes(noise, grid)
    resuming = prepare_store(path, resume=resume, overwrite=overwrite)
    run = secrets.token_hex(8)
    chosen = resolve_scheduler(scheduler)         # connects to a cluster before the store is touched
    try:
        if resuming:
            array = zarr.open_array(str(path), mode="r+")
            check_resumable(path, array, expected, wanted_chunks, codecs, noise.dtype)
            _remove_partial_files(path)
            array.update_attributes({ATTRIBUTE_KEY: {**dict(array.attrs)[ATTRIBUTE_KEY], "complete": False,
                                                     "run": run}})
        else:
            attributes = {**expected, "complete": False, "writer": f"pyperlin-cl {__version__}", "run": run}
            array = create_store(path, grid, wanted_chunks or chunk_shape(None, grid.shape), noise.dtype,
                                 codecs if codecs is not None else compressor_codecs(None), attributes, overwrite)
        chunks = tuple(array.chunks)
        counts = chunk_counts(grid.shape, chunks)
        total = math.prod(counts) if all(grid.shape) else 0
        job = ChunkJob(NoiseSource(noise), grid, str(path), chunks, run, verify=resuming)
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
            run_windowed(store_chunk, coords, chosen, done, args=(job,))
        seconds = time.perf_counter() - start
    finally:
        chosen.close()
    final = {key: value for key, value in dict(array.attrs)[ATTRIBUTE_KEY].items() if key != "run"}
    array.update_attributes({ATTRIBUTE_KEY: {**final, "complete": True}})
    return ZarrWrite(path, grid.shape, chunks, noise.dtype, total, tally.stored, seconds, tally.repaired,
                     tally.seconds)


def write(path: "str | os.PathLike", noise: Noise, shape, origin=0.0, step=checks.DEFAULT_STEP, *, chunks=None, compressor=None,
          scheduler=None, resume: bool = False, overwrite: bool = False, progress: bool = True) -> Written:
    """:func:`to_zarr` with the writers' argument order, reporting what it wrote as a ``Written``.

    An interrupt raises :class:`IncompleteOutput` (the chunks stored are whole and kept).
    """
    tally = _Tally()
    try:
        result = _locked_write(noise, path, shape, origin, step, chunks, compressor, scheduler, resume, overwrite,
                               progress, tally)
    except KeyboardInterrupt as error:
        raise IncompleteOutput(f"interrupted before {path} was complete ({tally.stored} chunks stored this run; "
                               "the chunks stored are whole and kept, its 'complete' attribute stays false); "
                               "rerun with resume=True to write the missing chunks", interrupted=True) from error
    except OSError as error:
        if not tally.started:      # before the store was there to write into: the error as it is
            raise
        raise IncompleteOutput(f"failed ({error}) before {path} was complete ({tally.stored} chunks stored this "
                               "run; the chunks stored are whole and kept, its 'complete' attribute stays false); "
                               "rerun with resume=True to write the missing chunks", interrupted=False) from error
    dims = "x".join(map(str, result.shape))
    repaired = f", {result.chunks_repaired} of them replacing damaged chunks" if result.chunks_repaired else ""
    description = (f"{result.path} ({dims} {result.dtype.name}, {noise.variant.name}, chunks "
                   f"{'x'.join(map(str, result.chunks))}, {result.chunks_written} of {result.chunks_total} "
                   f"chunks this run{repaired})")
    samples = math.prod(result.shape) * result.chunks_written // max(result.chunks_total, 1)
    return Written(description, result.stored_bytes(), samples, values=None)
