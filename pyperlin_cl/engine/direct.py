"""The ``direct`` engine: one work-item per sample, each hashing its own cell's corners.

Its grid kernels (``grid1``, ``grid2``, ``grid3`` in the kernels' direct part) read the
permutation as bytes and the gradient table as it is; the launch leaves the work-group size
to the runtime.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from ..regions import Region
from .base import SIZE_NAMES, Engine
from .fused_curl import FusedCurl
from .signature import KernelSignature, axis_tables, buffer, buffers, scalars


def grid_signature(dim: int) -> KernelSignature:
    """``grid{dim}(out, nx[, ny[, nz[, nw]]], cell_x, frac_x, ..., perm, grad, weights)``."""
    return KernelSignature(f"grid{dim}", (buffer("out"), *scalars(np.int32, *SIZE_NAMES[:dim]), *axis_tables(dim),
                                          *buffers("perm", "grad", "weights")))


class DirectEngine(Engine):
    """One work-item per sample (the default on GPUs)."""

    name = "direct"
    GRID_KERNELS = tuple(grid_signature(dim) for dim in (1, 2, 3))
    DERIVATIVE_ORDERS = (0, 1, 2)
    GRID4_KERNELS = (grid_signature(4),)

    def macros(self) -> tuple[tuple[str, int], ...]:
        return (("GRID_RUNS", 0),)

    def device_tables(self, dim: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        perm, grad = self.spec.tables.device_arrays(dim, self.dtype)
        return perm, grad, np.zeros(1, dtype=np.int32)  # no cube table: a placeholder

    def launch_grid(self, buffer: cl.Buffer, region: Region, origin, step) -> cl.Event:
        dim = len(region.shape)
        sizes = region.shape[::-1]
        perm, grad, _ = self.tables_for(dim)
        # 4D: OpenCL has three launch dimensions; z and w share the third (grid4 splits it)
        global_size = sizes if dim < 4 else (sizes[0], sizes[1], sizes[2] * sizes[3])
        return self.launch(f"grid{dim}", global_size, out=buffer, **dict(zip(SIZE_NAMES, sizes)),
                           **self.axis_buffers(self.axis_tables(region, origin, step)),
                           perm=perm, grad=grad, weights=self.weights)


class DirectCurlEngine(FusedCurl, DirectEngine):
    """Curl noise in one launch per tile, one work-item per sample (kernels/direct_curl.cl)."""
