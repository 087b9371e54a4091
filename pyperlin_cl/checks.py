"""Argument checks for the public API: each failure names the parameter and what was expected."""

from __future__ import annotations

import math
import numbers
from typing import Sequence

import numpy as np
import pyopencl.array as cl_array

from .parameters import DEFAULT_STEP, DTYPE_NAMES, MAX_OCTAVES  # the limits and defaults, re-exported here

DTYPES = {name: np.dtype(name) for name in DTYPE_NAMES}
#: Largest period (cells): the host wraps float64 cells by it, so it must be exact in float64, with room
#: for the octaves' multiples; it is far beyond the precise coordinate range (2**28) anyway.
MAX_PERIOD = 2**31 - 1
#: Most samples a grid may have: numpy's largest array of float64 (2**63 bytes) is 2**60 samples.
MAX_SAMPLES = 2**60


def _scalar(value):
    """A 0-d numpy array as the scalar it holds (``np.array(5)`` is 5); anything else as it is."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        return value[()]
    return value


def is_int(value) -> bool:
    """An integer (Python's or numpy's), not a bool."""
    return isinstance(value, (numbers.Integral, np.integer)) and not isinstance(value, (bool, np.bool_))


def _is_real(value) -> bool:
    return isinstance(value, (numbers.Real, np.floating, np.integer)) and not isinstance(value, (bool, np.bool_))


def positive_int(name: str, value, maximum: int | None = None) -> int:
    """An int >= 1 (and <= maximum when given)."""
    if not is_int(value):
        raise TypeError(f"{name} must be a positive integer, got {value!r} ({type(value).__name__})")
    if value < 1 or (maximum is not None and value > maximum):
        limit = f" and at most {maximum}" if maximum is not None else ""
        raise ValueError(f"{name} must be a positive integer{limit}, got {value}")
    return int(value)


def finite_real(name: str, value, positive: bool = False) -> float:
    """A finite real number (strictly positive when ``positive``)."""
    if not _is_real(value):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    if positive and value <= 0:
        raise ValueError(f"{name} must be positive, got {value}")
    return value


def boolean(name: str, value) -> bool:
    """A plain bool (numpy's included): no truthy strings or numbers."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r} ({type(value).__name__})")
    return bool(value)


def octave_growth(name: str, base: float, octaves: int) -> None:
    """``base ** (octaves - 1)`` (the top octave's frequency or weight) must be a finite float."""
    try:
        top = base ** (octaves - 1)
    except OverflowError:
        top = math.inf
    if not math.isfinite(top):
        raise ValueError(f"{name}={base} overflows over {octaves} octaves ({name}**{octaves - 1} is not a "
                         "finite float64): use a smaller value or fewer octaves")


#: The ridged multifractal's defaults (Musgrave's usual choices): offset 1, ridge gain 2.
RIDGE_DEFAULTS = {"offset": 1.0, "ridge_gain": 2.0}


def ridge(fractal: str, offset, ridge_gain) -> tuple[float, float] | None:
    """``(offset, ridge_gain)`` for ``fractal='ridged'`` (None taking the defaults), None for the
    other sums, which read neither: giving one there is refused rather than ignored."""
    if fractal != "ridged":
        for name, value in (("offset", offset), ("ridge_gain", ridge_gain)):
            if value is not None:
                raise ValueError(f"{name} must be left out unless fractal='ridged' (a constant of the ridged "
                                 f"multifractal only), got {name}={value!r} with fractal={fractal!r}")
        return None
    offset = RIDGE_DEFAULTS["offset"] if offset is None else finite_real("offset", offset)
    ridge_gain = RIDGE_DEFAULTS["ridge_gain"] if ridge_gain is None else finite_real("ridge_gain", ridge_gain)
    if ridge_gain < 0:
        raise ValueError(f"ridge_gain must be >= 0 (it scales the previous octave's signal into a weight "
                         f"clamped to [0, 1]), got {ridge_gain}")
    return offset, ridge_gain


def dtype(value) -> np.dtype:
    """float32 or float64 in this machine's byte order, from a name or a numpy dtype-like.

    The kernels write native-order floats; another byte order (``'>f4'`` on a little-endian
    machine) is refused rather than converted: convert the result with ``.astype(...)``.
    """
    if value is None:
        raise TypeError("dtype must be 'float32' or 'float64', got None")
    try:
        resolved = np.dtype(value)
    except TypeError:
        raise TypeError(f"dtype must be 'float32' or 'float64', got {value!r}") from None
    if resolved.kind == "f" and resolved.newbyteorder("=") in DTYPES.values() and not resolved.isnative:
        order = "big" if resolved.byteorder == ">" else "little"
        raise ValueError(f"dtype must be 'float32' or 'float64' in this machine's byte order (the kernels write "
                         f"native floats), got {resolved.str} ({order}-endian {resolved.name}): convert the result "
                         f"with .astype({resolved.str!r})")
    if resolved not in DTYPES.values():
        raise ValueError(f"dtype must be 'float32' or 'float64', got {resolved.str} ({resolved.name})")
    return resolved


def choice(name: str, value, options: Sequence[str]) -> str:
    """One of ``options``."""
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} must be one of {tuple(options)}, got {value!r}")
    return value


