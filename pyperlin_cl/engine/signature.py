"""Kernel argument lists, declared once per kernel.

A :class:`KernelSignature` names a kernel's arguments in the order the ``.cl`` file declares
them, each a buffer (a ``__global`` pointer) or a scalar of a fixed dtype. The program sets
the scalar dtypes from it (``set_scalar_arg_dtypes``) and checks the count against the
compiled kernel; launches pass values by name and the signature puts them in order, so the
order is written nowhere else. Modelled on pyopencl's ``VectorArg``/``ScalarArg`` lists.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field
from typing import Callable, Mapping, NoReturn

import numpy as np


@dataclass(frozen=True)
class Arg:
    """One kernel argument: a buffer (``dtype`` None) or a scalar of ``dtype``."""

    name: str
    dtype: np.dtype | None = None

    @property
    def is_buffer(self) -> bool:
        return self.dtype is None


def buffer(name: str) -> Arg:
    """A ``__global`` pointer argument (a ``pyopencl.Buffer`` at launch)."""
    return Arg(name)


def scalar(name: str, dtype) -> Arg:
    """A by-value argument of ``dtype`` (``np.int32`` for ``int``, ``np.uint64`` for ``ulong``...)."""
    return Arg(name, np.dtype(dtype))


def buffers(*names: str) -> tuple[Arg, ...]:
    return tuple(buffer(name) for name in names)


def scalars(dtype, *names: str) -> tuple[Arg, ...]:
    return tuple(scalar(name, dtype) for name in names)


def axis_tables(dim: int) -> tuple[Arg, ...]:
    """The per-axis lattice tables of a grid kernel: ``cell_x, frac_x[, cell_y, frac_y[, ...]]`` (axes x, y, z, w)."""
    return buffers(*(f"{kind}_{axis}" for axis in "xyzw"[:dim] for kind in ("cell", "frac")))


@dataclass(frozen=True)
class KernelSignature:
    """A kernel's name and its arguments, in the order of the kernel's declaration."""

    name: str
    args: tuple[Arg, ...]
    #: the argument names in order (derived: what every launch reads)
    names: tuple[str, ...] = field(init=False, repr=False, compare=False)
    _pick: Callable[[Mapping], tuple] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = tuple(arg.name for arg in self.args)
        if len(set(names)) != len(names):
            raise ValueError(f"kernel {self.name}: argument names repeat: {names}")
        object.__setattr__(self, "names", names)
        # the values in order, picked in one call (every launch does this)
        pick = operator.itemgetter(*names) if names else (lambda values: ())
        object.__setattr__(self, "_pick", pick if len(names) != 1 else (lambda values: (pick(values),)))

    def scalar_dtypes(self) -> list:
        """The list for ``pyopencl.Kernel.set_scalar_arg_dtypes`` (None for buffers)."""
        return [arg.dtype for arg in self.args]

    def check(self, num_args: int) -> None:
        """Raise unless the compiled kernel takes exactly as many arguments as declared."""
        if num_args != len(self.args):
            raise RuntimeError(f"kernel {self.name} takes {num_args} arguments but its signature declares "
                               f"{len(self.args)} ({', '.join(self.names)}): the .cl file and the "
                               "declaration disagree")

    def arguments(self, values: Mapping[str, object]) -> tuple:
        """``values`` (by argument name) in the kernel's order; every argument exactly once."""
        if len(values) == len(self.names):
            try:
                return self._pick(values)
            except KeyError:
                pass
        self._refuse(values)

    def _refuse(self, values: Mapping[str, object]) -> NoReturn:
        missing = [name for name in self.names if name not in values]
        if missing:
            raise TypeError(f"kernel {self.name}: no value for argument {missing[0]!r}")
        unknown = sorted(set(values) - set(self.names))
        raise TypeError(f"kernel {self.name}: unknown arguments {unknown}")
