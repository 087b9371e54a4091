"""The runs engine's derivative kernels (``-D DERIVATIVES=1|2``): grids and point sets, their
programs and work-group sizes.

Grids are launched through the engine at that order (``engine.at_order(d).launch_grid``), so
that 1D grids run the runs kernel too (``Noise.grid`` splits 1D grids in the kernel where it
can: ``grid1_split``); points go through ``Noise.at(points, derivatives=d)``.

Components (leading axis): 1D value, dx, dxx; 2D value, dx, dy, dxx, dyy, dxy; 3D value, dx,
dy, dz, dxx, dyy, dzz, dxy, dxz, dyz; order 1 writes the first 1 + d.

What is checked, and against what:

* the value component is bitwise the value kernel's output;
* every component against :func:`analytic_fields`, an independent per-sample formula in
  numpy: the product form of Perlin's blend (noise.c 1985, ImprovedNoise.java 2002, as
  :mod:`pyperlin_cl.reference` spells them), n = sum_c prod_a w_a(c) (g_c . r_c), differentiated
  by the product rule, with the fade polynomials differentiated by numpy;
* the gradient against central differences of the float64 value kernel, the Hessian against
  central differences of the float64 gradient;
* lattice points (value 0, gradient = the corner's gradient vector), periods, tiles and far
  grid origins.

Tolerances, relative to each component's scale (its largest magnitude over the samples):
float64 ``FLOAT64_RELATIVE`` = 1e-12 (the contract's figure; measured worst ~1e-14).
float32 ``FLOAT32_RELATIVE`` = 5e-6: the fractions are rounded to float32 (2**-24) and
every component is a few dozen float32 operations (fade and its derivatives, the plane
sums over 4 corners, the cell differences D1 = S1(X1) - S1(X0), the fractal sum), each
rounding at 6e-8 of operands up to a few times the component's scale. Measured worst over
the grids of these tests (PoCL, CPU): 1.0e-6 (value), 8.6e-7 (gradient), 7.0e-7 (Hessian);
float64 2.2e-15. The bound leaves a margin of 5.
"""

from __future__ import annotations

import itertools

import numpy as np
import pyopencl as cl
import pytest
from numpy.polynomial import Polynomial

import pyperlin_cl as pn
from pyperlin_cl.engine.runs_tables import RUN_CHUNK, RUN_GROUP, chunk_arrays
from pyperlin_cl.reference import octave_period
from pyperlin_cl.regions import Region
from pyperlin_cl.tables import EDGE_GRADIENTS

VARIANTS = ["original", "improved", "cubic+edges", "quintic+random"]
DTYPES = ["float32", "float64"]
FRACTALS = {
    "fbm3": dict(octaves=3, lacunarity=2.0, gain=0.5, fractal="fbm"),
    "turbulence3": dict(octaves=3, lacunarity=1.9, gain=0.6, fractal="turbulence"),
    "ridged3": dict(octaves=3, lacunarity=1.9, gain=0.6, fractal="ridged", offset=0.9, ridge_gain=1.6),
}
COMPONENTS = {
    1: ("value", "dx", "dxx"),
    2: ("value", "dx", "dy", "dxx", "dyy", "dxy"),
    3: ("value", "dx", "dy", "dz", "dxx", "dyy", "dzz", "dxy", "dxz", "dyz"),
}
#: grids per dimension: (shape, origin, step); x steps chosen so that the octaves take every
#: path (long segments at 0.05, segments, the row table below one sample a cell: 0.43 x 1.9^2)
GRIDS = {
    1: [((700,), (0.37,), (0.05,)), ((300,), (-3.1,), (0.43,))],
    2: [((5, 300), (0.37, -1.3), (0.05, 0.31)), ((6, 270), (-3.1, 2.2), (0.21, 0.43))],
    3: [((3, 4, 300), (0.37, -1.3, 0.61), (0.05, 0.31, 0.27)), ((3, 3, 270), (-3.1, 2.2, 1.1), (0.21, 0.43, 0.37))],
}
FLOAT64_RELATIVE = 1e-12
FLOAT32_RELATIVE = 5e-6


def component_count(dim: int, derivatives: int) -> int:
    return 1 + dim if derivatives == 1 else len(COMPONENTS[dim])


