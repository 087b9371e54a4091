"""Where an engine's samples go: the caller's array checked, or a new one within memory limits.

:class:`EngineOutputs` is a part of every engine (:class:`~.base.Engine`): it reads the
engine's ``dtype``, ``device``, ``queue``, ``context`` and ``derivatives``.
"""

from __future__ import annotations

import numpy as np
import pyopencl.array as cl_array

from .device import host_memory_bytes


class EngineOutputs:
    """The host and device outputs of an engine's grids and point sets, checked."""

    def host_output(self, shape: tuple[int, ...], out) -> np.ndarray:
        """``out`` checked against ``shape`` and the dtype, or a new array (refused beyond host memory)."""
        if out is None:
            nbytes = int(np.prod(shape, dtype=object)) * self.dtype.itemsize
            memory = host_memory_bytes()
            if memory is not None and nbytes > memory:
                raise MemoryError(f"a grid of shape {shape} needs {nbytes / 2**30:.1f} GiB, more than this "
                                  f"machine's {memory / 2**30:.1f} GiB of memory: pass out=numpy.memmap(...) "
                                  "or write a chunked store (such as Zarr)")
            return np.empty(shape, dtype=self.dtype)
        if not isinstance(out, np.ndarray):
            raise TypeError(f"out must be a numpy array or a pyopencl.array.Array, got {type(out).__name__}")
        if out.shape != shape or out.dtype != self.dtype:
            raise ValueError(f"out must have shape {shape}{self._component_note()} and dtype {self.dtype.name}, "
                             f"got shape {out.shape} and dtype {out.dtype}")
        if not out.flags.writeable:
            raise ValueError("out must be writeable")
        return out

    def device_output(self, shape: tuple[int, ...], out) -> cl_array.Array:
        """``out`` checked (C-contiguous, this context), or a new device array; refused beyond
        the device's largest allocation."""
        nbytes = int(np.prod(shape)) * self.dtype.itemsize
        if nbytes > self.device.max_mem_alloc_size:
            raise ValueError(f"a device-resident grid of shape {shape} needs {nbytes} bytes, more than the "
                             f"device's largest allocation ({self.device.max_mem_alloc_size}); "
                             "generate it into host memory (tiled) instead")
        if out is None:
            return cl_array.empty(self.queue, shape, self.dtype)
        if out.shape != shape or out.dtype != self.dtype or not out.flags.c_contiguous:
            raise ValueError(f"out must be a C-contiguous device array of shape {shape}{self._component_note()} "
                             f"and dtype {self.dtype.name}, got shape {out.shape} and dtype {out.dtype}")
        if out.context != self.context:
            raise ValueError("out lives in another OpenCL context than this Noise")
        return out

    def _component_note(self) -> str:
        return f" (the components first: derivatives={self.derivatives})" if self.derivatives else ""
