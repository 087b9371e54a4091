"""Noise at point sets: the points go to the kernel as they are, which splits them itself.

On devices with float64 the ``points{d}_split_{f32,f64}`` kernels (the kernels' points_split
part) read the caller's float32 or float64 points through element strides, so a numpy array of
any strided layout goes to the device without a host copy where the layout allows (on PoCL's
CPU device, a ``USE_HOST_PTR`` buffer over the caller's memory) and a ``pyopencl.array.Array``
never leaves the device. They split each coordinate per octave with the host's operations: the
values are bitwise those of the host split (:mod:`.lattice`, the ``points`` kernel), and the grids'.

On CPU devices a work-item takes a block of points (``BuildOptions.points_block``), in a loop
the compiler vectorises (kernels/points_split.cl); elsewhere a work-item takes one point.

The host split stays as the fallback: on devices without float64, and for any chunk the kernel
flags (a non-finite coordinate, or a scaled one beyond 2**51, where the kernel's split would no
longer be exact). Host point sets go in chunks of at most ``max_tile_bytes`` of device memory;
a chunk's values do not depend on the chunk size.
"""

from __future__ import annotations

import ctypes
import math
import weakref

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array

from ..reference import octave_period
from ..tables import TABLE_SIZE
from .groups import LINE_GROUP, launch_groups, whole_groups
from .lattice import point_tables
from .runtimes import host_pointer_alignment
from .signature import KernelSignature, buffer, buffers, scalar, scalars

#: The tables every point-set kernel reads (what they are depends on the engine).
POINT_TABLES = buffers("perm", "grad", "cube")

POINTS = KernelSignature("points", (
    buffer("out"), scalar("n", np.int64), scalar("dim", np.int32), *buffers("cells", "fracs"),
    *POINT_TABLES, buffer("weights")))

#: 4D point sets split on the host (the dimension is the kernel's own).
POINTS4 = KernelSignature("points4", (
    buffer("out"), scalar("n", np.int64), *buffers("cells", "fracs"), *POINT_TABLES, buffer("weights")))

#: The input dtypes the split kernels read, by kernel suffix.
SPLIT_INPUTS = {np.dtype(np.float32): "f32", np.dtype(np.float64): "f64"}


def split_signature(dim: int, suffix: str) -> KernelSignature:
    """``points{dim}_split_{suffix}(out, out_first, n, pts, first, stride_p, stride_a, frequency,
    modulus, perm, grad, cube, weights, flags)``."""
    return KernelSignature(f"points{dim}_split_{suffix}", (
        buffer("out"), *scalars(np.int64, "out_first", "n"), buffer("pts"),
        *scalars(np.int64, "first", "stride_p", "stride_a"), *buffers("frequency", "modulus"),
        *POINT_TABLES, *buffers("weights", "flags")))


#: Only in programs for devices with float64.
SPLIT_POINTS = tuple(split_signature(dim, suffix) for suffix in SPLIT_INPUTS.values() for dim in (1, 2, 3))

#: Work-items per group of the blocked split kernels (``BuildOptions.points_block`` points each).
BLOCK_GROUP = 16


#: The one-pass split for 4D (in 4D programs only).
SPLIT_POINTS4 = tuple(split_signature(4, suffix) for suffix in SPLIT_INPUTS.values())


def check_points(points):
    """``points`` as an (N, d) numpy array of float32 or float64 (other real dtypes converted to
    float64), or a checked ``pyopencl.array.Array``; raises naming ``points``."""
    if isinstance(points, cl_array.Array):
        if points.dtype not in SPLIT_INPUTS:
            raise TypeError(f"points on the device must be float32 or float64, got dtype {points.dtype}")
        array = points
    else:
        try:
            array = np.asarray(points)
        except (TypeError, ValueError) as error:
            raise TypeError(f"points must be an (N, d) array of numbers: {error}") from None
        if array.dtype.kind not in "iuf":
            raise TypeError(f"points must hold real numbers, got dtype {array.dtype}")
        if array.dtype not in SPLIT_INPUTS:
            array = array.astype(np.float64)
    if array.ndim != 2 or not 1 <= array.shape[1] <= 4:
        raise ValueError(f"points must have shape (N, d) with d in 1..4 (one row per point, "
                         f"columns x[, y[, z[, w]]]), got shape {array.shape}")
    return array


