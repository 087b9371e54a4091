"""What a chunk task carries for a field: a Noise and a derivative order, or a curl field's potentials.

:class:`FieldSource` is the field counterpart of :class:`~.chunk_source.NoiseSource`: it travels to
Dask workers as parameters and a device spec (never a context), and :meth:`FieldSource.block`
gives a block of the field, ``(components,) + region shape``, bitwise equal to the same
block of ``Noise.grid(..., derivatives=)`` or ``CurlNoise.grid``. In the process that made
it, it uses the caller's own object; elsewhere, a per-process cache of rebuilt ones (a curl
field's potentials are rebuilt on one queue, as CurlNoise requires).
"""

from __future__ import annotations

import collections
import json
import threading
from typing import TYPE_CHECKING, Mapping

import dask.array as da
import numpy as np
from dask.array.core import normalize_chunks
from dask.base import tokenize

from ..engine.device import resolve_queue
from ..regions import Region
from ..field import Field, field_of
from .chunk_source import GridSpec, NoiseSource, check_chunk_sizes, default_chunks

if TYPE_CHECKING:
    from ..curl import CurlNoise
    from ..curl_outputs import CurlOutput
    from ..noise import Noise

__all__ = ["FieldSource", "curl_grid_spec", "curl_to_dask", "curl_output"]

_CURLS: "collections.OrderedDict[tuple, CurlNoise]" = collections.OrderedDict()
_CURLS_LOCK = threading.Lock()
_CURLS_MAX = 8


def _rebuilt_curl(potentials: list[Mapping], device: str | None, kinds: tuple[type, type]) -> "CurlNoise":
    """The CurlNoise of these potentials' parameters in this process (built once, then cached);
    ``kinds``: the CurlNoise and Noise classes (carried, so that io imports neither)."""
    curl_kind, noise_kind = kinds
    key = (json.dumps(potentials, sort_keys=True, default=str), device, kinds)
    with _CURLS_LOCK:
        curl = _CURLS.get(key)
        if curl is None:
            queue = resolve_queue(device)
            curl = curl_kind(potentials=[noise_kind.from_parameters(p, device=queue) for p in potentials])
            _CURLS[key] = curl
            while len(_CURLS) > _CURLS_MAX:
                _CURLS.popitem(last=False)
        return curl


class FieldSource:
    """A field's blocks for chunk tasks: ``source`` a Noise (with ``derivatives``) or a CurlNoise."""

    def __init__(self, source: "Noise | CurlNoise | CurlOutput", derivatives: int = 0) -> None:
        self.curl = hasattr(source, "potentials")
        self.derivatives = int(derivatives)
        self.output = None
        if self.curl:
            self.potentials = [p.parameters() for p in source.potentials]
            self.device = source.potentials[0].device_spec
            if hasattr(source, "quantity"):              # a CurlOutput: its curl, rebuilt, and what of it
                self.output = (source.quantity, source.layout)
                self.kinds = (type(source.curl), type(source.potentials[0]))
            else:
                self.kinds = (type(source), type(source.potentials[0]))
            self.noise_source = None
        else:
            self.noise_source = NoiseSource(source)
        self._local = source

    def source(self) -> "Noise | CurlNoise":
        if self._local is not None:
            return self._local
        if self.curl:
            curl = _rebuilt_curl(self.potentials, self.device, self.kinds)
            return curl if self.output is None else curl_output(curl, *self.output)
        return self.noise_source.noise()

    def field(self, dim: int) -> Field:
        return field_of(self.source(), dim, self.derivatives)

    def block(self, grid: GridSpec, region: Region) -> np.ndarray:
        """The samples of ``region`` of ``grid``: the value, or every component first."""
        return self.field(len(grid.shape)).region(grid.shape, region.slices, grid.origin, grid.step)

    def __getstate__(self) -> dict:
        """Pickled without the local source: another process rebuilds its own (:meth:`source`)."""
        return {**self.__dict__, "_local": None}

    def __dask_tokenize__(self):
        if self.curl:
            return ("pyperlin_cl.CurlSource", json.dumps(self.potentials, sort_keys=True, default=str), self.device,
                    self.output)
        return ("pyperlin_cl.FieldSource", self.noise_source.__dask_tokenize__(), self.derivatives)


def curl_output(curl: "CurlNoise", quantity: str, layout: str):
    """The CurlOutput ``quantity`` in ``layout`` of ``curl`` (through its methods: io imports no curl module)."""
    return curl.staggered() if (quantity, layout) == ("velocity", "staggered") else (
        curl.potential(layout) if quantity == "potential" else curl)


def curl_grid_spec(curl: "CurlNoise", shape, origin, step) -> GridSpec:
    """The checked grid of a curl field (its first potential checks it; 2D or 3D)."""
    grid = GridSpec.make(curl.potentials[0], shape, origin, step)
    curl.components(len(grid.shape))           # a 1D grid, or 3D of one potential: a ValueError
    return grid


def _curl_block(source: FieldSource, grid: GridSpec, block_info=None) -> np.ndarray:
    location = block_info[None]["array-location"][1:]          # past the component axis
    return source.block(grid, Region(tuple(a for a, _ in location), tuple(b - a for a, b in location)))


def curl_to_dask(curl: "CurlNoise", shape, origin, step, chunks=None) -> "da.Array":
    """A lazy Dask array of ``curl.grid(shape, origin, step)``: the component axis first, chunked
    one component a chunk; a task computes every component of its region once (the potentials'
    gradients), and the component chunks are slices of it. ``chunks`` as for
    :func:`~.dask.to_dask` (the grid's axes)."""
    grid = curl_grid_spec(curl, shape, origin, step)
    dim = len(grid.shape)
    if chunks is None:
        chunks = default_chunks(grid.shape)
    check_chunk_sizes(chunks)
    try:
        blocks = normalize_chunks(chunks, grid.shape, dtype=curl.dtype)
    except (ValueError, TypeError, ZeroDivisionError, OverflowError) as error:
        raise ValueError(f"chunks {chunks!r} do not fit a grid of shape {grid.shape}: {error}") from None
    source = FieldSource(curl)
    count = len(curl.components(dim))              # a CurlOutput's potential in 2D has one
    name = "pyperlin-curl-" + tokenize(source, grid, blocks)
    meta = np.empty((0,) * (dim + 1), dtype=curl.dtype)
    fields = da.map_blocks(_curl_block, source, grid, chunks=((count,), *blocks), dtype=curl.dtype, meta=meta,
                           name=name)
    return fields.rechunk((1, *blocks))
