"""The ``runs`` engine: one work-item per chunk of a row, walking it run by run of samples.

A run is a stretch of samples along x in one lattice cell; the kernel hashes each cell's
corners once per run and does only arithmetic per sample (the tables it needs are built on
the host: :mod:`pyperlin_cl.engine.runs_tables`). The kernels accumulate octaves in their
output, so output buffers are read back; launches use small work-groups whose chunk arrays
fit the device's local memory.

Derivatives (``DERIVATIVES`` = 1: the gradient, 2: and the Hessian) come from programs of
their own, the engine's macros plus ``-D DERIVATIVES=n``, built on first use of that order
(:meth:`RunsEngine.program_for`) and memoized per (context, options) like the value program.
Their grid kernels have the value kernels' names and arguments; the output holds every
component, component ``c`` of sample ``s`` at ``out[c * count + s]``, and the weights buffer
holds each octave's weight times lacunarity^(k o) for k = 0 .. DERIVATIVES
(:meth:`RunsEngine.weights_for`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pyopencl as cl

from ..regions import Region
from .base import SIZE_NAMES, Engine, NoiseSpec
from .lattice import point_tables
from .program import NoiseProgram, get_program
from .runs_tables import (RUN_CHUNK, RUN_GROUP, chunk_arrays, chunk_count, coherent_octaves, cube_codes,
                          folded_gradients, hashed_cells, launch_sizes, local_group, long_run_octaves, paired_perm,
                          segments)
from .signature import KernelSignature, axis_tables, buffer, buffers, scalars


def grid_signature(dim: int) -> KernelSignature:
    """``grid{dim}_runs(out, nx[, ny[, nz]], nchunks, coherent, long_runs, chunk_first, seg_start,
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
    READS_OUTPUT = True

    def __init__(self, spec: NoiseSpec, queue: cl.CommandQueue, max_tile_bytes: int) -> None:
        #: work-items per group with their chunk arrays in local memory (0: in private memory)
        self.local_group = local_group(int(queue.device.local_mem_size), spec.dtype.itemsize,
                                       chunk_arrays(spec.variant.gradients))
        self._orders: dict[int, tuple[NoiseProgram, cl.Buffer, int]] = {}
        super().__init__(spec, queue, max_tile_bytes)

    def macros(self) -> tuple[tuple[str, int], ...]:
        return self.macros_for(0)

    def macros_for(self, derivatives: int) -> tuple[tuple[str, int], ...]:
        """The ``-D`` macros of the program for derivative order ``derivatives`` (0: values only)."""
        return (("GRID_RUNS", 1), ("RUN_CHUNK", RUN_CHUNK), ("RUN_LOCAL_GROUP", self.local_group_for(derivatives))) \
            + ((("DERIVATIVES", derivatives),) if derivatives else ())

    def local_group_for(self, derivatives: int) -> int:
        """Work-items per group with local chunk arrays, for the kernels of that derivative order."""
        if derivatives == 0:
            return self.local_group
        return local_group(int(self.device.local_mem_size), self.dtype.itemsize,
                           chunk_arrays(self.spec.variant.gradients, derivatives))

    def program_for(self, derivatives: int) -> NoiseProgram:
        """The program of derivative order 0, 1 or 2 (built on first use)."""
        return self.order(derivatives)[0]

    def weights_for(self, derivatives: int) -> cl.Buffer:
        """The weights buffer of derivative order 0, 1 or 2 (:func:`derivative_weights`)."""
        return self.order(derivatives)[1]

    def order(self, derivatives: int) -> tuple[NoiseProgram, cl.Buffer, int]:
        """(program, weights, local group) of one derivative order, made on first use."""
        if derivatives not in (0, 1, 2):
            raise ValueError(f"derivatives must be 0, 1 or 2, got {derivatives!r}")
        if derivatives == 0:
            return self.program, self.weights, self.local_group
        made = self._orders.get(derivatives)
        if made is None:
            options = dataclasses.replace(self.program.options, macros=self.macros_for(derivatives))
            program = get_program(self.context, options, self.kernels(options.fp64))
            weights = self.upload(derivative_weights(self.spec.gain, self.spec.lacunarity, self.octaves,
                                                     derivatives, self.dtype))
            made = self._orders[derivatives] = (program, weights, self.local_group_for(derivatives))
        return made

    def host_table_bytes(self) -> int:
        return super().host_table_bytes() + 4  # and the segment index of every sample

    def device_tables(self, dim: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Perm in int32 pairs, the gradients folded per partial hash and, in 3D, the four
        corner codes of every plane (a placeholder elsewhere)."""
        gradients = self.spec.variant.gradients
        perm, grad = self.spec.tables.device_arrays(dim, self.dtype)
        cube = cube_codes(perm, gradients) if dim == 3 else np.zeros(1, dtype=np.int32)
        return paired_perm(perm), folded_gradients(perm, gradients, dim, grad, self.dtype), cube

    def point_cells(self, cells: np.ndarray, dim: int) -> np.ndarray:
        """x cells with the first hash done (:func:`hashed_cells`) in 2D and 3D, as the grids."""
        if dim > 1:
            per_axis = cells.reshape(self.octaves, dim, -1)
            per_axis[:, 0] = hashed_cells(per_axis[:, 0], self.spec.tables.perm)
        return cells

    def launch_grid(self, buffer: cl.Buffer, region: Region, origin, step, derivatives: int = 0) -> cl.Event:
        """The grid kernel over ``region`` into ``buffer``; with ``derivatives`` (1, 2) the kernel of
        that order, ``buffer`` then holding every component (region.size samples each)."""
        program, weights, group = self.order(derivatives)
        dim = len(region.shape)
        sizes = region.shape[::-1]
        tables = self.axis_tables(region, origin, step)
        x_cells, x_fractions = tables[0]
        if dim > 1:
            x_cells = hashed_cells(x_cells, self.spec.tables.perm)
            tables[0] = (x_cells, x_fractions)
        nchunks = chunk_count(sizes[0])
        chunk_first, seg_start, seg_of = segments(x_cells, sizes[0], self.octaves)
        lacunarity = self.spec.lacunarity
        perm, grad, cube = self.tables_for(dim)
        cube_arg = {"cube": cube} if dim == 3 else {}
        # groups of whole chunks and rows; the kernels skip the work-items past the grid
        global_size, local_size = launch_sizes((nchunks, *sizes[1:]), group or RUN_GROUP)
        args = dict(out=buffer, **dict(zip(SIZE_NAMES, sizes)), nchunks=nchunks,
                    coherent=coherent_octaves(step[0], lacunarity, self.octaves),
                    long_runs=long_run_octaves(step[0], lacunarity, self.octaves),
                    chunk_first=self.upload(chunk_first), seg_start=self.upload(seg_start),
                    seg_of=self.upload(seg_of), **self.axis_buffers(tables), perm=perm, grad=grad,
                    **cube_arg, weights=weights)
        if derivatives == 0:
            return self.launch(f"grid{dim}_runs", global_size, local_size, **args)
        event = program.launch(self.queue, f"grid{dim}_runs", global_size, local_size, **args)
        for events in self._recorders:
            events.append(event)
        return event

    def launch_points(self, target: cl.Buffer, points: np.ndarray, derivatives: int) -> cl.Event:
        """The ``points`` kernel of derivative order 1 or 2 at finite float64 ``points`` (N, d),
        split on the host as :meth:`PointSets.host_split` splits them, into ``target``
        (components x N reals, component ``c`` of point ``p`` at ``c * N + p``)."""
        program, weights, _ = self.order(derivatives)
        n, dim = points.shape
        perm, grad, cube = self.tables_for(dim)
        cells, fractions = point_tables(points, self.octaves, self.spec.lacunarity, self.spec.axis_periods(dim),
                                        self.dtype)
        event = program.launch(self.queue, "points", (n,), None, out=target, n=n, dim=dim,
                               cells=self.upload(self.point_cells(cells, dim)), fracs=self.upload(fractions),
                               perm=perm, grad=grad, cube=cube, weights=weights)
        for events in self._recorders:
            events.append(event)
        return event


def derivative_weights(gain: float, lacunarity: float, octaves: int, derivatives: int, dtype) -> np.ndarray:
    """The weights of a derivative program: ``octaves * (1 + derivatives)`` entries, entry
    ``k * octaves + o`` = weight[o] * lacunarity^(k o) (octave o samples the noise at
    lacunarity^o p, so its k-th derivatives carry that factor), in float64, then ``dtype``.
    weight[o] = gain^o / sum(gain^j), as the value weights (the first ``octaves`` entries are
    bitwise those)."""
    weights = np.array([gain**o for o in range(octaves)], dtype=np.float64)
    weights = weights / weights.sum()
    scales = [np.array([lacunarity**(k * o) for o in range(octaves)], dtype=np.float64) for k in range(derivatives + 1)]
    return np.concatenate([weights * scale for scale in scales]).astype(dtype)
