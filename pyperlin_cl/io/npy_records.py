"""What a ``.npy`` file holds, kept beside it: the parameters that made it and a checksum per slab.

The ``.npy`` writer (:mod:`.npy`) computes a file in slabs (:class:`Layout`: contiguous
runs of the C-ordered array, z slices of a 3D grid when a slice is at most
:data:`SLAB_BYTES`) and writes a :class:`Record` of it in JSON: the noise parameters, the
grid (shape, origin, step), the dtype, the layout, and the CRC-32 of every slab written
(null for one not written yet). The record of a complete file is ``<name>.json`` beside
it (``v.npy.json``); while the file is being written, it is ``.<name>.partial.json`` and
names the temporary file it describes. A resumed run keeps a file, or the slabs of a
temporary file, only when the record holds exactly this run's parameters and the data
read back has the checksums the record holds (:func:`verify`).
"""

from __future__ import annotations

import json
import math
import os
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Mapping

import numpy as np

from ..regions import Region, block_shape, chunk_counts
from .atomic import glob_escape

__all__ = ["Layout", "Record", "SLAB_BYTES", "FORMAT", "final_record_path", "partial_record_path",
           "read_record", "write_record", "record_temporaries", "verify", "read_header", "crc"]

#: Largest slab the writer computes, checksums and writes at once.
SLAB_BYTES = 16 * 2**20
#: The record's format marker and version.
FORMAT = "pyperlin-cl npy record"
VERSION = 1


def final_record_path(output: Path) -> Path:
    """The record of a complete file: ``<name>.json`` beside it."""
    return output.with_name(output.name + ".json")


def partial_record_path(output: Path) -> Path:
    """The record of a file being written: ``.<name>.partial.json`` beside it."""
    return output.with_name(f".{output.name}.partial.json")


