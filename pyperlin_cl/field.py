"""What a grid's samples hold: the value alone, the value and its derivatives, or a curl field.

A :class:`Field` wraps a :class:`~pyperlin_cl.noise.Noise` (with a derivative order) or a
:class:`~pyperlin_cl.curl.CurlNoise` behind one interface, so that every writer
(:mod:`pyperlin_cl.io`) computes its blocks the same way: :meth:`Field.region` gives
``(components,) + region shape`` (or the region alone for the plain value, the layout of
files written before components existed), :attr:`Field.names` the components in order, and
:meth:`Field.parameters` what the headers record. How component names become a file's
channels and arrays is the writers' part (:mod:`pyperlin_cl.io.channels`).

Derivatives and velocities are per lattice unit (the unit of origin and step): a writer that
stores physical spacing must divide by it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Union

import numpy as np

from . import checks
from .value_bounds import check_finite

if TYPE_CHECKING:                   # a field reads its source through its methods: it imports neither
    from .curl import CurlNoise
    from .curl_outputs import CurlOutput
    from .io.domain import Domain
    from .noise import Noise

__all__ = ["Field", "field_of", "fitted", "UNITS", "CURL_KINDS", "VARIABLES"]

#: The units every derivative and velocity component is in (a potential: the noise's own units).
UNITS = "per lattice unit"
#: Field kinds made from a CurlNoise: the velocity at the grid points, on a staggered (MAC) grid,
#: and the vector potential.
CURL_KINDS = ("curl", "staggered", "potential")
#: What a field's variable is called where one array holds it (a Zarr store's array, xarray's variable).
VARIABLES = {"value": "noise", "curl": "velocity", "staggered": "velocity", "potential": "potential"}


@dataclass(frozen=True)
class Field:
    """``source`` sampled as ``kind``: "value" (one component, no component axis), "derivatives"
    (``Noise.grid(..., derivatives=order)``), "curl" (``CurlNoise.grid``), "staggered" or
    "potential" (a :class:`~pyperlin_cl.curl_outputs.CurlOutput`: ``layout`` its recorded layout)."""

    source: "Union[Noise, CurlNoise, CurlOutput]"
    kind: str
    order: int
    names: tuple[str, ...]
    layout: "dict | None" = None
    domain: "Domain | None" = None          # physical coordinates the writers record (:mod:`.io.domain`)

    @property
    def curl(self) -> bool:
        """Whether the field is made from a CurlNoise's potentials."""
        return self.kind in CURL_KINDS

    @property
    def variable(self) -> str:
        """The field's name as one variable: noise (the value), gradient (derivatives=1), hessian
        (derivatives=2: value, gradient and Hessian), velocity, potential."""
        if self.kind == "derivatives":
            return "gradient" if self.order == 1 else "hessian"
        return VARIABLES[self.kind]

    @property
    def components(self) -> int | None:
        """How many components lead each block (None: the plain value, no component axis)."""
        return None if self.kind == "value" else len(self.names)

    @property
    def noise(self) -> "Noise":
        """The Noise whose parameters describe the samples (curl: the first potential)."""
        return self.source.potentials[0] if self.curl else self.source

    @property
    def dtype(self) -> np.dtype:
        return self.source.dtype

    def file_shape(self, shape: tuple[int, ...]) -> tuple[int, ...]:
        """The stored array's shape for a grid of ``shape``: the component axis first."""
        return tuple(shape) if self.components is None else (self.components, *shape)

    def region(self, shape, slices, origin, step, out=None) -> np.ndarray:
        """Block ``slices`` of the grid, bitwise equal to the same block of the whole grid.

        Derivatives and velocities have no bound known beforehand (the values have: a Noise
        refuses values its dtype cannot hold): a block of them holding an infinity, grown beyond
        the dtype, raises :class:`~pyperlin_cl.value_bounds.ValuesOverflow` instead of being written."""
        if self.kind == "value":
            return self.source.grid_region(shape, slices, origin, step, out=out)
        with np.errstate(over="ignore"):        # a remap's product that overflows: found below, and told
            if self.curl:
                block = self.source.grid_region(shape, slices, origin, step, out=out)
            else:
                block = self.source.grid_region(shape, slices, origin, step, out=out, derivatives=self.order)
        what = {"curl": "velocity", "staggered": "velocity", "potential": "potential"}.get(self.kind, "derivatives")
        check_finite(block, f"the {what} ({', '.join(self.names)})",
                     "an octave's derivatives grow as lacunarity**octave, and a remap's scale multiplies them: use "
                     "fewer octaves, a smaller lacunarity or remap range"
                     + (", or dtype='float64'" if self.dtype == np.float32 else ""))
        return block

    def parameters(self) -> dict:
        """The recipe: the noise parameters (curl: each potential's), and the components."""
        if self.kind == "value":
            return self.source.parameters()
        described = {"components": list(self.names), "derivatives": self.order,
                     "units": "noise units" if self.kind == "potential" else UNITS}
        if self.curl:
            curl = {"seed": self.source.seed, "potentials": [p.parameters() for p in self.source.potentials]}
            if self.layout is not None:
                curl["output"] = self.layout
            return {"curl": curl, **described}
        return {**self.source.parameters(), **described}

    def describe(self) -> str:
        """A few words for the summary line."""
        if self.kind == "value":
            return self.noise.variant.name
        what = {"curl": "curl", "staggered": "staggered (MAC) curl", "potential": "curl potential"}.get(
            self.kind, f"derivatives={self.order}")
        if self.kind == "potential":
            what += f" ({self.layout['layout']})"
        return f"{self.noise.variant.name}, {what}: {', '.join(self.names)}"


