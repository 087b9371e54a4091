"""Volumes beyond one machine's memory: noise written chunk by chunk to a Zarr v3 store, through Dask.

* :func:`to_zarr` -- a Zarr v3 store, one task per chunk (compute, then write that chunk),
  so memory stays at a few chunks per worker thread whatever the volume size. The array's
  attributes record every noise parameter, the grid's origin, step and shape. It returns a
  :class:`ZarrWrite`; :func:`write` is the same write reporting a
  :class:`~pyperlin_cl.io.summary.Written`, as the other writers do.
* Resuming: Zarr writes every chunk as one whole object (the local store writes a temporary
  file and renames it over the chunk's key), so a chunk whose key exists is complete. A
  resumed write lists the chunk keys present and computes only the others.

Chunks are :func:`pyperlin_cl.regions.chunk_region` boxes of the grid, each computed by
:meth:`Noise.grid_region` (global sample indices), so the store equals :meth:`Noise.grid`
bit for bit at any chunk shape.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

try:
    import dask
    import zarr
    import zarr.codecs
    from dask.base import tokenize
    from dask.callbacks import Callback
except ImportError as error:  # pragma: no cover - exercised only without the extra
    raise ImportError(f"pyperlin_cl.io.zarr needs dask and zarr ({error}): "
                      "pip install 'pyperlin-cl[scale]'") from error

from tqdm import tqdm

from .. import __version__, checks
from ..noise import Noise
from ..regions import chunk_counts, chunk_region
from .dask import DEFAULT_CHUNKS, GridSpec, NoiseSource, Scheduler, check_scheduler, default_chunks, resolve_scheduler
from .errors import IncompleteOutput
from .progress import progress_bar
from .summary import Written

__all__ = ["write", "check", "to_zarr", "ZarrWrite", "missing_chunks", "chunk_shape", "compressor_codecs",
           "prepare_store", "COMPRESSORS", "DEFAULT_COMPRESSOR", "DEFAULT_CHUNKS", "ATTRIBUTE_KEY"]

#: Compressor names accepted by :func:`to_zarr` (a zarr codec object is accepted too).
COMPRESSORS = ("blosc", "zstd", "gzip", "none")
DEFAULT_COMPRESSOR = "blosc"
#: Attribute key under which the store records what it holds.
ATTRIBUTE_KEY = "pyperlin_cl"
AXIS_NAMES = ("z", "y", "x")


def chunk_shape(chunks, shape: tuple[int, ...]) -> tuple[int, ...]:
    """A regular chunk shape (one size per axis) from an int, a tuple of ints, or None (default)."""
    dim = len(shape)
    if chunks is None:
        return default_chunks(shape)
    if checks.is_int(chunks):
        chunks = (chunks,) * dim
    if isinstance(chunks, (str, bytes)) or not isinstance(chunks, (Sequence, np.ndarray)):
        raise TypeError(f"chunks must be an int or a tuple of {dim} ints ([z,] [y,] x), got {chunks!r}")
    chunks = list(chunks)
    if len(chunks) != dim:
        raise ValueError(f"chunks must have {dim} entries for a grid of shape {shape}, got {len(chunks)}")
    if any(isinstance(c, (tuple, list)) for c in chunks):
        raise ValueError("chunks must be regular (one size per axis) for a Zarr store, got "
                         f"explicit block sizes {chunks!r}")
    return tuple(checks.positive_int(f"chunks[{axis}]", c) for axis, c in enumerate(chunks))


def compressor_codecs(compressor) -> tuple:
    """The zarr compressor codecs for a name in :data:`COMPRESSORS` or a zarr codec object."""
    if compressor is None:
        compressor = DEFAULT_COMPRESSOR
    if isinstance(compressor, str):
        table = {
            # Byte-shuffled LZ4 compressed noise best and fastest of these (about 0.82 of the raw
            # size for float32 at 32 samples a cell, against 0.92 for zstd; docs/scale.md).
            "blosc": lambda: (zarr.codecs.BloscCodec(cname="lz4", clevel=5, shuffle="shuffle"),),
            "zstd": lambda: (zarr.codecs.ZstdCodec(level=1),),
            "gzip": lambda: (zarr.codecs.GzipCodec(level=5),),
            "none": lambda: (),
        }
        if compressor not in table:
            raise ValueError(f"compressor must be one of {COMPRESSORS} or a zarr codec, got {compressor!r}")
        return table[compressor]()
    codecs = tuple(compressor) if isinstance(compressor, (list, tuple)) else (compressor,)
    for codec in codecs:
        if not isinstance(codec, zarr.abc.codec.BytesBytesCodec):
            raise TypeError(f"compressor must be one of {COMPRESSORS} or a zarr bytes-to-bytes codec "
                            f"(such as zarr.codecs.ZstdCodec()), got {codec!r}")
    return codecs


def store_attributes(noise: Noise, grid: GridSpec) -> dict:
    """What the store's ``pyperlin_cl`` attribute records (JSON-ready)."""
    return json.loads(json.dumps({
        "noise": noise.parameters(), "shape": list(grid.shape), "origin": list(grid.origin),
        "step": list(grid.step),
        "layout": "C order [z, y, x]; sample [k, j, i] is the noise at "
                  "(x0 + i*dx, y0 + j*dy, z0 + k*dz), origin = (x0, y0, z0), step = (dx, dy, dz)",
    }))