# --- launching the kernels ---------------------------------------------------------------------


def kernel_grid(noise: pn.Noise, shape, origin, step, derivatives: int, region: Region | None = None) -> np.ndarray:
    """The runs grid kernel of order ``derivatives`` over ``region`` (default: the whole grid),
    shape (components,) + region shape."""
    engine = noise.engine.at_order(derivatives)
    region = region or Region((0,) * len(shape), tuple(shape))
    out = np.empty((component_count(len(shape), derivatives),) + region.shape, dtype=noise.dtype)
    buffer = cl.Buffer(engine.context, cl.mem_flags.READ_WRITE, out.nbytes)
    event = engine.launch_grid(buffer, region, tuple(map(float, origin)), tuple(map(float, step)))
    cl.enqueue_copy(engine.queue, out, buffer, wait_for=[event])
    return out


def value_grid(noise: pn.Noise, shape, origin, step) -> np.ndarray:
    """The value kernel's grid through the same launch (no 1D in-kernel split)."""
    return kernel_grid(noise, shape, origin, step, 0)[0]


# --- the independent formula -------------------------------------------------------------------

FADE_POLYNOMIALS = {"cubic": Polynomial([0, 0, 3, -2]), "quintic": Polynomial([0, 0, 0, 10, -15, 6])}


def corner_gradients(noise: pn.Noise, corners: np.ndarray) -> np.ndarray:
    """Gradient vectors (N, d) at wrapped lattice corners (N, d): noise.c's G1[P[X]],
    G2[P[P[X]+Y]], G3[P[P[X]+Y]+Z], or ImprovedNoise.java's edge vector of P[P[P[X]+Y]+Z] & 15."""
    tables = noise.tables
    p = np.array(tables.perm, dtype=np.int64)
    dim = corners.shape[1]
    if noise.variant.gradients == "random":
        x = corners[:, 0]
        if dim == 1:
            return np.array(tables.g1, dtype=np.float64)[p[x]][:, None]
        h = p[(p[x] + corners[:, 1]) % 256]
        if dim == 2:
            return np.array(tables.g2, dtype=np.float64)[h]
        return np.array(tables.g3, dtype=np.float64)[(h + corners[:, 2]) % 256]
    padded = np.zeros((corners.shape[0], 3), dtype=np.int64)
    padded[:, :dim] = corners
    h = p[(p[(p[padded[:, 0]] + padded[:, 1]) % 256] + padded[:, 2]) % 256]
    return np.array(EDGE_GRADIENTS, dtype=np.float64)[h & 15][:, :dim]


