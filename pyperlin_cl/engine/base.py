"""The shared part of every engine: device tables, tiling, output handling and launches.

An engine evaluates one :class:`NoiseSpec` on one command queue with one implementation of
the grid kernels. This base class does what all implementations share: it builds the
program with the engine's kernel signatures and macros, uploads the tables once per
dimension, splits grids into device tiles (:func:`pyperlin_cl.regions.tiles`), fills host or
device outputs, evaluates point sets (:mod:`.points`) and 1D grids split in the kernel
(``grid1_split``), and hands every kernel event to :meth:`Engine.record_events` blocks.
A subclass (:mod:`.direct`, :mod:`.runs`) declares its grid kernels, device tables, tile launch.
"""

from __future__ import annotations

import abc
import contextlib
import dataclasses
import threading
import weakref
from dataclasses import dataclass
from typing import ClassVar, Iterator

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array

from ..reference import component_names, octave_period
from ..regions import Region, block_shape
from ..tables import TABLE_SIZE, Tables
from ..variants import Variant
from .device import shares_host_memory, supports_fp64
from .groups import LINE_GROUP, launch_groups
from .lattice import axis_tables
from .orders import EventHooks, fractal_weights
from .outputs import EngineOutputs
from .points import POINT_TABLES, POINTS, POINTS4, SPLIT_POINTS, SPLIT_POINTS4, PointSets
from .program import BuildOptions, NoiseProgram, get_program, points_block
from .signature import KernelSignature, buffer, buffers, scalars

#: Only in programs for devices with float64 (1D grids split into cells in the kernel).
GRID1_SPLIT = KernelSignature("grid1_split", (
    buffer("out"), *scalars(np.int64, "nx", "start"), *scalars(np.float64, "origin", "step"),
    *buffers("frequency", "modulus"), *POINT_TABLES, buffer("weights")))

#: Grid kernels' size arguments, x first.
SIZE_NAMES = ("nx", "ny", "nz", "nw")


@dataclass(frozen=True)
class NoiseSpec:
    """What determines the values: variant, tables, fractal sum, period and dtype (checked)."""

    variant: Variant
    tables: Tables
    dtype: np.dtype
    octaves: int
    lacunarity: float
    gain: float
    turbulence: bool
    period: tuple[int, ...] | None
    #: the ridged multifractal's (offset, ridge_gain), or None for fBm and turbulence
    ridge: tuple[float, float] | None = None

    def axis_periods(self, dim: int) -> list[int | None]:
        """The period of each of the first ``dim`` axes (x first; None: not periodic)."""
        given = list(self.period[:dim]) if self.period is not None else []
        return given + [None] * (dim - len(given))