@dataclass(frozen=True)
class ZarrWrite:
    """What :func:`to_zarr` did."""

    path: Path
    shape: tuple[int, ...]
    chunks: tuple[int, ...]
    dtype: np.dtype
    chunks_total: int
    chunks_written: int
    seconds: float

    def stored_bytes(self) -> int:
        """Bytes the store takes on disk now."""
        return sum(p.stat().st_size for p in self.path.rglob("*") if p.is_file())

    def open(self) -> "zarr.Array":
        """The written array, read-only."""
        return zarr.open_array(str(self.path), mode="r")


# --- the store on disk --------------------------------------------------------------------------

def _is_zarr_array(path: Path) -> bool:
    try:
        return json.loads((path / "zarr.json").read_text()).get("node_type") == "array"
    except (OSError, ValueError):
        return False


def missing_chunks(path, array: "zarr.Array | None" = None) -> list[tuple[int, ...]]:
    """Chunk coordinates of the array at ``path`` that are not stored yet, in C order.

    A chunk is complete when its key exists: the local store writes each chunk to a
    temporary file renamed over the key only once written whole.
    """
    path = Path(path)
    array = zarr.open_array(str(path), mode="r") if array is None else array
    return [coords for coords in np.ndindex(*chunk_counts(array.shape, array.chunks))
            if not (path / array.metadata.encode_chunk_key(coords)).is_file()]


def _remove_partial_files(path: Path) -> None:
    """Delete the temporary files a killed writer can leave (never a chunk key)."""
    for stale in path.rglob("*.partial"):
        stale.unlink(missing_ok=True)


def _check_resumable(path: Path, array: "zarr.Array", expected: dict, chunks, codecs, dtype) -> None:
    stored = dict(array.attrs).get(ATTRIBUTE_KEY)
    if not isinstance(stored, Mapping):
        raise ValueError(f"{path} was not written by pyperlin-cl (no '{ATTRIBUTE_KEY}' attributes): cannot resume")
    for field in ("shape", "origin", "step"):
        if stored.get(field) != expected[field]:
            raise ValueError(f"cannot resume {path}: it holds {field} {stored.get(field)}, "
                             f"this write has {expected[field]}")
    stored_noise, noise = stored.get("noise", {}), expected["noise"]
    for name in sorted(set(stored_noise) | set(noise)):
        if stored_noise.get(name) != noise.get(name):
            raise ValueError(f"cannot resume {path}: it holds noise with {name}={stored_noise.get(name)!r}, "
                             f"this write has {name}={noise.get(name)!r}")
    if np.dtype(array.dtype) != dtype:
        raise ValueError(f"cannot resume {path}: it holds dtype {array.dtype}, this write has {dtype.name}")
    if chunks is not None and tuple(array.chunks) != chunks:
        raise ValueError(f"cannot resume {path}: it has chunks {tuple(array.chunks)}, this write asks for {chunks}")
    if codecs is not None:
        stored_names = [type(c).__name__ for c in array.compressors]
        wanted_names = [type(c).__name__ for c in codecs]
        if stored_names != wanted_names:
            raise ValueError(f"cannot resume {path}: it is compressed with {stored_names or 'nothing'}, "
                             f"this write asks for {wanted_names or 'nothing'}")


