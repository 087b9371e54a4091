"""What noise.c's gradient table does to the noise: extremes and the anisotropy of the spectrum.

For each of several tables (Perlin's noise.c table and seeded ones, :mod:`pyperlin_cl.tables`)
three noises share the permutation and the quintic fade and differ only in the gradients:
the table as noise.c's recipe drew it (``recipe``), a uniform-sphere table drawn by rejection
(``uniform``, :func:`~.gradient_claim.uniform_sphere_table`), and the 16 edge gradients
(``edges``, hashed as ImprovedNoise.java does). Measured on each:

* :func:`extremes`: the standard deviation, the 99.9th percentile and maximum of |n|, the
  fraction of samples beyond ``THRESHOLD_SD`` standard deviations, the heights of the local
  extrema, and the tail P(|n| > t sd);
* :func:`spectrum_anisotropy`: the mean power of a periodic grid's Fourier modes within
  ``CONE_DEGREES`` of the axes over that within the same angle of the diagonals.

The noise's covariance depends on the gradients only through E[g g^T], which the cube's
symmetry makes I/d for the recipe and the uniform set alike, so their expected spectra are
the same; only the tails (fourth and higher moments) can tell them apart.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from ..noise import Noise
from ..tables import Tables
from .gradient_claim import (ALIGNMENT_DEGREES, CONE_DEGREES, DirectionCounts, alignment_fractions,
                             class_directions, class_probability, corner_table_indices, cube_recipe_density,
                             direction_counts, edge_table, neighbour_pair_counts, noise_c_recipe_directions,
                             recipe_alignment, sphere_integral, uniform_sphere_table)

#: The gradient sets compared, in the order figures and tables list them.
SETS = ("recipe", "uniform", "edges")
#: Grids of the extremes: incommensurate spacing, off the lattice.
EXTREME_SHAPE = {2: (1024, 1024), 3: (128, 128, 128)}
EXTREME_STEP = 0.3671875
EXTREME_ORIGIN = (0.1, 0.2, 0.3)
#: Periodic grids of the spectra: (samples per side, step in cells, period in cells).
SPECTRUM_GRID = {2: (512, 0.125, 64), 3: (128, 0.25, 32)}
#: Band of wavenumbers (cycles per cell) the anisotropy averages over.
SPECTRUM_BAND = (0.25, 1.5)
THRESHOLD_SD = 3.0
#: Thresholds (in standard deviations) of the tail curve P(|n| > t sd).
TAIL_SD = np.round(np.arange(0.0, 5.01, 0.1), 2)
#: The uniform table of table i is drawn from SplitMix64(UNIFORM_SEED + i).
UNIFORM_SEED = 0x5EED_0000


@dataclass(frozen=True)
class Extremes:
    """The extremes of one noise over :data:`EXTREME_SHAPE` samples."""

    sd: float
    maximum: float
    p999: float
    beyond_threshold: float
    peak_mean: float
    peak_p99: float
    peaks: int
    excess_kurtosis: float
    tail: np.ndarray = field(repr=False)

    @property
    def p999_sd(self) -> float:
        return self.p999 / self.sd


def local_extremum_heights(values: np.ndarray) -> np.ndarray:
    """|n| at the strict local maxima of n and of -n (against all 3^d - 1 neighbours; interior)."""
    inner = tuple(slice(1, -1) for _ in range(values.ndim))
    centre = values[inner]
    is_max = np.ones(centre.shape, dtype=bool)
    is_min = np.ones(centre.shape, dtype=bool)
    for offset in itertools.product((-1, 0, 1), repeat=values.ndim):
        if not any(offset):
            continue
        neighbour = values[tuple(slice(1 + o, values.shape[i] - 1 + o) for i, o in enumerate(offset))]
        is_max &= centre > neighbour
        is_min &= centre < neighbour
    return np.abs(np.concatenate([centre[is_max], centre[is_min]]))


def extremes(values: np.ndarray) -> Extremes:
    """The statistics of :class:`Extremes` of a grid of noise values."""
    values = np.asarray(values, dtype=np.float64)
    flat = values.ravel()
    magnitude = np.abs(flat)
    sd = float(flat.std())
    centred = flat - flat.mean()
    kurtosis = float(np.mean(centred**4) / np.mean(centred**2) ** 2 - 3.0)
    peaks = local_extremum_heights(values)
    tail = np.array([np.mean(magnitude > t * sd) for t in TAIL_SD])
    return Extremes(sd, float(magnitude.max()), float(np.percentile(magnitude, 99.9)),
                    float(np.mean(magnitude > THRESHOLD_SD * sd)), float(peaks.mean() / sd),
                    float(np.percentile(peaks, 99) / sd), int(peaks.size), kurtosis, tail)


def spectrum_anisotropy(values: np.ndarray, step: float, degrees: float = CONE_DEGREES,
                        band: tuple[float, float] = SPECTRUM_BAND) -> float:
    """Mean power of modes within ``degrees`` of an axis over that of modes near a diagonal.

    ``values`` is one period of a periodic grid with spacing ``step`` cells; modes with
    wavenumber |k| (cycles per cell) inside ``band`` count. The cosine to the nearest axis is
    max|k_i| / |k|, to the nearest diagonal sum|k_i| / (sqrt(d) |k|).
    """
    dim = values.ndim
    power = np.abs(np.fft.fftn(np.asarray(values, dtype=np.float64))) ** 2
    k = np.meshgrid(*[np.abs(np.fft.fftfreq(n, d=step)) for n in values.shape], indexing="ij", sparse=True)
    norm = np.sqrt(sum(c * c for c in k))
    largest = np.maximum.reduce(np.broadcast_arrays(*k))
    total = sum(k)
    with np.errstate(invalid="ignore", divide="ignore"):
        in_band = (norm >= band[0]) & (norm <= band[1])
        limit = math.cos(math.radians(degrees))
        near_axis = in_band & (largest / norm >= limit)
        near_diagonal = in_band & (total / (math.sqrt(dim) * norm) >= limit)
    return float(power[near_axis].mean() / power[near_diagonal].mean())


@dataclass(frozen=True)
class TableMeasurement:
    """Every measurement of one table in one dimension."""

    label: str
    dim: int
    recipe_directions: DirectionCounts
    uniform_directions: DirectionCounts
    alignment: dict[str, dict[float, float]]
    extremes: dict[str, Extremes]
    anisotropy: dict[str, float]


def claim_tables(count: int) -> list[Tables]:
    """Perlin's noise.c tables, then :meth:`Tables.from_seed` 1 .. count - 1."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"count must be a positive int (tables measured), got {count!r}")
    return [Tables.noise_c()] + [Tables.from_seed(seed) for seed in range(1, count)]


