"""Point sets split in the kernel: the same bits as the grids and as the host split, whatever the
input's dtype, layout, residence or chunking; refusals that name the parameter."""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array
import pytest

import pyperlin_cl as pn
from pyperlin_cl.engine import GRID_IMPLS
from pyperlin_cl.engine.points import BLOCK_GROUP
from pyperlin_cl.engine.device import is_simulator
from pyperlin_cl.engine.program import CPU_POINTS_BLOCK
from pyperlin_cl.variants import ALL_VARIANTS

OCTAVES = {"single": dict(octaves=1), "fbm3": dict(octaves=3, lacunarity=2.0, gain=0.5)}
# dyadic origins and steps: every grid coordinate is exact in float32 too
GRIDS = {
    1: dict(shape=(70,), origin=(-9.375,), step=(0.28125,)),
    2: dict(shape=(6, 11), origin=(1.5, -2.25), step=(0.40625, 0.65625)),
    3: dict(shape=(3, 4, 9), origin=(0.25, -1.75, 2.125), step=(0.53125, 0.84375, 0.71875)),
}
PERIODS = [None, (4, 3, 5)]


def make(queue, impl="direct", variant="improved", dtype="float32", octaves="single", **kwargs) -> pn.Noise:
    if dtype == "float64" and not pn.describe(queue.device).fp64:
        pytest.fail("this device has no fp64; select one with PYOPENCL_CTX")
    return pn.Noise(variant, dtype=dtype, impl=impl, device=queue, **OCTAVES[octaves], **kwargs)


def bits(values) -> np.ndarray:
    values = values.get() if isinstance(values, cl_array.Array) else np.asarray(values)
    return values.view(np.uint32 if values.dtype == np.float32 else np.uint64)


def host_split(noise: pn.Noise, points) -> np.ndarray:
    """``noise.at(points)`` through the host split (as on a device without float64)."""
    noise.engine.point_sets.in_kernel = False
    try:
        return noise.at(points)
    finally:
        noise.engine.point_sets.in_kernel = True


def test_cpu_devices_take_blocks_of_points(queue):
    """One launch per point set; on CPU devices a work-item takes a block of points (one on
    GPUs and simulators)."""
    noise = make(queue)
    block = noise.engine.options.points_block
    cpu = queue.device.type & cl.device_type.CPU and not is_simulator(queue.device)
    assert block == (CPU_POINTS_BLOCK if cpu else 1)
    for dim in (1, 2, 3):
        with noise.record_events() as events:
            noise.at(np.zeros((10, dim)))
        assert len(events) == 1, dim


def grid_points(dim: int) -> np.ndarray:
    grid = GRIDS[dim]
    axes = [o + s * np.arange(n) for o, s, n in zip(grid["origin"], grid["step"], reversed(grid["shape"]))]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")  # [z][y][x]
    return np.stack([m.ravel() for m in reversed(mesh)], axis=1)


@pytest.mark.parametrize("octaves", sorted(OCTAVES))
@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_at_equals_grid_bitwise(queue, impl, variant, dtype, octaves):
    for period in PERIODS:
        noise = make(queue, impl, variant, dtype, octaves, period=period)
        assert noise.engine.point_sets.in_kernel, "PoCL's CPU device has float64: points split in the kernel"
        for dim in (1, 2, 3):
            expected = bits(noise.grid(**GRIDS[dim]).ravel())
            points = grid_points(dim)
            for inputs in (points, points.astype(np.float32)):
                assert np.array_equal(bits(noise.at(inputs)), expected), (period, dim, inputs.dtype)
                assert np.array_equal(bits(host_split(noise, inputs)), expected), (period, dim, inputs.dtype)


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_kernel_split_equals_host_split_far_and_near(queue, impl):
    """Random points at every scale: float32 keeps its precision far out (the split is in
    float64), and past 2**51 the host evaluates the chunk the kernel flags."""
    rng = np.random.default_rng(5)
    noise = make(queue, impl, octaves="fbm3")
    for dim in (1, 2, 3):
        scale = 10.0 ** rng.uniform(-2, 15, size=(300, dim))
        points = rng.uniform(-1, 1, size=(300, dim)) * scale
        points[7] = -0.0
        points[11, 0] = 2.0**52 + 2.0
        for inputs in (points, points.astype(np.float32)):
            expected = bits(host_split(noise, inputs))
            assert np.array_equal(bits(noise.at(inputs)), expected), (dim, inputs.dtype)


