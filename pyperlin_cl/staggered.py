"""Curl noise on a staggered (MAC) grid, and the vector potential itself: fields whose discrete
divergence is zero to rounding, as a fluid solver's initial condition needs.

:meth:`CurlNoise.grid` samples the analytic curl at the grid points; it is divergence-free in
the continuum only (a central-difference divergence of it is of the order of h^2). On a
marker-and-cell grid (Harlow and Welch 1965) the velocity components sit on cell faces and the
discrete divergence of a cell is the sum of its face differences. Taking the velocity as the
*discrete* curl of the potential sampled on cell edges makes that divergence vanish identically
(each edge value enters two faces of a cell with opposite signs), so it is zero up to the
rounding of the stored values.

Layout (one array per component, all of the grid's shape, ``(C,) + shape``, the convention of
Mantaflow's ``MACGrid`` and Bridson's *Fluid Simulation for Computer Graphics*: index (i, j, k)
holds the faces and edges at the lower corner of cell (i, j, k)). With the grid's points
``p = origin + (i, j, k) * step``, the positions, in steps, x, y, z order, are
:data:`VELOCITY_POSITIONS` and :data:`POTENTIAL_POSITIONS`::

    vx[k, j, i] at (i, j + 1/2, k + 1/2)    psix[k, j, i] at (i + 1/2, j, k)
    vy[k, j, i] at (i + 1/2, j, k + 1/2)    psiy[k, j, i] at (i, j + 1/2, k)
    vz[k, j, i] at (i + 1/2, j + 1/2, k)    psiz[k, j, i] at (i, j, k + 1/2)

    vx = (psiz[j + 1] - psiz[j]) / dy - (psiy[k + 1] - psiy[k]) / dz
    vy = (psix[k + 1] - psix[k]) / dz - (psiz[i + 1] - psiz[i]) / dx
    vz = (psiy[i + 1] - psiy[i]) / dx - (psix[j + 1] - psix[j]) / dy

and the divergence of cell (i, j, k) is (vx[i + 1] - vx[i]) / dx + (vy[j + 1] - vy[j]) / dy +
(vz[k + 1] - vz[k]) / dz. In 2D the stream function psi (psi3) sits on the nodes,
vx = (psi[j + 1] - psi[j]) / dy at (i, j + 1/2), vy = -(psi[i + 1] - psi[i]) / dx at
(i + 1/2, j). In 4D the same 3D layout holds at every w (no staggering in w).

Periodic axes: along an axis where the grid spans a whole number of periods of every potential
(every octave: :func:`periodic_axes`), index n is index 0 again (the potential's samples wrap),
so the field is periodic and the divergence is zero in every cell, the last one included.
Along other axes the samples continue past the grid (the potential at index n is sampled at
``origin + n * step``), so every stored face is exact, and the cells whose divergence the grid
holds are those with all their faces stored: 0 .. n - 2. For a box of N cells with its boundary
faces, ask for N + 1 samples along that axis.

The differences are formed in float64 from the potentials' samples and rounded once to the
noise's dtype. The samples come from :meth:`Noise.grid_region` of the potentials at origins
shifted by half a step, so no kernel of its own is needed.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .regions import Region
from .tiling import WHOLE_CELLS, broken_octaves

if TYPE_CHECKING:
    from .noise import Noise

__all__ = ["VELOCITY_POSITIONS", "POTENTIAL_POSITIONS", "POTENTIAL_COMPONENTS", "LAYOUTS", "periodic_axes",
           "potential_block", "velocity_block"]

#: How a curl output places its components: at the grid points, or on faces and edges.
LAYOUTS = ("collocated", "staggered")
#: The potential's components by grid dimension (2D: the stream function, the z component).
POTENTIAL_COMPONENTS = {2: ("psiz",), 3: ("psix", "psiy", "psiz"), 4: ("psix", "psiy", "psiz")}
#: Staggered positions, in steps from the grid point, x, y, z order (4D: w offset 0).
VELOCITY_POSITIONS = {2: {"vx": (0.0, 0.5), "vy": (0.5, 0.0)},
                      3: {"vx": (0.0, 0.5, 0.5), "vy": (0.5, 0.0, 0.5), "vz": (0.5, 0.5, 0.0)}}
POTENTIAL_POSITIONS = {2: {"psiz": (0.0, 0.0)},
                       3: {"psix": (0.5, 0.0, 0.0), "psiy": (0.0, 0.5, 0.0), "psiz": (0.0, 0.0, 0.5)}}
#: Per 3D potential component (x, y, z = 0, 1, 2): the space axes it is differenced along.
_DIFFERENCED = {0: (1, 2), 1: (0, 2), 2: (0, 1)}


def _space(dim: int) -> int:
    """How many space axes a grid of ``dim`` axes staggers: 2 in 2D, 3 in 3D and 4D (x, y, z)."""
    return 2 if dim == 2 else 3


def positions(quantity: str, layout: str, dim: int) -> dict[str, list[float]]:
    """Each component's position in steps from its grid point, x, y, z (4D: and w) order."""
    space = _space(dim)
    table = VELOCITY_POSITIONS if quantity == "velocity" else POTENTIAL_POSITIONS
    names = table[space]
    found = {}
    for name, offset in names.items():
        offset = offset if layout == "staggered" else (0.0,) * space
        found[name] = [float(o) for o in offset] + [0.0] * (dim - space)
    return found