def noise_fields(noise: pn.Noise, c: np.ndarray, periods) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Single-octave noise, gradient (N, d) and Hessian (N, d, d) at scaled coordinates c (N, d)."""
    n, dim = c.shape
    cell = np.floor(c)
    f = c - cell
    fade = FADE_POLYNOMIALS[noise.variant.fade]
    s, s1, s2 = fade(f), fade.deriv(1)(f), fade.deriv(2)(f)
    value = np.zeros(n)
    grad = np.zeros((n, dim))
    hess = np.zeros((n, dim, dim))
    for bits in itertools.product((0, 1), repeat=dim):
        o = np.array(bits)
        corner = cell + o
        for a in range(dim):
            if periods[a] is not None:
                corner[:, a] = np.mod(corner[:, a], periods[a])
        g = corner_gradients(noise, np.mod(corner, 256).astype(np.int64))
        dot = (g * (f - o)).sum(axis=1)
        w = np.where(o == 1, s, 1 - s)        # blend weight per axis
        dw = np.where(o == 1, s1, -s1)        # its derivative
        ddw = np.where(o == 1, s2, -s2)

        def product(factors: dict) -> np.ndarray:
            out = np.ones(n)
            for a in range(dim):
                out = out * factors.get(a, w[:, a])
            return out
        weight = product({})
        d_weight = [product({b: dw[:, b]}) for b in range(dim)]
        value += weight * dot
        for b in range(dim):
            grad[:, b] += d_weight[b] * dot + weight * g[:, b]
            for a in range(dim):
                second = product({a: ddw[:, a]}) if a == b else product({a: dw[:, a], b: dw[:, b]})
                hess[:, a, b] += second * dot + d_weight[a] * g[:, b] + d_weight[b] * g[:, a]
    return value, grad, hess


def ridged_octave(ridge, value, grad, hess, previous):
    """Musgrave's ridged signal s = (offset - |n|)^2 clamp(ridge_gain s_prev, 0, 1) of one octave
    with its gradient and Hessian, by the chain rule, vectorised over points (n's derivatives at
    the sum's scale): ``((s, ds, dds), distance)``, distance per point how near the weight's
    argument comes to the clamp's ends 0 and 1 (inf in the first octave), whose derivative is
    taken as 0 where the clamp is active, its ends included."""
    offset, ridge_gain = ridge
    sign = np.sign(value)
    ridge_value = offset - np.abs(value)
    d_ridge, dd_ridge = -sign[:, None] * grad, -sign[:, None, None] * hess
    square = ridge_value**2
    d_square = 2 * ridge_value[:, None] * d_ridge
    dd_square = 2 * (d_ridge[:, :, None] * d_ridge[:, None, :] + ridge_value[:, None, None] * dd_ridge)
    if previous is None:
        return (square, d_square, dd_square), np.full(value.shape, np.inf)
    raw = previous[0] * ridge_gain
    weight = np.clip(raw, 0.0, 1.0)
    slope = np.where((raw > 0) & (raw < 1), ridge_gain, 0.0)
    d_weight, dd_weight = slope[:, None] * previous[1], slope[:, None, None] * previous[2]
    signal = (square * weight, weight[:, None] * d_square + square[:, None] * d_weight,
              weight[:, None, None] * dd_square + d_square[:, :, None] * d_weight[:, None, :]
              + d_weight[:, :, None] * d_square[:, None, :] + square[:, None, None] * dd_weight)
    return signal, np.minimum(np.abs(raw), np.abs(raw - 1.0))


def analytic_fields(noise: pn.Noise, coordinates: list[np.ndarray], derivatives: int
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The fractal sum and its derivatives at points (per axis float64 arrays, x first), as
    (components, N) in the layout's order (octave o scaled as the host scales it), and per
    point the smallest non-zero magnitude of an octave's noise (turbulence takes its sign; a
    noise exactly 0, at a lattice point or in a cell whose gradients are all 0 along the
    axes, is exactly 0 in the kernels too)."""
    dim = len(coordinates)
    spec = noise.engine.spec
    periods = spec.axis_periods(dim)
    weights = np.array([spec.gain**o for o in range(spec.octaves)])
    weights = weights / weights.sum()
    total_value = 0.0
    total_grad = 0.0
    total_hess = 0.0
    smallest = np.full(coordinates[0].size, np.inf)  # of the octaves' non-zero |noise|
    signal = None  # the ridged sum's previous octave: (s, ds, dds) per point
    for octave in range(spec.octaves):
        frequency = spec.lacunarity**octave
        c = np.stack([x if octave == 0 else frequency * x for x in coordinates], axis=1)
        value, grad, hess = noise_fields(noise, c, [octave_period(p, spec.lacunarity, octave) for p in periods])
        smallest = np.minimum(smallest, np.where(value == 0, np.inf, np.abs(value)))
        if spec.ridge is not None:
            signal, distance = ridged_octave(spec.ridge, value, frequency * grad, frequency**2 * hess, signal)
            smallest = np.minimum(smallest, distance)
            total_value = total_value + weights[octave] * signal[0]
            total_grad = total_grad + weights[octave] * signal[1]
            total_hess = total_hess + weights[octave] * signal[2]
            continue
        if spec.turbulence:
            sign = np.sign(value)
            value, grad, hess = np.abs(value), sign[:, None] * grad, sign[:, None, None] * hess
        total_value = total_value + weights[octave] * value
        total_grad = total_grad + weights[octave] * frequency * grad
        total_hess = total_hess + weights[octave] * frequency**2 * hess
    rows = [total_value] + [total_grad[:, a] for a in range(dim)]
    if derivatives == 2:
        rows += [total_hess[:, a, a] for a in range(dim)]
        rows += [total_hess[:, a, b] for a, b in itertools.combinations(range(dim), 2)]
    return np.stack(rows), smallest


def grid_coordinates(shape, origin, step, start=None) -> list[np.ndarray]:
    """Per axis (x first) the float64 coordinate of every sample of the grid (C order), as the
    host forms them: origin + index * step."""
    dim = len(shape)
    start = start or (0,) * dim
    axes = [origin[a] + np.arange(start[::-1][a], start[::-1][a] + shape[::-1][a], dtype=np.float64) * step[a]
            for a in range(dim)]
    mesh = np.meshgrid(*axes[::-1], indexing="ij")[::-1]
    return [m.ravel() for m in mesh]


#: Turbulence takes each octave's sign(n): where |n| is within a kernel's rounding of 0 the
#: sign, hence the derivatives' sign, is not determined by the arithmetic (nor is it
#: continuous there). Samples with an octave's |n| below this are left out of the derivative
#: comparisons of turbulence (their values are still compared); likewise for the ridged sum,
#: which also leaves out samples whose weight's argument is this near the clamp's ends.
SIGN_DETERMINED = {"float32": 1e-5, "float64": 1e-12}


def assert_close_per_component(actual: np.ndarray, expected, relative: float, what: str, noise=None) -> None:
    """Every component within ``relative`` of its scale; ``expected`` as :func:`analytic_fields`
    returns it (turbulence: derivatives where every octave's sign is determined)."""
    expected, smallest = expected
    actual = actual.reshape(expected.shape[0], -1).astype(np.float64)
    determined = np.ones(expected.shape[1], dtype=bool)
    if noise is not None and noise.fractal in ("turbulence", "ridged"):
        determined = smallest > SIGN_DETERMINED[noise.dtype.name]
        assert determined.mean() > 0.95
    for c in range(expected.shape[0]):
        keep = slice(None) if c == 0 else determined
        scale = np.abs(expected[c]).max()
        error = np.abs(actual[c] - expected[c])[keep].max()
        assert error <= relative * scale, f"{what}: component {c} off by {error:.3g}, scale {scale:.3g}"


def tolerance(dtype: str) -> float:
    return FLOAT64_RELATIVE if dtype == "float64" else FLOAT32_RELATIVE


def make_noise(variant: str, dtype: str, fractal: str = "fbm3", **kwargs) -> pn.Noise:
    return pn.Noise(variant, dtype=dtype, impl="runs", **FRACTALS[fractal], **kwargs)


# --- the tests ---------------------------------------------------------------------------------


#: (fractal, variant) pairs: fBm for every variant, turbulence for the two that differ in both
#: fade and gradients (each pair builds three programs: keeps the default run modest)
GRID_CASES = [("fbm3", v) for v in VARIANTS] + [(f, v) for f in ("turbulence3", "ridged3") for v in ("original", "improved")]


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("fractal, variant", GRID_CASES)
def test_grids_against_the_analytic_formula(queue, variant, dtype, fractal):
    """Every component of every dimension and path, orders 1 and 2; the value bitwise that of
    the value kernel, order 1 bitwise the first components of order 2."""
    noise = make_noise(variant, dtype, fractal)
    for dim, grids in GRIDS.items():
        for shape, origin, step in grids:
            second = kernel_grid(noise, shape, origin, step, 2)
            first = kernel_grid(noise, shape, origin, step, 1)
            assert np.array_equal(second[0], value_grid(noise, shape, origin, step), equal_nan=False)
            assert np.array_equal(first, second[: 1 + dim])
            expected = analytic_fields(noise, grid_coordinates(shape, origin, step), 2)
            assert_close_per_component(second, expected, tolerance(dtype), f"{dim}D {shape} step {step}", noise)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_gradient_and_hessian_against_central_differences(queue, variant, dim):
    """float64: the gradient against central differences of the value kernel (h = 1e-4 cells:
    error h^2 |f'''| / 6 below 1e-6 of the scale here), the Hessian against central differences
    of the gradient kernel (h = 1e-5). Samples within 2h of a cell face along the differenced
    axis (in any octave) are left out: the cubic fade's second derivative jumps there."""
    noise = make_noise(variant, "float64")
    shape, origin, step = GRIDS[dim][1]
    fields = kernel_grid(noise, shape, origin, step, 2).reshape(len(COMPONENTS[dim]), -1)
    coordinates = grid_coordinates(shape, origin, step)
    pairs = {(a, a): 1 + dim + a for a in range(dim)}
    pairs.update({pair: 1 + 2 * dim + i for i, pair in enumerate(itertools.combinations(range(dim), 2))})
    for axis in range(dim):
        keep = np.ones(coordinates[0].size, dtype=bool)
        for octave in range(noise.octaves):
            fraction = np.mod(noise.lacunarity**octave * coordinates[axis], 1.0)
            margin = 2 * 1e-4 * noise.lacunarity**octave
            keep &= (fraction > margin) & (fraction < 1 - margin)
        assert keep.mean() > 0.5
        for h, order, tolerance_relative in ((1e-4, 0, 1e-6), (1e-5, 1, 1e-6)):
            plus, minus = list(origin), list(origin)
            plus[axis] += h
            minus[axis] -= h
            if order == 0:
                difference = (value_grid(noise, shape, plus, step) - value_grid(noise, shape, minus, step)) / (2 * h)
                checks = [(difference.ravel(), fields[1 + axis])]
            else:
                up = kernel_grid(noise, shape, plus, step, 1).reshape(1 + dim, -1)
                down = kernel_grid(noise, shape, minus, step, 1).reshape(1 + dim, -1)
                difference = (up - down) / (2 * h)
                checks = [(difference[1 + b], fields[pairs[tuple(sorted((axis, b)))]]) for b in range(dim)]
            for estimate, analytic in checks:
                scale = np.abs(analytic).max()
                error = np.abs(estimate - analytic)[keep].max()
                assert error <= tolerance_relative * scale, (axis, order, error, scale)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("variant", ["original", "improved"])
def test_periodic_rows(queue, variant, dtype):
    """With a period, the wrap rows (unpaired corners) and every other row against the formula,
    and the fields repeat after one period (to rounding of the shifted coordinates)."""
    period = (5, 7, 3)
    noise = make_noise(variant, dtype, period=period)
    for dim in (1, 2, 3):
        shape, origin, step = GRIDS[dim][1]
        fields = kernel_grid(noise, shape, origin, step, 2)
        expected = analytic_fields(noise, grid_coordinates(shape, origin, step), 2)
        assert_close_per_component(fields, expected, tolerance(dtype), f"{dim}D periodic")
        shifted = [o + p for o, p in zip(origin, period)]
        again = kernel_grid(noise, shape, shifted, step, 2)
        assert_close_per_component(again, expected, 1e-9 if dtype == "float64" else 1e-4, f"{dim}D shifted")


@pytest.mark.parametrize("dtype", DTYPES)
def test_tiles_are_bitwise_the_whole_grid(queue, dtype):
    """A region launched alone gives bitwise the matching part of the whole grid's fields."""
    noise = make_noise("improved", dtype, period=(5, 7, 3))
    for dim in (1, 2, 3):
        shape, origin, step = GRIDS[dim][0]
        whole = kernel_grid(noise, shape, origin, step, 2)
        start = tuple(s // 3 for s in shape)
        size = tuple(max(1, s // 2) for s in shape)
        region = Region(start, size)
        part = kernel_grid(noise, shape, origin, step, 2, region)
        assert np.array_equal(part, whole[(slice(None),) + region.slices])


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("variant", ["original", "improved"])
def test_far_grid_origins(queue, variant, dtype):
    """Origins a million cells and 2**31 cells out: the host's float64 split keeps the kernels'
    arithmetic that of small fractions."""
    noise = make_noise(variant, dtype, fractal="turbulence3")
    for dim, far in itertools.product((1, 2, 3), (1.0e6 + 0.37, 2.0**31 + 0.37)):
        shape, origin, step = GRIDS[dim][0]
        origin = tuple(far + o for o in origin)
        fields = kernel_grid(noise, shape, origin, step, 2)
        expected = analytic_fields(noise, grid_coordinates(shape, origin, step), 2)
        assert_close_per_component(fields, expected, tolerance(dtype), f"{dim}D far {far}", noise)


@pytest.mark.parametrize("variant", VARIANTS)
def test_lattice_points_give_the_corner_gradient(queue, variant):
    """At a lattice point a single octave is 0 and its gradient is the corner's gradient vector
    (noise.c's G entry, or the edge vector), looked up here from the tables."""
    noise = pn.Noise(variant, dtype="float64", impl="runs")
    for dim in (1, 2, 3):
        shape = {1: (260,), 2: (4, 260), 3: (3, 3, 260)}[dim]
        origin = (-7.0, 3.0, 250.0)[:dim]
        fields = kernel_grid(noise, shape, origin, (1.0,) * dim, 1).reshape(1 + dim, -1)
        corners = np.stack([np.mod(c, 256).astype(np.int64) for c in grid_coordinates(shape, origin, (1.0,) * dim)],
                           axis=1)
        assert np.all(fields[0] == 0.0)
        assert np.array_equal(fields[1:].T, corner_gradients(noise, corners))


@pytest.mark.parametrize("dtype", DTYPES)
def test_each_order_has_its_own_work_group_in_its_build_options_and_launches(queue, dtype):
    """Order d's program is built with RUN_LOCAL_GROUP = local_group_for(d), whose chunk arrays
    fit the device's local memory (order 2 in float64 does not at the value group on PoCL),
    DERIVATIVES defined once (by the build options), and its grids launch in those groups."""
    noise = pn.Noise("improved", dtype=dtype, impl="runs", device=queue)
    local_memory = queue.device.local_mem_size
    itemsize = np.dtype(dtype).itemsize
    for derivatives in (0, 1, 2):
        engine = noise.engine.at_order(derivatives)
        group = engine.local_group_for(derivatives)
        defines = engine.program.options.defines()
        assert f"-DRUN_LOCAL_GROUP={group}" in defines
        assert [d for d in defines if d.startswith("-DDERIVATIVES=")] == [f"-DDERIVATIVES={derivatives}"]
        local_sizes = []
        launch = engine.launch
        engine.launch = lambda name, global_size, local_size=None, /, **args: (
            local_sizes.append(local_size), launch(name, global_size, local_size, **args))[1]
        try:
            kernel_grid(noise, (8, 64, 300), (0.5, 0.25, 0.125), (0.05, 0.3, 0.3), derivatives)
        finally:
            del engine.launch
        # the launch's groups: this order's size, within the local memory of its chunk arrays
        assert np.prod(local_sizes[0]) == min(group or RUN_GROUP, 2 * 64 * 8)
        assert np.prod(local_sizes[0]) * RUN_CHUNK * chunk_arrays("edges", derivatives) * itemsize <= local_memory
    if dtype == "float64" and local_memory < 3 * 2**20:  # PoCL's 2 MiB: order 2 needs a smaller group
        assert noise.engine.local_group_for(2) < noise.engine.local_group


def test_orders_outside_0_to_2_are_refused(queue):
    noise = pn.Noise(impl="runs", device=queue)
    with pytest.raises(ValueError, match="derivatives"):
        noise.grid((4, 4), derivatives=3)


# --- point sets --------------------------------------------------------------------------------


def points_with_derivatives(noise: pn.Noise, points: np.ndarray, derivatives: int) -> np.ndarray:
    """``noise.at(points, derivatives=derivatives)``: (components, N)."""
    return noise.at(np.asarray(points, dtype=np.float64), derivatives=derivatives)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("variant", VARIANTS)
def test_points_against_the_analytic_formula_and_the_grids(queue, variant, dtype):
    """2,000 points a dimension (near the origin, and a million cells out) against the formula;
    the value bitwise that of ``at``; at a grid's coordinates, bitwise the grid's fields."""
    noise = make_noise(variant, dtype, period=(6, 5, 4) if variant == "original" else None)
    rng = np.random.default_rng(7)
    for dim in (1, 2, 3):
        points = np.concatenate([rng.uniform(-20, 20, (1000, dim)), 1.0e6 + rng.uniform(-20, 20, (1000, dim))])
        fields = points_with_derivatives(noise, points, 2)
        assert np.array_equal(fields[0], noise.at(points))
        assert np.array_equal(points_with_derivatives(noise, points, 1), fields[: 1 + dim])
        expected = analytic_fields(noise, list(points.T), 2)
        assert_close_per_component(fields, expected, tolerance(dtype), f"{dim}D points")
        shape, origin, step = GRIDS[dim][1]
        on_grid = points_with_derivatives(noise, np.stack(grid_coordinates(shape, origin, step), axis=1), 2)
        assert np.array_equal(on_grid, kernel_grid(noise, shape, origin, step, 2).reshape(on_grid.shape))
