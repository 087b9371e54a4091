"""What a chunk task carries: a checked grid and the noise's parameters, never a context.

Noise is a pure function of position, so a grid is split into chunks computed independently,
in whatever process a scheduler puts them (:mod:`.dask` builds the graph). A task carries
the grid (:class:`GridSpec`) and a :class:`NoiseSource`: the noise parameters and device
spec. In the process that made it, the source gives the caller's own Noise; in a worker, the
Noise of the same parameters from :data:`WORKER_NOISE`, a per-process :class:`NoiseCache`, so
that a worker builds its context and program once and reuses them for every later chunk.

Nothing here imports Dask: the chunk shapes are checked here (:func:`check_chunk_sizes`)
and read by Dask where a graph is built.
"""

from __future__ import annotations

import collections
import json
import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping

import numpy as np

from .. import checks
from ..regions import Region

if TYPE_CHECKING:                   # io builds on noise; noise reaches io only through its methods
    from ..noise import Noise

#: Chunk shape used when none is given (clipped to the volume): 8 MiB of float32 in 3D.
DEFAULT_CHUNKS = {1: (2**21,), 2: (1024, 1024), 3: (128, 128, 128), 4: (8, 64, 64, 64)}


def default_chunks(shape: tuple[int, ...]) -> tuple[int, ...]:
    """:data:`DEFAULT_CHUNKS` for a grid of ``shape``, clipped to it."""
    return tuple(max(1, min(c, n)) for c, n in zip(DEFAULT_CHUNKS[len(shape)], shape))


def check_chunk_sizes(chunks) -> None:
    """Every size in ``chunks`` (an int, or nested sequences of them) must be positive; -1 and
    None mean "the whole axis" and strings ("auto", "64 MiB") are Dask's to read."""
    if isinstance(chunks, (str, bytes)) or chunks is None:
        return
    if isinstance(chunks, (list, tuple)):
        for inner in chunks:
            check_chunk_sizes(inner)
        return
    if isinstance(chunks, Mapping):
        for inner in chunks.values():
            check_chunk_sizes(inner)
        return
    if checks.is_int(chunks) and chunks != -1 and chunks < 1:
        raise ValueError(f"chunks must be positive sizes (or -1 for a whole axis), got {chunks}")


# --- per-process Noise objects ------------------------------------------------------------

def canonical_parameters(parameters: Mapping) -> str:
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
        self._items: "collections.OrderedDict[tuple, Noise]" = collections.OrderedDict()
        self._lock = threading.Lock()
        self.builds = 0

    def get(self, parameters: Mapping, device: str | None = None, *, kind: "type[Noise]") -> "Noise":
        """The ``kind`` (the Noise class) for ``parameters`` on ``device`` (None: the default device)."""
        key = (canonical_parameters(parameters), device, kind)
        with self._lock:
            noise = self._items.get(key)
            if noise is None:
                noise = kind.from_parameters(parameters, device=device)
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


# --- what a task carries ------------------------------------------------------------------------

@dataclass(frozen=True)
class GridSpec:
    """A checked grid: shape ([nz,] [ny,] nx), origin and step in x, y, z order."""

    shape: tuple[int, ...]
    origin: tuple[float, ...]
    step: tuple[float, ...]

    @classmethod
    def make(cls, noise: Noise, shape, origin, step) -> "GridSpec":
        return cls(*noise.check_grid(shape, origin, step))


class NoiseSource:
    """What a chunk task carries: noise parameters and device spec, never a context.

    In the process that made it, :meth:`noise` returns the user's own Noise; once pickled to
    another process it returns that process's cached Noise of the same parameters.
    """

    def __init__(self, noise: Noise) -> None:
        self.parameters = noise.parameters()
        self.device = noise.device_spec
        self.kind = type(noise)
        self._local: Noise | None = noise

    def noise(self) -> Noise:
        return self._local if self._local is not None else WORKER_NOISE.get(self.parameters, self.device, kind=self.kind)

    def block(self, grid: GridSpec, region: Region, derivatives: int = 0) -> np.ndarray:
        """The samples of ``region`` of ``grid``, placed by their global index (with
        ``derivatives``, every component: shape (components,) + region shape)."""
        return self.noise().grid_region(grid.shape, region.slices, grid.origin, grid.step, derivatives=derivatives)

    def __getstate__(self) -> dict:
        """Pickled without the local Noise: another process uses its own (:meth:`noise`)."""
        return {**self.__dict__, "_local": None}

    def __dask_tokenize__(self):
        return ("pyperlin_cl.NoiseSource", canonical_parameters(self.parameters), self.device)
