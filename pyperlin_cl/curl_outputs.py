"""What of a curl field is computed and written: the velocity at the grid points or on a staggered
(MAC) grid, or the vector potential, at the grid points or on cell edges.

:class:`CurlOutput` is one of those, made by :meth:`CurlNoise.staggered` or
:meth:`CurlNoise.potential`. It has the grid methods of a CurlNoise (``grid``, ``grid_region``,
``components``) and its ``potentials``, so every writer takes it where it takes a CurlNoise
(``npy.write(path, curl.staggered(), shape, ...)``) and records its quantity and layout. The
arithmetic of the staggered grid is :mod:`pyperlin_cl.staggered`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import checks
from .regions import Region
from .staggered import LAYOUTS, POTENTIAL_COMPONENTS, periodic_axes, positions, potential_block, velocity_block

if TYPE_CHECKING:
    from .curl import CurlNoise

__all__ = ["CurlOutput", "QUANTITIES"]

#: What a curl output holds: the velocity (the curl) or the vector potential it is the curl of.
QUANTITIES = ("velocity", "potential")
#: Bytes of float64 work per sample and component of a staggered block (the potential's samples, the
#: differences), against which the potentials' max_tile_bytes bounds a slab.
_WORK_BYTES = 3 * 8


class CurlOutput:
    """``quantity`` ("velocity" or "potential") of ``curl`` in ``layout`` ("collocated": at the grid
    points; "staggered": faces for the velocity, edges for the potential): a source for
    :meth:`grid` and for every writer."""

    def __init__(self, curl: "CurlNoise", quantity: str, layout: str) -> None:
        if quantity not in QUANTITIES:
            raise ValueError(f"quantity must be one of {', '.join(QUANTITIES)}, got {quantity!r}")
        if layout not in LAYOUTS:
            raise ValueError(f"layout must be one of {', '.join(LAYOUTS)}, got {layout!r}")
        self.curl, self.quantity, self.layout = curl, quantity, layout

    @property
    def potentials(self):
        return self.curl.potentials

    @property
    def seed(self):
        return self.curl.seed

    @property
    def dtype(self) -> np.dtype:
        return self.curl.dtype

    def components(self, dim: int = 3) -> tuple[str, ...]:
        """The component names over a ``dim``-dimensional grid: vx, vy[, vz] or psix, psiy, psiz
        (2D: psiz, the stream function)."""
        names = self.curl.components(dim)
        return names if self.quantity == "velocity" else POTENTIAL_COMPONENTS[len(names) if dim < 4 else 4]

    def positions(self, dim: int = 3) -> dict[str, list[float]]:
        """Each component's position in steps from its grid point (x, y, z[, w] order)."""
        self.components(dim)
        return positions(self.quantity, self.layout, dim)

    def periodic_axes(self, shape, step=checks.DEFAULT_STEP) -> tuple[bool, ...]:
        """Per space axis (x, y[, z]): whether the samples wrap there (the grid spans whole periods of
        every potential), so that the field is periodic and index n is index 0."""
        shape, _, step = self.curl.potentials[0].check_grid(shape, 0.0, step)
        return periodic_axes(self._used(len(shape)), shape, step)

    def _used(self, dim: int):
        """The potentials a ``dim``-dimensional field uses (2D: psi3 alone), the dimension checked."""
        self.curl.components(dim)
        potentials = self.curl.potentials
        return potentials if dim >= 3 else potentials[-1:]

    def _out(self, shape: tuple[int, ...], out) -> np.ndarray:
        if out is None:
            return np.empty(shape, dtype=self.dtype)
        if not isinstance(out, np.ndarray):
            raise TypeError(f"out must be a numpy array, got {type(out).__name__}")
        if out.shape != shape or out.dtype != self.dtype or not out.flags.writeable:
            raise ValueError(f"out must be a writeable array of shape {shape} (the components first) and dtype "
                             f"{self.dtype.name}, got shape {out.shape} and dtype {out.dtype}")
        return out

    def describe_layout(self, dim: int) -> dict:
        """The layout as the writers record it: quantity, layout, positions and the wrap rule."""
        return {"quantity": self.quantity, "layout": self.layout, "positions": self.positions(dim),
                "positions_unit": "steps from the grid point, x, y, z order",
                "wraps": "along an axis where the grid spans whole periods of every potential, index n is index 0; "
                         "elsewhere the samples continue past the grid"}

    def grid(self, shape, origin=0.0, step=checks.DEFAULT_STEP, *, out=None) -> np.ndarray:
        """The output over a grid of ``shape`` ([[nw,] nz,] ny, nx): (c,) + shape, in the noise's dtype,
        computed in slabs of bounded memory."""
        if self.quantity == "velocity" and self.layout == "collocated":
            return self.curl.grid(shape, origin, step, out=out)
        first = self.curl.potentials[0]
        shape, origin, step = first.check_grid(shape, origin, step)
        count = len(self.components(len(shape)))
        out = self._out((count, *shape), out)
        plane = int(np.prod(shape[1:], dtype=np.int64)) * count * _WORK_BYTES
        rows = max(1, first.max_tile_bytes // max(plane, 1))
        for start in range(0, shape[0], rows):
            box = Region((start, *([0] * (len(shape) - 1))), (min(rows, shape[0] - start), *shape[1:]))
            self.grid_region(shape, box.slices, origin, step, out=out[(slice(None), *box.slices)])
        return out

    def grid_region(self, shape, region, origin=0.0, step=checks.DEFAULT_STEP, *, out=None) -> np.ndarray:
        """The part ``region`` (one slice per axis) of :meth:`grid`, computed alone and bitwise equal
        to it: (c,) + region shape."""
        if self.quantity == "velocity" and self.layout == "collocated":
            return self.curl.grid_region(shape, region, origin, step, out=out)
        first = self.curl.potentials[0]
        shape, origin, step = first.check_grid(shape, origin, step)
        dim = len(shape)
        used = self._used(dim)
        box = Region.from_slices(checks.region(region, shape))
        if self.quantity == "velocity":
            values = velocity_block(used, shape, box, origin, step)
        else:
            values = np.stack(potential_block(used, shape, box, origin, step, self.layout))
        target = self._out((values.shape[0], *box.shape), out)
        target[...] = values
        return target

    def to_dask(self, shape, origin=0.0, step=checks.DEFAULT_STEP, *, chunks=None):
        """A lazy ``dask.array.Array`` of :meth:`grid`, one component a chunk, as :meth:`CurlNoise.to_dask`."""
        from .io.field_source import curl_to_dask

        return curl_to_dask(self, shape, origin, step, chunks=chunks)

    def __repr__(self) -> str:
        return f"{self.curl!r}.{'staggered()' if self.quantity == 'velocity' else f'potential({self.layout!r})'}"
