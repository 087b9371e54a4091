"""Curl noise: divergence-free vector fields from noise potentials (Bridson, Hourihan and
Nordenstam, "Curl-noise for procedural fluid flow", SIGGRAPH 2007).

In 3D the field is v = curl psi for a vector potential psi = (psi1, psi2, psi3) of three
independent noises:

    v = (d psi3/dy - d psi2/dz,  d psi1/dz - d psi3/dx,  d psi2/dx - d psi1/dy),

in 2D v = (d psi/dy, -d psi/dx) for one potential (the z component of a potential in the plane).
Animated (4D) curl noise takes 4D potentials psi(x, y, z, w) and the same 3D curl over x, y, z:
at every w (time, say) v(., w) is the curl of psi(., w), divergence-free in x, y, z, and the
field changes smoothly with w (``grid((nw, nz, ny, nx))``, ``at((N, 4) points)``: (vx, vy, vz)).
Every first derivative is analytic (``Noise.grid(..., derivatives=1)``), so v is divergence-free
up to rounding: div v sums the mixed second derivatives of the potentials, which cancel in
pairs. Derivatives are per lattice unit, as the coordinates; periodic potentials give a
periodic field.

Seed rule (stable across machines and versions): ``CurlNoise(seed=s)`` draws the potentials'
seeds from SplitMix64 seeded with s (:class:`pyperlin_cl.tables.SplitMix64`): its first three
outputs seed psi1, psi2, psi3 (``Noise(seed=...)``, which draws each one's tables from
SplitMix64 in turn). A 2D field uses psi3. ``seed=None`` (the default, as for ``Noise``: the
default tables) gives the default potentials, those of s = 0; ``CurlNoise.seed`` is then None.

Grids take one launch per tile where the potentials differ in their tables only (those made
from a seed always do): the fused curl kernels (:mod:`pyperlin_cl.engine.fused_curl`) evaluate
every potential's gradient at a sample and write the velocity alone, with the bits of the
potentials' ``grid(..., derivatives=1)`` combined here. Other potentials, and point sets,
take those gradients and the combination on the host or device.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Sequence

import numpy as np
import pyopencl.array as cl_array

from . import checks
from .engine import fused_curl_engine
from .engine.device import DeviceLike, resolve_queue
from .engine.fused_curl import VELOCITY_COMPONENTS, NeedsPotentials
from .engine.points import check_points
from .noise import Noise
from .regions import Region
from .tables import SplitMix64

if TYPE_CHECKING:
    from .curl_outputs import CurlOutput

#: (+ potential, its derivative axis, - potential, its derivative axis) per 3D component:
#: v_i = d psi_a / d x_p - d psi_b / d x_q, potentials and axes counted from 0.
CURL_TERMS = ((2, 1, 1, 2), (0, 2, 2, 0), (1, 0, 0, 1))


def potential_seeds(seed: int) -> tuple[int, int, int]:
    """The seeds of psi1, psi2, psi3 for ``CurlNoise(seed=seed)``: SplitMix64(seed)'s first three outputs."""
    if isinstance(seed, bool) or not checks.is_int(seed):
        raise TypeError(f"seed must be an int in [0, 2**64), got {seed!r} ({type(seed).__name__})")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"seed must be an int in [0, 2**64), got {seed}")
    draw = SplitMix64(int(seed))
    return draw(), draw(), draw()


