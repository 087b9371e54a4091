"""Volumes beyond one machine's memory: noise as a Dask array, written chunk by chunk to Zarr.

Noise is a pure function of position, so a volume is split into chunks that are computed
independently, by whatever Dask scheduler the user has (local threads, processes, or a
``dask.distributed`` cluster); nothing here schedules work by itself.

* :func:`to_dask` -- a lazy ``dask.array.Array``; each block is computed on demand by
  :meth:`Noise.grid_region`, so it is bitwise equal to the same block of :meth:`Noise.grid`.
* :func:`to_zarr` -- a Zarr v3 store, one task per chunk (compute, then write that chunk),
  so memory stays at a few chunks per worker thread whatever the volume size. The array's
  attributes record every noise parameter, the grid's origin, step and shape.
* Resuming: Zarr writes every chunk as one whole object (the local store writes a temporary
  file and renames it over the chunk's key), so a chunk whose key exists is complete. A
  resumed write lists the chunk keys present and computes only the others.
* :func:`iter_slices` -- 2D slices of a chunked volume, one slab of chunks at a time, for
  slice-sequence exporters (EXR) of volumes larger than memory.

Tasks carry the noise parameters (:class:`NoiseSource`), never an OpenCL context. A worker
process turns them into a :class:`~pyperlin_cl.noise.Noise` through :data:`WORKER_NOISE`, a
per-process :class:`NoiseCache`, so it builds its context and program once and reuses them for
every later chunk.
"""

from __future__ import annotations

import collections
import json
import math
import os
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

try:
    import dask
    import dask.array as da
    import zarr
    import zarr.codecs
    from dask.array.core import normalize_chunks
    from dask.base import tokenize
    from dask.callbacks import Callback
except ImportError as error:  # pragma: no cover - exercised only without the extra
    raise ImportError(f"pyperlin_cl.scale needs dask and zarr ({error}): "
                      "pip install 'pyperlin-cl[scale]'") from error

from tqdm import tqdm

from . import __version__, checks
from .noise import Noise
from .progress import progress_bar

#: Chunk shape used when none is given (clipped to the volume): 8 MiB of float32 in 3D.
DEFAULT_CHUNKS = {1: (2**21,), 2: (1024, 1024), 3: (128, 128, 128)}
#: Compressor names accepted by :func:`to_zarr` (a zarr codec object is accepted too).
COMPRESSORS = ("blosc", "zstd", "gzip", "none")
DEFAULT_COMPRESSOR = "blosc"
#: Local Dask scheduler names; any other string is taken as a distributed scheduler address.
LOCAL_SCHEDULERS = ("threads", "threading", "sync", "synchronous", "single-threaded", "processes",
                    "multiprocessing")
#: Attribute key under which the store records what it holds.
ATTRIBUTE_KEY = "pyperlin_cl"
#: Largest slab :func:`iter_slices` computes at once (unless told otherwise).
DEFAULT_SLAB_BYTES = 256 * 2**20
AXIS_NAMES = ("z", "y", "x")


# --- per-process Noise objects ------------------------------------------------------------

def _canonical(parameters: Mapping) -> str:
    """A stable text form of noise parameters (JSON, sorted keys): the cache key."""
    return json.dumps(parameters, sort_keys=True, default=str)


class NoiseCache:
    """Noise objects of one process, keyed by (parameters, device spec), each built once.

    A Dask worker runs many chunk tasks; each carries only the noise parameters, and building
    a context and a program per task would cost more than many chunks. The cache changes no
    value (a Noise is a pure function of its parameters); it only saves the rebuild. It holds
    at most ``maxsize`` entries (least recently used dropped first), is safe to use from
    several threads, and :meth:`clear` empties it (the next use rebuilds).
    """

    def __init__(self, maxsize: int = 8) -> None:
        self.maxsize = checks.positive_int("maxsize", maxsize)
        self._items: "collections.OrderedDict[tuple[str, str | None], Noise]" = collections.OrderedDict()
        self._lock = threading.Lock()
        self.builds = 0

    def get(self, parameters: Mapping, device: str | None = None) -> Noise:
        """The Noise for ``parameters`` on ``device`` (None: the process's default device)."""
        key = (_canonical(parameters), device)
        with self._lock:
            noise = self._items.get(key)
            if noise is None:
                noise = Noise.from_parameters(parameters, device=device)
                self.builds += 1
                self._items[key] = noise
                while len(self._items) > self.maxsize:
                    self._items.popitem(last=False)
            else:
                self._items.move_to_end(key)
            return noise

    def clear(self) -> None:
        """Forget every cached Noise (and with it, its context)."""
        with self._lock:
            self._items.clear()

    def __len__(self) -> int:
        with self._lock:
            return len(self._items)


#: The cache chunk tasks use in this process (one per worker process); see :class:`NoiseCache`.
WORKER_NOISE = NoiseCache()


