"""The Zarr store on disk: its chunk shape and codecs, what its attributes record, and whether a write may go there.

Everything here is checked before a store is created or changed: a chunk shape that cannot
be held in memory, a compressor zarr does not have, a folder that is not writable, an
existing store without ``resume`` or ``overwrite``, and, when resuming, a store holding
other noise, another grid, other chunks or codecs, or no chunk checksums.
"""

from __future__ import annotations

import json
import math
import os
import shutil
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

try:
    import zarr
    import zarr.codecs
except ImportError as error:  # pragma: no cover - exercised only without the extra
    raise ImportError(f"pyperlin_cl.io.zarr needs dask and zarr ({error}): "
                      "pip install 'pyperlin-cl[scale]'") from error

from .. import checks
from ..regions import chunk_counts
from .atomic import check_folder_writable
from .chunk_source import GridSpec, default_chunks
from .zarr_chunks import ATTRIBUTE_KEY
from .zarr_layout import (AXIS_NAMES, DATA_ARRAY, FIELD_ARRAYS, StoreTarget, create_layout, data_array_name,
                          open_noise_array)

__all__ = ["chunk_shape", "compressor_codecs", "store_codecs", "store_attributes", "prepare_store",
           "check_resumable", "missing_chunks", "create_store", "COMPRESSORS", "DEFAULT_COMPRESSOR",
           "MAX_CHUNK_BYTES", "AXIS_NAMES", "chunk_key"]

#: Compressor names accepted by :func:`~.zarr.to_zarr` (a zarr codec object is accepted too).
COMPRESSORS = ("blosc", "zstd", "gzip", "none")
DEFAULT_COMPRESSOR = "blosc"
#: Largest chunk (bytes): every chunk is held in memory whole, and compressed as one buffer.
MAX_CHUNK_BYTES = 2**30


def chunk_shape(chunks, shape: tuple[int, ...], dtype="float32") -> tuple[int, ...]:
    """A regular chunk shape (one size per axis) from an int, a tuple of ints, or None (default).

    Sizes beyond the grid are cut to it (a chunk never needs more); a chunk may hold at most
    :data:`MAX_CHUNK_BYTES`.
    """
    dim = len(shape)
    if chunks is None:
        return default_chunks(shape)
    if checks.is_int(chunks):
        chunks = (chunks,) * dim
    if isinstance(chunks, (str, bytes)) or not isinstance(chunks, (Sequence, np.ndarray)):
        raise TypeError(f"chunks must be an int or a tuple of {dim} ints ([[w,] z,] [y,] x), got {chunks!r}")
    chunks = list(chunks)
    if len(chunks) != dim:
        raise ValueError(f"chunks must have {dim} entries for a grid of shape {shape}, got {len(chunks)}")
    if any(isinstance(c, (tuple, list)) for c in chunks):
        raise ValueError("chunks must be regular (one size per axis) for a Zarr store, got "
                         f"explicit block sizes {chunks!r}")
    sizes = tuple(max(1, min(checks.positive_int(f"chunks[{axis}]", c), n)) for axis, (c, n) in
                  enumerate(zip(chunks, shape)))
    nbytes = math.prod(sizes) * checks.dtype(dtype).itemsize
    if nbytes > MAX_CHUNK_BYTES:
        raise ValueError(f"chunks must hold at most {MAX_CHUNK_BYTES // 2**20} MiB each (a chunk is computed and "
                         f"compressed in memory whole), got {'x'.join(map(str, sizes))}: {nbytes / 2**20:.0f} MiB")
    return sizes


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
    return tuple(c for c in codecs if not isinstance(c, zarr.codecs.Crc32cCodec))


def store_codecs(compressors: tuple) -> tuple:
    """The bytes-to-bytes codecs a store gets: the compressors, then a CRC-32C checksum of every chunk."""
    return (*compressors, zarr.codecs.Crc32cCodec())


def store_attributes(parameters: Mapping, grid: GridSpec, components: tuple[str, ...] = (),
                     domain: Mapping | None = None) -> dict:
    """What the store's ``pyperlin_cl`` attribute records (JSON-ready): the noise ``parameters``, the
    grid, the ``components`` along the leading axis (none for the value alone) and the ``domain``
    (:meth:`.domain.Domain.record`) where one is given."""
    axes = "w, z, y, x" if len(grid.shape) == 4 else "z, y, x"
    layout = (f"C order [{axes}]; sample [k, j, i] is the noise at (x0 + i*dx, y0 + j*dy, z0 + k*dz), "
              "origin = (x0, y0, z0), step = (dx, dy, dz)")
    if len(grid.shape) == 4:
        layout = (f"C order [{axes}]; sample [l, k, j, i] is the noise at (x0 + i*dx, y0 + j*dy, z0 + k*dz, "
                  "w0 + l*dw), origin = (x0, y0, z0, w0), step = (dx, dy, dz, dw)")
    described = {}
    if components:
        layout = f"C order [component, {axes}], components {', '.join(components)}; " + layout.split("; ", 1)[1]
        described = {"components": list(components), "units": parameters.get("units", "per lattice unit")}
    if domain is not None:
        described["domain"] = dict(domain)
    return json.loads(json.dumps({
        "noise": dict(parameters), "shape": list(grid.shape), "origin": list(grid.origin),
        "step": list(grid.step), "layout": layout, **described,
    }))