def strided_layouts(points: np.ndarray):
    """The same points in layouts numpy gives: Fortran order, a row step, columns of a wider
    array, float32, a broadcast row."""
    n, dim = points.shape
    yield "fortran", np.asfortranarray(points), points
    wide = np.zeros((2 * n, dim + 2))
    wide[::2, 1:dim + 1] = points
    yield "row step and columns", wide[::2, 1:dim + 1], points
    yield "float32 transposed", points.astype(np.float32).T.copy().T, points.astype(np.float32)
    yield "broadcast", np.broadcast_to(points[:1], points.shape), np.repeat(points[:1], n, axis=0)


@pytest.mark.parametrize("dim", [1, 2, 3, 4])
def test_strided_inputs(queue, dim):
    noise = make(queue, octaves="fbm3")
    points = np.random.default_rng(2).uniform(-50, 50, size=(200, dim))
    for name, layout, contiguous in strided_layouts(points):
        assert not layout.flags.c_contiguous or name == "broadcast" or dim == 1
        expected = bits(host_split(noise, np.ascontiguousarray(contiguous)))
        assert np.array_equal(bits(noise.at(layout)), expected), name


@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_device_inputs_and_outputs(queue, dtype):
    noise = make(queue, dtype=dtype, octaves="fbm3")
    points = np.random.default_rng(4).uniform(-30, 30, size=(257, 3))
    expected = bits(noise.at(points))
    for in_dtype in (np.float32, np.float64):
        host = points.astype(in_dtype)
        expected_in = bits(noise.at(host))
        device = cl_array.to_device(queue, host)
        result = noise.at(device)
        assert isinstance(result, cl_array.Array) and result.dtype == noise.dtype
        assert np.array_equal(bits(result), expected_in)
        # a strided device view: the first 3 of 5 columns
        wide = np.zeros((len(host), 5), dtype=in_dtype)
        wide[:, 1:4] = host
        view = cl_array.to_device(queue, wide)[:, 1:4]
        assert not view.flags.c_contiguous
        assert np.array_equal(bits(noise.at(view)), expected_in)
        # out= numpy and out= device (with an offset inside a larger array)
        host_out = np.empty(len(host), dtype=noise.dtype)
        assert noise.at(device, out=host_out) is host_out and np.array_equal(bits(host_out), expected_in)
        block = cl_array.zeros(queue, (2, len(host)), noise.dtype)
        assert noise.at(host, out=block[1]).offset == block[1].offset
        assert np.array_equal(bits(block.get()[1]), expected_in)
    assert np.array_equal(bits(noise.at(points)), expected)


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_chunking_is_invisible(queue, impl):
    rng = np.random.default_rng(9)
    points = rng.uniform(-40, 40, size=(301, 3))
    points[150] = (3e15, 1.0, 2.0)  # one chunk falls back to the host split
    whole = make(queue, impl, octaves="fbm3")
    expected = bits(host_split(whole, points))
    assert np.array_equal(bits(whole.at(points)), expected)
    for tile in (40, 136, 1000):
        tiny = make(queue, impl, octaves="fbm3", max_tile_bytes=tile)
        assert tiny.engine.point_sets.chunk(3, 8) < len(points)
        assert np.array_equal(bits(tiny.at(points)), expected), tile
        assert np.array_equal(bits(tiny.at(points.astype(np.float32))), bits(whole.at(points.astype(np.float32))))
        assert np.array_equal(bits(host_split(tiny, points)), expected), tile
        out = cl_array.empty(queue, len(points), np.float32)
        assert np.array_equal(bits(tiny.at(points, out=out)), expected), tile


