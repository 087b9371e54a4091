"""One chunk of a Zarr store, as a task: keep it if it is stored whole, else compute and store it.

A :class:`ChunkJob` is what every chunk task of one write shares (the noise parameters, the
grid, the store path, the chunk shape, this run's token); :func:`store_chunk` does one chunk.
Chunks end with a CRC-32C checksum (zarr's ``crc32c`` codec), so reading a chunk back tells
a whole one from a truncated or damaged one: a resumed write keeps the first and computes
the others again. Before storing, the task reads the store's run token: a store replaced
since the write started (another run's) is never written into.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import zarr

from ..regions import chunk_region
from .chunk_source import GridSpec, NoiseSource
from .zarr_layout import DATA_ARRAY, StoreTarget

__all__ = ["ChunkJob", "store_chunk", "StoreReplaced", "ATTRIBUTE_KEY", "KEPT", "WRITTEN", "REPAIRED"]

#: Attribute key under which the store records what it holds.
ATTRIBUTE_KEY = "pyperlin_cl"
#: What :func:`store_chunk` did: the chunk was stored whole already, stored now, or stored again over a damaged one.
KEPT, WRITTEN, REPAIRED = "kept", "written", "repaired"


class StoreReplaced(RuntimeError):
    """The store no longer belongs to the write a task was part of."""


@dataclass(frozen=True)
class ChunkJob:
    """What the chunk tasks of one write share. ``store``: a local folder's path, or a zarr store
    object (it travels to the workers: one they can reach). ``verify``: existing chunks are read
    back first (a resumed write); without it every chunk is computed (a new store has none)."""

    source: NoiseSource
    grid: GridSpec
    store: Any
    chunks: tuple[int, ...]
    run: str
    verify: bool
    components: int | None = None      # a leading component axis of that many (chunks of one component)
    array: str = DATA_ARRAY            # the field's array in the group


def run_token(array: "zarr.Array") -> str | None:
    """The token of the write that owns the store now (None when no write is running)."""
    return dict(array.attrs).get(ATTRIBUTE_KEY, {}).get("run")


def store_chunk(job: ChunkJob, coords: tuple[int, ...]) -> tuple[str, float]:
    """Keep or store chunk ``coords``; returns (:data:`KEPT`, :data:`WRITTEN` or :data:`REPAIRED`, seconds)."""
    start = time.perf_counter()
    region = chunk_region(coords, job.grid.shape, job.chunks)
    outcome = WRITTEN
    where = region.slices if job.components is None else (slice(None), *region.slices)
    keys = [coords] if job.components is None else [(c, *coords) for c in range(job.components)]
    if job.verify:
        array = zarr.open_array(store=job.store, path=job.array, mode="r")
        target = StoreTarget.of(job.store)
        if all(target.exists(f"{job.array}/{array.metadata.encode_chunk_key(key)}") for key in keys):
            try:
                array[where]                  # decoding checks the chunk's checksum and size
                return KEPT, time.perf_counter() - start
            except Exception:                 # truncated, damaged or unreadable: compute it again
                outcome = REPAIRED
    values = job.source.block(job.grid, region)
    array = zarr.open_array(store=job.store, path=job.array, mode="r+")
    if run_token(array) != job.run:
        raise StoreReplaced(f"{StoreTarget.of(job.store).label} was replaced by another write while chunk {coords} "
                            "was computed; it was not stored")
    array.with_config({"write_empty_chunks": True})[where] = values
    return outcome, time.perf_counter() - start
