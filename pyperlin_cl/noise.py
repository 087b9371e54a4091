"""The public ``Noise`` object: a variant, its tables and fractal settings, bound to a device.

Memory layout of :meth:`Noise.grid`: a C-ordered array of shape ``([nz,] [ny,] nx)``, x
fastest; sample ``[k, j, i]`` is the noise at ``(x0 + i*dx, y0 + j*dy, z0 + k*dz)``, with
``origin = (x0, y0, z0)`` and ``step = (dx, dy, dz)`` given in x, y, z order.
"""

from __future__ import annotations

import functools
import math
import os
from typing import Mapping, Sequence

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array

from . import checks, lattice
from .device import POCL_PLATFORM, DeviceLike, resolve_queue, supports_fp64
from .program import GRID_IMPLS, BuildOptions, get_program
from .reference import octave_period
from .runs import (chunk_arrays, chunk_count, coherent_octaves, cube_codes, folded_gradients, hashed_cells,
                   local_group, long_run_octaves, paired_perm, segments)
from .tables import TABLE_SIZE, Tables
from .tiling import tile_shape, tiles
from .variants import Variant

FRACTALS = ("fbm", "turbulence")
IMPLS = ("auto",) + GRID_IMPLS
_REQUIRED_PARAMETERS = ("fade", "gradients_set", "octaves", "lacunarity", "gain", "fractal", "dtype")
DEFAULT_TILE_BYTES = 256 * 2**20


def _host_memory_bytes() -> int | None:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None


def _device_failures(action: str):
    """Re-raise OpenCL failures inside the decorated method as errors saying what failed and what to try.

    Out-of-memory reports (``pyopencl.MemoryError``) become :class:`MemoryError`, any other
    OpenCL error a :class:`RuntimeError`; both keep the OpenCL error as their cause.
    """
    def decorate(method):
        @functools.wraps(method)
        def wrapper(self, *args, **kwargs):
            try:
                return method(self, *args, **kwargs)
            except cl.Error as error:
                device = self.device.name.strip() if hasattr(self, "device") else "the OpenCL device"
                if isinstance(error, cl.MemoryError):
                    tile = getattr(self, "max_tile_bytes", None)
                    hint = f"pass a smaller max_tile_bytes (now {tile})" if tile else "pass a smaller max_tile_bytes"
                    raise MemoryError(f"{action} ran out of memory on {device} ({error.routine}: {error}); "
                                      f"{hint} or free device memory") from error
                raise RuntimeError(f"{action} failed on {device} ({error.routine}: {error})") from error
        return wrapper
    return decorate


