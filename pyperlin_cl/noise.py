"""The public ``Noise`` object: a variant, its tables and fractal settings, bound to a device.

Memory layout of :meth:`Noise.grid`: a C-ordered array of shape ``([[nw,] nz,] [ny,] nx)``, x
fastest; sample ``[k, j, i]`` is the noise at ``(x0 + i*dx, y0 + j*dy, z0 + k*dz)``, with
``origin = (x0, y0, z0)`` and ``step = (dx, dy, dz)`` given in x, y, z order; in 4D, sample
``[l, k, j, i]`` adds ``w0 + l*dw`` (time, say; ``docs/time.md``). Every grid method's ``step``
defaults to :data:`~pyperlin_cl.checks.DEFAULT_STEP` (1/32 cell: 32 samples a cell), the CLI's
default too; a step of whole cells samples only lattice points, where the noise is zero.

With ``derivatives=1`` or ``2`` (1D to 4D) the components of every sample come first: shape
``(components,) + shape`` (``(components, N)`` for points), each component a contiguous volume,
in the order of :meth:`Noise.components` (docs/fields.md).
"""

from __future__ import annotations

import contextlib
import math
import warnings
from typing import Mapping, Sequence

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array

from . import checks
from .device_failures import device_failures as _device_failures
from .engine import GRID_IMPLS, Engine, NoiseSpec, engine_for
from .engine.device import DeviceLike, resolve_queue, supports_fp64
from .engine.points import check_points
from .engine.program import NoiseProgram
from .parameters import FRACTALS  # re-exported here, beside the other choices of Noise
from . import remap as remapping
from . import value_bounds
from .reference import component_names
from .regions import Region
from .tables import Tables, noise_tables
from .tiling import broken_octaves, tile_period
from .variants import Variant

IMPLS = ("auto",) + GRID_IMPLS
_REQUIRED_PARAMETERS = ("fade", "gradients_set", "octaves", "lacunarity", "gain", "fractal", "dtype")
DEFAULT_TILE_BYTES = 256 * 2**20


