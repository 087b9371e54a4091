"""Curl noise in one launch: an engine whose grid kernels evaluate every potential's gradient
at a sample and write only the velocity.

:class:`FusedCurl` is a mixin over an implementation's engine class (``DirectCurlEngine``,
``RunsCurlEngine``): an engine at derivative order 1 whose program is built with ``-D CURL=1``
(kernels/direct.cl, kernels/runs.cl: the grid kernels of the same names and
arguments) and whose device tables are the potentials' tables one after the other. Every
launch and output path of :class:`~.base.Engine` (tiles, in-place host tiles, device arrays)
then serves the field unchanged, its components being the velocity's. The potentials must
differ in their tables only (:func:`fusable`); the kernels' bits are those of each potential's
gradient combined on the host (``pyperlin_cl.curl``).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .points import PointSets

if TYPE_CHECKING:
    from .base import Engine

#: The velocity's components by dimension.
VELOCITY_COMPONENTS = {2: ("vx", "vy"), 3: ("vx", "vy", "vz"), 4: ("vx", "vy", "vz")}
#: The build option that turns the grid kernels into curl kernels.
CURL_MACRO = ("CURL", 1)


class NeedsPotentials(Exception):
    """A point set that the curl build's kernels cannot evaluate (see :class:`CurlPointSets`)."""


class CurlPointSets(PointSets):
    """The velocity at 2D and 3D points in one launch per chunk: the curl build's split point
    kernels (kernels/points_split.cl) evaluate every potential's gradient and store only the
    velocity. Points that the split kernels flag (a coordinate not finite, or too far out for
    their split: see :mod:`.points`) would need the host split's ``points`` kernel, which a
    curl build does not have; those raise :class:`NeedsPotentials`, and the caller evaluates
    the potentials' gradients instead (the same bits)."""

    def __init__(self, engine) -> None:
        super().__init__(engine)
        #: whether this device's program has the split point kernels (float64 devices)
        self.available = self.in_kernel

    def host_split(self, points: np.ndarray, target, out_first: int = 0) -> None:
        raise NeedsPotentials


def fusable(engines: Sequence["Engine"]) -> bool:
    """Whether one curl launch can evaluate these potentials' engines: one class, one queue and
    tile size, one spec but for the tables (the lattice tables and weights are then shared)."""
    first = engines[0]
    return all(type(e) is type(first) and e.queue == first.queue and e.max_tile_bytes == first.max_tile_bytes
               and dataclasses.replace(e.spec, tables=first.spec.tables) == first.spec for e in engines)


class FusedCurl:
    """The curl mixin (see the module docstring); build one with :meth:`over`."""

    #: the potentials' engines (value order), psi1, psi2, psi3 or psi alone
    potential_engines: tuple["Engine", ...]
    POINT_SETS = CurlPointSets

    @classmethod
    def over(cls, engines: Sequence["Engine"]) -> "Engine":
        """The fused engine of the potentials ``engines`` (:func:`fusable`; their class is the
        implementation under ``cls``): derived from the first one at order 1 with tables of its
        own (the potentials'), sharing its event hooks, so that its ``record_events`` sees the
        curl launches."""
        return engines[0].derived(1, cls, own_tables=True, potential_engines=tuple(engines))

    def macros_for(self, derivatives: int) -> tuple[tuple[str, int], ...]:
        return super().macros_for(derivatives) + (CURL_MACRO,)

    def at_order(self, derivatives: int) -> "Engine":
        raise NotImplementedError("a curl engine computes the velocity only")

    def components(self, dim: int) -> tuple[str, ...]:
        return VELOCITY_COMPONENTS[dim]

    def used(self, dim: int) -> tuple["Engine", ...]:
        """The potentials a ``dim``-dimensional field reads: all three in 3D and 4D, the last in 2D."""
        return self.potential_engines if dim >= 3 else self.potential_engines[-1:]

    def device_tables(self, dim: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each of perm, grad and cube: the used potentials' arrays one after the other (the
        kernels find potential p's at p times one array's length)."""
        per_potential = [e.device_tables(dim) for e in self.used(dim)]
        return tuple(np.concatenate(arrays) for arrays in zip(*per_potential))

    def hashed_x_cells(self, cells: np.ndarray, dim: int) -> np.ndarray:
        """The runs kernels' x cells: each used potential's hashed cells, one after the other."""
        return np.concatenate([e.hashed_x_cells(cells, dim) for e in self.used(dim)])