def _noises(tables: Tables, dim: int, uniform: np.ndarray, dtype, device, period=None) -> dict[str, Noise]:
    perm = list(tables.perm)
    recipe = np.array(tables.gradient_table(dim))
    return {"recipe": Noise("quintic+random", perm=perm, gradients={dim: recipe}, period=period,
                            dtype=dtype, device=device),
            "uniform": Noise("quintic+random", perm=perm, gradients={dim: uniform}, period=period,
                             dtype=dtype, device=device),
            "edges": Noise("quintic+edges", perm=perm, period=period, dtype=dtype, device=device)}


def measure_table(tables: Tables, index: int, dim: int, dtype="float32", device=None) -> TableMeasurement:
    """All measurements of ``tables`` (the ``index``-th of :func:`claim_tables`) in ``dim`` dimensions."""
    recipe = np.array(tables.gradient_table(dim))
    uniform = uniform_sphere_table(UNIFORM_SEED + index, dim)
    pairs = neighbour_pair_counts(corner_table_indices(tables.perm, dim, "noise.c"), len(recipe))
    edge_pairs = neighbour_pair_counts(corner_table_indices(tables.perm, dim, "improved"), 16)
    alignment = {"recipe": alignment_fractions(recipe, pairs), "uniform": alignment_fractions(uniform, pairs),
                 "edges": alignment_fractions(edge_table(dim), edge_pairs)}
    shape = EXTREME_SHAPE[dim]
    found = {name: extremes(noise.grid(shape, origin=EXTREME_ORIGIN[:dim], step=EXTREME_STEP))
             for name, noise in _noises(tables, dim, uniform, dtype, device).items()}
    side, step, period = SPECTRUM_GRID[dim]
    anisotropy = {name: spectrum_anisotropy(noise.grid((side,) * dim, step=step), step)
                  for name, noise in _noises(tables, dim, uniform, dtype, device, period=period).items()}
    label = "noise.c" if tables.source == "noise.c" else tables.source
    return TableMeasurement(label, dim, direction_counts(recipe), direction_counts(uniform), alignment, found,
                            anisotropy)


@dataclass(frozen=True)
class Estimate:
    """A mean over tables and its standard error (the spread of the tables over sqrt(n))."""

    mean: float
    error: float

    @classmethod
    def of(cls, values) -> "Estimate":
        values = np.asarray(list(values), dtype=np.float64)
        error = float(values.std(ddof=1) / math.sqrt(values.size)) if values.size > 1 else float("nan")
        return cls(float(values.mean()), error)

    def format(self, digits: int = 3) -> str:
        """``mean ± error`` with the error to two significant figures (``digits`` significant without one)."""
        if math.isnan(self.error) or self.error <= 0 or math.isnan(self.mean):
            return f"{self.mean:.{digits}g}"
        decimals = max(0, 1 - math.floor(math.log10(self.error)))
        return f"{self.mean:.{decimals}f} ± {self.error:.{decimals}f}"