@pytest.mark.parametrize("dim", [1, 2, 3, 4])
def test_partial_blocks_and_groups_are_invisible(queue, dim):
    """Point counts that fill no whole block of a work-item, nor a whole group of blocks: the
    same bits as the host split, for host and device points (one far point flags its tile)."""
    noise = make(queue, octaves="fbm3")
    rng = np.random.default_rng(3)
    block = noise.engine.options.points_block * BLOCK_GROUP
    for count in (1, noise.engine.options.points_block - 1, block - 1, 2 * block + 3):
        points = rng.uniform(-60, 60, size=(count, dim))
        expected = bits(host_split(noise, points))
        assert np.array_equal(bits(noise.at(points)), expected), count
        device = cl_array.to_device(queue, points.astype(np.float32))
        assert np.array_equal(bits(noise.at(device)), bits(host_split(noise, points.astype(np.float32)))), count
    far = rng.uniform(-60, 60, size=(block + 5, dim))
    far[block + 2, 0] = 2.0**53 + 6.0
    assert np.array_equal(bits(noise.at(far)), bits(host_split(noise, far)))


def test_particles_advected_on_the_device_match_the_host_loop(queue):
    """Positions (3, N) on the device, read by at() as the (N, 3) transposed view; velocities
    written by at() straight into rows of a device array: nothing leaves the device."""
    fields = [make(queue, seed=s, octaves="fbm3") for s in (1, 2, 3)]
    start = np.random.default_rng(0).uniform(-5, 5, size=(3, 10_000)).astype(np.float32)
    dt = np.float32(0.05)
    host = start.copy()
    velocity = np.empty_like(host)
    device = cl_array.to_device(queue, start)
    device_velocity = cl_array.empty_like(device)
    for _ in range(20):
        for axis, field in enumerate(fields):
            field.at(host.T, out=velocity[axis])
            field.at(device.T, out=device_velocity[axis])
        velocity *= dt
        host += velocity
        device_velocity *= dt
        device += device_velocity
    assert np.abs(host - start).max() > 0.1, "the particles moved"
    assert np.array_equal(bits(device), bits(host))


def test_the_readme_curl_loop_on_the_device_matches_the_host_loop(queue):
    """Particles (x, y, z, t) as rows of a (4, N) device array; the 3D velocity of curl noise at
    the (N, 4) transposed view (time as w), written into a (3, N) device array; Euler steps on the
    device equal the same steps on numpy arrays bit for bit."""
    curl = pn.CurlNoise("improved", seed=7, octaves=3, period=8, device=queue)   # test_curl_fused's 4D build
    start = np.random.default_rng(0).uniform(-5, 5, size=(4, 10_000)).astype(np.float32)
    start[3] = 0
    dt = np.float32(0.02)
    host = start.copy()
    particles = cl_array.to_device(queue, start)
    velocity = cl_array.empty(queue, (3, 10_000), np.float32)
    for step in range(5):
        host[:3] += dt * curl.at(host.T)
        host[3] = np.float32((step + 1) * dt)
        curl.at(particles.T, out=velocity)
        particles[:3] += dt * velocity
        particles[3].fill(np.float32((step + 1) * dt))
    assert np.abs(host[:3] - start[:3]).max() > 0.01, "the particles moved"
    assert np.array_equal(bits(particles), bits(host))


def check_error(call, name: str, kind=(ValueError, TypeError)):
    with pytest.raises(kind) as caught:
        call()
    assert name in str(caught.value), f"error does not name {name!r}: {caught.value}"


