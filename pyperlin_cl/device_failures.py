"""OpenCL failures inside a method turned into errors that say what failed and what to try."""

from __future__ import annotations

import functools

import pyopencl as cl


def device_failures(action: str):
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