def field_of(source: "Union[Noise, CurlNoise]", dim: int, derivatives: int = 0, domain=None, grid=None) -> Field:
    """The Field a writer stores for ``source`` over a ``dim``-dimensional grid: a CurlNoise gives
    its velocity components; a Noise its value, or with ``derivatives`` 1 or 2 its components.
    ``domain``: physical coordinates to record (:func:`.io.domain.check_domain`). ``grid``: (shape,
    step), for a staggered layout's record of the axes along which it wraps."""
    from .io.domain import check_domain

    found = _field_of(source, dim, derivatives)
    if found.layout is not None and found.layout["layout"] == "staggered" and grid is not None:
        wraps = source.periodic_axes(*grid)
        found = replace(found, layout={**found.layout, "periodic": dict(zip("xyz", wraps))})
    checked = check_domain(domain, dim)
    return found if checked is None else replace(found, domain=checked)


def _field_of(source, dim: int, derivatives: int) -> Field:
    derivatives = checks.derivatives(derivatives)
    if hasattr(source, "potentials"):                  # a CurlNoise, or a CurlOutput of one
        if derivatives:
            raise ValueError("derivatives must be 0 for a CurlNoise: its field is already a first derivative "
                             "(the velocity)")
        quantity = getattr(source, "quantity", "velocity")
        layout = getattr(source, "layout", "collocated")
        if quantity == "velocity" and layout == "collocated":
            return Field(source, "curl", 1, tuple(source.components(dim)))
        kind, order = ("staggered", 1) if quantity == "velocity" else ("potential", 0)
        return Field(source, kind, order, tuple(source.components(dim)), source.describe_layout(dim))
    if not derivatives:
        return Field(source, "value", 0, ("value",))
    return Field(source, "derivatives", derivatives, tuple(source.components(derivatives, dim)))


def fitted(source: "Union[Noise, CurlNoise]", shape, origin, step) -> "Union[Noise, CurlNoise]":
    """``source`` with its remap resolved for the grid (:meth:`Noise.fitted`: a ``fit`` map's first
    pass over the grid), so that every part a writer writes uses one map; a CurlNoise as it is."""
    return source.fitted(shape, origin, step) if hasattr(source, "fitted") else source