class Noise:
    """Perlin noise of one variant, with its tables, fractal sum and period, on one device.

    Parameters
    ----------
    variant : ``"improved"`` (default), ``"original"``, ``"fade+gradients"`` or a :class:`Variant`.
    seed : draw the tables from this seed (:meth:`Tables.from_seed`); default: Perlin's tables.
    perm, gradients : user tables, a permutation of 0..255 and ``{dim: table}`` for ``random``.
    octaves, lacunarity, gain, fractal : the fractal sum (``"fbm"`` or ``"turbulence"``).
    period : cells per axis after which the noise repeats exactly (int or per axis, x y z).
    dtype : ``"float32"`` (default) or ``"float64"`` (needs a device with fp64).
    device : None (default device, or ``PYOPENCL_CTX``), a string, or a pyopencl
        Device / Context / CommandQueue.
    max_tile_bytes : largest device buffer one tile of output may take (capped at the device's
        largest allocation).
    impl : grid kernel implementation: ``"direct"`` (one work-item per sample), ``"runs"``
        (one work-item per run of samples along x, hashing each lattice cell once), or
        ``"auto"`` (default): ``runs`` on CPU devices, ``direct`` on others. All agree with
        :mod:`pyperlin_cl.reference` to the same tolerance; they may differ in the last bits.
        ``at`` uses the same arithmetic as the grids, so both agree bitwise.

    Coordinates of any finite size are accepted; see :mod:`pyperlin_cl.lattice` for how
    precise the result is far from the origin. A device failure (out of memory included)
    raises :class:`MemoryError` or :class:`RuntimeError` naming what failed.
    """

    @_device_failures("setting up the noise")
    def __init__(self, variant: "str | Variant" = "improved", *, seed: int | None = None,
                 perm: Sequence[int] | None = None, gradients: Mapping[int, object] | None = None,
                 octaves: int = 1, lacunarity: float = 2.0, gain: float = 0.5, fractal: str = "fbm",
                 period: "int | Sequence[int] | None" = None, dtype="float32",
                 device: DeviceLike = None, max_tile_bytes: int | None = None, impl: str = "auto") -> None:
        self.variant = Variant.parse(variant)
        self.tables = self._make_tables(self.variant, seed, perm, gradients)
        self.seed = None if seed is None else int(seed)
        self.octaves = checks.positive_int("octaves", octaves, checks.MAX_OCTAVES)
        self.lacunarity = checks.finite_real("lacunarity", lacunarity, positive=True)
        self.gain = checks.finite_real("gain", gain, positive=True)
        checks.octave_growth("lacunarity", self.lacunarity, self.octaves)
        checks.octave_growth("gain", self.gain, self.octaves)
        self.fractal = checks.choice("fractal", fractal, FRACTALS)
        self.period = checks.period(period)
        self.dtype = checks.dtype(dtype)
        self.impl_requested = checks.choice("impl", impl, IMPLS)
        if max_tile_bytes is not None:
            max_tile_bytes = checks.positive_int("max_tile_bytes", max_tile_bytes)

        self.queue = resolve_queue(device)
        self.context = self.queue.context
        self.device = self.queue.device
        self._device_spec = device if isinstance(device, str) else None
        if self.dtype == np.float64 and not supports_fp64(self.device):
            raise ValueError(f"dtype='float64' needs a device with double precision; "
                             f"{self.device.name.strip()} has none (use dtype='float32')")
        limit = int(self.device.max_mem_alloc_size)
        self.max_tile_bytes = min(max_tile_bytes or DEFAULT_TILE_BYTES, limit)

        self.impl = self._resolve_impl(self.impl_requested, self.device)
        # USE_HOST_PTR is zero-copy on PoCL's CPU device (same memory); elsewhere, copy.
        self._writes_in_place = bool(self.device.type & cl.device_type.CPU) and \
            POCL_PLATFORM in self.device.platform.name.lower()
        group = 0
        if self.impl == "runs":
            group = local_group(int(self.device.local_mem_size), self.dtype.itemsize,
                                chunk_arrays(self.variant.gradients))
        options = BuildOptions(self.variant, self.dtype == np.float64, self.octaves, self.fractal == "turbulence",
                               self.impl, fp64=supports_fp64(self.device), local_group=group)
        self.program = get_program(self.context, options)
        weights = np.array([self.gain**o for o in range(self.octaves)], dtype=np.float64)
        self._weights = self._upload((weights / weights.sum()).astype(self.dtype))
        self._tables_on_device: dict[int, tuple[cl.Buffer, cl.Buffer, cl.Buffer]] = {}
        self._split_buffers: tuple[cl.Buffer, cl.Buffer] | None = None

    # --- construction helpers -----------------------------------------------------------

    @staticmethod
    def _resolve_impl(impl: str, device: cl.Device) -> str:
        """``auto``: the run-walking kernels on CPUs (long loops per work-item suit them, and
        they measure fastest there: ``pyperlin-cl bench``); one work-item per sample elsewhere."""
        if impl != "auto":
            return impl
        return "runs" if device.type & cl.device_type.CPU else "direct"

    @staticmethod
    def _make_tables(variant: Variant, seed, perm, gradients) -> Tables:
        if seed is not None and perm is not None:
            raise ValueError("give either seed or perm, not both")
        if gradients is not None:
            if variant.gradients != "random":
                raise ValueError("gradients tables are read only by the 'random' gradient set; "
                                 f"variant {variant.name!r} uses the 16 edge gradients")
            if not isinstance(gradients, Mapping):
                raise TypeError("gradients must be a mapping {dim: table} with dim in 1, 2, 3")
        if seed is not None:
            tables = Tables.from_seed(seed)
        elif variant.gradients == "random":
            tables = Tables.noise_c()
        else:
            tables = Tables.improved()
        if perm is not None or gradients is not None:
            tables = Tables.from_arrays(tables.perm if perm is None else perm, gradients, fallback=tables)
        return tables

    def parameters(self) -> dict:
        """Everything that determines the values (not the device): enough to rebuild this noise."""
        params = {
            "variant": self.variant.name, "fade": self.variant.fade, "gradients_set": self.variant.gradients,
            "seed": self.seed, "octaves": self.octaves, "lacunarity": self.lacunarity, "gain": self.gain,
            "fractal": self.fractal, "period": list(self.period) if self.period else None,
            "dtype": self.dtype.name, "tables": self.tables.source, "impl": self.impl_requested,
        }
        if self.tables.source == "user":
            params["perm"] = list(self.tables.perm)
            params["gradient_tables"] = {1: list(self.tables.g1), 2: [list(g) for g in self.tables.g2],
                                         3: [list(g) for g in self.tables.g3]}
        return params

    @classmethod
    def from_parameters(cls, params: Mapping, device: DeviceLike = None, **overrides) -> "Noise":
        """Rebuild a Noise from :meth:`parameters` (e.g. in another process)."""
        if not isinstance(params, Mapping):
            raise TypeError(f"params must be a mapping as returned by Noise.parameters(), got {type(params).__name__}")
        missing = [key for key in _REQUIRED_PARAMETERS if key not in params]
        if missing:
            raise ValueError(f"params lacks {', '.join(missing)}: pass a mapping as returned by Noise.parameters()")
        kwargs = dict(
            variant=Variant(params["fade"], params["gradients_set"]), seed=params.get("seed"),
            octaves=params["octaves"], lacunarity=params["lacunarity"], gain=params["gain"],
            fractal=params["fractal"], period=params.get("period"), dtype=params["dtype"], device=device,
            impl=params.get("impl", "auto"),
        )
        if "perm" in params:
            kwargs["perm"] = params["perm"]
            if params["gradients_set"] == "random":
                kwargs["gradients"] = {int(k): v for k, v in params["gradient_tables"].items()}
        kwargs.update(overrides)
        return cls(**kwargs)

    @property
    def device_spec(self) -> str | None:
        """The ``device=`` text this Noise was made with (None otherwise): what another process
        rebuilds it from."""
        return self._device_spec

    def check_grid(self, shape, origin=0.0, step=1.0
                   ) -> tuple[tuple[int, ...], tuple[float, ...], tuple[float, ...]]:
        """``(shape, origin, step)`` checked and normalised (tuples; origin and step in x, y, z
        order), raising what :meth:`grid` raises for them."""
        shape = checks.shape(shape)
        origin = checks.per_axis("origin", origin, len(shape))
        step = checks.per_axis("step", step, len(shape))
        self._check_grid_range(shape, origin, step)
        return shape, origin, step

    def __reduce__(self):
        # Pickle the parameters, never the context: the receiving process picks its own device.
        return (_rebuild, (self.parameters(), self._device_spec))

    def __repr__(self) -> str:
        extra = "" if self.octaves == 1 else (f", octaves={self.octaves}, lacunarity={self.lacunarity}, "
                                              f"gain={self.gain}, fractal={self.fractal!r}")
        period = f", period={self.period}" if self.period else ""
        impl = "" if self.impl_requested == "auto" else f", impl={self.impl!r}"
        return (f"Noise({self.variant.name!r}, tables={self.tables.source!r}{extra}{period}, "
                f"dtype={self.dtype.name!r}{impl}, device={self.device.name.strip()!r})")

    # --- device buffers -------------------------------------------------------------------

    def _upload(self, array: np.ndarray) -> cl.Buffer:
        flags = cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR
        return cl.Buffer(self.context, flags, hostbuf=np.ascontiguousarray(array))

    def _tables_for(self, dim: int) -> tuple[cl.Buffer, cl.Buffer, cl.Buffer]:
        """The permutation, gradient and cube tables this Noise's program reads (grids, points).

        ``direct``: perm as uint8 and the gradient table as it is; ``runs``: perm in int32
        pairs, the gradients folded per partial hash and, in 3D, the four corner codes of
        every plane (:mod:`pyperlin_cl.runs`). The cube table is a placeholder elsewhere.
        """
        if dim not in self._tables_on_device:
            perm, grad = self.tables.device_arrays(dim, self.dtype)
            cube = np.zeros(1, dtype=np.int32)
            if self.impl == "runs":
                if dim == 3:
                    cube = cube_codes(perm, self.variant.gradients)
                perm, grad = paired_perm(perm), folded_gradients(perm, self.variant.gradients, dim, grad, self.dtype)
            self._tables_on_device[dim] = (self._upload(perm), self._upload(grad), self._upload(cube))
        return self._tables_on_device[dim]

    def _axis_periods(self, dim: int) -> list[int | None]:
        if self.period is None:
            return [None] * dim
        return list(self.period[:dim]) + [None] * (dim - len(self.period))

    # --- evaluation -----------------------------------------------------------------------

    @_device_failures("computing noise at points")
    def at(self, points) -> np.ndarray:
        """Noise at an (N, d) array of points (columns x[, y[, z]], d in 1..3); returns shape (N,)."""
        pts = checks.points(points)
        n, dim = pts.shape
        self._check_range(np.abs(pts).max(initial=0.0), "points")
        result = np.empty(n, dtype=self.dtype)
        if n == 0:
            return result
        perm_buf, grad_buf, cube_buf = self._tables_for(dim)
        periods = self._axis_periods(dim)
        per_point = self.dtype.itemsize + self.octaves * dim * (4 + self.dtype.itemsize)
        chunk = max(1, self.max_tile_bytes // per_point)
        out_buf = cl.Buffer(self.context, cl.mem_flags.WRITE_ONLY, min(n, chunk) * self.dtype.itemsize)
        for start in range(0, n, chunk):
            stop = min(n, start + chunk)
            cells, fractions = lattice.point_tables(pts[start:stop], self.octaves, self.lacunarity,
                                                    periods, self.dtype)
            if self.impl == "runs" and dim > 1:
                per_axis = cells.reshape(self.octaves, dim, -1)
                per_axis[:, 0] = hashed_cells(per_axis[:, 0], self.tables.perm)
            self.program.launch(self.queue, "points", (stop - start,), out_buf, stop - start, dim,
                                self._upload(cells), self._upload(fractions), perm_buf, grad_buf, cube_buf,
                                self._weights)
            cl.enqueue_copy(self.queue, result[start:stop], out_buf)
        return result

    @_device_failures("computing the grid")
    def grid(self, shape, origin=0.0, step=1.0, *, out=None, on_device: bool = False):
        """Noise over a grid of ``shape`` = ([nz,] [ny,] nx); see the module docstring for the layout.

        ``out`` may be a numpy array (a ``numpy.memmap`` included) or a ``pyopencl.array.Array``
        of that shape and dtype; ``on_device=True`` returns a device-resident array instead of
        a numpy one. Grids larger than ``max_tile_bytes`` are computed tile by tile; every
        value depends only on its own coordinates, so the result does not depend on tiling.
        """
        shape = checks.shape(shape)
        dim = len(shape)
        origin = checks.per_axis("origin", origin, dim)
        step = checks.per_axis("step", step, dim)
        on_device = checks.grid_output(out, on_device)
        self._check_grid_range(shape, origin, step)

        if on_device or isinstance(out, cl_array.Array):
            return self._grid_on_device(shape, origin, step, out)
        result = self._host_output(shape, out)
        if result.size == 0:
            return result

        self._fill_host(result, (0,) * dim, origin, step)
        return result

    @_device_failures("computing a grid region")
    def grid_region(self, shape, region, origin=0.0, step=1.0, *, out=None) -> np.ndarray:
        """The part ``region`` of ``grid(shape, origin, step)``, computed alone, bitwise equal to it.

        ``region`` is a tuple of one slice per axis (C order, step 1, within ``shape``). Samples
        are placed by their global indices (``origin + i * step`` with ``i`` counted from the
        grid's first sample), so a block computed here is identical to the same block of the
        whole grid; shifting ``origin`` to the block's corner instead would round differently.
        This is what chunked writers (:mod:`pyperlin_cl.io.zarr`) call for each chunk.
        """
        shape = checks.shape(shape)
        dim = len(shape)
        region = checks.region(region, shape)
        origin = checks.per_axis("origin", origin, dim)
        step = checks.per_axis("step", step, dim)
        self._check_grid_range(shape, origin, step)
        block_shape = tuple(s.stop - s.start for s in region)
        result = self._host_output(block_shape, out)
        if result.size:
            self._fill_host(result, tuple(s.start for s in region), origin, step)
        return result

    def to_dask(self, shape, origin=0.0, step=1.0, *, chunks=None):
        """A lazy ``dask.array.Array`` of :meth:`grid`, computed chunk by chunk on any Dask scheduler.

        Needs the ``scale`` extra; see :func:`pyperlin_cl.io.dask.to_dask`.
        """
        from .io import dask

        return dask.to_dask(self, shape, origin, step, chunks=chunks)

    def to_zarr(self, store, shape, origin=0.0, step=1.0, *, chunks=None, compressor=None,
                scheduler=None, resume: bool = False, overwrite: bool = False, progress: bool = True):
        """Write :meth:`grid` to a chunked Zarr v3 store with bounded memory; resumable.

        Needs the ``scale`` extra; see :func:`pyperlin_cl.io.zarr.to_zarr`.
        """
        from .io import zarr

        return zarr.to_zarr(self, store, shape, origin, step, chunks=chunks, compressor=compressor,
                            scheduler=scheduler, resume=resume, overwrite=overwrite, progress=progress)

    def _fill_host(self, result: np.ndarray, offset: tuple[int, ...], origin, step,
                   events: list | None = None) -> None:
        """Fill host array ``result``, the block of the grid whose first sample has index ``offset``.

        Kernel events are appended to ``events`` (for the benchmark). On PoCL's CPU device a
        C-contiguous tile is written in place: a ``USE_HOST_PTR`` buffer over the tile, mapped
        once the kernel is done, is the very same memory on PoCL (no copy). Other tiles (and
        other devices) go through one device buffer and a copy.
        """
        shape = result.shape
        dim = len(shape)
        itemsize = self.dtype.itemsize
        # 1D tiles split on the host also hold per-sample lattice tables (cells, fractions;
        # segment indices for runs)
        per_octave = 4 + itemsize + (4 if self.impl == "runs" else 0)
        tables_per_sample = dim == 1 and not self._splits_in_kernel(origin[0], step[0], offset[0], shape[0])
        per_sample = itemsize + (self.octaves * per_octave if tables_per_sample else 0)
        block = tile_shape(shape, self.max_tile_bytes // per_sample)
        in_place = self._writes_in_place
        # the runs kernels accumulate octaves in the output: they read it back
        access = cl.mem_flags.READ_WRITE if self.impl == "runs" else cl.mem_flags.WRITE_ONLY
        device_buf = None
        staging = None
        for local in tiles(shape, block):
            region = tuple(slice(o + s.start, o + s.stop) for o, s in zip(offset, local))
            view = result[local]
            if in_place and view.flags.c_contiguous:
                host_buf = cl.Buffer(self.context, access | cl.mem_flags.USE_HOST_PTR, hostbuf=view)
                try:
                    event = self._run_grid(host_buf, region, origin, step)
                    mapped, _ = cl.enqueue_map_buffer(self.queue, host_buf, cl.map_flags.READ, 0, view.shape,
                                                      self.dtype, wait_for=[event], is_blocking=True)
                    mapped.base.release(self.queue)
                except BaseException:
                    # The kernel writes into the caller's memory (a memory map, maybe about to be
                    # closed): never leave it running behind an error or an interrupt.
                    self.queue.finish()
                    raise
                finally:
                    host_buf.release()
                if events is not None:
                    events.append(event)
                continue
            if device_buf is None:
                device_buf = cl.Buffer(self.context, access, int(np.prod(block)) * itemsize)
            event = self._run_grid(device_buf, region, origin, step)
            if events is not None:
                events.append(event)
            if view.flags.c_contiguous:
                cl.enqueue_copy(self.queue, view, device_buf)
            else:
                tile_dims = tuple(s.stop - s.start for s in local)
                if staging is None:
                    staging = np.empty(int(np.prod(block)), dtype=self.dtype)
                host_tile = staging[: int(np.prod(tile_dims))].reshape(tile_dims)
                cl.enqueue_copy(self.queue, host_tile, device_buf)
                view[...] = host_tile

    def _splits_in_kernel(self, origin: float, step: float, start: int, count: int) -> bool:
        """Whether 1D samples start..start+count-1 are split into cells and fractions by the
        kernel (``grid1_split``: devices with float64, every scaled coordinate below 2**51)
        rather than from per-sample tables built on the host. Both give the same bits."""
        if "grid1_split" not in self.program.kernels or count == 0:
            return False
        ends = (origin + start * step, origin + (start + count - 1) * step)
        top_frequency = max(self.lacunarity**o for o in range(self.octaves))
        return max(abs(e) for e in ends) * top_frequency < 2.0**51

    def _split_constants(self) -> tuple[cl.Buffer, cl.Buffer]:
        """Per octave, the frequency and the x modulus (period, or 256) for grid1_split."""
        if self._split_buffers is None:
            period = self._axis_periods(1)[0]
            frequency = [1.0] + [self.lacunarity**o for o in range(1, self.octaves)]
            modulus = [float(octave_period(period, self.lacunarity, o) or TABLE_SIZE) for o in range(self.octaves)]
            self._split_buffers = (self._upload(np.array(frequency, dtype=np.float64)),
                                   self._upload(np.array(modulus, dtype=np.float64)))
        return self._split_buffers

    def _run_grid(self, buffer: cl.Buffer, region: tuple[slice, ...], origin, step) -> cl.Event:
        """Launch the grid kernel for one C-ordered block ``region`` into ``buffer``."""
        dim = len(region)
        if dim == 1:
            start, count = region[0].start, region[0].stop - region[0].start
            if self._splits_in_kernel(origin[0], step[0], start, count):
                return self.program.launch(self.queue, "grid1_split", (count,), buffer, count, start,
                                           float(origin[0]), float(step[0]), *self._split_constants(),
                                           *self._tables_for(1), self._weights)
        perm_buf, grad_buf, cube_buf = self._tables_for(dim)
        cube_arg = [cube_buf] if dim == 3 and self.impl == "runs" else []
        periods = self._axis_periods(dim)
        region_xyz = tuple(reversed(region))
        sizes = [s.stop - s.start for s in region_xyz]
        axis_args = []
        x_cells = None
        for axis in range(dim):
            cells, fractions = lattice.axis_tables(origin[axis], step[axis], region_xyz[axis].start, sizes[axis],
                                                   self.octaves, self.lacunarity, periods[axis], self.dtype)
            if axis == 0:
                if self.impl == "runs" and dim > 1:
                    cells = hashed_cells(cells, self.tables.perm)
                x_cells = cells
            axis_args += [self._upload(cells), self._upload(fractions)]
        name = self.program.grid_kernel_name(dim)
        if self.impl == "direct":
            return self.program.launch(self.queue, name, tuple(sizes), buffer, *sizes, *axis_args,
                                       perm_buf, grad_buf, self._weights)
        nchunks = chunk_count(sizes[0])
        chunk_first, seg_start, seg_of = segments(x_cells, sizes[0], self.octaves)
        coherent = coherent_octaves(step[0], self.lacunarity, self.octaves)
        long_runs = long_run_octaves(step[0], self.lacunarity, self.octaves)
        return self.program.launch(self.queue, name, (nchunks, *sizes[1:]), buffer, *sizes, nchunks, coherent,
                                   long_runs, self._upload(chunk_first), self._upload(seg_start),
                                   self._upload(seg_of), *axis_args, perm_buf, grad_buf, *cube_arg, self._weights)

    def _host_output(self, shape: tuple[int, ...], out) -> np.ndarray:
        if out is None:
            nbytes = int(np.prod(shape, dtype=object)) * self.dtype.itemsize
            memory = _host_memory_bytes()
            if memory is not None and nbytes > memory:
                raise MemoryError(f"a grid of shape {shape} needs {nbytes / 2**30:.1f} GiB, more than this "
                                  f"machine's {memory / 2**30:.1f} GiB of memory: pass out=numpy.memmap(...) "
                                  "or write a chunked store (such as Zarr)")
            return np.empty(shape, dtype=self.dtype)
        if not isinstance(out, np.ndarray):
            raise TypeError(f"out must be a numpy array or a pyopencl.array.Array, got {type(out).__name__}")
        if out.shape != shape or out.dtype != self.dtype:
            raise ValueError(f"out must have shape {shape} and dtype {self.dtype.name}, "
                             f"got shape {out.shape} and dtype {out.dtype}")
        if not out.flags.writeable:
            raise ValueError("out must be writeable")
        return out

    def _grid_on_device(self, shape, origin, step, out) -> cl_array.Array:
        nbytes = int(np.prod(shape)) * self.dtype.itemsize
        if nbytes > self.device.max_mem_alloc_size:
            raise ValueError(f"a device-resident grid of shape {shape} needs {nbytes} bytes, more than the "
                             f"device's largest allocation ({self.device.max_mem_alloc_size}); "
                             "generate it into host memory (tiled) instead")
        if out is None:
            out = cl_array.empty(self.queue, shape, self.dtype)
        elif out.shape != shape or out.dtype != self.dtype or not out.flags.c_contiguous:
            raise ValueError(f"out must be a C-contiguous device array of shape {shape} and dtype "
                             f"{self.dtype.name}, got shape {out.shape} and dtype {out.dtype}")
        elif out.context != self.context:
            raise ValueError("out lives in another OpenCL context than this Noise")
        if out.size:
            region = tuple(slice(0, n) for n in shape)
            self._run_grid(out.base_data, region, origin, step)
        return out

    def _check_grid_range(self, shape, origin, step) -> None:
        sizes_xyz = tuple(reversed(shape))
        far = max((abs(o) + abs(s) * max(n - 1, 0) for o, s, n in zip(origin, step, sizes_xyz)), default=0.0)
        self._check_range(far, "origin and step")

    def _check_range(self, largest: float, name: str) -> None:
        """Coordinates times the top octave's frequency must stay finite in float64."""
        if not math.isfinite(float(largest) * self.lacunarity ** (self.octaves - 1)):
            raise ValueError(f"{name} reach coordinates too large for {self.octaves} octaves at lacunarity "
                             f"{self.lacunarity} (float64 overflow)")


def _rebuild(params: Mapping, device_spec: str | None) -> Noise:
    return Noise.from_parameters(params, device=device_spec)