def clear_worker_noise_cache() -> None:
    """Empty :data:`WORKER_NOISE` in this process (e.g. ``client.run(clear_worker_noise_cache)``)."""
    WORKER_NOISE.clear()


class NoiseSource:
    """What a chunk task carries: noise parameters and device spec, never a context.

    In the process that made it, :meth:`noise` returns the user's own Noise; once pickled to
    another process it returns that process's cached Noise of the same parameters.
    """

    def __init__(self, noise: Noise) -> None:
        self.parameters = noise.parameters()
        self.device = noise._device_spec
        self._local: Noise | None = noise

    def noise(self) -> Noise:
        return self._local if self._local is not None else WORKER_NOISE.get(self.parameters, self.device)

    def __reduce__(self):
        return (_source_from_parameters, (self.parameters, self.device))

    def __dask_tokenize__(self):
        return ("pyperlin_cl.NoiseSource", _canonical(self.parameters), self.device)


def _source_from_parameters(parameters: Mapping, device: str | None) -> NoiseSource:
    source = NoiseSource.__new__(NoiseSource)
    source.parameters, source.device, source._local = dict(parameters), device, None
    return source


# --- the grid and its chunks ---------------------------------------------------------------

@dataclass(frozen=True)
class GridSpec:
    """A checked grid: shape ([nz,] [ny,] nx), origin and step in x, y, z order."""

    shape: tuple[int, ...]
    origin: tuple[float, ...]
    step: tuple[float, ...]

    @classmethod
    def make(cls, noise: Noise, shape, origin, step) -> "GridSpec":
        shape = checks.shape(shape)
        origin = checks.per_axis("origin", origin, len(shape))
        step = checks.per_axis("step", step, len(shape))
        noise._check_grid_range(shape, origin, step)
        return cls(shape, origin, step)

    def attributes(self, noise: Noise) -> dict:
        """What the store's attributes record (JSON-ready)."""
        return json.loads(json.dumps({
            "noise": noise.parameters(), "shape": list(self.shape), "origin": list(self.origin),
            "step": list(self.step),
            "layout": "C order [z, y, x]; sample [k, j, i] is the noise at "
                      "(x0 + i*dx, y0 + j*dy, z0 + k*dz), origin = (x0, y0, z0), step = (dx, dy, dz)",
        }))


def chunk_shape(chunks, shape: tuple[int, ...]) -> tuple[int, ...]:
    """A regular chunk shape (one size per axis) from an int, a tuple of ints, or None (default)."""
    dim = len(shape)
    if chunks is None:
        return tuple(max(1, min(c, n)) for c, n in zip(DEFAULT_CHUNKS[dim], shape))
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


def chunk_grid(shape: tuple[int, ...], chunks: tuple[int, ...]) -> tuple[int, ...]:
    """How many chunks along each axis."""
    return tuple(max(1, math.ceil(n / c)) if n else 0 for n, c in zip(shape, chunks))


def chunk_region(coords: tuple[int, ...], shape: tuple[int, ...], chunks: tuple[int, ...]) -> tuple[slice, ...]:
    """The part of the grid chunk ``coords`` covers (edge chunks are clipped to the shape)."""
    return tuple(slice(i * c, min((i + 1) * c, n)) for i, c, n in zip(coords, chunks, shape))


def _noise_block(source: NoiseSource, grid: GridSpec, region: tuple[slice, ...]) -> np.ndarray:
    return source.noise().grid_region(grid.shape, region, grid.origin, grid.step)


def _dask_block(source: NoiseSource, grid: GridSpec, block_info=None) -> np.ndarray:
    region = tuple(slice(start, stop) for start, stop in block_info[None]["array-location"])
    return _noise_block(source, grid, region)


def to_dask(noise: Noise, shape, origin=0.0, step=1.0, chunks=None) -> "da.Array":
    """A lazy Dask array of ``noise.grid(shape, origin, step)``, generated block by block.

    ``chunks`` is anything Dask accepts (an int, one size per axis, explicit block sizes per
    axis, ``"auto"``); None gives :data:`DEFAULT_CHUNKS`. Every block is bitwise equal to the
    same region of :meth:`Noise.grid`.
    """
    grid = GridSpec.make(noise, shape, origin, step)
    if chunks is None:
        chunks = chunk_shape(None, grid.shape)
    try:
        blocks = normalize_chunks(chunks, grid.shape, dtype=noise.dtype)
    except (ValueError, TypeError) as error:
        raise ValueError(f"chunks {chunks!r} do not fit a grid of shape {grid.shape}: {error}") from None
    source = NoiseSource(noise)
    name = "pyperlin-noise-" + tokenize(source, grid, blocks)
    meta = np.empty((0,) * len(grid.shape), dtype=noise.dtype)
    return da.map_blocks(_dask_block, source, grid, chunks=blocks, dtype=noise.dtype, meta=meta, name=name)


