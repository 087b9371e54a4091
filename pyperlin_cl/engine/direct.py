"""The ``direct`` engine: one work-item per sample, each hashing its own cell's corners.

Its grid kernels (``grid1``, ``grid2``, ``grid3`` in the kernels' direct part) read the
permutation as bytes and the gradient table as it is; on CPU devices its launches take three
work-group sizes whatever the grid's (:func:`.groups.column_launches`), elsewhere the runtime's choice.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from ..regions import Region
from .base import SIZE_NAMES, Engine
from .direct_tables import perm_with_hash_table
from .fused_curl import FusedCurl
from .groups import column_launches
from .lattice import split_float32_macro, split_macro
from .signature import KernelSignature, axis_tables, buffer, buffers, scalars


def grid_signature(dim: int) -> KernelSignature:
    """``grid{dim}(out, nx[, ny[, nz[, nw]]], cell_x, frac_x, ..., perm, grad, weights)``."""
    return KernelSignature(f"grid{dim}", (buffer("out"), *scalars(np.int32, *SIZE_NAMES[:dim]), *axis_tables(dim),
                                          *buffers("perm", "grad", "weights")))


def pair_table_pays(device: cl.Device) -> bool:
    """Whether the hash tables make the direct kernels faster on ``device``."""
    return bool(device.type & cl.device_type.CPU)


class DirectEngine(Engine):
    """One work-item per sample (the default on GPUs)."""

    name = "direct"
    GRID_KERNELS = tuple(grid_signature(dim) for dim in (1, 2, 3))
    DERIVATIVE_ORDERS = (0, 1, 2)
    GRID4_KERNELS = (grid_signature(4),)

    #: Whether the kernels read the hash tables (``-D PERM_PAIRS``, :mod:`.direct_tables`):
    #: None decides by device (:func:`pair_table_pays`).
    PAIR_TABLE: bool | None = None

    def macros(self) -> tuple[tuple[str, int], ...]:
        return (("GRID_RUNS", 0), ("PERM_PAIRS", int(self.pair_table())), split_macro(self.spec), split_float32_macro(self.spec))

    def pair_table(self) -> bool:
        """Whether this engine's kernels read the hash tables after the permutation."""
        return pair_table_pays(self.device) if self.PAIR_TABLE is None else self.PAIR_TABLE

    def device_tables(self, dim: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        perm, grad = self.spec.tables.device_arrays(dim, self.dtype)
        if dim < 4 and self.pair_table():
            perm = perm_with_hash_table(perm, dim, self.spec.variant.gradients)
        return perm, grad, np.zeros(1, dtype=np.int32)  # no cube table: a placeholder

    def launch_grid(self, buffer: cl.Buffer, region: Region, origin, step) -> cl.Event:
        dim = len(region.shape)
        sizes = region.shape[::-1]
        perm, grad, _ = self.tables_for(dim)
        # 4D: OpenCL has three launch dimensions; z and w share the third (grid4 splits it)
        work = sizes if dim < 4 else (sizes[0], sizes[1], sizes[2] * sizes[3])
        args = dict(out=buffer, **dict(zip(SIZE_NAMES, sizes)), **self.axis_buffers(self.axis_tables(region, origin, step)),
                    perm=perm, grad=grad, weights=self.weights)
        events = [self.launch(f"grid{dim}", *launch, **args) for launch in column_launches(self.device, work)]
        return events[0] if len(events) == 1 else cl.enqueue_marker(self.queue, wait_for=events or None)


class DirectCurlEngine(FusedCurl, DirectEngine):
    """Curl noise in one launch per tile, one work-item per sample (kernels/direct.cl with -D CURL=1)."""