def finite_points(points: np.ndarray, first: int = 0) -> np.ndarray:
    """``points`` as float64, refused (naming the row, counted from ``first``) if not all finite."""
    array = np.asarray(points, dtype=np.float64)
    finite = np.isfinite(array).all(axis=1)
    if not finite.all():
        bad = int(np.argmin(finite))
        raise ValueError(f"points must be finite: row {first + bad} is {array[bad].tolist()}")
    return array


class PointSets:
    """Point-set evaluation for one engine (its program, queue, tables and spec)."""

    def __init__(self, engine) -> None:
        # a proxy, not a reference: no cycle, so an engine (and its context) is freed as soon as
        # it is dropped, not at the next garbage collection
        self.engine = weakref.proxy(engine)
        spec = engine.spec
        self.dtype = spec.dtype
        #: whether points are split in the kernel (float64 devices); False forces the host split
        self.in_kernel = SPLIT_POINTS[0].name in engine.program.kernels
        #: whether the float32 inputs' kernels split in float32 (``-D SPLIT_FLOAT32=1``); they
        #: flag what that split cannot do exactly, which the float64 kernel then takes
        self.splits_float32 = ("SPLIT_FLOAT32", 1) in engine.options.macros
        #: the alignment of host inputs that the device reads in place (1: any)
        self.host_alignment = host_pointer_alignment(engine.device)
        self._constants: dict[int, tuple[cl.Buffer, cl.Buffer]] = {}
        frequencies = [1.0] + [spec.lacunarity**o for o in range(1, spec.octaves)]
        self.top_frequency = max(frequencies)

    def constants(self, dim: int) -> tuple[cl.Buffer, cl.Buffer]:
        """Per octave the frequency, and per octave and axis the modulus (period or 256)."""
        if dim not in self._constants:
            spec = self.engine.spec
            periods = spec.axis_periods(dim)
            frequency = [1.0] + [spec.lacunarity**o for o in range(1, spec.octaves)]
            modulus = [float(octave_period(p, spec.lacunarity, o) or TABLE_SIZE)
                       for o in range(spec.octaves) for p in periods]
            self._constants[dim] = (self.engine.upload(np.array(frequency, dtype=np.float64)),
                                    self.engine.upload(np.array(modulus, dtype=np.float64)))
        return self._constants[dim]

    # --- the chunk size -----------------------------------------------------------------------

    def chunk(self, dim: int, in_itemsize: int) -> int:
        """Points per chunk: the device buffers of a chunk (input, output, host tables on the
        host path) stay within ``max_tile_bytes``."""
        itemsize = self.dtype.itemsize
        per_point = itemsize * len(self.engine.components(dim)) + max(dim * in_itemsize, self.engine.octaves * dim * (4 + itemsize))
        return max(1, self.engine.max_tile_bytes // per_point)

    # --- host point sets ----------------------------------------------------------------------

    def evaluate(self, points, out=None):
        """Noise at checked ``points`` (:func:`check_points`) into ``out`` or a new array: a device
        array for device points, a numpy array for host points (``out`` may be either)."""
        engine = self.engine
        n, dim = points.shape
        shape = engine.output_shape((n,), dim)  # components first with derivatives
        if isinstance(points, cl_array.Array) and points.context != engine.context:
            raise ValueError("points live in another OpenCL context than this Noise")
        if isinstance(out, cl_array.Array) or (out is None and isinstance(points, cl_array.Array)):
            out = engine.device_output(shape, out)
            if isinstance(points, cl_array.Array):
                return self.on_device(points, out)
            return self.on_host(points, out)
        out = engine.host_output(shape, out)
        if isinstance(points, cl_array.Array):
            if n:
                out[...] = self.on_device(points, engine.device_output(shape, None)).get()
            return out
        return self.on_host(points, out)

    def on_host(self, points: np.ndarray, out):
        """Noise at host ``points`` into ``out`` (a host or device array of shape (N,), or
        (components, N) with derivatives)."""
        n, dim = points.shape
        chunk = self.chunk(dim, points.dtype.itemsize)
        count = len(self.engine.components(dim))
        if isinstance(out, cl_array.Array):
            first = out.offset // self.dtype.itemsize
            if count > 1 and n > chunk:
                self.chunks_into_rows(points, out.base_data, first, chunk)
                return out
            for start in range(0, n, chunk):
                self.chunk_on_host(points[start:start + chunk], out.base_data, start, first + start)
            return out
        stack = out if self.engine.derivatives else out[np.newaxis]  # components first
        device_out = None
        for start in range(0, n, chunk):
            stop = min(n, start + chunk)
            view = stack[:, start:stop]
            in_place = self.engine.writes_in_place and view.flags.c_contiguous
            if in_place:
                target = cl.Buffer(self.engine.context, cl.mem_flags.WRITE_ONLY | cl.mem_flags.USE_HOST_PTR,
                                   hostbuf=view)
            else:
                if device_out is None:
                    device_out = cl.Buffer(self.engine.context, cl.mem_flags.WRITE_ONLY,
                                           count * min(n, chunk) * self.dtype.itemsize)
                target = device_out
            try:
                self.chunk_on_host(points[start:stop], target, start)
                if in_place:
                    mapped, _ = cl.enqueue_map_buffer(self.engine.queue, target, cl.map_flags.READ, 0, view.shape,
                                                      self.dtype, is_blocking=True)
                    mapped.base.release(self.engine.queue)
                elif view.flags.c_contiguous:
                    cl.enqueue_copy(self.engine.queue, view, target)
                else:
                    staging = np.empty(view.shape, dtype=self.dtype)
                    cl.enqueue_copy(self.engine.queue, staging, target)
                    view[...] = staging
            except BaseException:
                self.engine.queue.finish()  # never leave a kernel writing into the caller's memory
                raise
            finally:
                if in_place:
                    target.release()
        return out

    def chunks_into_rows(self, points: np.ndarray, target: cl.Buffer, first: int, chunk: int) -> None:
        """Host ``points`` in chunks into the (components, N) device array at element ``first`` of
        ``target``: each chunk's components (contiguous per launch) are copied to their rows."""
        n, dim = points.shape
        itemsize = self.dtype.itemsize
        scratch = cl.Buffer(self.engine.context, cl.mem_flags.READ_WRITE,
                            len(self.engine.components(dim)) * chunk * itemsize)
        for start in range(0, n, chunk):
            size = min(n, start + chunk) - start
            self.chunk_on_host(points[start:start + size], scratch, start)
            for c in range(len(self.engine.components(dim))):
                cl.enqueue_copy(self.engine.queue, target, scratch, src_offset=c * size * itemsize,
                                dst_offset=(first + c * n + start) * itemsize, byte_count=size * itemsize)
        self.engine.queue.finish()

    def chunk_on_host(self, view: np.ndarray, target: cl.Buffer, first: int, out_first: int = 0) -> None:
        """One chunk of host points (rows from ``first`` on) into device buffer ``target`` from
        element ``out_first`` on (waits for the kernel)."""
        if self.in_kernel:
            source, first_point, strides = self.input_buffer(view)
            if self.split(view.shape, view.dtype, source, first_point, strides, target, out_first) == 0:
                return
            if self.widens(view.dtype):
                view = view.astype(np.float64)
                source, first_point, strides = self.input_buffer(view)
                if self.split(view.shape, view.dtype, source, first_point, strides, target, out_first) == 0:
                    return
        self.host_split(finite_points(view, first), target, out_first)

    def widens(self, dtype) -> bool:
        """Whether points of ``dtype`` the split kernel flagged go to the float64 kernel next: float32
        points split in float32 (exactly only below 2**22), which float64 widens exactly."""
        return self.splits_float32 and np.dtype(dtype) == np.float32

    def input_buffer(self, view: np.ndarray) -> tuple[cl.Buffer, int, tuple[int, int]]:
        """A device buffer holding ``view``, the element of its first point and its element strides:
        the caller's memory itself on CPU devices computing in host memory (non-negative strides),
        a copy of the chunk's span or of the chunk elsewhere.

        In place, the buffer starts at the address below the view's first element that is a
        multiple of :func:`.runtimes.host_pointer_alignment` (within the same page: mapped memory),
        and the kernel starts that many elements in: Intel's CPU runtime copies host memory that
        is off its alignment (numpy's arrays are 16-byte aligned), and reads aligned memory in
        place; the kernels never read before their first element."""
        itemsize = view.dtype.itemsize
        strides = view.strides
        n, dim = view.shape
        address = view.__array_interface__["data"][0]
        lead = address % self.host_alignment if self.engine.writes_in_place else 0
        aligned = lead % itemsize == 0 and all(s >= 0 and s % itemsize == 0 for s in strides)
        span = (n - 1) * strides[0] + (dim - 1) * strides[1] + itemsize if aligned else 0
        if aligned and span <= 2 * view.nbytes:
            memory = np.ctypeslib.as_array((ctypes.c_uint8 * (lead + span)).from_address(address - lead))
            flags = cl.mem_flags.READ_ONLY | (cl.mem_flags.USE_HOST_PTR if self.engine.writes_in_place
                                              else cl.mem_flags.COPY_HOST_PTR)
            return (cl.Buffer(self.engine.context, flags, hostbuf=memory), lead // itemsize,
                    (strides[0] // itemsize, strides[1] // itemsize))
        return self.engine.upload(np.ascontiguousarray(view)), 0, (dim, 1)

    def split(self, shape, dtype, source: cl.Buffer, first: int, strides, target: cl.Buffer, out_first: int) -> int:
        """Run the split kernel over ``shape`` points of ``source``; returns its flag (0: all exact)."""
        n, dim = shape
        frequency, modulus = self.constants(dim)
        perm, grad, cube = self.engine.tables_for(dim)
        flags = np.zeros(1, dtype=np.int32)
        flag_buffer = cl.Buffer(self.engine.context, cl.mem_flags.READ_WRITE | cl.mem_flags.COPY_HOST_PTR,
                                hostbuf=flags)
        suffix = SPLIT_INPUTS[np.dtype(dtype)]
        self.engine.launch(f"points{dim}_split_{suffix}", *self.block_groups(n), out=target, out_first=out_first,
                           n=n, pts=source, first=first, stride_p=strides[0], stride_a=strides[1],
                           frequency=frequency, modulus=modulus, perm=perm, grad=grad, cube=cube,
                           weights=self.engine.weights, flags=flag_buffer)
        cl.enqueue_copy(self.engine.queue, flags, flag_buffer)
        return int(flags[0])

    def block_groups(self, count: int) -> tuple[tuple[int], tuple[int] | None]:
        """Global and local size of a split kernel's launch over ``count`` points, a block per work-item."""
        block = self.engine.options.points_block
        if block == 1:
            return (count,), None
        items = -(-count // block)
        return (-(-items // BLOCK_GROUP) * BLOCK_GROUP,), (BLOCK_GROUP,)

    def host_split(self, points: np.ndarray, target: cl.Buffer, out_first: int = 0) -> None:
        """Finite float64 ``points`` split on the host, evaluated by the ``points`` kernel into
        ``target`` from element ``out_first`` on (waits)."""
        n, dim = points.shape
        self.check_range(points)
        engine = self.engine
        perm, grad, cube = engine.tables_for(dim)
        # On CPU devices the launch covers whole work-groups of points, the last point repeated
        # to fill them (see groups.whole_groups): every point then takes the vector code.
        count = whole_groups(engine.device, n, LINE_GROUP)
        if count > n:
            points = np.concatenate([points, np.repeat(points[-1:], count - n, axis=0)])
        components = len(engine.components(dim))
        itemsize = self.dtype.itemsize
        result = target if out_first == 0 and count == n else cl.Buffer(
            engine.context, cl.mem_flags.READ_WRITE, count * components * itemsize)
        cells, fractions = point_tables(points, engine.octaves, engine.spec.lacunarity, engine.spec.axis_periods(dim),
                                        self.dtype)
        kernel = {"name": "points4"} if dim == 4 else {"name": "points", "dim": dim}
        engine.launch(kernel.pop("name"), *launch_groups(engine.device, (count,), LINE_GROUP), out=result, n=count,
                      **kernel, cells=engine.upload(engine.point_cells(cells, dim)), fracs=engine.upload(fractions),
                      perm=perm, grad=grad, cube=cube, weights=engine.weights)
        if result is not target:  # component c of the launch at c * count, of the caller's at c * n
            for c in range(components if count > n else 1):
                cl.enqueue_copy(engine.queue, target, result, src_offset=c * count * itemsize,
                                dst_offset=(out_first + c * n) * itemsize,
                                byte_count=(n if count > n else n * components) * itemsize)
        engine.queue.finish()

    def check_range(self, points: np.ndarray) -> None:
        """Coordinates times the top octave's frequency must stay finite in float64."""
        largest = float(np.abs(points).max(initial=0.0))
        if not math.isfinite(largest * self.top_frequency):
            spec = self.engine.spec
            raise ValueError(f"points reach coordinates too large for {spec.octaves} octaves at lacunarity "
                             f"{spec.lacunarity} (float64 overflow)")

    # --- device point sets --------------------------------------------------------------------

    def on_device(self, points: cl_array.Array, out: cl_array.Array) -> cl_array.Array:
        """Noise at device ``points`` (checked, this context) into device array ``out`` (shape (N,),
        or (components, N) with derivatives: one launch writes that layout)."""
        n, dim = points.shape
        itemsize = points.dtype.itemsize
        if n == 0:
            return out
        if points.offset % itemsize or any(s < 0 or s % itemsize for s in points.strides):
            raise ValueError(f"points on the device must have non-negative strides and offset in whole "
                             f"elements, got strides {points.strides} and offset {points.offset}")
        first = points.offset // itemsize
        strides = (points.strides[0] // itemsize, points.strides[1] // itemsize)
        out_first = out.offset // self.dtype.itemsize
        if self.in_kernel and self.split(points.shape, points.dtype, points.base_data, first, strides,
                                         out.base_data, out_first) == 0:
            return out
        host = device_to_host(points)
        if self.in_kernel and self.widens(points.dtype):
            wide = cl_array.to_device(self.engine.queue, host.astype(np.float64))
            if self.split(wide.shape, wide.dtype, wide.data, 0, (dim, 1), out.base_data, out_first) == 0:
                return out
        host = finite_points(host)
        self.host_split(host, out.base_data, out_first)
        return out


def device_to_host(points: cl_array.Array) -> np.ndarray:
    """A host copy of a (possibly strided) 2D device array (non-negative strides in whole elements)."""
    itemsize = points.dtype.itemsize
    n, dim = points.shape
    span = ((n - 1) * points.strides[0] + (dim - 1) * points.strides[1]) // itemsize + 1
    raw = np.empty(span, dtype=points.dtype)
    cl.enqueue_copy(points.queue, raw, points.base_data, src_offset=points.offset)
    return np.lib.stride_tricks.as_strided(raw, shape=(n, dim), strides=points.strides).copy()