# --- writing a Zarr store ---------------------------------------------------------------------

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


def _is_zarr_array(path: Path) -> bool:
    try:
        return json.loads((path / "zarr.json").read_text()).get("node_type") == "array"
    except (OSError, ValueError):
        return False


def _chunk_file(path: Path, array: "zarr.Array", coords: tuple[int, ...]) -> Path:
    return path / array.metadata.encode_chunk_key(coords)


def missing_chunks(path, array: "zarr.Array | None" = None) -> list[tuple[int, ...]]:
    """Chunk coordinates of the array at ``path`` that are not stored yet, in C order.

    A chunk is complete when its key exists: the local store writes each chunk to a
    temporary file renamed over the key only once written whole.
    """
    path = Path(path)
    array = zarr.open_array(str(path), mode="r") if array is None else array
    counts = chunk_grid(array.shape, array.chunks)
    return [coords for coords in np.ndindex(*counts) if not _chunk_file(path, array, coords).is_file()]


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


def _write_chunk(source: NoiseSource, grid: GridSpec, path: str, coords: tuple[int, ...],
                 chunks: tuple[int, ...]) -> tuple[int, ...]:
    """One task: compute chunk ``coords`` and store it (the whole chunk, in one write)."""
    array = zarr.open_array(path, mode="r+").with_config({"write_empty_chunks": True})
    region = chunk_region(coords, grid.shape, chunks)
    array[region] = _noise_block(source, grid, region)
    return coords


class _ChunkProgress(Callback):
    """Advances a tqdm bar each time a chunk task finishes on a local Dask scheduler."""

    def __init__(self, bar: tqdm, keys: set) -> None:
        super().__init__()
        self._bar, self._keys = bar, keys

    def _posttask(self, key, result, dsk, state, worker_id):
        if key in self._keys:
            self._bar.update(1)


@dataclass
class _Scheduler:
    """The scheduler a write runs on: a distributed client, or a local Dask scheduler name."""

    client: Any = None
    local: str | None = None
    owned: bool = False

    def describe(self) -> str:
        if self.client is not None:
            return f"dask.distributed scheduler at {self.client.scheduler.address}"
        return f"local Dask scheduler ({self.local or 'threads'})"

    def close(self) -> None:
        if self.owned and self.client is not None:
            self.client.close()


def resolve_scheduler(scheduler=None) -> _Scheduler:
    """None: the active ``dask.distributed`` client if there is one, else Dask's threads; a
    name in :data:`LOCAL_SCHEDULERS`; a ``distributed.Client``; or a scheduler address
    (``tcp://host:8786``), to which a client is connected for this write only.
    """
    if scheduler is None:
        try:
            from distributed import default_client
            return _Scheduler(client=default_client())
        except (ImportError, ValueError):
            return _Scheduler(local=None)
    if isinstance(scheduler, str):
        if scheduler in LOCAL_SCHEDULERS:
            return _Scheduler(local=scheduler)
        try:
            from distributed import Client
        except ImportError as error:
            raise RuntimeError(f"scheduler address {scheduler!r} needs dask.distributed: "
                               "pip install 'pyperlin-cl[scale]'") from error
        try:
            return _Scheduler(client=Client(scheduler, timeout="10s"), owned=True)
        except (OSError, TimeoutError) as error:
            raise OSError(f"could not connect to the Dask scheduler at {scheduler!r}: {error}") from None
    if hasattr(scheduler, "compute") and hasattr(scheduler, "scheduler"):
        return _Scheduler(client=scheduler)
    raise TypeError(f"scheduler must be None, one of {LOCAL_SCHEDULERS}, a scheduler address or a "
                    f"distributed.Client, got {type(scheduler).__name__}")


def _run_tasks(tasks: list, keys: set, chosen: _Scheduler, bar: tqdm) -> None:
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


def prepare_store(path: Path, *, resume: bool, overwrite: bool, overwrite_hint: str = "overwrite=True",
                  resume_hint: str = "resume=True") -> bool:
    """Check what is at ``path``; True when an existing store is to be resumed."""
    if resume and overwrite:
        raise ValueError(f"give either {resume_hint.split('=')[0]} or {overwrite_hint.split('=')[0]}, not both")
    if not path.parent.is_dir():
        raise FileNotFoundError(f"folder {path.parent} does not exist")
    if not path.exists() or (path.is_dir() and not any(path.iterdir())):
        return False
    if not _is_zarr_array(path):
        raise FileExistsError(f"{path} exists and is not a Zarr array: refusing to write into or replace it")
    if resume:
        return True
    if not overwrite:
        raise FileExistsError(f"{path} exists (use {overwrite_hint} to replace it, or {resume_hint} "
                              "to finish an interrupted write)")
    return False