def prepare_store(target: StoreTarget, *, resume: bool, overwrite: bool) -> bool:
    """Check what is at ``target``; True when an existing store is to be resumed."""
    if resume and overwrite:
        raise ValueError("give either resume=True or overwrite=True, not both")
    path = target.folder
    if path is not None:
        check_folder_writable(path.parent)
    if target.is_empty():
        if path is not None and path.is_dir() and not os.access(path, os.W_OK):
            raise PermissionError(f"folder {path} is not writable")
        return False
    kind = target.node_type()
    if kind is None:
        raise FileExistsError(f"{target.label} exists and is not a Zarr store: refusing to write into or replace it")
    if path is not None and not os.access(path, os.W_OK):
        raise PermissionError(f"folder {path} is not writable")
    if resume:
        if kind == "array":
            raise ValueError(f"cannot resume {target.label}: it is a bare Zarr array (the layout of earlier "
                             "versions, before stores were groups); it can still be read (pyperlin_cl.io.zarr."
                             "open_noise_array); use overwrite=True to write it again as a group")
        if data_array_name(target) is None:
            raise ValueError(f"cannot resume {target.label}: it is a Zarr group without a field array "
                             f"({', '.join(FIELD_ARRAYS)}): not written by pyperlin-cl")
        return True
    if not overwrite:
        raise FileExistsError(f"{target.label} exists (use overwrite=True to replace it, or resume=True "
                              "to finish an interrupted write)")
    return False


def check_resumable(path, array: "zarr.Array", expected: dict, chunks, compressors, dtype) -> None:
    """A ValueError naming what differs when the store at ``path`` is not the volume this write makes."""
    stored = dict(array.attrs).get(ATTRIBUTE_KEY)
    if not isinstance(stored, Mapping):
        raise ValueError(f"{path} was not written by pyperlin-cl (no '{ATTRIBUTE_KEY}' attributes): cannot resume")
    for field in ("shape", "origin", "step", "domain"):
        if stored.get(field) != expected.get(field):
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
    codecs = list(array.compressors)
    if not codecs or not isinstance(codecs[-1], zarr.codecs.Crc32cCodec):
        raise ValueError(f"cannot resume {path}: its chunks have no checksums (crc32c codec), so the chunks it "
                         "holds cannot be verified; use overwrite=True to rewrite it")
    if compressors is not None:
        stored_names = [type(c).__name__ for c in codecs[:-1]]
        wanted_names = [type(c).__name__ for c in compressors]
        if stored_names != wanted_names:
            raise ValueError(f"cannot resume {path}: it is compressed with {stored_names or 'nothing'}, "
                             f"this write asks for {wanted_names or 'nothing'}")


def create_store(target: StoreTarget, grid: GridSpec, chunks: tuple[int, ...], dtype: np.dtype,
                 compressors: tuple, attributes: dict, overwrite: bool, components: tuple[str, ...] = (),
                 name: str = DATA_ARRAY, domain=None, units: str = "per lattice unit") -> "zarr.Array":
    """A new store at ``target`` (:func:`~.zarr_layout.create_layout`); a failure leaves no store behind
    (where there was none)."""
    existed = not target.is_empty()
    try:
        return create_layout(target, grid, chunks, dtype, store_codecs(compressors), attributes, overwrite,
                             components, name, domain, units)
    except BaseException:
        if not existed and target.folder is not None:
            shutil.rmtree(target.folder, ignore_errors=True)
        raise


def missing_chunks(store, array: "zarr.Array | None" = None) -> list[tuple[int, ...]]:
    """Chunk coordinates of the samples' array of ``store`` (a path or a zarr store object) whose
    keys are not stored, in C order.

    It lists every chunk of the array: for tests and small stores (a resumed write reads
    each stored chunk back instead, in its chunk tasks). The local store writes each chunk
    to a temporary file renamed over its key, so a key holds a whole chunk unless the file
    was damaged afterwards (which its checksum tells).
    """
    target = StoreTarget.of(store)
    array = open_noise_array(target.store) if array is None else array
    return [coords for coords in np.ndindex(*chunk_counts(array.shape, array.chunks))
            if not target.exists(chunk_key(array, coords))]


def chunk_key(array: "zarr.Array", coords: tuple[int, ...]) -> str:
    """The store key of chunk ``coords`` of ``array`` (its path in the group, then the chunk's key)."""
    key = array.metadata.encode_chunk_key(coords)
    return f"{array.path}/{key}" if array.path else key