@dataclass(frozen=True)
class Layout:
    """A C-ordered array of ``shape`` and ``dtype`` after a header of ``offset`` bytes, in slabs of ``block``."""

    shape: tuple[int, ...]
    dtype: np.dtype
    offset: int
    block: tuple[int, ...]

    @classmethod
    def make(cls, shape, dtype, offset: int, components: int | None = None) -> "Layout":
        """The layout of a grid of ``shape``; ``components``: that many volumes one after the other
        (a leading component axis), each cut into the same slabs, one component a slab, so that
        all components of one slab of the grid take at most :data:`SLAB_BYTES` together."""
        shape, dtype = tuple(int(n) for n in shape), np.dtype(dtype)
        samples = max(1, SLAB_BYTES // (dtype.itemsize * (components or 1)))
        if len(shape) == 3 and math.prod(shape[1:]) <= samples:
            block = (1, *shape[1:])                      # whole z slices
        else:
            block = block_shape(shape, samples)          # contiguous: inner axes whole, or rows of a slice
        if components is not None:
            shape, block = (int(components), *shape), (1, *block)
        return cls(shape, dtype, int(offset), tuple(block))

    def grid_slabs(self, components: int | None) -> Iterator[Region]:
        """The slabs of the grid (without the component axis, when ``components``), in file order."""
        if components is None:
            yield from self.slabs()
        elif all(self.shape):
            yield from Region.whole(self.shape[1:]).split(self.block[1:])

    @property
    def nbytes(self) -> int:
        return math.prod(self.shape) * self.dtype.itemsize

    @property
    def count(self) -> int:
        """How many slabs there are (0 for an empty array)."""
        return math.prod(chunk_counts(self.shape, self.block)) if all(self.shape) else 0

    def slabs(self) -> Iterator[Region]:
        """The slabs, in file order."""
        if all(self.shape):
            yield from Region.whole(self.shape).split(self.block)

    def byte_offset(self, slab: Region) -> int:
        """Where ``slab`` starts in the file (slabs are contiguous runs of the array)."""
        flat = 0
        for start, n in zip(slab.start, self.shape):
            flat = flat * n + start
        return self.offset + flat * self.dtype.itemsize

    def describe(self, index: int, slab: Region) -> str:
        if len(self.shape) == 3 and self.block[0] == 1 and self.block[1:] == self.shape[1:]:
            return f"slab {index} (z slice {slab.start[0]})"
        return f"slab {index} (samples from {list(slab.start)})"


def crc(data) -> int:
    """The CRC-32 of a buffer."""
    return zlib.crc32(memoryview(data).cast("B")) & 0xFFFFFFFF


@dataclass
class Record:
    """The parameters a file was written with and the checksum of each slab written (None: not yet)."""

    grid: dict                      # noise parameters, shape, origin, step, dtype (JSON values)
    layout: Layout
    checksums: list = field(default_factory=list)
    data: str | None = None         # the temporary file a partial record describes

    @classmethod
    def new(cls, parameters: Mapping, shape, origin, step, layout: Layout, domain: Mapping | None = None) -> "Record":
        grid = {"noise": dict(parameters), "shape": list(shape), "origin": list(origin), "step": list(step),
                "dtype": layout.dtype.name}
        if domain is not None:
            grid["domain"] = dict(domain)
        grid = json.loads(json.dumps(grid))
        return cls(grid, layout, [None] * layout.count)

    @property
    def complete(self) -> bool:
        return all(c is not None for c in self.checksums)

    @property
    def done(self) -> int:
        return sum(c is not None for c in self.checksums)

    def to_json(self) -> dict:
        return {"format": FORMAT, "version": VERSION, **self.grid, "header_bytes": self.layout.offset,
                "slab": list(self.layout.block), "checksum": "crc32", "slabs": list(self.checksums),
                "complete": self.complete, **({"data": self.data} if self.data else {})}

    def difference(self, other: "Record") -> str | None:
        """How ``other`` (what a file's record holds) differs from this one's parameters, in words."""
        for key in ("shape", "origin", "step", "dtype", "domain"):
            if other.grid.get(key) != self.grid.get(key):
                return f"{key} {other.grid.get(key)}, this run has {self.grid.get(key)}"
        mine, theirs = self.grid["noise"], other.grid.get("noise", {})
        for name in sorted(set(mine) | set(theirs)):
            if mine.get(name) != theirs.get(name):
                return f"noise {name}={theirs.get(name)!r}, this run has {name}={mine.get(name)!r}"
        if (other.layout.offset, other.layout.block) != (self.layout.offset, self.layout.block):
            return "another slab layout"
        return None


def read_record(path: Path) -> Record | None:
    """The record at ``path``; None when there is none or it is not a readable record."""
    try:
        data = json.loads(path.read_text())
        if data.get("format") != FORMAT or data.get("version") != VERSION:
            return None
        grid = {key: data[key] for key in ("noise", "shape", "origin", "step", "dtype")}
        if "domain" in data:
            grid["domain"] = data["domain"]
        layout = Layout(tuple(data["shape"]), np.dtype(data["dtype"]), int(data["header_bytes"]),
                        tuple(data["slab"]))
        checksums = [None if c is None else int(c) for c in data["slabs"]]
        if len(checksums) != layout.count:
            return None
        return Record(grid, layout, checksums, data.get("data"))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def record_temporaries(output: Path) -> list[Path]:
    """Temporary files :func:`write_record` left for either record of ``output`` (a killed run's)."""
    found = []
    for record in (final_record_path(output), partial_record_path(output)):
        if record.parent.is_dir():
            found.extend(record.parent.glob(f".{glob_escape(record.name)}.*.tmp"))
    return sorted(found)


def write_record(path: Path, record: Record, durable: bool = False) -> None:
    """Write ``record`` to ``path`` atomically (a temporary file renamed over it); ``durable``:
    flushed to disk first (the folder is the caller's to sync)."""
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(temporary, "w") as handle:
            json.dump(record.to_json(), handle, separators=(",", ":"))
            if durable:
                handle.flush()
                os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def read_header(path: Path) -> tuple[tuple[int, ...], np.dtype, bool, int]:
    """(shape, dtype, fortran_order, header bytes) of a ``.npy`` file (ValueError if it is not one)."""
    with open(path, "rb") as handle:
        version = np.lib.format.read_magic(handle)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(handle)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(handle)
        else:
            raise ValueError(f"unsupported .npy version {version}")
        return tuple(shape), dtype, fortran, handle.tell()


def verify(path: Path, record: Record) -> tuple[list[int], str | None]:
    """Check the file at ``path`` against ``record``: (slabs whose data has the recorded checksum,
    the first problem found in words, or None).

    Slabs the record holds no checksum for are not read. The header must give the record's
    shape, dtype, C order and header size, and the file must be exactly as long as they say.
    """
    layout = record.layout
    try:
        shape, dtype, fortran, offset = read_header(path)
        size = os.stat(path).st_size
    except (OSError, ValueError, EOFError) as error:
        return [], f"is not a readable .npy file ({error})"
    if (shape, dtype, fortran, offset) != (layout.shape, layout.dtype, False, layout.offset):
        return [], "has a header other than its record's"
    if size != layout.offset + layout.nbytes:
        return [], f"is {size} bytes long, its header and record say {layout.offset + layout.nbytes}"
    good, problem = [], None
    with open(path, "rb") as handle:
        for index, slab in enumerate(layout.slabs()):
            expected = record.checksums[index]
            if expected is None:
                continue
            length = slab.size * layout.dtype.itemsize
            data = os.pread(handle.fileno(), length, layout.byte_offset(slab))
            if len(data) == length and crc(data) == expected:
                good.append(index)
            elif problem is None:
                problem = f"{layout.describe(index, slab)} does not match the checksum its record holds"
    return good, problem
