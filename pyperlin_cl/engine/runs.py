"""The ``runs`` engine: one work-item per chunk of a row, walking it run by run of samples.

A run is a stretch of samples along x in one lattice cell; the kernel hashes each cell's
corners once per run and does only arithmetic per sample (the tables it needs are built on
the host: :mod:`pyperlin_cl.engine.runs_tables`). The kernels accumulate octaves in their
output, so output buffers are read back; launches use small work-groups whose chunk arrays
fit the device's local memory.

Derivatives (:meth:`Engine.at_order`: ``-D DERIVATIVES=1``, the gradient, ``2``, and the
Hessian) come from the same grid kernels' names and arguments in programs of their own; their
plane tables and component accumulators take more local memory per work-item, so each order
has its own work-group size (:meth:`RunsEngine.local_group_for`), set in its build options
(``RUN_LOCAL_GROUP``) and in its launches.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from ..regions import Region
from .base import SIZE_NAMES, Engine, NoiseSpec
from .device import is_simulator
from .fused_curl import FusedCurl
from .groups import fixed_groups
from .lattice import split_float32_macro, split_macro
from .runs_tables import (CURL_HELD_ARRAYS, RUN_CHUNK, RUN_GROUP, chunk_arrays, chunk_count, coherent_octaves, cube_codes,
                          field_long_run_octaves, field_segment_octaves, folded_gradients, hashed_cells, launch_sizes, local_group,
                          long_run_octaves, paired_perm, segments)
from .runs_tables_4d import folded_gradients_4d
from .signature import KernelSignature, axis_tables, buffer, buffers, scalars


def grid_signature(dim: int) -> KernelSignature:
    """``grid{dim}_runs(out, nx[, ny[, nz[, nw]]], nchunks, coherent, long_runs, chunk_first, seg_start,
    seg_of, cell_x, frac_x, ..., perm, grad[, cube], weights)`` (``cube`` in 3D only)."""
    cube = (buffer("cube"),) if dim == 3 else ()
    return KernelSignature(f"grid{dim}_runs", (
        buffer("out"), *scalars(np.int32, *SIZE_NAMES[:dim], "nchunks"), *scalars(np.uint64, "coherent", "long_runs"),
        *buffers("chunk_first", "seg_start", "seg_of"), *axis_tables(dim), *buffers("perm", "grad"), *cube,
        buffer("weights")))


class RunsEngine(Engine):
    """One work-item per ``RUN_CHUNK`` samples of a row (the default on CPUs)."""

    name = "runs"
    GRID_KERNELS = tuple(grid_signature(dim) for dim in (1, 2, 3))
    GRID4_KERNELS = (grid_signature(4),)
    READS_OUTPUT = True

    DERIVATIVE_ORDERS = (0, 1, 2)

    def __init__(self, spec: NoiseSpec, queue: cl.CommandQueue, max_tile_bytes: int) -> None:
        #: work-items per group with their chunk arrays in local memory (0: in private memory),
        #: for the value kernels (see :meth:`local_group_for` for the derivative orders)
        self.local_group = local_group(int(queue.device.local_mem_size), spec.dtype.itemsize,
                                       chunk_arrays(spec.variant.gradients))
        super().__init__(spec, queue, max_tile_bytes)

    def macros(self) -> tuple[tuple[str, int], ...]:
        return self.macros_for(0)

    def macros_for(self, derivatives: int) -> tuple[tuple[str, int], ...]:
        """The ``-D`` macros of the program of derivative order ``derivatives`` (0: values only):
        its own ``RUN_LOCAL_GROUP``, as order 2 in float64 would not fit the value kernels' group."""
        return (("GRID_RUNS", 1), ("RUN_CHUNK", RUN_CHUNK), ("RUN_LOCAL_GROUP", self.local_group_for(derivatives)),
                split_macro(self.spec), split_float32_macro(self.spec), ("NO_HELPER_RESTRICT", int(is_simulator(self.device))),
                ("SEGMENT_LOOP_HINTS", int(bool(self.device.type & cl.device_type.CPU) and not is_simulator(self.device))))

    def local_group_for(self, derivatives: int) -> int:
        """Work-items per group with local chunk arrays, for the kernels of that derivative order."""
        if derivatives == 0:
            return self.local_group
        return local_group(int(self.device.local_mem_size), self.dtype.itemsize,
                           chunk_arrays(self.spec.variant.gradients, derivatives))

    def host_table_bytes(self) -> int:
        return super().host_table_bytes() + 4  # and the segment index of every sample

    def device_tables(self, dim: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Perm in int32 pairs, the gradients folded per partial hash and, in 3D, the four
        corner codes of every plane (a placeholder elsewhere)."""
        gradients = self.spec.variant.gradients
        perm, grad = self.spec.tables.device_arrays(dim, self.dtype)
        if dim == 4:  # 4D (kernels/runs4_planes.cl): no cube table
            return paired_perm(perm), folded_gradients_4d(perm, gradients, grad, self.dtype), np.zeros(1, np.int32)
        cube = cube_codes(perm, gradients) if dim == 3 else np.zeros(1, dtype=np.int32)
        return paired_perm(perm), folded_gradients(perm, gradients, dim, grad, self.dtype), cube

    def point_cells(self, cells: np.ndarray, dim: int) -> np.ndarray:
        """x cells with the first hash done (:func:`hashed_cells`) in 2D and 3D, as the grids."""
        if dim > 1:
            per_axis = cells.reshape(self.octaves, dim, -1)
            per_axis[:, 0] = hashed_cells(per_axis[:, 0], self.spec.tables.perm)
        return cells

    def hashed_x_cells(self, cells: np.ndarray, dim: int) -> np.ndarray:
        """The x cells of a 2D or 3D grid as its kernels read them (:func:`hashed_cells`)."""
        return hashed_cells(cells, self.spec.tables.perm)

    def launch_grid(self, buffer: cl.Buffer, region: Region, origin, step) -> cl.Event:
        """The grid kernel over ``region`` into ``buffer`` (with derivatives, every component:
        region.size samples each), in groups of this order's size."""
        dim = len(region.shape)
        sizes = region.shape[::-1]
        tables = self.axis_tables(region, origin, step)
        x_cells, x_fractions = tables[0]
        nchunks = chunk_count(sizes[0])
        # hashing permutes the cells: the segments of the hashed cells are these
        chunk_first, seg_start, seg_of = segments(x_cells, sizes[0], self.octaves)
        if dim > 1:
            tables[0] = (self.hashed_x_cells(x_cells, dim), x_fractions)
        lacunarity = self.spec.lacunarity
        perm, grad, cube = self.tables_for(dim)
        cube_arg = {"cube": cube} if dim == 3 else {}
        if self.derivatives:  # segments from a sample a cell on, one by one from a few samples
            coherent = field_segment_octaves(step[0], lacunarity, self.octaves)
            long_runs = field_long_run_octaves(step[0], lacunarity, self.octaves)
        else:
            coherent = coherent_octaves(step[0], lacunarity, self.octaves)
            long_runs = long_run_octaves(step[0], lacunarity, self.octaves)
        # groups of whole chunks and rows; the kernels skip the work-items past the grid
        rows = sizes[1:] if dim < 4 else (sizes[1], sizes[2] * sizes[3])  # 4D: z and w share a launch axis
        group = self.local_group_for(self.derivatives) or RUN_GROUP
        global_size, local_size = launch_sizes((nchunks, *rows), group, fixed_groups(self.device))
        return self.launch(f"grid{dim}_runs", global_size, local_size, out=buffer, **dict(zip(SIZE_NAMES, sizes)),
                           nchunks=nchunks, coherent=coherent, long_runs=long_runs,
                           chunk_first=self.upload(chunk_first), seg_start=self.upload(seg_start),
                           seg_of=self.upload(seg_of), **self.axis_buffers(tables), perm=perm, grad=grad,
                           **cube_arg, weights=self.weights)


class RunsCurlEngine(FusedCurl, RunsEngine):
    """Curl noise in one launch per tile, one work-item per chunk of a row (kernels/runs.cl, -D CURL=1)."""

    def local_group_for(self, derivatives: int) -> int:
        """The curl kernels' group: the derivative kernels' chunk arrays and the held partials."""
        return local_group(int(self.device.local_mem_size), self.dtype.itemsize,
                           chunk_arrays(self.spec.variant.gradients, 1) + CURL_HELD_ARRAYS)
