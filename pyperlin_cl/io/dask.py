"""Noise as a Dask array, the scheduler a write runs on, and the slices of a chunked volume.

Noise is a pure function of position, so a volume is split into chunks that are computed
independently, by whatever Dask scheduler the user has (local threads, processes, or a
``dask.distributed`` cluster); nothing here schedules work by itself.

* :func:`to_dask` -- a lazy ``dask.array.Array``; each block is computed on demand by
  :meth:`Noise.grid_region`, so it is bitwise equal to the same block of :meth:`Noise.grid`.
* :func:`iter_slices` -- the 2D slices of a chunked volume (a Dask or Zarr array), one slab
  of chunks at a time, for code that exports the slices of a volume larger than memory.
* :func:`resolve_scheduler` -- the scheduler a write runs on (:mod:`pyperlin_cl.io.zarr`).

Tasks carry the noise parameters (:class:`NoiseSource`), never an OpenCL context. A worker
process turns them into a :class:`~pyperlin_cl.noise.Noise` through :data:`WORKER_NOISE`, a
per-process :class:`NoiseCache`, so it builds its context and program once and reuses them for
every later chunk. Those live in :mod:`.chunk_source`, which does not import Dask (re-exported
here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterator

import numpy as np

try:
    import dask.array as da
    import zarr
    from dask.array.core import normalize_chunks
    from dask.base import tokenize
except ImportError as error:  # pragma: no cover - exercised only without the extra
    raise ImportError(f"pyperlin_cl.io.dask needs dask and zarr ({error}): "
                      "pip install 'pyperlin-cl[scale]'") from error

from .. import checks
from ..regions import Region
# re-exported here: what the tasks of this module's graphs carry (:mod:`.chunk_source`)
from .chunk_source import (DEFAULT_CHUNKS, WORKER_NOISE, GridSpec, NoiseCache, NoiseSource, check_chunk_sizes,
                           clear_worker_noise_cache, default_chunks)
from .zarr_layout import noise_array_of

if TYPE_CHECKING:                   # io builds on noise; noise reaches io only through its methods
    from ..noise import Noise

__all__ = ["to_dask", "iter_slices", "resolve_scheduler", "check_scheduler", "Scheduler", "LOCAL_SCHEDULERS",
           "DEFAULT_SLAB_BYTES", "DEFAULT_CHUNKS", "WORKER_NOISE", "GridSpec", "NoiseCache", "NoiseSource",
           "check_chunk_sizes", "clear_worker_noise_cache", "default_chunks"]

#: Local Dask scheduler names; any other string is taken as a distributed scheduler address.
LOCAL_SCHEDULERS = ("threads", "threading", "sync", "synchronous", "single-threaded", "processes",
                    "multiprocessing")
#: Largest slab :func:`iter_slices` computes at once (unless told otherwise).
DEFAULT_SLAB_BYTES = 256 * 2**20


# --- a lazy array -----------------------------------------------------------------------------

def _dask_block(source: NoiseSource, grid: GridSpec, derivatives: int = 0, block_info=None) -> np.ndarray:
    location = block_info[None]["array-location"][1 if derivatives else 0:]  # past the component axis
    region = Region(tuple(a for a, _ in location), tuple(b - a for a, b in location))
    return source.block(grid, region, derivatives)


def to_dask(noise: Noise, shape, origin=0.0, step=checks.DEFAULT_STEP, chunks=None, derivatives: int = 0) -> "da.Array":
    """A lazy Dask array of ``noise.grid(shape, origin, step, derivatives=derivatives)``, generated
    block by block.

    ``chunks`` is anything Dask accepts (an int, one size per axis, explicit block sizes per
    axis, ``"auto"``) for the grid's axes; None gives :data:`DEFAULT_CHUNKS`. Every block is
    bitwise equal to the same region of :meth:`Noise.grid`. With ``derivatives`` 1 or 2 a
    leading component axis comes first (``noise.components(derivatives, dim)``), chunked one
    component per chunk; a task computes every component of its region once, and the
    component chunks are slices of it.
    """
    derivatives = checks.derivatives(derivatives)
    grid = GridSpec.make(noise, shape, origin, step)
    noise = noise.fitted(grid.shape, grid.origin, grid.step)     # a fit map: its first pass, now
    components = noise.components(derivatives, len(grid.shape)) if derivatives else ()
    if chunks is None:
        chunks = default_chunks(grid.shape)
    check_chunk_sizes(chunks)
    try:
        blocks = normalize_chunks(chunks, grid.shape, dtype=noise.dtype)
    except (ValueError, TypeError, ZeroDivisionError, OverflowError) as error:
        raise ValueError(f"chunks {chunks!r} do not fit a grid of shape {grid.shape}: {error}") from None
    source = NoiseSource(noise)
    if not derivatives:
        name = "pyperlin-noise-" + tokenize(source, grid, blocks)
        meta = np.empty((0,) * len(grid.shape), dtype=noise.dtype)
        return da.map_blocks(_dask_block, source, grid, chunks=blocks, dtype=noise.dtype, meta=meta, name=name)
    name = "pyperlin-fields-" + tokenize(source, grid, blocks, derivatives)
    meta = np.empty((0,) * (len(grid.shape) + 1), dtype=noise.dtype)
    fields = da.map_blocks(_dask_block, source, grid, derivatives, chunks=((len(components),), *blocks),
                           dtype=noise.dtype, meta=meta, name=name)
    return fields.rechunk((1, *blocks))


# --- schedulers -------------------------------------------------------------------------------

@dataclass
class Scheduler:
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


def check_scheduler(scheduler) -> None:
    """A TypeError unless ``scheduler`` is something :func:`resolve_scheduler` takes (connects to nothing)."""
    if scheduler is None or isinstance(scheduler, str) or _is_client(scheduler):
        return
    raise TypeError(f"scheduler must be None, one of {LOCAL_SCHEDULERS}, a scheduler address or a "
                    f"distributed.Client, got {type(scheduler).__name__}")


def _is_client(value) -> bool:
    return hasattr(value, "compute") and hasattr(value, "scheduler")


def resolve_scheduler(scheduler=None) -> Scheduler:
    """None: the active ``dask.distributed`` client if there is one, else Dask's threads; a
    name in :data:`LOCAL_SCHEDULERS`; a ``distributed.Client``; or a scheduler address
    (``tcp://host:8786``), to which a client is connected for this write only.
    """
    check_scheduler(scheduler)
    if scheduler is None:
        try:
            from distributed import default_client
            return Scheduler(client=default_client())
        except (ImportError, ValueError):
            return Scheduler(local=None)
    if not isinstance(scheduler, str):
        return Scheduler(client=scheduler)
    if scheduler in LOCAL_SCHEDULERS:
        return Scheduler(local=scheduler)
    try:
        from distributed import Client
    except ImportError as error:
        raise RuntimeError(f"scheduler address {scheduler!r} needs dask.distributed: "
                           "pip install 'pyperlin-cl[scale]'") from error
    try:
        return Scheduler(client=Client(scheduler, timeout="10s"), owned=True)
    except (OSError, TimeoutError) as error:
        raise OSError(f"could not connect to the Dask scheduler at {scheduler!r}: {error}") from None


# --- 2D slices of a chunked volume --------------------------------------------------------------

def iter_slices(volume, axis: int = 0, *, max_bytes: int = DEFAULT_SLAB_BYTES,
                scheduler=None) -> Iterator[tuple[int, np.ndarray]]:
    """Yield ``(index, plane)`` for every 2D slice of a 3D volume along ``axis``, in order.

    ``volume`` is a Dask array (:func:`to_dask`, ``dask.array.from_zarr``), a zarr array, or the
    zarr group of a store :func:`~.zarr.to_zarr` wrote (its field's array is read).
    Slices are computed a slab at a time: the slice-axis extent of one chunk, or fewer slices
    when a slab would exceed ``max_bytes`` (then each chunk is computed once per slab; give
    :func:`to_dask` thin chunks along ``axis`` to avoid that). Memory stays at one slab plus
    the chunks in flight, whatever the volume size. Planes are C-contiguous numpy arrays.
    (The EXR writer computes its slices from the noise itself; this serves volumes that
    exist only as a store or a Dask graph.)
    """
    if isinstance(volume, zarr.Group):          # a store of this package: its samples' array
        volume = noise_array_of(volume)
    if isinstance(volume, zarr.Array):
        volume = da.from_zarr(volume)
    if not isinstance(volume, da.Array):
        raise TypeError(f"volume must be a dask or zarr array (or a pyperlin-cl zarr group), "
                        f"got {type(volume).__name__}")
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