class Engine(EngineOutputs, abc.ABC):
    """One implementation of the noise kernels, bound to a queue (see the module docstring).

    A subclass sets :attr:`name` and :attr:`GRID_KERNELS` and defines :meth:`macros`,
    :meth:`device_tables` and :meth:`launch_grid`; the other hooks have defaults. Methods
    may be called from several threads at once (launches serialise in the program).
    """

    #: the ``impl`` name that selects this engine
    name: ClassVar[str]
    #: this engine's grid kernels (besides :data:`POINTS` and :data:`GRID1_SPLIT`)
    GRID_KERNELS: ClassVar[tuple[KernelSignature, ...]] = ()
    #: its 4D grid kernel, in the 4D program (``-D WITH_4D=1``, built on first 4D use)
    GRID4_KERNELS: ClassVar[tuple[KernelSignature, ...]] = ()
    #: the grid kernels read their output back (they accumulate octaves in it)
    READS_OUTPUT: ClassVar[bool] = False
    #: the derivative orders this engine's kernels compute (``-D DERIVATIVES``; 0: the value)
    DERIVATIVE_ORDERS: ClassVar[tuple[int, ...]] = (0,)
    #: how this engine evaluates point sets (:mod:`.points`)
    POINT_SETS: ClassVar[type[PointSets]] = PointSets

    def __init__(self, spec: NoiseSpec, queue: cl.CommandQueue, max_tile_bytes: int) -> None:
        self.spec = spec
        self.dtype = spec.dtype
        self.octaves = spec.octaves
        self.queue = queue
        self.context = queue.context
        self.device = queue.device
        self.max_tile_bytes = max_tile_bytes
        fp64 = supports_fp64(self.device)
        self.options = BuildOptions(spec.variant, spec.dtype == np.float64, spec.octaves, spec.turbulence,
                                    fp64=fp64, macros=self.macros() + (("WITH_4D", 0),),
                                    ridged=spec.ridge is not None, points_block=points_block(self.device))
        self.program = get_program(self.context, self.options, self.kernels(fp64))
        self._fp64 = fp64
        self._program4 = None
        # USE_HOST_PTR is zero-copy on CPU devices computing in host memory; elsewhere, copy.
        self.writes_in_place = shares_host_memory(self.device)
        self.weights = self.upload(fractal_weights(spec, 0).astype(spec.dtype))
        self._tables: dict[int, tuple[cl.Buffer, cl.Buffer, cl.Buffer]] = {}
        self._split_buffers: tuple[cl.Buffer, cl.Buffer] | None = None
        self._hooks = EventHooks()
        #: what each sample holds (0: the value; 1, 2: and derivatives, see :meth:`at_order`)
        self.derivatives = 0
        self._orders: dict[int, Engine] = {}
        self._orders_lock = threading.Lock()
        #: the order-0 engine this one was derived from (:meth:`derived`; a weak proxy), or None
        self._base: Engine | None = None
        #: point-set evaluation (:mod:`.points`)
        self.point_sets = self.POINT_SETS(self)

    # --- what a subclass declares -----------------------------------------------------------

    @abc.abstractmethod
    def macros(self) -> tuple[tuple[str, int], ...]:
        """This engine's ``-D`` macros (:attr:`BuildOptions.macros`)."""

    def macros_for(self, derivatives: int) -> tuple[tuple[str, int], ...]:
        """The ``-D`` macros of this engine's program at derivative order ``derivatives``
        (:meth:`at_order`): :meth:`macros` unless an engine's kernels need others there."""
        return self.macros()

    @abc.abstractmethod
    def device_tables(self, dim: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The (perm, grad, cube) arrays the kernels of ``dim`` dimensions read."""

    @abc.abstractmethod
    def launch_grid(self, buffer: cl.Buffer, region: Region, origin, step) -> cl.Event:
        """Launch the grid kernel for ``region`` (sample indices of the whole grid) into ``buffer``."""

    def point_cells(self, cells: np.ndarray, dim: int) -> np.ndarray:
        """The packed cells of a point set as the ``points`` kernel reads them ([octave][axis][point])."""
        return cells

    def host_table_bytes(self) -> int:
        """Bytes per sample and octave of a 1D tile's host-built tables (cells, fractions)."""
        return 4 + self.dtype.itemsize

    # --- derived engines --------------------------------------------------------------------

    def derived(self, derivatives: int, engine_class: "type[Engine] | None" = None, *, own_tables: bool = False,
                **attributes) -> "Engine":
        """A new engine of ``engine_class`` (this engine's class, or a subclass of it) computing
        ``derivatives`` per sample, the one way to derive an engine (:meth:`at_order`, the curl
        engines of :mod:`.fused_curl`).

        It shares this engine's spec, queue, tile size, event hooks (so :meth:`record_events`
        of either sees the other's launches) and the state of its class (such as the runs
        engine's work-group size), and, unless ``own_tables``, its device tables (uploaded once
        for both). Its own are the program, built with this engine's build options at that order
        and :meth:`macros_for` of ``engine_class`` (memoized like every program), the 4D program
        (built on its first 4D call), the weights of that order and its point sets.
        ``attributes`` are the new class's own public state, set before its program is built.
        """
        engine_class = engine_class or type(self)
        if not issubclass(engine_class, type(self)):
            raise TypeError(f"engine_class must be a subclass of {type(self).__name__}, got {engine_class.__name__}")
        engine = engine_class.__new__(engine_class)
        engine._copy_of(self, derivatives, own_tables, attributes)
        return engine

    def _copy_of(self, source: "Engine", derivatives: int, own_tables: bool, attributes: dict) -> None:
        """Make this new engine :meth:`derived` from ``source`` (see there)."""
        self.__dict__.update(source.__dict__)  # spec, queue, hooks, the class's state...
        self.__dict__.update(attributes)
        self.derivatives = derivatives
        # (the 4D program's options follow these: program4)
        self.options = dataclasses.replace(source.options, derivatives=derivatives, macros=self.macros_for(derivatives))
        self.program = get_program(self.context, self.options, self.kernels(self._fp64))
        self._program4 = None
        self.weights = self.upload(fractal_weights(self.spec, derivatives).astype(self.dtype))
        if own_tables:
            self._tables = {}
        self._orders = {}
        self._orders_lock = threading.Lock()
        # a weak proxy: no cycle, as the order-0 engine holds its orders
        self._base = source._base if source._base is not None else weakref.proxy(source)
        self.point_sets = self.POINT_SETS(self)

    def at_order(self, derivatives: int) -> "Engine":
        """This engine computing ``derivatives`` (0, 1, 2) per sample: itself for 0, else an
        engine :meth:`derived` from it (sharing its tables), made on first use and kept.

        Raises NotImplementedError where this implementation's kernels lack that order.
        """
        if derivatives == self.derivatives:
            return self
        if self.derivatives:
            return self._base.at_order(derivatives)
        if derivatives not in self.DERIVATIVE_ORDERS:
            raise NotImplementedError(f"impl={self.name!r} does not compute derivatives yet; pass impl='direct' "
                                      "(to Noise or CurlNoise) for derivatives=1 or 2 and curl noise")
        with self._orders_lock:
            engine = self._orders.get(derivatives)
            if engine is None:
                engine = self._orders[derivatives] = self.derived(derivatives)
        return engine

    def components(self, dim: int) -> tuple[str, ...]:
        """The names of what each sample holds in ``dim`` dimensions (:func:`component_names`)."""
        return component_names(dim, self.derivatives)

    def output_shape(self, shape: tuple[int, ...], dim: int | None = None) -> tuple[int, ...]:
        """The array for samples of ``shape`` (a grid's, or ``(N,)`` points of ``dim`` axes):
        ``shape`` itself for the value alone, else the components first."""
        if not self.derivatives:
            return tuple(shape)
        return (len(self.components(len(shape) if dim is None else dim)), *shape)

    # --- program and launches ---------------------------------------------------------------

    @classmethod
    def kernels(cls, fp64: bool) -> tuple[KernelSignature, ...]:
        """Every kernel of this engine's program (``grid1_split`` and the point-set kernels that
        split their points only on float64 devices)."""
        return (*cls.GRID_KERNELS, POINTS) + ((GRID1_SPLIT, *SPLIT_POINTS) if fp64 else ())

    @classmethod
    def kernels4(cls, fp64: bool) -> tuple[KernelSignature, ...]:
        """The 4D kernels, which the 4D program has besides :meth:`kernels`."""
        return (*cls.GRID4_KERNELS, POINTS4) + (SPLIT_POINTS4 if fp64 else ())

    def program4(self) -> NoiseProgram:
        """The program with the 4D kernels too (``-D WITH_4D=1``), built on first use: 1D-3D
        programs do not pay for compiling them."""
        if self._program4 is None:
            options = dataclasses.replace(self.options, macros=self.macros_for(self.derivatives) + (("WITH_4D", 1),))
            self._program4 = get_program(self.context, options, self.kernels(self._fp64) + self.kernels4(self._fp64))
        return self._program4

    def launch(self, name: str, global_size, local_size=None, global_offset=None, /, **args) -> cl.Event:
        """Enqueue kernel ``name`` with its arguments by name; open :meth:`record_events` blocks get the event."""
        program = self.program if name in self.program.kernels else self.program4()
        event = program.launch(self.queue, name, global_size, local_size, global_offset, **args)
        for events in self._hooks.recorders:
            events.append(event)
        return event

    @contextlib.contextmanager
    def record_events(self) -> Iterator[list[cl.Event]]:
        """A block whose list receives the event of every kernel this engine launches meanwhile."""
        events: list[cl.Event] = []
        hooks = self._hooks
        with hooks.lock:
            hooks.recorders = (*hooks.recorders, events)
        try:
            yield events
        finally:
            with hooks.lock:
                hooks.recorders = tuple(r for r in hooks.recorders if r is not events)

    def upload(self, array: np.ndarray) -> cl.Buffer:
        """A read-only device copy of ``array``."""
        flags = cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR
        return cl.Buffer(self.context, flags, hostbuf=np.ascontiguousarray(array))

    def tables_for(self, dim: int) -> tuple[cl.Buffer, cl.Buffer, cl.Buffer]:
        """The (perm, grad, cube) buffers for ``dim`` dimensions, uploaded on first use."""
        tables = self._tables.get(dim)
        if tables is None:
            tables = self._tables[dim] = tuple(self.upload(a) for a in self.device_tables(dim))
        return tables

    def axis_tables(self, region: Region, origin, step) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per axis (x first): the cells and fractions of ``region``'s samples, octave-major."""
        dim = len(region.shape)
        periods = self.spec.axis_periods(dim)
        starts, sizes = region.start[::-1], region.shape[::-1]
        return [axis_tables(origin[a], step[a], starts[a], sizes[a], self.octaves, self.spec.lacunarity,
                            periods[a], self.dtype) for a in range(dim)]

    def axis_buffers(self, tables: list[tuple[np.ndarray, np.ndarray]]) -> dict[str, cl.Buffer]:
        """``cell_x``, ``frac_x``, ... uploaded (the grid kernels' axis arguments)."""
        args = {}
        for axis, (cells, fractions) in zip("xyzw", tables):
            args[f"cell_{axis}"] = self.upload(cells)
            args[f"frac_{axis}"] = self.upload(fractions)
        return args

    # --- 1D grids split in the kernel -------------------------------------------------------

    def splits_in_kernel(self, origin: float, step: float, start: int, count: int) -> bool:
        """Whether 1D samples start..start+count-1 are split into cells and fractions by the
        kernel (``grid1_split``: devices with float64, every scaled coordinate below 2**51)
        rather than from per-sample tables built on the host. Both give the same bits."""
        if "grid1_split" not in self.program.kernels or count == 0:
            return False
        ends = (origin + start * step, origin + (start + count - 1) * step)
        top_frequency = max(self.spec.lacunarity**o for o in range(self.octaves))
        return max(abs(e) for e in ends) * top_frequency < 2.0**51

    def _split_constants(self) -> tuple[cl.Buffer, cl.Buffer]:
        """Per octave, the frequency and the x modulus (period, or 256) for grid1_split."""
        if self._split_buffers is None:
            period = self.spec.axis_periods(1)[0]
            lacunarity = self.spec.lacunarity
            frequency = [1.0] + [lacunarity**o for o in range(1, self.octaves)]
            modulus = [float(octave_period(period, lacunarity, o) or TABLE_SIZE) for o in range(self.octaves)]
            self._split_buffers = (self.upload(np.array(frequency, dtype=np.float64)),
                                   self.upload(np.array(modulus, dtype=np.float64)))
        return self._split_buffers

    def run_region(self, buffer: cl.Buffer, region: Region, origin, step) -> cl.Event:
        """Launch the kernel that computes ``region`` of the grid into ``buffer`` (C order)."""
        if len(region.shape) == 1:
            start, count = region.start[0], region.shape[0]
            if self.splits_in_kernel(origin[0], step[0], start, count):
                frequency, modulus = self._split_constants()
                perm, grad, cube = self.tables_for(1)
                return self.launch("grid1_split", *launch_groups(self.device, (count,), LINE_GROUP), out=buffer, nx=count,
                                   start=start, origin=float(origin[0]), step=float(step[0]), frequency=frequency,
                                   modulus=modulus, perm=perm, grad=grad, cube=cube, weights=self.weights)
        return self.launch_grid(buffer, region, origin, step)

    # --- evaluation -------------------------------------------------------------------------

    def at(self, points, out=None):
        """Noise at checked points (:func:`.points.check_points`), shape (N,): a device array for
        device points; ``out`` may be a numpy or a device array."""
        return self.point_sets.evaluate(points, out)

    def grid_on_host(self, region: Region, origin, step, out=None) -> np.ndarray:
        """``region`` of the grid into ``out`` (a numpy array of its shape) or a new array."""
        result = self.host_output(self.output_shape(region.shape), out)
        if result.size:
            self.fill_host(result, region, origin, step)
        return result

    def grid_on_device(self, shape: tuple[int, ...], origin, step, out=None) -> cl_array.Array:
        """The whole grid into ``out`` (a ``pyopencl.array.Array``) or a new device array, in one launch.

        The kernel's event is added to the array, as pyopencl's own operations do, so ``out.finish()``
        waits for it and later operations on the array are ordered after it."""
        out = self.device_output(self.output_shape(shape), out)
        if out.size:
            out.add_event(self.run_region(out.base_data, Region((0,) * len(shape), shape), origin, step))
        return out

    def fill_host(self, result: np.ndarray, region: Region, origin, step) -> None:
        """Fill host array ``result``, which holds ``region`` of the grid (components first with
        derivatives), tile by tile.

        On a CPU device computing in host memory (:func:`.device.shares_host_memory`: PoCL's,
        Intel's) a C-contiguous tile is written in place: a ``USE_HOST_PTR`` buffer over the
        tile, mapped once the kernel is done, is the very same memory there (no copy). Other tiles (and other devices) go through one device buffer and a copy.
        """
        itemsize = self.dtype.itemsize
        # the components of a sample on a leading axis (one for the value alone)
        stack = result if self.derivatives else result[np.newaxis]
        count = stack.shape[0]
        # 1D tiles split on the host also hold per-sample lattice tables
        tables_per_sample = len(region.shape) == 1 and \
            not self.splits_in_kernel(origin[0], step[0], region.start[0], region.shape[0])
        per_sample = count * itemsize + (self.octaves * self.host_table_bytes() if tables_per_sample else 0)
        block = block_shape(region.shape, self.max_tile_bytes // per_sample)
        access = cl.mem_flags.READ_WRITE if self.READS_OUTPUT else cl.mem_flags.WRITE_ONLY
        device_buf = None
        staging = None
        # one tile (the common case) is the whole region: no need to split it
        parts = [(region, stack)] if block == region.shape else \
            ((tile, stack[(slice(None), *tile.within(region))]) for tile in region.split(block))
        for tile, view in parts:
            if self.writes_in_place and view.flags.c_contiguous:
                self._fill_in_place(view, tile, origin, step, access)
                continue
            if device_buf is None:
                device_buf = cl.Buffer(self.context, access, count * int(np.prod(block)) * itemsize)
            self.run_region(device_buf, tile, origin, step)
            if view.flags.c_contiguous:
                cl.enqueue_copy(self.queue, view, device_buf)
            else:
                if staging is None:
                    staging = np.empty(count * int(np.prod(block)), dtype=self.dtype)
                host_tile = staging[: count * tile.size].reshape((count, *tile.shape))
                cl.enqueue_copy(self.queue, host_tile, device_buf)
                view[...] = host_tile

    def _fill_in_place(self, view: np.ndarray, tile: Region, origin, step, access) -> None:
        host_buf = cl.Buffer(self.context, access | cl.mem_flags.USE_HOST_PTR, hostbuf=view)
        try:
            event = self.run_region(host_buf, tile, origin, step)
            mapped, _ = cl.enqueue_map_buffer(self.queue, host_buf, cl.map_flags.READ, 0, view.shape, self.dtype,
                                              wait_for=[event], is_blocking=True)
            mapped.base.release(self.queue)
        except BaseException:
            # The kernel writes into the caller's memory (a memory map, maybe about to be
            # closed): never leave it running behind an error or an interrupt.
            self.queue.finish()
            raise
        finally:
            host_buf.release()