class Noise:
    """Perlin noise of one variant, with its tables, fractal sum and period, on one device.

    Parameters
    ----------
    variant : ``"improved"`` (default), ``"original"``, ``"fade+gradients"`` or a :class:`Variant`.
    seed : draw the tables from this seed (:meth:`Tables.from_seed`); default: Perlin's tables.
    perm, gradients : user tables, a permutation of 0..255 and ``{dim: table}`` for ``random``.
    octaves, lacunarity, gain, fractal : the fractal sum: ``"fbm"`` (default), ``"turbulence"`` or
        ``"ridged"`` (Musgrave's ridged multifractal, :func:`pyperlin_cl.reference.ridged_signal`).
    offset, ridge_gain : the ridged sum's constants, default 1.0 and 2.0 (ridge_gain >= 0); given
        with another ``fractal``, a ValueError.
    period : cells per axis after which the noise repeats exactly (int, or per axis in x y z w
        order, None for an axis that does not repeat; :func:`pyperlin_cl.loop_period` gives the
        time axis's period of a seamless loop).
    dtype : ``"float32"`` (default) or ``"float64"`` (needs a device with fp64).
    device : None (default device, or ``PYOPENCL_CTX``), a string, or a pyopencl
        Device / Context / CommandQueue.
    max_tile_bytes : largest device buffer one tile of output may take (capped at the device's
        largest allocation).
    impl : grid kernel implementation: ``"direct"`` (one work-item per sample), ``"runs"``
        (one work-item per run of samples along x, hashing each lattice cell once), or
        ``"auto"`` (default): ``runs`` on CPU devices, ``direct`` on others. All agree with
        :mod:`pyperlin_cl.reference` to the same tolerance; they may differ in the last bits.
        ``at`` uses the same arithmetic as the grids, so both agree bitwise.
    remap : ``(lo, hi)``, e.g. ``(0, 1)``: every value mapped by the fixed affine map that sends
        the variant's bound ``[-B, B]`` (turbulence: ``[0, B]``, ridged: its bounds) onto
        ``[lo, hi]``; or a :class:`~pyperlin_cl.remap.Remap`: ``Remap.fit(lo, hi)`` (the grid's own
        min..max, :meth:`fitted`), ``Remap.stddev(lo, hi, k=3)`` (mean ± k standard deviations of
        this noise, values beyond clamped). Each is recorded and invertible
        (:mod:`pyperlin_cl.remap`). Default None: the signed noise.

    Coordinates of any finite size are accepted; see :mod:`pyperlin_cl.engine.lattice` for how
    precise the result is far from the origin. A device failure (out of memory included)
    raises :class:`MemoryError` or :class:`RuntimeError` naming what failed.
    """

    @_device_failures("setting up the noise")
    def __init__(self, variant: "str | Variant" = "improved", *, seed: int | None = None,
                 perm: Sequence[int] | None = None, gradients: Mapping[int, object] | None = None,
                 octaves: int = 1, lacunarity: float = 2.0, gain: float = 0.5, fractal: str = "fbm",
                 offset: float | None = None, ridge_gain: float | None = None,
                 period: "int | Sequence[int] | None" = None, dtype="float32",
                 device: DeviceLike = None, max_tile_bytes: int | None = None, impl: str = "auto",
                 remap: "tuple[float, float] | remapping.Remap | None" = None) -> None:
        self.variant = Variant.parse(variant)
        self.tables = noise_tables(self.variant, seed, perm, gradients)
        self.seed = None if seed is None else int(seed)
        self.octaves = checks.positive_int("octaves", octaves, checks.MAX_OCTAVES)
        self.lacunarity = checks.finite_real("lacunarity", lacunarity, positive=True)
        self.gain = checks.finite_real("gain", gain, positive=True)
        checks.octave_growth("lacunarity", self.lacunarity, self.octaves)
        checks.octave_growth("gain", self.gain, self.octaves)
        self.fractal = checks.choice("fractal", fractal, FRACTALS)
        self.ridge = checks.ridge(self.fractal, offset, ridge_gain)
        self.period = checks.period(period)
        broken = broken_octaves(self.period, self.lacunarity, self.octaves)
        if broken:
            warnings.warn(f"period {list(self.period)} with lacunarity {self.lacunarity:g}: the fractal sum does not "
                          f"repeat with the period, since {broken[0]}" + (f" and {len(broken) - 1} more" if
                          len(broken) > 1 else "") + "; use an integer lacunarity", UserWarning, stacklevel=3)
        self.dtype = checks.dtype(dtype)
        self.impl_requested = checks.choice("impl", impl, IMPLS)
        self.remap = remapping.Remap.parse(remap)
        value_bounds.check_noise(self)      # values the dtype cannot hold (stored as inf): refused before any work
        if max_tile_bytes is not None:
            max_tile_bytes = checks.positive_int("max_tile_bytes", max_tile_bytes)

        self.queue = resolve_queue(device)
        self.context = self.queue.context
        self.device = self.queue.device
        self._device_spec = device if isinstance(device, str) else None
        if self.dtype == np.float64 and not supports_fp64(self.device):
            raise ValueError(f"dtype='float64' needs a device with double precision; "
                             f"{self.device.name.strip()} has none (use dtype='float32')")
        limit = int(self.device.max_mem_alloc_size)
        self.max_tile_bytes = min(max_tile_bytes or DEFAULT_TILE_BYTES, limit)

        spec = NoiseSpec(self.variant, self.tables, self.dtype, self.octaves, self.lacunarity, self.gain,
                         self.fractal == "turbulence", self.period, self.ridge)
        #: The engine that runs the kernels of the implementation chosen (``engine.name``).
        self.engine: Engine = engine_for(self.impl_requested, self.device)(spec, self.queue, self.max_tile_bytes)
        self.impl = self.engine.name
        self._tilings: dict[tuple[int, ...], Noise] = {}

    # --- construction helpers -----------------------------------------------------------

    def parameters(self) -> dict:
        """Everything that determines the values (not the device): enough to rebuild this noise."""
        params = {
            "variant": self.variant.name, "fade": self.variant.fade, "gradients_set": self.variant.gradients,
            "seed": self.seed, "octaves": self.octaves, "lacunarity": self.lacunarity, "gain": self.gain,
            "fractal": self.fractal, "period": list(self.period) if self.period else None,
            "dtype": self.dtype.name, "tables": self.tables.source, "impl": self.impl_requested,
        }
        if self.ridge is not None:
            params["offset"], params["ridge_gain"] = self.ridge
        if self.remap is not None:
            params["remap"] = self.remap.as_parameter()
        if self.tables.source == "user":
            params["perm"] = list(self.tables.perm)
            params["gradient_tables"] = {1: list(self.tables.g1), 2: [list(g) for g in self.tables.g2],
                                         3: [list(g) for g in self.tables.g3], 4: [list(g) for g in self.tables.g4]}
        return params

    @classmethod
    def from_parameters(cls, params: Mapping, device: DeviceLike = None, **overrides) -> "Noise":
        """Rebuild a Noise from :meth:`parameters` (e.g. in another process)."""
        if not isinstance(params, Mapping):
            raise TypeError(f"params must be a mapping as returned by Noise.parameters(), got {type(params).__name__}")
        missing = [key for key in _REQUIRED_PARAMETERS if key not in params]
        if missing:
            raise ValueError(f"params lacks {', '.join(missing)}: pass a mapping as returned by Noise.parameters()")
        kwargs = dict(
            variant=Variant(params["fade"], params["gradients_set"]), seed=params.get("seed"),
            octaves=params["octaves"], lacunarity=params["lacunarity"], gain=params["gain"],
            fractal=params["fractal"], period=params.get("period"), dtype=params["dtype"], device=device,
            impl=params.get("impl", "auto"), remap=params.get("remap"), offset=params.get("offset"),
            ridge_gain=params.get("ridge_gain"),
        )
        if "perm" in params:
            kwargs["perm"] = params["perm"]
            if params["gradients_set"] == "random":
                kwargs["gradients"] = {int(k): v for k, v in params["gradient_tables"].items()}
        kwargs.update(overrides)
        return cls(**kwargs)

    def __reduce__(self):
        # Pickle the parameters, never the context: the receiving process picks its own device.
        return (_rebuild, (self.parameters(), self._device_spec))

    def __repr__(self) -> str:
        extra = "" if self.octaves == 1 else (f", octaves={self.octaves}, lacunarity={self.lacunarity}, "
                                              f"gain={self.gain}, fractal={self.fractal!r}")
        if self.ridge is not None:
            extra += (", fractal='ridged'" if self.octaves == 1 else "") + ", offset=%r, ridge_gain=%r" % self.ridge
        period = f", period={self.period}" if self.period else ""
        impl = "" if self.impl_requested == "auto" else f", impl={self.impl!r}"
        remap = "" if self.remap is None else f", remap={self.remap.describe()!r}"
        return (f"Noise({self.variant.name!r}, tables={self.tables.source!r}{extra}{period}, "
                f"dtype={self.dtype.name!r}{impl}{remap}, device={self.device.name.strip()!r})")

    # --- the engine's public face -----------------------------------------------------------

    @property
    def device_spec(self) -> str | None:
        """The ``device=`` string this Noise was made with (None for objects or the default):
        what another process passes to rebuild it on a device of its own."""
        return self._device_spec

    @property
    def program(self) -> NoiseProgram:
        """The built program (shared by every Noise of the same build options and context)."""
        return self.engine.program

    def record_events(self) -> "contextlib.AbstractContextManager[list[cl.Event]]":
        """A ``with`` block yielding a list that receives the ``pyopencl.Event`` of every kernel
        this Noise launches inside it (read kernel times from them on a profiling queue)."""
        return self.engine.record_events()

    def tiling(self, shape, step=checks.DEFAULT_STEP) -> "Noise":
        """This noise with the period that makes a grid of ``shape`` and ``step`` tile seamlessly.

        The period of each axis is the grid's extent, ``n * step`` cells (a ValueError where that
        is not a whole number); ``self`` when it already has that period. A fractal sum whose
        lacunarity would break the period (octave periods that are not whole cells) is refused.
        ``noise.tiling(shape, step).grid(shape, step=step)`` is ``noise.grid(shape, step=step,
        tileable=True)``; the tiling Noise also serves ``to_zarr`` and the other writers.
        """
        shape = checks.shape(shape)
        period = tile_period(shape, checks.per_axis("step", step, len(shape)))
        if self.period is not None and tuple(self.period[:len(period)]) == period:
            return self
        broken = broken_octaves(period, self.lacunarity, self.octaves)
        if broken:
            raise ValueError(f"tileable: lacunarity {self.lacunarity:g} breaks the period {list(period)}, since "
                             f"{broken[0]}; use an integer lacunarity")
        cached = self._tilings.get(period)
        if cached is None:
            cached = self._tilings[period] = self._rebuilt(period=period)
        return cached

    def with_remap(self, remap: "tuple[float, float] | remapping.Remap | None") -> "Noise":
        """This noise, on the same queue, with another ``remap``."""
        return self._rebuilt(remap=remapping.Remap.parse(remap))

    def _rebuilt(self, **overrides) -> "Noise":
        """A Noise of these parameters but ``overrides``, of this tile size, on this queue and
        with this :attr:`device_spec`: passing the ``device=`` string again gives this very queue
        (one per device and process: :func:`resolve_queue`), else the queue is passed itself."""
        device = self.queue if self._device_spec is None else self._device_spec
        return Noise.from_parameters(self.parameters(), device=device, max_tile_bytes=self.max_tile_bytes, **overrides)

    def fitted(self, shape, origin=0.0, step=checks.DEFAULT_STEP) -> "Noise":
        """This noise with its remap's interval known for the grid ``(shape, origin, step)``:
        for ``Remap.fit`` the grid's exact min..max, found in a first pass over the grid, tile by
        tile; for ``Remap.stddev`` the measured statistics; ``self`` for the bound map or none.
        ``fitted(...).grid_region`` of every part then uses one map, the one ``grid()`` of the
        whole grid uses, and ``fitted(...).remap`` holds it (for :func:`~pyperlin_cl.remap.unmap`)."""
        return remapping.resolve(self, shape, origin, step)

    def components(self, derivatives: int = 1, dim: int = 3) -> tuple[str, ...]:
        """The names of the components ``derivatives=`` gives in ``dim`` dimensions, in their order:
        ``("value", "dx", "dy", "dz")`` for 1 in 3D; 2 adds ``"dxx", "dyy", "dzz", "dxy", "dxz", "dyz"``
        (2D: value, dx, dy, dxx, dyy, dxy; 1D: value, dx, dxx; 4D: value, dx, dy, dz, dw, then dxx,
        dyy, dzz, dww, dxy, dxz, dxw, dyz, dyw, dzw). Derivatives are per lattice unit."""
        return component_names(checks.dimension(dim), checks.derivatives(derivatives))

    def _engine_for(self, derivatives, dim: int) -> Engine:
        """The engine computing ``derivatives`` (checked) in ``dim`` dimensions; NotImplementedError
        where the kernels lack them (an implementation without them)."""
        derivatives = checks.derivatives(derivatives)
        return self.engine.at_order(derivatives)

    def check_grid(self, shape, origin=0.0, step=checks.DEFAULT_STEP
                   ) -> tuple[tuple[int, ...], tuple[float, ...], tuple[float, ...]]:
        """``(shape, origin, step)`` checked and normalised as :meth:`grid` takes them (tuples;
        origin and step per axis in x, y, z order); raises what :meth:`grid` raises for them."""
        shape, origin, step = self._grid_arguments(shape, origin, step)
        self._check_grid_range(shape, origin, step)
        return shape, origin, step

    # --- evaluation -----------------------------------------------------------------------

    @_device_failures("computing noise at points")
    def at(self, points, *, out=None, derivatives: int = 0):
        """Noise at an (N, d) array of points (columns x[, y[, z[, w]]], d in 1..4); returns shape (N,),
        or ``(components, N)`` with ``derivatives=1`` (the gradient) or ``2`` (and the Hessian).

        ``points`` may be a numpy array (float32 and float64 are read as they are, in any strided
        layout; other real dtypes are converted) or a ``pyopencl.array.Array`` of float32 or
        float64 in this Noise's context: then the result is a device array, and nothing leaves
        the device. ``out`` may be a numpy or a device array of shape (N,) and this dtype.
        Values equal :meth:`grid`'s at the same coordinates bit for bit, whatever the input's
        dtype, layout or residence.
        """
        points = check_points(points)
        engine = self._engine_for(derivatives, points.shape[1])
        return self._remapped(engine.at(points, out), points.shape[1], derivatives)

    @_device_failures("computing the grid")
    def grid(self, shape, origin=0.0, step=checks.DEFAULT_STEP, *, out=None, on_device: bool = False,
             tileable: bool = False, derivatives: int = 0):
        """Noise over a grid of ``shape`` = ([[nw,] nz,] [ny,] nx); see the module docstring for the layout.

        ``derivatives=1`` adds the gradient, ``2`` also the Hessian, with respect to the
        coordinates in lattice units: the result then has shape ``(components,) + shape``
        (:meth:`components`), and ``out`` must have that shape.

        ``out`` may be a numpy array (a ``numpy.memmap`` included) or a ``pyopencl.array.Array``
        of that shape and dtype; ``on_device=True`` returns a device-resident array instead of
        a numpy one. Grids larger than ``max_tile_bytes`` are computed tile by tile; every
        value depends only on its own coordinates, so the result does not depend on tiling.
        ``tileable=True``: computed with the period that makes the grid repeat seamlessly
        (:meth:`tiling`), so that its last sample continues into its first on every axis.
        """
        if tileable:
            return self.tiling(shape, step).grid(shape, origin, step, out=out, on_device=on_device,
                                                 derivatives=derivatives)
        shape, origin, step = self._grid_arguments(shape, origin, step)
        on_device = checks.grid_output(out, on_device)
        engine = self._engine_for(derivatives, len(shape))
        self._check_grid_range(shape, origin, step)
        if on_device or isinstance(out, cl_array.Array):
            values = engine.grid_on_device(shape, origin, step, out)
        else:
            values = engine.grid_on_host(Region((0,) * len(shape), shape), origin, step, out)
        if self.remap is not None and self.remap.map == "fit" and self.remap.source is None:
            # the whole grid is here: its own range is the fit's
            return remapping.apply(remapping.fit_values(self, values, derivatives), values, len(shape), derivatives)
        return self._remapped(values, len(shape), derivatives)

    @_device_failures("computing a grid region")
    def grid_region(self, shape, region, origin=0.0, step=checks.DEFAULT_STEP, *, out=None,
                    derivatives: int = 0) -> np.ndarray:
        """The part ``region`` of ``grid(shape, origin, step)``, computed alone, bitwise equal to it.

        ``region`` is a tuple of one slice per axis (C order, step 1, within ``shape``). Samples
        are placed by their global indices (``origin + i * step`` with ``i`` counted from the
        grid's first sample), so a block computed here is identical to the same block of the
        whole grid; shifting ``origin`` to the block's corner instead would round differently.
        This is what chunked writers (:mod:`pyperlin_cl.io.zarr`) call for each chunk. With
        ``derivatives`` (as :meth:`grid`) the components come first: ``(components,) + region shape``.
        """
        shape = checks.shape(shape)
        dim = len(shape)
        region = checks.region(region, shape)
        origin = checks.per_axis("origin", origin, dim)
        step = checks.per_axis("step", step, dim)
        engine = self._engine_for(derivatives, dim)
        self._check_grid_range(shape, origin, step)
        return self._remapped(engine.grid_on_host(Region.from_slices(region), origin, step, out), dim, derivatives)

    def to_dask(self, shape, origin=0.0, step=checks.DEFAULT_STEP, *, chunks=None, derivatives: int = 0):
        """A lazy ``dask.array.Array`` of :meth:`grid`, computed chunk by chunk on any Dask scheduler.

        With ``derivatives=1`` or ``2`` the array has a leading component axis (:meth:`components`)
        chunked one component per chunk; each block is the component of ``grid(..., derivatives=)``.

        Needs the ``scale`` extra; see :func:`pyperlin_cl.io.dask.to_dask`.
        """
        from .io import dask

        return dask.to_dask(self, shape, origin, step, chunks=chunks, derivatives=derivatives)

    def to_zarr(self, store, shape, origin=0.0, step=checks.DEFAULT_STEP, *, chunks=None, compressor=None,
                scheduler=None, resume: bool = False, overwrite: bool = False, progress: bool = True,
                derivatives: int = 0, domain=None):
        """Write :meth:`grid` to a chunked Zarr v3 store with bounded memory; resumable.
        ``derivatives`` 1 or 2 store every component, as :meth:`to_dask` gives them.

        Needs the ``scale`` extra; see :func:`pyperlin_cl.io.zarr.to_zarr`.
        """
        from .io import zarr

        return zarr.to_zarr(self, store, shape, origin, step, chunks=chunks, compressor=compressor,
                            scheduler=scheduler, resume=resume, overwrite=overwrite, progress=progress,
                            derivatives=derivatives, domain=domain)

    def _remapped(self, values, dim: int, derivatives: int = 0):
        return values if self.remap is None else remapping.apply(self, values, dim, derivatives)

    # --- checks ---------------------------------------------------------------------------

    @staticmethod
    def _grid_arguments(shape, origin, step) -> tuple:
        shape = checks.shape(shape)
        dim = len(shape)
        return shape, checks.per_axis("origin", origin, dim), checks.per_axis("step", step, dim)

    def _check_grid_range(self, shape, origin, step) -> None:
        sizes_xyz = tuple(reversed(shape))
        far = max((abs(o) + abs(s) * max(n - 1, 0) for o, s, n in zip(origin, step, sizes_xyz)), default=0.0)
        self._check_range(far, "origin and step")

    def _check_range(self, largest: float, name: str) -> None:
        """Coordinates times the top octave's frequency must stay finite in float64."""
        if not math.isfinite(float(largest) * self.lacunarity ** (self.octaves - 1)):
            raise ValueError(f"{name} reach coordinates too large for {self.octaves} octaves at lacunarity "
                             f"{self.lacunarity} (float64 overflow)")


def _rebuild(params: Mapping, device_spec: str | None) -> Noise:
    return Noise.from_parameters(params, device=device_spec)