def prepare_store(path: Path, *, resume: bool, overwrite: bool) -> bool:
    """Check what is at ``path``; True when an existing store is to be resumed."""
    if resume and overwrite:
        raise ValueError("give either resume=True or overwrite=True, not both")
    if not path.parent.is_dir():
        raise FileNotFoundError(f"folder {path.parent} does not exist")
    if not path.exists() or (path.is_dir() and not any(path.iterdir())):
        return False
    if not _is_zarr_array(path):
        raise FileExistsError(f"{path} exists and is not a Zarr array: refusing to write into or replace it")
    if resume:
        return True
    if not overwrite:
        raise FileExistsError(f"{path} exists (use overwrite=True to replace it, or resume=True "
                              "to finish an interrupted write)")
    return False


# --- chunk tasks ----------------------------------------------------------------------------------

def _write_chunk(source: NoiseSource, grid: GridSpec, path: str, coords: tuple[int, ...],
                 chunks: tuple[int, ...]) -> tuple[int, ...]:
    """One task: compute chunk ``coords`` and store it (the whole chunk, in one write)."""
    array = zarr.open_array(path, mode="r+").with_config({"write_empty_chunks": True})
    region = chunk_region(coords, grid.shape, chunks)
    array[region.slices] = source.block(grid, region)
    return coords


class _ChunkProgress(Callback):
    """Advances a tqdm bar each time a chunk task finishes on a local Dask scheduler."""

    def __init__(self, bar: tqdm, keys: set) -> None:
        super().__init__()
        self._bar, self._keys = bar, keys

    def _posttask(self, key, result, dsk, state, worker_id):
        if key in self._keys:
            self._bar.update(1)


def _run_tasks(tasks: list, keys: set, chosen: Scheduler, bar: tqdm) -> None:
    if not tasks:
        return
    if chosen.client is not None:
        from distributed import as_completed

        futures = chosen.client.compute(tasks)
        try:
            for future in as_completed(futures):
                future.result()
                bar.update(1)
        except BaseException:
            chosen.client.cancel(futures)
            raise
    else:
        with _ChunkProgress(bar, keys):
            dask.compute(*tasks, scheduler=chosen.local)


# --- writing ----------------------------------------------------------------------------------------

def _store_path(store) -> Path:
    if not isinstance(store, (str, os.PathLike)):
        raise TypeError(f"store must be a path to a folder (.zarr), got {type(store).__name__}")
    return Path(store).absolute()


def check(store: "str | os.PathLike", shape, dtype="float32", *, chunks=None, compressor=None, scheduler=None,
          resume: bool = False, overwrite: bool = False) -> None:
    """The errors :func:`to_zarr` raises for its target and options, found before any noise is computed."""
    path = _store_path(store)
    shape = checks.shape(shape)
    checks.dtype(dtype)
    chunk_shape(chunks, shape)
    compressor_codecs(compressor)
    check_scheduler(scheduler)
    prepare_store(path, resume=checks.boolean("resume", resume), overwrite=checks.boolean("overwrite", overwrite))