def periodic_axes(potentials: Sequence["Noise"], shape: Sequence[int], step: Sequence[float]) -> tuple[bool, ...]:
    """Per space axis (x, y[, z] order): whether the grid spans a whole number of periods of every
    potential along it, every octave included (then the staggered samples wrap there)."""
    dim = len(shape)
    sizes = tuple(reversed(tuple(shape)))
    found = []
    for axis in range(_space(dim)):
        cells = sizes[axis] * abs(float(step[axis]))
        whole = True
        for noise in potentials:
            period = noise.period
            p = period[axis] if period is not None and axis < len(period) else None
            if p is None or broken_octaves(period, noise.lacunarity, noise.octaves):
                whole = False
                break
            repeats = cells / p
            if round(repeats) < 1 or abs(repeats - round(repeats)) > WHOLE_CELLS * max(1.0, repeats):
                whole = False
                break
        found.append(whole)
    return tuple(found)


def _samples(noise: "Noise", shape, origin, step, start, count, wraps) -> np.ndarray:
    """``noise`` at the grid indices ``start[a] .. start[a] + count[a] - 1`` per C-order axis a, index
    n of a wrapping axis read as index 0 (a periodic potential), of other axes as sample n past the
    grid (its coordinate ``origin + n * step``); float64."""
    dim = len(shape)
    pieces, sampled_shape = [], []
    for a in range(dim):
        n, s, m = shape[a], start[a], count[a]
        if wraps[a] and s + m > n:
            pieces.append([(s, n - s, 0), (0, s + m - n, n - s)])     # (first index, length, place in block)
            sampled_shape.append(n)
        else:
            pieces.append([(s, m, 0)])
            sampled_shape.append(max(n, s + m))
    block = np.empty(tuple(count), dtype=np.float64)
    for combination in itertools.product(*pieces):
        if any(length == 0 for _, length, _ in combination):
            continue
        source = tuple(slice(first, first + length) for first, length, _ in combination)
        target = tuple(slice(place, place + length) for _, length, place in combination)
        block[target] = noise.grid_region(tuple(sampled_shape), source, origin, step)
    return block


def _shifted(origin, step, offset) -> tuple[float, ...]:
    """``origin`` moved by ``offset`` steps per axis (x, y, z order), in float64."""
    return tuple(float(o) + float(f) * float(d) for o, d, f in zip(origin, step, offset))


def potential_block(potentials: Sequence["Noise"], shape, box: Region, origin, step, layout: str,
                    extend: Sequence[Sequence[int]] = ()) -> list[np.ndarray]:
    """Each potential component over ``box`` of the grid (float64), at its ``layout`` positions;
    ``extend[c]`` lists the space axes (x = 0) along which component c takes one sample more."""
    dim = len(shape)
    space = _space(dim)
    names = list(POTENTIAL_POSITIONS[space])
    wraps = periodic_axes(potentials, shape, step) + (False,) * (dim - space)
    wraps_c = tuple(reversed(wraps))                      # C order
    blocks = []
    for c, name in enumerate(names):
        offset = POTENTIAL_POSITIONS[space][name] if layout == "staggered" else (0.0,) * space
        offset = tuple(offset) + (0.0,) * (dim - space)
        count = list(box.shape)
        for axis in (extend[c] if extend else ()):
            count[dim - 1 - axis] += 1
        blocks.append(_samples(potentials[c], shape, _shifted(origin, step, offset), step, box.start, count, wraps_c))
    return blocks


def velocity_block(potentials: Sequence["Noise"], shape, box: Region, origin, step) -> np.ndarray:
    """The staggered velocity over ``box``: (c,) + box shape, float64 (see the module docstring)."""
    dim = len(shape)
    space = _space(dim)
    inner = tuple(slice(0, n) for n in box.shape)

    def diff(values: np.ndarray, axis: int) -> np.ndarray:
        """Forward difference along space ``axis`` (x = 0) over the step, cut to the box."""
        a = dim - 1 - axis
        return (np.diff(values, axis=a) / float(step[axis]))[inner]

    if space == 2:
        (psi,) = potential_block(potentials, shape, box, origin, step, "staggered", extend=[(0, 1)])
        return np.stack([diff(psi, 1), -diff(psi, 0)])
    px, py, pz = potential_block(potentials, shape, box, origin, step, "staggered",
                                 extend=[_DIFFERENCED[c] for c in range(3)])
    return np.stack([diff(pz, 1) - diff(py, 2), diff(px, 2) - diff(pz, 0), diff(py, 0) - diff(px, 1)])