def paired_ratio(recipe, uniform) -> Estimate:
    """recipe / uniform over tables as 1 + mean(recipe - uniform) / mean(uniform), with the paired error.

    The difference of each table's pair is averaged first, so a ratio of two small, noisy
    numbers (a tail fraction) is not averaged table by table. nan where uniform's mean is 0.
    """
    recipe, uniform = np.asarray(list(recipe), dtype=np.float64), np.asarray(list(uniform), dtype=np.float64)
    difference = Estimate.of(recipe - uniform)
    scale = float(uniform.mean())
    if scale == 0.0:
        return Estimate(float("nan"), float("nan"))
    return Estimate(1.0 + difference.mean / scale, difference.error / abs(scale))


def summary(measurements: list[TableMeasurement]) -> dict[str, Estimate]:
    """Means over tables (with standard errors) of the quantities figures.md reports, by name.

    ``"ratio <quantity>"`` is the recipe table's value over the uniform table's (:func:`paired_ratio`),
    ``"edges ratio <quantity>"`` the edge gradients' over the uniform table's.
    """
    out: dict[str, Estimate] = {}
    for cls in measurements[0].recipe_directions.classes:
        for which in ("recipe", "uniform"):
            counts = [getattr(m, f"{which}_directions").classes[cls] for m in measurements]
            out[f"{which} {cls} density"] = Estimate.of(c.relative_density for c in counts)
            out[f"{which} {cls} z"] = Estimate.of(c.z for c in counts)
    for degrees in ALIGNMENT_DEGREES:
        for name in SETS:
            out[f"{name} aligned {degrees:g}"] = Estimate.of(m.alignment[name][degrees] for m in measurements)
        out[f"ratio aligned {degrees:g}"] = paired_ratio((m.alignment["recipe"][degrees] for m in measurements),
                                                         (m.alignment["uniform"][degrees] for m in measurements))
    for quantity in ("sd", "p999", "p999_sd", "maximum", "beyond_threshold", "peak_mean", "peak_p99",
                     "excess_kurtosis"):
        for name in SETS:
            out[f"{name} {quantity}"] = Estimate.of(getattr(m.extremes[name], quantity) for m in measurements)
        for name in ("recipe", "edges"):
            prefix = "ratio" if name == "recipe" else "edges ratio"
            out[f"{prefix} {quantity}"] = paired_ratio((getattr(m.extremes[name], quantity) for m in measurements),
                                                       (getattr(m.extremes["uniform"], quantity) for m in measurements))
    for name in SETS:
        out[f"{name} anisotropy"] = Estimate.of(m.anisotropy[name] for m in measurements)
    out["ratio anisotropy"] = paired_ratio((m.anisotropy["recipe"] for m in measurements),
                                           (m.anisotropy["uniform"] for m in measurements))
    return out


#: Directions drawn for the Monte-Carlo check of the analytic density and of recipe alignment.
MONTE_CARLO_DRAWS = 1_000_000


@dataclass(frozen=True)
class GradientClaim:
    """The whole measurement of the gradient claim: every table, in 2D and 3D, and the checks."""

    dtype: str
    measurements: dict[int, list[TableMeasurement]]
    summaries: dict[int, dict[str, Estimate]]
    density_integral: dict[int, float]
    class_check: dict[int, dict[str, tuple[float, float, float]]]
    recipe_alignment: dict[int, dict[float, tuple[float, float]]]


def measure_gradient_claim(count: int = 16, dtype="float32", device=None) -> GradientClaim:
    """Measure ``count`` tables (:func:`claim_tables`) in 2D and 3D, and check the analytic density.

    ``class_check[dim][class]`` is (analytic probability, Monte-Carlo probability, its error)
    of a recipe direction falling in the class's cones, from :data:`MONTE_CARLO_DRAWS` draws.
    """
    tables = claim_tables(count)
    measurements = {dim: [measure_table(t, i, dim, dtype, device) for i, t in enumerate(tables)] for dim in (3, 2)}
    integral, check, alignment = {}, {}, {}
    for dim in (3, 2):
        integral[dim] = sphere_integral(cube_recipe_density, dim)
        draws = noise_c_recipe_directions(MONTE_CARLO_DRAWS, dim, seed=dim)
        check[dim] = {}
        for name, centres in class_directions(dim).items():
            p = float(np.mean(np.max(draws @ centres.T, axis=1) >= math.cos(math.radians(CONE_DEGREES))))
            check[dim][name] = (class_probability(cube_recipe_density, centres), p,
                                math.sqrt(p * (1 - p) / len(draws)))
        alignment[dim] = recipe_alignment(ALIGNMENT_DEGREES, dim, MONTE_CARLO_DRAWS)
    return GradientClaim(str(np.dtype(dtype)), measurements, {d: summary(m) for d, m in measurements.items()},
                         integral, check, alignment)