def test_bad_points_and_out(queue):
    noise = make(queue, octaves="fbm3")
    good = np.zeros((4, 3))
    check_error(lambda: noise.at(np.zeros((4, 5))), "points")
    check_error(lambda: noise.at(np.zeros(4)), "points")
    check_error(lambda: noise.at(np.array([["a", "b"]])), "points")
    for bad in (np.nan, np.inf, -np.inf):
        points = good.copy()
        points[2, 1] = bad
        check_error(lambda: noise.at(points), "row 2")
        check_error(lambda: noise.at(points.astype(np.float32)), "points")
        check_error(lambda: noise.at(cl_array.to_device(queue, points)), "points")
    check_error(lambda: noise.at([[1e308, 0.0, 0.0]]), "points")
    check_error(lambda: noise.at(good, out=np.empty(4, dtype=np.float64)), "out")
    check_error(lambda: noise.at(good, out=np.empty(5, dtype=np.float32)), "out")
    check_error(lambda: noise.at(good, out=cl_array.empty(queue, 3, np.float32)), "out")
    check_error(lambda: noise.at(good, out=[0.0] * 4), "out")
    check_error(lambda: noise.at(cl_array.to_device(queue, good.astype(np.int32))), "points")
    other_context = cl.Context([queue.device])  # held: Intel's CPU runtime refuses a context only a queue holds
    other = cl.CommandQueue(other_context)
    check_error(lambda: noise.at(cl_array.to_device(other, good)), "points")
    check_error(lambda: noise.at(good, out=cl_array.empty(other, 4, np.float32)), "out")


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_host_memory_is_input_output_and_a_bounded_chunk(queue, dtype):
    """No per-octave host tables and no copy of the points: a call's host allocations are its
    output and a few bytes (numpy's allocations are traced)."""
    import tracemalloc

    noise = make(queue, octaves="fbm3")
    points = np.random.default_rng(1).uniform(-50, 50, size=(1 << 19, 3)).astype(dtype)
    noise.at(points[:10])
    tracemalloc.start()
    try:
        values = noise.at(points)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < values.nbytes + (256 << 10), f"peak {peak} bytes for an output of {values.nbytes}"
    # the host split (devices without float64) builds its tables per chunk only
    small = make(queue, octaves="fbm3", max_tile_bytes=1 << 20)
    small.engine.point_sets.in_kernel = False
    tracemalloc.start()
    try:
        small.at(points)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < values.nbytes + 4 * small.max_tile_bytes, peak  # a float64 copy of the points: 12 MiB