class CurlNoise:
    """A divergence-free vector field, the curl of noise potentials (see the module docstring).

    ``CurlNoise(variant, seed=s, **parameters)`` makes the three potentials as
    ``Noise(variant, seed=..., **parameters)`` with Noise's keyword parameters (octaves,
    lacunarity, gain, fractal, period, dtype, device, max_tile_bytes, impl), on one device.
    ``CurlNoise(potentials=(n1, n2, n3))`` uses your own Noise objects (one for a 2D field
    only); they must share one device and dtype. :meth:`grid` and :meth:`at` give the
    components first: shape (d,) + grid shape, or (d, N); over 4D grids and points, the 3D
    velocity (3,) + shape or (3, N), the curl over x, y, z at every w.
    """

    def __init__(self, variant="improved", *, seed: int | None = None, potentials: Sequence[Noise] | None = None,
                 device: DeviceLike = None, **parameters) -> None:
        if potentials is not None:
            if parameters or device is not None or seed is not None or variant != "improved":
                raise ValueError("give either potentials or the parameters of the potentials (variant, seed, "
                                 f"device, {', '.join(sorted(parameters)) or 'octaves...'}), not both")
            self._potentials = self._check_potentials(potentials)
        else:
            for name in ("perm", "gradients"):
                if name in parameters:
                    raise TypeError(f"{name} would give the three potentials the same tables: build three Noise "
                                    "objects and pass potentials=(n1, n2, n3)")
            queue = resolve_queue(device)  # one device for all three
            self._potentials = tuple(Noise(variant, seed=s, device=queue, **parameters)
                                     for s in potential_seeds(0 if seed is None else seed))
        for p in self._potentials:
            p.engine.at_order(1)  # NotImplementedError now, not at the first grid, where the kernels lack derivatives
        self.seed = None if seed is None else int(seed)
        self._given_potentials = potentials is not None
        self.dtype = self._potentials[0].dtype
        self.queue = self._potentials[0].queue
        self._fused_engine = None  # built on first use (its program compiles then): _fused()
        self._fused_known = False
        self._fused_lock = threading.Lock()

    @staticmethod
    def _check_potentials(potentials) -> tuple[Noise, ...]:
        if isinstance(potentials, Noise) or not isinstance(potentials, Sequence):
            raise TypeError("potentials must be a sequence of 1 Noise (a 2D field) or 3 (a 3D field), got "
                            f"{type(potentials).__name__}")
        potentials = tuple(potentials)
        for i, p in enumerate(potentials):
            if not isinstance(p, Noise):
                raise TypeError(f"potentials[{i}] must be a Noise, got {type(p).__name__}")
        if len(potentials) not in (1, 3):
            raise ValueError(f"potentials must be 1 Noise (psi of a 2D field) or 3 (psi1, psi2, psi3 of a 3D "
                             f"field), got {len(potentials)}: mixed dimensions")
        first = potentials[0]
        for i, p in enumerate(potentials[1:], start=1):
            if p.context != first.context:
                raise ValueError(f"potentials[{i}] lives on another device or OpenCL context than potentials[0] "
                                 f"({p.device.name.strip()!r}): build them with one device=")
            if p.dtype != first.dtype:
                raise ValueError(f"potentials[{i}] has dtype {p.dtype.name}, potentials[0] {first.dtype.name}: "
                                 "they must share one dtype")
        return potentials

    @property
    def potentials(self) -> tuple[Noise, ...]:
        """The Noise objects of the potential: (psi1, psi2, psi3), or (psi,) for a 2D-only field."""
        return self._potentials

    @property
    def fused(self) -> bool:
        """Whether grids take one launch per tile (the fused curl kernels: potentials that differ
        in their tables only), rather than the potentials' gradients combined afterwards."""
        return self._fused() is not None

    def components(self, dim: int = 3) -> tuple[str, ...]:
        """The field's components in ``dim`` (2, 3 or 4) dimensions: ("vx", "vy"[, "vz"]); 4D gives
        the 3D velocity ("vx", "vy", "vz")."""
        return VELOCITY_COMPONENTS[self._dimension(checks.dimension(dim), "dim")]

    def _dimension(self, dim: int, name: str) -> int:
        if dim not in VELOCITY_COMPONENTS:
            raise ValueError(f"curl noise is a 2D or 3D field (or 3D animated over w, in 4D); {name} gives {dim} "
                             "dimension(s)")
        if dim >= 3 and len(self._potentials) != 3:
            raise ValueError(f"a {dim}D field needs three potentials; this CurlNoise has one ({name} gives {dim} "
                             "dimensions)")
        return dim

    # --- evaluation -----------------------------------------------------------------------

    def grid(self, shape, origin=0.0, step=checks.DEFAULT_STEP, *, out=None, on_device: bool = False):
        """The field over a grid of ``shape`` = ([[nw,] nz,] ny, nx), as :meth:`Noise.grid` places
        samples: an array of shape (c,) + shape (vx, vy[, vz]; c = 3 in 4D); ``out`` and
        ``on_device`` as there."""
        first = self._potentials[0]
        shape, origin, step = first.check_grid(shape, origin, step)
        dim = self._dimension(len(shape), "shape")
        count = len(VELOCITY_COMPONENTS[dim])
        on_device = checks.grid_output(out, on_device)
        fused = self._fused() if dim < 4 else None  # 4D: the potentials' 4D gradients
        if on_device or isinstance(out, cl_array.Array):
            out = self._device_out((count, *shape), out)
            if fused is not None:
                return fused.grid_on_device(shape, origin, step, out)
            fields = [p.grid(shape, origin, step, derivatives=1, on_device=True) for p in self._used(dim)]
            self._combine(fields, out)
            return out
        out = self._host_out((count, *shape), out)
        if fused is not None:  # tiles of at most max_tile_bytes of velocity
            return fused.grid_on_host(Region((0,) * dim, shape), origin, step, out)
        # slabs along the slowest axis, so the potentials' gradients take a bounded memory
        plane = int(np.prod(shape[1:], dtype=np.int64)) * (1 + dim) * len(self._used(dim)) * self.dtype.itemsize
        rows = max(1, first.max_tile_bytes // max(plane, 1))
        for start in range(0, shape[0], rows):
            region = Region((start, *([0] * (dim - 1))), (min(rows, shape[0] - start), *shape[1:]))
            fields = [p.grid_region(shape, region.slices, origin, step, derivatives=1) for p in self._used(dim)]
            self._combine(fields, out[:, start:start + region.shape[0]])
        return out

    def grid_region(self, shape, region, origin=0.0, step=checks.DEFAULT_STEP, *, out=None) -> np.ndarray:
        """The part ``region`` (one slice per axis, as :meth:`Noise.grid_region` takes it) of
        ``grid(shape, origin, step)``, computed alone and bitwise equal to it: shape (d,) + region
        shape. Chunked and slab-by-slab writers call this for each block."""
        first = self._potentials[0]
        shape, origin, step = first.check_grid(shape, origin, step)
        dim = self._dimension(len(shape), "shape")
        box = Region.from_slices(checks.region(region, shape))
        out = self._host_out((len(VELOCITY_COMPONENTS[dim]), *box.shape), out)
        fused = self._fused() if dim < 4 else None
        if fused is not None:
            return fused.grid_on_host(box, origin, step, out)
        fields = [p.grid_region(shape, box.slices, origin, step, derivatives=1) for p in self._used(dim)]
        self._combine(fields, out)
        return out

    def at(self, points, *, out=None):
        """The field at an (N, d) array of points (d = 2, 3 or 4; as :meth:`Noise.at` takes them):
        shape (c, N) (c = d, 3 for 4D points), a device array for device points; ``out`` may be a
        numpy or a device array."""
        dim = points.shape[1] if hasattr(points, "shape") and len(points.shape) == 2 else None
        if dim is None:
            points = np.asarray(points)
            dim = points.shape[1] if points.ndim == 2 else 0
        self._dimension(dim, "points")
        fused = self._fused()
        if fused is not None and fused.point_sets.available:
            try:
                return fused.at(check_points(points), out)
            except NeedsPotentials:
                pass  # a point beyond the kernels' split: the potentials' own point sets take it
        fields = [p.at(points, derivatives=1) for p in self._used(dim)]
        n, count = fields[0].shape[1], len(VELOCITY_COMPONENTS[dim])
        if isinstance(fields[0], cl_array.Array) or isinstance(out, cl_array.Array):
            fields = [f if isinstance(f, cl_array.Array) else cl_array.to_device(self.queue, f) for f in fields]
            out = self._device_out((count, n), out)
        else:
            out = self._host_out((count, n), out)
        self._combine(fields, out)
        return out

    def to_dask(self, shape, origin=0.0, step=checks.DEFAULT_STEP, *, chunks=None):
        """A lazy ``dask.array.Array`` of :meth:`grid`: the component axis first, one component a
        chunk (``chunks`` for the grid's axes, as :meth:`Noise.to_dask`); each task computes its
        box's components once. Needs the ``scale`` extra."""
        from .io.field_source import curl_to_dask

        return curl_to_dask(self, shape, origin, step, chunks=chunks)

    def to_zarr(self, store, shape, origin=0.0, step=checks.DEFAULT_STEP, *, chunks=None, compressor=None, scheduler=None,
                resume: bool = False, overwrite: bool = False, progress: bool = True, domain=None):
        """Write :meth:`grid` to a chunked Zarr v3 store (the ``velocity`` array with a leading
        ``component`` axis of one component a chunk, labelled vx, vy[, vz]), resumable, as
        :meth:`Noise.to_zarr`; ``domain``: physical coordinates. For the staggered field or the
        potential, write ``curl.staggered()`` or ``curl.potential()`` with
        :func:`pyperlin_cl.io.zarr.to_zarr`. Needs the ``scale`` extra."""
        from .io import zarr

        return zarr.to_zarr(self, store, shape, origin, step, chunks=chunks, compressor=compressor,
                            scheduler=scheduler, resume=resume, overwrite=overwrite, progress=progress,
                            domain=domain)

    # --- staggered (MAC) grids and the vector potential: pyperlin_cl.staggered ------------------

    def staggered(self) -> "CurlOutput":
        """The velocity on a staggered (MAC) grid, as a source for :meth:`CurlOutput.grid` and every
        writer: vx, vy, vz on the cell faces, the discrete curl of the potential on the cell edges,
        so that its discrete divergence is zero to rounding (:mod:`pyperlin_cl.staggered`)."""
        from .curl_outputs import CurlOutput

        return CurlOutput(self, "velocity", "staggered")

    def potential(self, layout: str = "collocated") -> "CurlOutput":
        """The vector potential (psix, psiy, psiz; 2D: the stream function psiz) whose curl is this
        field, at the grid points (``"collocated"``) or on the cell edges where :meth:`staggered`
        differences it (``"staggered"``), as a source for every writer."""
        from .curl_outputs import CurlOutput

        return CurlOutput(self, "potential", layout)

    def staggered_grid(self, shape, origin=0.0, step=checks.DEFAULT_STEP, *, out=None) -> np.ndarray:
        """The staggered (MAC) velocity over a grid of ``shape``: (c,) + shape, component i on the
        faces of the cells' lower corner (:mod:`pyperlin_cl.staggered` gives the positions)."""
        return self.staggered().grid(shape, origin, step, out=out)

    def staggered_grid_region(self, shape, region, origin=0.0, step=checks.DEFAULT_STEP, *, out=None) -> np.ndarray:
        """The part ``region`` of :meth:`staggered_grid`, computed alone and bitwise equal to it."""
        return self.staggered().grid_region(shape, region, origin, step, out=out)

    def potential_grid(self, shape, origin=0.0, step=checks.DEFAULT_STEP, *, layout: str = "collocated",
                       out=None) -> np.ndarray:
        """The vector potential over a grid of ``shape``: (3,) + shape (2D: (1,) + shape), the
        potentials' values at the grid points or, ``layout="staggered"``, on the cell edges."""
        return self.potential(layout).grid(shape, origin, step, out=out)

    def potential_grid_region(self, shape, region, origin=0.0, step=checks.DEFAULT_STEP, *,
                              layout: str = "collocated", out=None) -> np.ndarray:
        """The part ``region`` of :meth:`potential_grid`, computed alone and bitwise equal to it."""
        return self.potential(layout).grid_region(shape, region, origin, step, out=out)

    def _fused(self):
        """The engine of one-launch curl grids (:func:`pyperlin_cl.engine.fused_curl_engine`), or
        None where the potentials differ in more than their tables."""
        if not self._fused_known:
            with self._fused_lock:
                if not self._fused_known:
                    self._fused_engine = fused_curl_engine(tuple(p.engine for p in self._potentials))
                    self._fused_known = True
        return self._fused_engine

    def _used(self, dim: int) -> tuple[Noise, ...]:
        return self._potentials if dim >= 3 else self._potentials[-1:]

    @staticmethod
    def _combine(fields, out) -> None:
        """v from the potentials' (value, gradient) components into ``out`` (host or device); 4D
        potentials' dw is not used (the curl is over x, y, z)."""
        if len(fields) == 1:  # 2D: (d psi/dy, -d psi/dx)
            out[0] = fields[0][2]
            out[1] = -fields[0][1]
            return
        for i, (plus, plus_axis, minus, minus_axis) in enumerate(CURL_TERMS):
            if isinstance(out, np.ndarray):  # no temporary on the host
                np.subtract(fields[plus][1 + plus_axis], fields[minus][1 + minus_axis], out=out[i])
            else:
                out[i] = fields[plus][1 + plus_axis] - fields[minus][1 + minus_axis]

    def _host_out(self, shape, out) -> np.ndarray:
        if out is None:
            return np.empty(shape, dtype=self.dtype)
        if not isinstance(out, np.ndarray):
            raise TypeError(f"out must be a numpy array or a pyopencl.array.Array, got {type(out).__name__}")
        if out.shape != shape or out.dtype != self.dtype or not out.flags.writeable:
            raise ValueError(f"out must be a writeable array of shape {shape} (the components first) and dtype "
                             f"{self.dtype.name}, got shape {out.shape} and dtype {out.dtype}")
        return out

    def _device_out(self, shape, out) -> cl_array.Array:
        if out is None:
            return cl_array.empty(self.queue, shape, self.dtype)
        if out.shape != shape or out.dtype != self.dtype or not out.flags.c_contiguous:
            raise ValueError(f"out must be a C-contiguous device array of shape {shape} (the components first) and "
                             f"dtype {self.dtype.name}, got shape {out.shape} and dtype {out.dtype}")
        if out.context != self.queue.context:
            raise ValueError("out lives in another OpenCL context than this CurlNoise")
        return out

    def __repr__(self) -> str:
        first = self._potentials[0]
        origin = (f"{len(self._potentials)} potentials" if self._given_potentials
                  else "default seed" if self.seed is None else f"seed={self.seed}")
        return f"CurlNoise({first.variant.name!r}, {origin}, octaves={first.octaves}, dtype={first.dtype.name!r})"