def to_zarr(noise: Noise, store, shape, origin=0.0, step=1.0, *, chunks=None, compressor=None,
            scheduler=None, resume: bool = False, overwrite: bool = False, progress: bool = True,
            _hints: tuple[str, str] = ("overwrite=True", "resume=True")) -> ZarrWrite:
    """Write ``noise.grid(shape, origin, step)`` to a Zarr v3 store at path ``store``, chunk by chunk.

    ``chunks``: one size per axis (an int for all); None: :data:`DEFAULT_CHUNKS`, or the
    stored chunks when resuming. ``compressor``: a name in :data:`COMPRESSORS` (default
    blosc: LZ4 with byte shuffle) or a zarr codec; None keeps the stored one when resuming. ``scheduler``: see :func:`resolve_scheduler`. ``resume``: finish
    an interrupted write of the same noise and grid, computing only the chunks not stored;
    ``overwrite``: replace an existing store. ``progress``: a tqdm bar of chunks (stderr).
    The store's ``pyperlin_cl`` attribute records the noise parameters, shape, origin and
    step, and ``complete`` (False until every chunk is stored). Chunks not written read as
    NaN. The path must be on a filesystem every worker sees.
    """
    if not isinstance(store, (str, os.PathLike)):
        raise TypeError(f"store must be a path to a folder (.zarr), got {type(store).__name__}")
    path = Path(store).absolute()
    grid = GridSpec.make(noise, shape, origin, step)
    wanted_chunks = None if chunks is None else chunk_shape(chunks, grid.shape)
    codecs = None if compressor is None else compressor_codecs(compressor)
    expected = grid.attributes(noise)
    resuming = prepare_store(path, resume=resume, overwrite=overwrite, overwrite_hint=_hints[0],
                             resume_hint=_hints[1])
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
        total = int(np.prod(chunk_grid(grid.shape, chunks)))
        source = NoiseSource(noise)
        token = tokenize(source, grid, chunks, str(path))
        write = dask.delayed(_write_chunk, pure=True)
        tasks, keys = [], set()
        for coords in todo:
            key = f"pyperlin-zarr-chunk-{token}-" + ".".join(map(str, coords))
            tasks.append(write(source, grid, str(path), coords, chunks, dask_key_name=key))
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


# --- 2D slices for slice-sequence exporters ----------------------------------------------------

def iter_slices(volume, axis: int = 0, *, max_bytes: int = DEFAULT_SLAB_BYTES,
                scheduler=None) -> Iterator[tuple[int, np.ndarray]]:
    """Yield ``(index, plane)`` for every 2D slice of a 3D volume along ``axis``, in order.

    ``volume`` is a Dask array (:func:`to_dask`, ``dask.array.from_zarr``) or a zarr array.
    Slices are computed a slab at a time: the slice-axis extent of one chunk, or fewer slices
    when a slab would exceed ``max_bytes`` (then each chunk is computed once per slab; give
    :func:`to_dask` thin chunks along ``axis`` to avoid that). Memory stays at one slab plus
    the chunks in flight, whatever the volume size. Planes are C-contiguous numpy arrays.
    """
    if isinstance(volume, zarr.Array):
        volume = da.from_zarr(volume)
    if not isinstance(volume, da.Array):
        raise TypeError(f"volume must be a dask or zarr array, got {type(volume).__name__}")
    if volume.ndim != 3:
        raise ValueError(f"slices need a 3D volume, got {volume.ndim} dimensions (shape {volume.shape})")
    axis = int(axis)
    if axis not in (0, 1, 2, -1, -2, -3):
        raise ValueError(f"axis must be 0, 1 or 2 (z, y, x), got {axis}")
    axis %= 3
    max_bytes = checks.positive_int("max_bytes", max_bytes)
    plane_bytes = volume.dtype.itemsize * math.prod(n for a, n in enumerate(volume.shape) if a != axis)
    per_slab = max(1, max_bytes // max(plane_bytes, 1))
    chosen = None if scheduler is None else resolve_scheduler(scheduler)
    try:
        start = 0
        for size in volume.chunks[axis]:
            for offset in range(0, size, per_slab):
                low, high = start + offset, start + min(size, offset + per_slab)
                index = [slice(None)] * 3
                index[axis] = slice(low, high)
                # Copy each piece out of its chunk so the chunk itself is freed at once.
                pieces = volume[tuple(index)].map_blocks(np.array, dtype=volume.dtype)
                if chosen is not None and chosen.client is not None:
                    slab = chosen.client.compute(pieces).result()
                else:
                    slab = pieces.compute(scheduler=None if chosen is None else chosen.local)
                for k in range(high - low):
                    yield low + k, np.ascontiguousarray(np.take(slab, k, axis=axis))
                del slab
            start += size
    finally:
        if chosen is not None:
            chosen.close()