def to_zarr(noise: Noise, store, shape, origin=0.0, step=1.0, *, chunks=None, compressor=None,
            scheduler=None, resume: bool = False, overwrite: bool = False, progress: bool = True) -> ZarrWrite:
    """Write ``noise.grid(shape, origin, step)`` to a Zarr v3 store at path ``store``, chunk by chunk.

    ``chunks``: one size per axis (an int for all); None: :data:`DEFAULT_CHUNKS`, or the
    stored chunks when resuming. ``compressor``: a name in :data:`COMPRESSORS` (default
    blosc: LZ4 with byte shuffle) or a zarr codec; None keeps the stored one when resuming.
    ``scheduler``: see :func:`~pyperlin_cl.io.dask.resolve_scheduler`. ``resume``: finish
    an interrupted write of the same noise and grid, computing only the chunks not stored;
    ``overwrite``: replace an existing store. ``progress``: a tqdm bar of chunks (stderr).
    The store's ``pyperlin_cl`` attribute records the noise parameters, shape, origin and
    step, and ``complete`` (False until every chunk is stored). Chunks not written read as
    NaN. The path must be on a filesystem every worker sees.
    """
    path = _store_path(store)
    grid = GridSpec.make(noise, shape, origin, step)
    wanted_chunks = None if chunks is None else chunk_shape(chunks, grid.shape)
    codecs = None if compressor is None else compressor_codecs(compressor)
    expected = store_attributes(noise, grid)
    resuming = prepare_store(path, resume=resume, overwrite=overwrite)
    chosen = resolve_scheduler(scheduler)
    try:
        if resuming:
            array = zarr.open_array(str(path), mode="r+")
            _check_resumable(path, array, expected, wanted_chunks, codecs, noise.dtype)
            _remove_partial_files(path)
        else:
            array = zarr.create_array(
                store=str(path), shape=grid.shape, chunks=wanted_chunks or chunk_shape(None, grid.shape),
                dtype=noise.dtype, compressors=codecs if codecs is not None else compressor_codecs(None),
                fill_value=np.nan, dimension_names=AXIS_NAMES[-len(grid.shape):], overwrite=overwrite,
                attributes={ATTRIBUTE_KEY: {**expected, "complete": False, "writer": f"pyperlin-cl {__version__}"}})
        chunks = tuple(array.chunks)
        todo = missing_chunks(path, array)
        total = int(np.prod(chunk_counts(grid.shape, chunks)))
        source = NoiseSource(noise)
        token = tokenize(source, grid, chunks, str(path))
        write_task = dask.delayed(_write_chunk, pure=True)
        tasks, keys = [], set()
        for coords in todo:
            key = f"pyperlin-zarr-chunk-{token}-" + ".".join(map(str, coords))
            tasks.append(write_task(source, grid, str(path), coords, chunks, dask_key_name=key))
            keys.add(key)
        start = time.perf_counter()
        with progress_bar(total, "chunk", quiet=not progress, description="chunks") as bar:
            bar.update(total - len(todo))  # chunks already stored by an earlier run
            _run_tasks(tasks, keys, chosen, bar)
        seconds = time.perf_counter() - start
    finally:
        chosen.close()
    left = missing_chunks(path, array)
    if left:
        raise RuntimeError(f"{len(left)} chunks of {path} were not stored (first: {left[0]}); "
                           "resume the write to finish it")
    array.update_attributes({ATTRIBUTE_KEY: {**dict(array.attrs)[ATTRIBUTE_KEY], "complete": True}})
    return ZarrWrite(path, grid.shape, chunks, noise.dtype, total, len(todo), seconds)


def write(path: "str | os.PathLike", noise: Noise, shape, origin=0.0, step=1.0, *, chunks=None, compressor=None,
          scheduler=None, resume: bool = False, overwrite: bool = False, progress: bool = True) -> Written:
    """:func:`to_zarr` with the writers' argument order, reporting what it wrote as a ``Written``.

    An interrupt raises :class:`IncompleteOutput` (the chunks stored are whole and kept).
    """
    try:
        result = to_zarr(noise, path, shape, origin, step, chunks=chunks, compressor=compressor,
                         scheduler=scheduler, resume=resume, overwrite=overwrite, progress=progress)
    except KeyboardInterrupt as error:
        raise IncompleteOutput(f"interrupted before {path} was complete (the chunks stored are whole and kept; "
                               "its 'complete' attribute stays false); rerun with resume=True to write the "
                               "missing chunks", interrupted=True) from error
    dims = "x".join(map(str, result.shape))
    description = (f"{result.path} ({dims} {result.dtype.name}, {noise.variant.name}, chunks "
                   f"{'x'.join(map(str, result.chunks))}, {result.chunks_written} of {result.chunks_total} "
                   "chunks this run)")
    return Written(description, result.stored_bytes(), int(np.prod(result.shape)), values=None)