@pytest.mark.parametrize("impl, fractal", [("direct", "fbm"), ("direct", "ridged"), ("runs", "ridged")])
@pytest.mark.parametrize("derivatives", [1, 2])
def test_derivatives_in_blocks_equal_host_split(queue, derivatives, impl, fractal):
    """With derivatives the blocked kernels store every component as the host split's points
    kernel does (component-major over the call's points), across partial blocks; the ridged
    sum's chain (its previous octave's jet per point) included."""
    noise = make(queue, impl, octaves="fbm3", fractal=fractal)
    rng = np.random.default_rng(8)
    for dim in (2, 3):
        points = rng.uniform(-60, 60, size=(2 * noise.engine.options.points_block * BLOCK_GROUP + 7, dim))
        kernel = noise.at(points, derivatives=derivatives)
        point_sets = noise.engine.at_order(derivatives).point_sets
        point_sets.in_kernel = False
        try:
            host = noise.at(points, derivatives=derivatives)
        finally:
            point_sets.in_kernel = True
        components = 1 + dim + (dim * (dim + 1) // 2 if derivatives == 2 else 0)  # value, gradient, Hessian
        assert kernel.shape == host.shape == (components, len(points))
        assert np.array_equal(bits(kernel), bits(host)), dim


@pytest.mark.parametrize("derivatives", [0, 1])
def test_one_point_per_work_item_gives_the_same_bits(queue, monkeypatch, derivatives):
    """The split kernels built with one point per work-item (what GPUs run) give the bits of
    the blocked kernels (what CPUs run), in every dimension."""
    import pyperlin_cl.engine.base as engine_base

    blocked = make(queue, "runs", octaves="fbm3")
    monkeypatch.setattr(engine_base, "points_block", lambda device: 1)
    single = make(queue, "runs", octaves="fbm3")
    assert single.engine.options.points_block == 1
    rng = np.random.default_rng(12)
    for dim in (1, 2, 3, 4):
        points = rng.uniform(-60, 60, size=(3 * CPU_POINTS_BLOCK + 5, dim))
        for inputs in (points, points.astype(np.float32)):
            assert np.array_equal(bits(single.at(inputs, derivatives=derivatives)),
                                  bits(blocked.at(inputs, derivatives=derivatives))), (dim, inputs.dtype)


def awkward_float32(rng, count: int, dim: int) -> np.ndarray:
    """float32 coordinates where a float32 split could go wrong: every scale from subnormal to
    past 2**22, signed zeros, integers and their float32 neighbours, halves."""
    scale = np.float32(10.0) ** rng.uniform(-44, 7.5, size=(count, dim)).astype(np.float32)
    points = (rng.uniform(-1, 1, size=(count, dim)) * scale).astype(np.float32)
    integers = rng.integers(-300, 300, size=(count // 4, dim)).astype(np.float32)
    points[: count // 4] = integers
    points[count // 4: count // 2] = np.nextafter(integers, np.float32(np.inf))
    points[count // 2: 3 * count // 4] = np.nextafter(integers, np.float32(-np.inf))
    points[3 * count // 4: 3 * count // 4 + 8] = -0.0
    points[3 * count // 4 + 8: 3 * count // 4 + 16] = np.float32(2.0**22) - np.float32(0.5)
    points[3 * count // 4 + 16: 3 * count // 4 + 24] = np.float32(-1e-45)
    return points


@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("variant", ALL_VARIANTS, ids=lambda v: v.name)
def test_float32_split_gives_the_float64_splits_bits(queue, impl, variant):
    """float32 points split in float32 (-D SPLIT_FLOAT32=1: no period, power-of-two frequencies)
    give the bits of the same points widened to float64 (the float64 kernel); what that split
    cannot do exactly (a scaled coordinate past 2**22) goes to the float64 kernel, host and
    device points alike."""
    rng = np.random.default_rng(21)
    for settings in (dict(octaves=1), dict(octaves=3, lacunarity=2.0, fractal="turbulence"),
                     dict(octaves=3, lacunarity=4.0, fractal="ridged")):
        noise = pn.Noise(variant, impl=impl, device=queue, **settings)
        assert noise.engine.point_sets.splits_float32
        for dim in (1, 2, 3):
            points = awkward_float32(rng, 4 * CPU_POINTS_BLOCK * BLOCK_GROUP + 9, dim)
            expected = bits(noise.at(points.astype(np.float64)))
            assert np.array_equal(bits(noise.at(points)), expected), (settings, dim)
            assert np.array_equal(bits(noise.at(cl_array.to_device(queue, points))), expected), (settings, dim)
            near = points[np.abs(points).max(axis=1) < 2.0**18]  # no chunk needs the float64 kernel
            assert np.array_equal(bits(noise.at(near)), bits(noise.at(near.astype(np.float64)))), (settings, dim)


@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("derivatives", [1, 2])
def test_float32_split_keeps_the_derivatives_bits(queue, impl, derivatives):
    """With derivatives too, float32 points split in float32 give every component's bits of the
    same points widened to float64, fBm and ridged sums alike."""
    rng = np.random.default_rng(22)
    for settings in (dict(octaves=1), dict(octaves=3, lacunarity=2.0, fractal="ridged")):
        noise = pn.Noise(impl=impl, device=queue, **settings)
        assert noise.engine.at_order(derivatives).point_sets.splits_float32
        for dim in (1, 2, 3):
            points = awkward_float32(rng, 2 * CPU_POINTS_BLOCK * BLOCK_GROUP + 9, dim)
            expected = bits(noise.at(points.astype(np.float64), derivatives=derivatives))
            assert np.array_equal(bits(noise.at(points, derivatives=derivatives)), expected), (settings, dim)


def test_float32_split_only_where_it_is_exact(queue):
    """Float64 output, a period and a lacunarity that is not a power of two keep the float64 split."""
    def splits_float32(**settings) -> bool:
        return pn.Noise(device=queue, **settings).engine.point_sets.splits_float32
    assert splits_float32(octaves=4) and splits_float32(octaves=1, lacunarity=1.7)
    assert splits_float32(octaves=1, period=256)  # wraps at 256 as without a period
    assert not splits_float32(octaves=4, dtype="float64")
    assert not splits_float32(octaves=1, period=32)
    assert not splits_float32(octaves=3, lacunarity=1.7)
    assert not splits_float32(octaves=3, lacunarity=0.5)
