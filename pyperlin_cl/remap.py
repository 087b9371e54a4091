"""Remapping noise values to a range such as [0, 1]: three affine maps, each recorded and invertible.

Every map sends an interval ``[a, b]`` of noise values onto the target ``[lo, hi]``::

    r = v * scale + offset,   scale = (hi - lo) / (b - a),   offset = lo - a * scale
    v = (r - offset) / scale  (the inverse, :func:`unmap`)  =  a + (r - lo) * (b - a) / (hi - lo)

computed in the output's dtype as one multiplication then one addition, each rounded once, on
the host and on the device alike (the same bits for ``grid``, ``at`` and device arrays), then
clamped to ``[lo, hi]``. The maps differ in where ``[a, b]`` comes from:

``bound`` (``remap=(lo, hi)``, the default map)
    The variant's bound ``B`` = :func:`pyperlin_cl.reference.bound` in the grid's dimension:
    ``[-B, B]`` for fbm, ``[0, B]`` for turbulence, :func:`pyperlin_cl.reference.ridged_bounds`
    for the ridged sum. It depends on nothing but the noise, so it is the same map for every
    tile, file and run; no value needs clamping (the clamp only absorbs the last rounding), but
    a typical grid fills only the middle of ``[lo, hi]`` (5-octave fbm about 0.26-0.76 of 0..1).
``fit`` (``Remap.fit(lo, hi)``)
    The grid's own exact minimum and maximum, found in a first pass over the whole grid
    (:func:`resolve`; writers do it before writing, so every tile, chunk and file of one output
    uses one map): the grid spans exactly ``[lo, hi]``, as Houdini's Fit or Nuke's Grade would
    make it. Another grid of the same noise gets another map.
``sd`` (``Remap.sd(lo, hi, k=3)``)
    ``mean ± k`` standard deviations of the noise (variant, tables, fractal sum, dimension),
    measured once per noise by :func:`statistics` at a fixed set of points; values beyond are
    clamped to ``lo`` or ``hi`` (writers report how many samples sit there). Independent of
    the grid, so every grid of the same noise gets the same map, with more contrast than
    ``bound``.

The map is part of :meth:`Noise.parameters` (``bound``: the pair ``[lo, hi]`` as before;
``fit`` and ``sd``: a mapping with the interval ``source = [a, b]`` found), hence of every EXR
header (``pyperlin:remap*``), Zarr attribute and ``.npy`` record. Undoing the map recovers each
unclamped value to within the two roundings: at most ``(|v·scale| + |r|) · eps/2 / scale``
(:func:`remap_tolerance`); a clamped sample gives back only the end of ``[a, b]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np
import pyopencl.array as cl_array

from . import reference
from .parameters import REMAP_MAPS
from .reference_ridged import ridged_bounds

if TYPE_CHECKING:
    from .noise import Noise

__all__ = ["Remap", "MAPS", "DEFAULT_K", "STATISTICS_POINTS", "unmap", "remap_tolerance", "resolve", "statistics",
           "source_interval", "coefficients", "clamped_count"]

#: The maps :class:`Remap` knows, in the words the headers record.
MAPS = REMAP_MAPS
#: Standard deviations on each side of the mean an ``sd`` map keeps by default.
DEFAULT_K = 3.0
#: Points at which :func:`statistics` measures a noise: uniform in [0, 256)^d (one table period
#: of every axis), drawn by numpy's PCG64 from :data:`STATISTICS_SEED`.
STATISTICS_POINTS = 65536
STATISTICS_SEED = 1985


@dataclass(frozen=True)
class Remap:
    """A map of noise values onto ``(lo, hi)`` (lo < hi, both finite); see the module docstring.

    ``map`` is ``"bound"``, ``"fit"`` or ``"sd"``; ``k`` the standard deviations of an ``sd`` map;
    ``source`` the interval ``(a, b)`` sent onto ``(lo, hi)`` once known (always for ``sd``, for
    ``fit`` once :func:`resolve` measured the grid; ``bound`` computes it from the noise);
    ``mean``, ``sd``: the statistics an ``sd`` map was made from.
    """

    lo: float
    hi: float
    map: str = "bound"
    k: float | None = None
    source: tuple[float, float] | None = None
    mean: float | None = None
    sd: float | None = None

    @classmethod
    def bound(cls, lo: float = 0.0, hi: float = 1.0) -> "Remap":
        """The variant's bound onto ``(lo, hi)``: the same for every grid, no clamping."""
        return cls.parse((lo, hi))

    @classmethod
    def fit(cls, lo: float = 0.0, hi: float = 1.0) -> "Remap":
        """The grid's own exact min..max onto ``(lo, hi)``."""
        return replace(cls.parse((lo, hi)), map="fit")

    @classmethod
    def stddev(cls, lo: float = 0.0, hi: float = 1.0, k: float = DEFAULT_K) -> "Remap":
        """``mean ± k`` standard deviations of the noise onto ``(lo, hi)``, values beyond clamped."""
        k = float(k)
        if not (math.isfinite(k) and k > 0):
            raise ValueError(f"remap-k must be a positive number of standard deviations, got {k!r}")
        return replace(cls.parse((lo, hi)), map="sd", k=k)

    @classmethod
    def parse(cls, value) -> "Remap | None":
        """None, a :class:`Remap`, a pair ``(lo, hi)`` such as ``(0, 1)`` (the bound map), or the
        mapping :meth:`as_parameter` gives (a recipe's)."""
        if value is None or isinstance(value, Remap):
            return value
        if isinstance(value, Mapping):
            return cls._from_mapping(value)
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 2:
            raise TypeError(f"remap must be a pair (lo, hi) such as (0, 1), a pyperlin_cl.Remap, or None; "
                            f"got {value!r}")
        try:
            lo, hi = float(value[0]), float(value[1])
        except (TypeError, ValueError):
            raise TypeError(f"remap must be a pair of numbers (lo, hi), got {value!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
            raise ValueError(f"remap must be finite (lo, hi) with lo < hi, got {value!r}")
        return cls(lo, hi)

    @classmethod
    def _from_mapping(cls, value: Mapping) -> "Remap":
        kind = value.get("map", "bound")
        if kind not in MAPS:
            raise ValueError(f"remap map must be one of {', '.join(MAPS)}, got {kind!r}")
        base = cls.parse(value.get("range"))
        if base is None:
            raise ValueError(f"remap {value!r} lacks its range [lo, hi]")
        if kind == "sd":
            base = cls.stddev(base.lo, base.hi, value.get("k", DEFAULT_K))
        elif kind == "fit":
            base = cls.fit(base.lo, base.hi)
        source = value.get("source")
        if source is not None:
            a, b = (float(source[0]), float(source[1]))
            if not (math.isfinite(a) and math.isfinite(b) and a < b):
                raise ValueError(f"remap source must be finite [a, b] with a < b, got {source!r}")
            base = replace(base, source=(a, b))
        if kind == "sd" and value.get("sd") is not None:
            base = replace(base, mean=float(value["mean"]), sd=float(value["sd"]))
        return base

    @property
    def clamps(self) -> bool:
        """Whether values beyond the source interval are expected (and clamped)."""
        return self.map == "sd"

    def as_list(self) -> list[float]:
        return [self.lo, self.hi]

    def as_parameter(self):
        """What :meth:`Noise.parameters` records: ``[lo, hi]`` for the bound map (as ever), else a
        mapping with ``map``, ``range``, ``source`` (and ``k``, ``mean``, ``sd`` for ``sd``)."""
        if self.map == "bound":
            return self.as_list()
        found = {"map": self.map, "range": self.as_list()}
        if self.k is not None:
            found["k"] = self.k
        if self.source is not None:
            found["source"] = list(self.source)
        if self.mean is not None:
            found["mean"], found["sd"] = self.mean, self.sd
        return found

    def describe(self) -> str:
        """A short label: ``bound 0..1``, ``fit 0..1``, ``sd±3 0..1``."""
        label = f"sd±{self.k:g}" if self.map == "sd" else self.map
        return f"{label} {self.lo:g}..{self.hi:g}"

    def coefficients(self, bound: float, turbulence: bool) -> tuple[float, float]:
        """(scale, offset) of the bound map for a noise of ``bound`` and fbm or turbulence."""
        if turbulence:
            return (self.hi - self.lo) / bound, self.lo
        return (self.hi - self.lo) / (2.0 * bound), (self.lo + self.hi) / 2.0


def source_interval(noise: "Noise", dim: int) -> tuple[float, float]:
    """The interval ``[a, b]`` of noise values ``noise.remap`` sends onto ``[lo, hi]`` in ``dim`` dimensions."""
    remap = noise.remap
    if remap.map == "sd" and remap.source is None:
        return _sd_interval(noise, dim)[0]
    if remap.map != "bound":
        if remap.source is None:
            raise ValueError("remap 'fit' needs the grid's range: use noise.fitted(shape, origin, step) (writers "
                             "do), or grid() of the whole grid")
        return remap.source
    bound = reference.bound(noise.variant, noise.tables, dim)
    if noise.fractal == "ridged":
        offset, _ = noise.ridge
        return ridged_bounds(bound, offset, noise.octaves, noise.gain)
    if noise.fractal == "turbulence":
        return 0.0, bound
    return -bound, bound


def coefficients(noise: "Noise", dim: int) -> tuple[float, float]:
    """(scale, offset) of ``noise.remap`` in ``dim`` dimensions: ``r = v * scale + offset``."""
    remap = noise.remap
    if remap.map == "bound" and noise.fractal != "ridged":
        bound = reference.bound(noise.variant, noise.tables, dim)
        return remap.coefficients(bound, noise.fractal == "turbulence")
    a, b = source_interval(noise, dim)
    if not b > a:
        raise ValueError(f"remap {remap.map}: the noise's values span no interval ([{a!r}, {b!r}]); nothing to "
                         "stretch onto the range (a grid of lattice points is 0 everywhere)")
    scale = (remap.hi - remap.lo) / (b - a)
    return scale, remap.lo - a * scale


def apply(noise: "Noise", values, dim: int, derivatives: int = 0):
    """Remap ``values`` (a numpy or device array of ``noise``'s dtype, ``dim``-dimensional
    noise) in place, as ``noise.remap`` says; returns ``values``.

    With ``derivatives`` 1 or 2, ``values`` holds components (value first): the value takes the
    affine map and the clamp, every derivative the same scale (the derivative of the map)."""
    scale, offset = coefficients(noise, dim)
    kind = noise.dtype.type
    lo, hi = kind(noise.remap.lo), kind(noise.remap.hi)
    if isinstance(values, cl_array.Array):
        values *= kind(scale)
        value = values[0] if derivatives else values
        value += kind(offset)
        cl_array.maximum(value, lo, out=value)
        cl_array.minimum(value, hi, out=value)
    else:
        np.multiply(values, kind(scale), out=values)
        value = values[0] if derivatives else values
        np.add(value, kind(offset), out=value)
        np.clip(value, lo, hi, out=value)
    return values


def unmap(values, noise: "Noise", dim: int) -> np.ndarray:
    """The noise values before ``noise``'s remap (float64), for values it produced in ``dim``
    dimensions (a grid's ``len(shape)``, or the columns of the points)."""
    if noise.remap is None:
        return np.asarray(values, dtype=np.float64)
    scale, offset = coefficients(noise, dim)
    return (np.asarray(values, dtype=np.float64) - offset) / scale


def remap_tolerance(noise: "Noise", dim: int) -> float:
    """The largest error :func:`unmap` can leave for an unclamped value (the module docstring's
    bound at the far end of the source interval, ``|r| = max(|lo|, |hi|)``)."""
    scale, _ = coefficients(noise, dim)
    a, b = source_interval(noise, dim)
    eps = float(np.finfo(noise.dtype).eps)
    far = max(abs(a), abs(b))
    return (far * scale + max(abs(noise.remap.lo), abs(noise.remap.hi))) * eps / 2.0 / scale


def clamped_count(noise: "Noise", values) -> int:
    """Samples of remapped ``values`` held at ``lo`` or ``hi`` by an ``sd`` map's clamp (at or
    beyond ``mean ± k sd``); 0 for the other maps, which clamp only roundings."""
    if noise.remap is None or not noise.remap.clamps:
        return 0
    kind = noise.dtype.type
    values = np.asarray(values)
    return int(np.count_nonzero(values <= kind(noise.remap.lo)) + np.count_nonzero(values >= kind(noise.remap.hi)))


# --- resolving a map: the statistics of a noise, the range of a grid ---------------------------------


def _unmapped(noise: "Noise") -> "Noise":
    """The signed noise of ``noise`` (the same tables, queue and tile size; no remap)."""
    return noise.with_remap(None)


def statistics(noise: "Noise", dim: int) -> tuple[float, float]:
    """(mean, standard deviation) of ``noise`` (its remap ignored) in ``dim`` dimensions.

    Measured once per noise and dimension (cached by the parameters) at
    :data:`STATISTICS_POINTS` points uniform in ``[0, 256)^dim`` drawn from
    :data:`STATISTICS_SEED`, by the noise's own kernel (which agrees with the reference to its
    tolerance), in float64 sums: the same figures on every machine to a few units of the
    dtype's last place. The standard error of the sd this gives is about 0.3 %."""
    params = {key: value for key, value in noise.parameters().items() if key not in ("remap", "impl")}
    key = (repr(sorted(params.items(), key=lambda item: item[0])), int(dim))
    return _statistics(key, lambda: _unmapped(noise), int(dim))


_CACHE: dict = {}


def _statistics(key, make, dim: int) -> tuple[float, float]:
    found = _CACHE.get(key)
    if found is None:
        points = np.random.Generator(np.random.PCG64(STATISTICS_SEED)).uniform(0.0, 256.0, (STATISTICS_POINTS, dim))
        values = np.asarray(make().at(points), dtype=np.float64)
        found = _CACHE[key] = (float(values.mean()), float(values.std()))
    return found


def _sd_interval(noise: "Noise", dim: int) -> tuple[tuple[float, float], float, float]:
    mean, sd = statistics(noise, dim)
    return (mean - noise.remap.k * sd, mean + noise.remap.k * sd), mean, sd


def resolve(noise: "Noise", shape: Sequence[int], origin, step, *, derivatives: int = 0) -> "Noise":
    """``noise`` with its remap's interval known for the grid of ``shape``, ``origin``, ``step``.

    ``noise`` itself when it has no remap, a ``bound`` map or a known interval; for ``sd``, the
    interval of :func:`statistics` in the grid's dimension, recorded; for ``fit``, a first pass computes the whole grid in tiles of at
    most ``max_tile_bytes`` (the signed values only) and returns a Noise whose map sends the
    grid's exact min..max onto ``[lo, hi]``, for every writer to use on every part."""
    remap = noise.remap
    if remap is None or remap.source is not None or remap.map == "bound":
        return noise
    shape, origin, step = noise.check_grid(shape, origin, step)
    if remap.map == "sd":
        source, mean, sd = _sd_interval(noise, len(shape))
        return noise.with_remap(replace(remap, source=source, mean=mean, sd=sd))
    from .regions import Region, tiles

    signed = _unmapped(noise)
    low, high = math.inf, -math.inf
    per_tile = max(1, noise.max_tile_bytes // noise.dtype.itemsize)
    for region in tiles(Region.whole(shape), per_tile):
        block = signed.grid_region(shape, region.slices, origin, step)
        low, high = min(low, float(block.min())), max(high, float(block.max()))
    return noise.with_remap(replace(remap, source=(low, high)))


def fit_values(noise: "Noise", values, derivatives: int = 0) -> "Noise":
    """``noise`` with a ``fit`` map resolved to the range of ``values`` (signed, a whole grid)."""
    value = values[0] if derivatives else values
    if isinstance(value, cl_array.Array):
        value = value.get()          # pyopencl's reductions need Mako, which is not a dependency
    low, high = float(np.min(value)), float(np.max(value))
    return noise.with_remap(replace(noise.remap, source=(low, high)))