def period(value) -> tuple[int, ...] | None:
    """None, one positive int for every axis, or one per axis in x, y, z, w order (1 to 4 values,
    each a positive int or None: that axis is not periodic; axes beyond those given are not)."""
    if value is None:
        return None
    value = _scalar(value)
    if is_int(value):
        p = positive_int("period", value, MAX_PERIOD)
        return (p, p, p, p)
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise TypeError(f"period must be a positive integer or a sequence of 1 to 4 of them, got {value!r}")
    values = list(value)
    if not 1 <= len(values) <= 4:
        raise ValueError(f"period must have 1 to 4 values (x, y, z, w), got {len(values)}")
    return tuple(None if v is None else positive_int(f"period[{i}]", v, MAX_PERIOD) for i, v in enumerate(values))


def shape(value) -> tuple[int, ...]:
    """A grid shape ([[nw,] nz,] [ny,] nx) of 1 to 4 non-negative ints, at most :data:`MAX_SAMPLES` samples in all."""
    value = _scalar(value)
    if is_int(value):
        value = (value,)
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise TypeError(f"shape must be an int or a tuple of 1 to 4 ints ([[nw,] nz,] [ny,] nx), got {value!r}")
    values = list(value)
    if not 1 <= len(values) <= 4:
        raise ValueError(f"shape must have 1 to 4 entries ([[nw,] nz,] [ny,] nx), got {len(values)}")
    for i, n in enumerate(values):
        if not is_int(n):
            raise TypeError(f"shape[{i}] must be an int, got {n!r} ({type(n).__name__})")
        if n < 0:
            raise ValueError(f"shape[{i}] must be >= 0, got {n}")
    if math.prod(int(n) for n in values) > MAX_SAMPLES:
        raise ValueError(f"shape must have at most 2**60 samples in all (numpy's largest array), got "
                         f"{' x '.join(str(int(n)) for n in values)} = {math.prod(int(n) for n in values):.3g}")
    return tuple(int(n) for n in values)


def region(value, grid_shape: tuple[int, ...]) -> tuple[slice, ...]:
    """One slice per axis of ``grid_shape`` (C order), step 1, bounds inside the grid, as explicit slices."""
    if isinstance(value, slice):
        value = (value,)
    if not isinstance(value, Sequence) or isinstance(value, (str, bytes)):
        raise TypeError(f"region must be a tuple of {len(grid_shape)} slices ([z,] [y,] x), got {value!r}")
    if len(value) != len(grid_shape):
        raise ValueError(f"region must have {len(grid_shape)} slices for a grid of shape {grid_shape}, "
                         f"got {len(value)}")
    slices = []
    for axis, (s, n) in enumerate(zip(value, grid_shape)):
        if not isinstance(s, slice):
            raise TypeError(f"region[{axis}] must be a slice, got {s!r}")
        start = 0 if s.start is None else s.start
        stop = n if s.stop is None else s.stop
        if not (is_int(start) and is_int(stop)) or s.step not in (None, 1):
            raise ValueError(f"region[{axis}] must be a slice of ints with step 1, got {s!r}")
        if not 0 <= start <= stop <= n:
            raise ValueError(f"region[{axis}] = {start}:{stop} must lie within 0:{n} (grid shape {grid_shape})")
        slices.append(slice(int(start), int(stop)))
    return tuple(slices)


def per_axis(name: str, value, dim: int) -> tuple[float, ...]:
    """A scalar (same on every axis) or ``dim`` finite reals in x, y, z[, w] order."""
    value = _scalar(value)
    if _is_real(value):
        return (finite_real(name, value),) * dim
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise TypeError(f"{name} must be a number or a sequence of {dim} numbers (x, y, z, w order), got {value!r}")
    values = list(value)
    if len(values) != dim:
        raise ValueError(f"{name} must have {dim} values (x, y, z, w order) for a {dim}D grid, got {len(values)}")
    return tuple(finite_real(f"{name}[{i}]", v) for i, v in enumerate(values))


def grid_output(out, on_device) -> bool:
    """``on_device`` as a bool, refused with an ``out=`` numpy array (a device-resident grid fills a device array)."""
    on_device = boolean("on_device", on_device)
    if on_device and out is not None and not isinstance(out, cl_array.Array):
        hint = ": drop on_device=True to fill it on the host" if isinstance(out, np.ndarray) else ""
        raise TypeError("out must be a pyopencl.array.Array with on_device=True (a device-resident grid), got "
                        f"{type(out).__module__}.{type(out).__name__}{hint}")
    return on_device


#: The derivative orders ``derivatives=`` takes: 0 the value, 1 and the gradient, 2 and the Hessian.
DERIVATIVE_ORDERS = (0, 1, 2)


def derivatives(value) -> int:
    """0, 1 or 2: what each sample holds (the value; and the gradient; and the Hessian)."""
    value = _scalar(value)
    if not is_int(value):
        raise TypeError(f"derivatives must be 0, 1 or 2 (an int), got {value!r} ({type(value).__name__})")
    if value not in DERIVATIVE_ORDERS:
        raise ValueError(f"derivatives must be 0 (the value), 1 (and the gradient) or 2 (and the Hessian), got {value}")
    return int(value)


def dimension(value) -> int:
    """A number of dimensions, 1 to 4 (an int)."""
    value = _scalar(value)
    if not is_int(value):
        raise TypeError(f"dim must be 1, 2, 3 or 4, got {value!r} ({type(value).__name__})")
    if value not in (1, 2, 3, 4):
        raise ValueError(f"dim must be 1, 2, 3 or 4, got {value}")
    return int(value)
