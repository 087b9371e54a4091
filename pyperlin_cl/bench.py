"""``pyperlin-cl bench``: throughput of every grid kernel, beside peer libraries and machine limits.

One run measures, on the chosen device:

* per case (dimension, octaves, variant, dtype, periodic or not, kernel implementation):
  kernel-only time from OpenCL event profiling, end-to-end ``grid(out=...)`` into a reused
  array, end-to-end ``grid()`` into a fresh one, and the program build time (cold, after
  :func:`~pyperlin_cl.program.clear_program_cache`, and cached); a warm-up, then the median,
  min and max of ``--repeat`` runs, in Msamples/s;
* the first grid of a machine's first run, in a child process with empty compiler caches,
  beside the floor the compiler sets: a one-line kernel's first build and launch there;
* side by side on the 3D grid: improved float32, original float32 and improved float64,
  calls alternating, for ratios that a shared machine's busy spells do not skew;
* peers on the same grid spacing (each optional: the ``bench`` extra installs them):
  ``noise`` (``pnoise*`` in a Python loop, on a subgrid), ``pyfastnoiselite``
  (``gen_from_coords``, on a slab), ``vnoise`` (vectorised numpy, on a subgrid);
* limits: a store-only kernel, numpy ``fill`` into warm and fresh memory, and a compute
  roofline from the counted operations of each case and the measured FMA rate.

Output: a markdown table on stdout, a JSON file and a PNG plot.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import sys
import time
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Callable

import numpy as np
import pyopencl as cl

from .device import resolve_queue, supports_fp64
from .noise import Noise
from .program import GRID_IMPLS, clear_program_cache, kernel_source
from .runs import RUN_CHUNK, coherent_octaves
from .variants import ALL_VARIANTS, Variant

#: Samples per axis of each dimension's grid (the issue's cases: 256^3, 4096^2, 2^24).
FULL_SHAPES = {3: (256, 256, 256), 2: (4096, 4096), 1: (2**24,)}
#: Lattice cells spanned by each axis of every benchmark grid.
CELLS_PER_AXIS = 32
PERIOD_CELLS = 32
OCTAVE_CHOICES = (1, 4, 8)

# Counted operations (FMA-unit slots: an add, multiply or fused multiply-add is one) of the
# kernels in kernels/direct.cl and kernels/runs.cl, per sample and octave. Table loads are not
# counted, so the roofline is optimistic for sparse octaves, where gathers dominate.
DIRECT_OPS = {1: 12, 2: 30, 3: 56}          # fades, corner dots, lerps, accumulate
RUNS_SAMPLE_OPS = 9                          # fade (5), two linear parts and the blend (3), accumulate
RUNS_PLANE_OPS = {1: 1, 2: 8, 3: 24}         # per lattice plane of a row: gradient conversions and products
RUNS_CELL_OPS = 2                            # per cell, from its two planes: two differences
SPLIT_OPS_1D = 10                            # 1D grids: the float64 split of a sample (grid1_split)


@dataclass
class Timing:
    """Seconds of the repeated runs; rates in Msamples/s."""

    seconds: list[float]
    samples: int

    @property
    def median_s(self) -> float:
        return statistics.median(self.seconds)

    def rates(self) -> dict:
        return {"median": self.samples / self.median_s / 1e6, "min": self.samples / max(self.seconds) / 1e6,
                "max": self.samples / min(self.seconds) / 1e6, "median_s": self.median_s}


@dataclass
class Case:
    dim: int
    octaves: int
    variant: str
    dtype: str
    periodic: bool
    impl: str
    shape: tuple[int, ...] = ()
    results: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        period = " periodic" if self.periodic else ""
        return f"{self.dim}D {self.variant} {self.dtype} {self.octaves}oct{period} {self.impl}"


def repeat(run: Callable[[], float], repeats: int, warmup: int = 1) -> list[float]:
    """Call ``run`` (which returns its own duration in seconds) warmup + repeats times."""
    for _ in range(warmup):
        run()
    return [run() for _ in range(repeats)]


def interleaved(runs: dict[str, Callable[[], float]], repeats: int, warmup: int = 1) -> dict[str, list[float]]:
    """Like :func:`repeat` for several measurements at once, in rounds that call each in
    turn: a busy spell of a machine shared with other jobs then falls on all of them alike,
    instead of on every run of one (which made a kernel-only median come out below the
    end-to-end one, though the latter includes the kernel)."""
    for _ in range(warmup):
        for run in runs.values():
            run()
    seconds: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, run in runs.items():
            seconds[name].append(run())
    return seconds


def process_cpu_seconds() -> float:
    """User + system CPU time of this process (PoCL's CPU device runs its threads here)."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def wall(function: Callable[[], object]) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


# --- the machine ---------------------------------------------------------------------------


def machine_info(queue: cl.CommandQueue) -> dict:
    """Device, platform (PoCL version), CPU model and thread counts of this run."""
    device = queue.device
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    packages = {}
    for name in ("pyopencl", "pocl-binary-distribution", "numpy"):
        try:
            packages[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            packages[name] = None
    return {
        "device": device.name.strip(), "device_is_cpu": is_cpu_device(queue), "platform": device.platform.name.strip(),
        "platform_version": device.platform.version.strip(), "driver_version": device.driver_version.strip(),
        "compute_units": int(device.max_compute_units), "cpu_model": cpu, "cpu_threads": os.cpu_count(),
        "python": platform.python_version(), "packages": packages,
        "time": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
    }


def grid_spacing(shape: tuple[int, ...]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """origin and step (x, y, z order) spanning CELLS_PER_AXIS cells on every axis.

    The step 32/(n-1) is not a power of two, so no octave lands on lattice points only.
    """
    sizes_xyz = tuple(reversed(shape))
    return tuple(0.0 for _ in sizes_xyz), tuple(CELLS_PER_AXIS / (n - 1) for n in sizes_xyz)


# --- our kernels ---------------------------------------------------------------------------


def measure_case(case: Case, queue: cl.CommandQueue, repeats: int) -> None:
    """Fill ``case.results`` with build times and kernel-only / end-to-end timings."""
    shape = case.shape
    samples = int(np.prod(shape))
    origin, step = grid_spacing(shape)
    kwargs = dict(octaves=case.octaves, dtype=case.dtype, impl=case.impl, device=queue,
                  period=PERIOD_CELLS if case.periodic else None)
    clear_program_cache()
    build_cold = wall(lambda: Noise(case.variant, **kwargs))
    start = time.perf_counter()
    noise = Noise(case.variant, **kwargs)
    build_cached = time.perf_counter() - start
    first_grid = wall(lambda: noise.grid((8,) * case.dim, origin=origin, step=step))

    out = np.empty(shape, dtype=noise.dtype)
    runs = {"kernel": lambda: kernel_seconds(noise, out, origin, step),
            "reused": lambda: wall(lambda: noise.grid(shape, origin=origin, step=step, out=out)),
            "fresh": lambda: wall(lambda: noise.grid(shape, origin=origin, step=step))}
    # CPU time of one whole-grid launch into a device buffer (with its small per-tile table
    # preparation on the host; 1D grids only where the kernel splits them, since per-sample
    # host tables are not small).
    region = tuple(slice(0, n) for n in shape)
    nbytes = samples * noise.dtype.itemsize
    small_preparation = case.dim > 1 or noise._splits_in_kernel(origin[0], step[0], 0, shape[0])
    if is_cpu_device(queue) and small_preparation and nbytes <= noise.max_tile_bytes:
        scratch = cl.Buffer(queue.context, cl.mem_flags.READ_WRITE, nbytes)

        def kernel_cpu() -> float:
            start = process_cpu_seconds()
            noise._run_grid(scratch, region, origin, step).wait()
            return process_cpu_seconds() - start

        runs["cpu"] = kernel_cpu
    seconds = interleaved(runs, repeats)
    cpu_seconds = seconds.get("cpu", [])
    kernel, reused, fresh = (Timing(seconds[name], samples) for name in ("kernel", "reused", "fresh"))
    case.results = {
        "build_cold_s": build_cold, "build_cached_s": build_cached, "first_small_grid_s": first_grid,
        "kernel": kernel.rates(), "e2e_reused": reused.rates(), "e2e_fresh": fresh.rates(),
        "kernel_cpu_time": cpu_time_rate(samples, cpu_seconds, queue) if cpu_seconds else None,
        "ops_per_sample": counted_ops(case, step[0]),
    }


def kernel_seconds(noise: Noise, out: np.ndarray, origin, step) -> float:
    """Kernel-only seconds of one grid into ``out``: the OpenCL profiling times of its
    launches (every tile), on a queue with profiling enabled."""
    events: list[cl.Event] = []
    noise._fill_host(out, (0,) * out.ndim, origin, step, events)
    return sum((e.profile.end - e.profile.start) * 1e-9 for e in events)


#: The side-by-side comparison: what the targets compare with improved float32.
SIDE_BY_SIDE = (("improved", "float32"), ("original", "float32"), ("improved", "float64"))


def measure_side_by_side(queue: cl.CommandQueue, shape: tuple[int, ...], octave_counts: list[int],
                         repeats: int) -> dict:
    """Kernel-only rates of improved float32, original float32 and improved float64 on one
    grid (default implementation), their calls alternating round by round: ratios that a
    busy spell of a shared machine, falling on all three alike, does not skew as it can
    skew cases measured minutes apart."""
    origin, step = grid_spacing(shape)
    result = {}
    for octaves in octave_counts:
        noises = {f"{variant} {dtype}": Noise(variant, octaves=octaves, dtype=dtype, device=queue)
                  for variant, dtype in SIDE_BY_SIDE if dtype == "float32" or supports_fp64(queue.device)}
        outs = {label: np.empty(shape, dtype=n.dtype) for label, n in noises.items()}
        seconds = interleaved({label: (lambda n=n, out=outs[label]: kernel_seconds(n, out, origin, step))
                               for label, n in noises.items()}, max(repeats, 5))
        rates = {label: Timing(t, int(np.prod(shape))).rates() for label, t in seconds.items()}
        base = rates["improved float32"]["median_s"]
        result[str(octaves)] = {label: {**r, "slower_than_improved_float32": r["median_s"] / base}
                                for label, r in rates.items()}
    return result


def is_cpu_device(queue: cl.CommandQueue) -> bool:
    return bool(queue.device.type & cl.device_type.CPU)


def cpu_time_rate(samples: int, cpu_seconds: list[float], queue: cl.CommandQueue) -> dict:
    """Ms/s the kernel would reach with all compute units to itself: samples over its CPU
    time spread on the device's threads. Robust to other jobs sharing the cores, though
    hyper-threads and caches shared with them still cost something."""
    threads = int(queue.device.max_compute_units)
    return {"median": samples * threads / statistics.median(cpu_seconds) / 1e6, "threads": threads}


def counted_ops(case: Case, step_x: float) -> float:
    """Counted FMA-unit operations per sample of ``case`` (see the constants above)."""
    plane = RUNS_PLANE_OPS[case.dim]
    if case.dim == 1:  # grid1_split: the float64 split and each sample's cell from its two planes
        per_sample = DIRECT_OPS[1] if case.impl == "direct" else RUNS_SAMPLE_OPS + 2 * plane + RUNS_CELL_OPS
        return (SPLIT_OPS_1D + per_sample) * case.octaves
    if case.impl == "direct":
        return DIRECT_OPS[case.dim] * case.octaves
    mask = coherent_octaves(step_x, 2.0, case.octaves)
    row_chunk = min(case.shape[-1], RUN_CHUNK)
    ops = 0.0
    for octave in range(case.octaves):
        if (mask >> octave) & 1:  # per segment: the cell's two planes
            cells_per_sample = abs(step_x) * 2.0**octave
            ops += RUNS_SAMPLE_OPS + (2 * plane + RUNS_CELL_OPS) * min(1.0, cells_per_sample)
        else:  # the row's table of 256 planes, then each sample's cell from it
            ops += RUNS_SAMPLE_OPS + plane * 256 / row_chunk + RUNS_CELL_OPS
    return ops


# --- limits ----------------------------------------------------------------------------------


def measure_limits(queue: cl.CommandQueue, dtype: str, samples: int, repeats: int) -> dict:
    """Store-only kernel, numpy fill (warm and fresh) in Gsamples/s; FMA rate in G FMA/s."""
    np_dtype = np.dtype(dtype)
    source, include = kernel_source("limits.cl")
    fma_steps = 128
    program = cl.Program(queue.context, source).build(
        options=[f"-DREAL_DOUBLE={int(np_dtype == np.float64)}", f"-DFMA_STEPS={fma_steps}", *include])
    store = cl.Kernel(program, "store_only")
    store.set_scalar_arg_dtypes([None, np_dtype.type])
    fma = cl.Kernel(program, "fma_peak")
    fma.set_scalar_arg_dtypes([None, np_dtype.type, np_dtype.type])
    buffer = cl.Buffer(queue.context, cl.mem_flags.WRITE_ONLY, samples * np_dtype.itemsize)

    def store_run() -> float:
        event = store(queue, (samples,), None, buffer, np_dtype.type(0.5))
        event.wait()
        return (event.profile.end - event.profile.start) * 1e-9

    fma_items = 1 << 20
    fma_out = cl.Buffer(queue.context, cl.mem_flags.WRITE_ONLY, fma_items * np_dtype.itemsize)

    def fma_run() -> float:
        event = fma(queue, (fma_items,), None, fma_out, np_dtype.type(0.999), np_dtype.type(1e-3))
        event.wait()
        return (event.profile.end - event.profile.start) * 1e-9

    warm = np.empty(samples, dtype=np_dtype)
    warm.fill(0)
    store_s = repeat(store_run, repeats)
    fill_warm = repeat(lambda: wall(lambda: warm.fill(0.5)), repeats)
    fill_fresh = repeat(lambda: wall(lambda: np.empty(samples, dtype=np_dtype).fill(0.5)), repeats)
    fma_s = repeat(fma_run, repeats)
    return {
        "store_kernel_gs": samples / statistics.median(store_s) / 1e9,
        "numpy_fill_warm_gs": samples / statistics.median(fill_warm) / 1e9,
        "numpy_fill_fresh_gs": samples / statistics.median(fill_fresh) / 1e9,
        "fma_rate_g": fma_items * 8 * fma_steps / statistics.median(fma_s) / 1e9,
    }


def measure_overhead(queue: cl.CommandQueue, repeats: int) -> dict:
    """A new Noise's first 32^3 grid (program build included) and the per-call time of later
    32^3 grids into a reused array, per implementation (improved, float32, 1 octave)."""
    shape = (32, 32, 32)
    origin, step = grid_spacing(shape)
    result = {}
    for impl in GRID_IMPLS:
        clear_program_cache()
        out = np.empty(shape, dtype=np.float32)
        start = time.perf_counter()
        noise = Noise("improved", impl=impl, device=queue)
        noise.grid(shape, origin=origin, step=step, out=out)
        first = time.perf_counter() - start
        calls = repeat(lambda: wall(lambda: noise.grid(shape, origin=origin, step=step, out=out)),
                       max(repeats, 20), warmup=3)
        result[impl] = {"first_grid_s": first, "per_call_s": statistics.median(calls),
                        "per_call_min_s": min(calls)}
    return result


#: A child process's script for :func:`measure_first_build`: import, construct, first 32^3 grid.
_FIRST_BUILD_SCRIPT = """
import json, sys, time
start = time.perf_counter()
import pyperlin_cl
imported = time.perf_counter()
noise = pyperlin_cl.Noise("improved", octaves=int(sys.argv[2]), device=sys.argv[1] or None)
built = time.perf_counter()
noise.grid((32, 32, 32), step=1 / 8)
print(json.dumps({"import_s": imported - start, "construct_s": built - imported,
                  "first_grid_s": time.perf_counter() - built}))
"""

#: The same for a one-line kernel: the floor that the OpenCL compiler itself sets for a
#: first build and launch in a fresh process, on the same device.
_FLOOR_BUILD_SCRIPT = """
import json, sys, time
import pyopencl as cl
from pyperlin_cl.device import resolve_queue
queue = resolve_queue(sys.argv[1] or None)
start = time.perf_counter()
program = cl.Program(queue.context, "__kernel void fill(__global float *out) { out[get_global_id(0)] = 0.0f; }").build()
built = time.perf_counter()
out = cl.Buffer(queue.context, cl.mem_flags.WRITE_ONLY, 4 * 32768)
program.fill(queue, (32768,), None, out)
queue.finish()
print(json.dumps({"build_s": built - start, "first_launch_s": time.perf_counter() - built}))
"""


def measure_first_build(device: str | None, octave_counts: list[int]) -> dict:
    """The first grid of a machine's first run: in a child process whose OpenCL compiler
    caches are empty (a fresh PoCL cache directory, pyopencl's and NVIDIA's caches off), the
    seconds to import, to construct an improved float32 Noise, and for its first 32^3 grid
    (where PoCL compiles the kernel for its launch). Later processes find their kernels in
    the caches (the ``build cold`` column). Key ``one_line_kernel``: the same compiler's
    first build and launch of a one-line kernel, the floor of any first grid."""
    import subprocess
    import tempfile

    def child(script: str, *args: str) -> dict:
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, POCL_CACHE_DIR=cache, PYOPENCL_NO_CACHE="1", CUDA_CACHE_DISABLE="1")
            run = subprocess.run([sys.executable, "-c", script, device or "", *args],
                                 capture_output=True, text=True, env=env, timeout=600)
        if run.returncode != 0:
            raise RuntimeError(f"the first-build probe failed: {run.stderr.strip()[-2000:]}")
        return json.loads(run.stdout.strip().splitlines()[-1])

    result = {str(octaves): child(_FIRST_BUILD_SCRIPT, str(octaves)) for octaves in octave_counts}
    result["one_line_kernel"] = child(_FLOOR_BUILD_SCRIPT)
    return result


# --- peers -----------------------------------------------------------------------------------


def _peer_coordinates(shape: tuple[int, ...], limit: int) -> tuple[list[np.ndarray], int]:
    """Per-axis coordinates (x, y, z order) of the leading part of the grid, at most ``limit`` samples."""
    _, step = grid_spacing(shape)
    sizes_xyz = list(reversed(shape))
    while int(np.prod(sizes_xyz)) > limit and len(sizes_xyz) > 1 and sizes_xyz[-1] > 1:
        sizes_xyz[-1] = max(1, sizes_xyz[-1] // 2)
    if int(np.prod(sizes_xyz)) > limit:
        sizes_xyz[0] = limit
    axes = [np.arange(n) * s for n, s in zip(sizes_xyz, step)]
    return axes, int(np.prod(sizes_xyz))


def peer_noise(dim: int, octaves: int, shape, limit: int, repeats: int) -> dict | None:
    """``noise`` (Perlin's improved noise in C, called per sample from Python)."""
    try:
        import noise
    except ImportError:
        return None
    axes, samples = _peer_coordinates(shape, limit)
    function = {1: noise.pnoise1, 2: noise.pnoise2, 3: noise.pnoise3}[dim]
    if dim == 1:
        points = [(x,) for x in axes[0].tolist()]
    elif dim == 2:
        points = [(x, y) for y in axes[1].tolist() for x in axes[0].tolist()]
    else:
        points = [(x, y, z) for z in axes[2].tolist() for y in axes[1].tolist() for x in axes[0].tolist()]

    def run() -> float:
        start = time.perf_counter()
        np.array([function(*p, octaves=octaves) for p in points], dtype=np.float32)
        return time.perf_counter() - start

    return {"samples": samples, **Timing(repeat(run, repeats), samples).rates()}


def peer_pyfastnoiselite(dim: int, octaves: int, shape, limit: int, repeats: int) -> dict | None:
    """``pyfastnoiselite`` Perlin (one thread), bulk ``gen_from_coords`` over the same spacing."""
    if dim == 1:
        return None  # FastNoise Lite has 2D and 3D noise only
    try:
        from pyfastnoiselite.pyfastnoiselite import FastNoiseLite, FractalType, NoiseType
    except ImportError:
        return None
    axes, samples = _peer_coordinates(shape, limit)
    mesh = np.meshgrid(*reversed(axes), indexing="ij")  # C order [z][y]x
    coords = np.ascontiguousarray(np.stack([m.ravel() for m in reversed(mesh)]).astype(np.float32))
    generator = FastNoiseLite()
    generator.noise_type = NoiseType.NoiseType_Perlin
    generator.frequency = 1.0
    if octaves > 1:
        generator.fractal_type = FractalType.FractalType_FBm
        generator.fractal_octaves = octaves
        generator.fractal_lacunarity = 2.0
        generator.fractal_gain = 0.5
    return {"samples": samples, **Timing(repeat(lambda: wall(lambda: generator.gen_from_coords(coords)), repeats),
                                         samples).rates()}


def peer_vnoise(dim: int, octaves: int, shape, limit: int, repeats: int) -> dict | None:
    """``vnoise`` (vectorised numpy improved noise) on a subgrid (``grid_mode``)."""
    try:
        import vnoise
    except ImportError:
        return None
    axes, samples = _peer_coordinates(shape, limit)
    generator = vnoise.Noise()
    if dim == 1:
        run = lambda: generator.noise1(axes[0], octaves=octaves)  # noqa: E731
    elif dim == 2:
        run = lambda: generator.noise2(axes[0], axes[1], octaves=octaves, grid_mode=True)  # noqa: E731
    else:
        run = lambda: generator.noise3(axes[0], axes[1], axes[2], octaves=octaves, grid_mode=True)  # noqa: E731
    return {"samples": samples, **Timing(repeat(lambda: wall(run), repeats), samples).rates()}


PEERS = {"noise": (peer_noise, 20_000), "pyfastnoiselite": (peer_pyfastnoiselite, 1 << 20),
         "vnoise": (peer_vnoise, 1 << 19)}


# --- the run ---------------------------------------------------------------------------------


def select_cases(args) -> list[Case]:
    cases = []
    variants = [Variant.parse(v).name for v in args.variants] if args.variants else [v.name for v in ALL_VARIANTS]
    for dim in args.dims:
        shape = tuple(int(n) for n in (args.shape_3d if dim == 3 else args.shape_2d if dim == 2 else args.shape_1d))
        for octaves in args.octaves:
            for variant in variants:
                for dtype in args.dtypes:
                    for periodic in args.periodic:
                        for impl in args.impls:
                            cases.append(Case(dim, octaves, variant, dtype, periodic == "yes", impl, shape))
    return cases


QUICK = dict(dims=[3], octaves=[1, 4], variants=["improved", "original"], dtypes=["float32", "float64"],
             periodic=["no"], impls=list(GRID_IMPLS), shape_3d=[128, 128, 128], repeat=3)


def quick_filter(case: Case) -> bool:
    """--quick: improved float32 everywhere, the others at 1 octave with the runs kernels."""
    if case.variant == "improved" and case.dtype == "float32":
        return True
    return case.octaves == 1 and case.impl == "runs" and (case.variant == "improved" or case.dtype == "float32")


def standard_filter(case: Case) -> bool:
    """The default set: every 3D variant and dtype (not periodic); periodic, 2D and 1D cases
    for improved float32 (1D at 1 octave: its end-to-end time is the host's lattice split)."""
    if case.dim == 3 and not case.periodic:
        return True
    if case.variant != "improved" or case.dtype != "float32":
        return False
    if case.dim == 1:
        return case.octaves == 1 and not case.periodic
    return case.dim == 3 or not case.periodic


PRESETS = {"quick": quick_filter, "standard": standard_filter, "full": lambda case: True}


def run_benchmark(args) -> dict:
    queue0 = resolve_queue(args.device)
    queue = cl.CommandQueue(queue0.context, queue0.device, properties=cl.command_queue_properties.PROFILING_ENABLE)
    info = machine_info(queue)
    cases = [c for c in select_cases(args) if PRESETS[args.preset](c)]
    if not cases:
        raise ValueError("no benchmark case matches these options")
    print(f"# pyperlin-cl bench: {len(cases)} cases on {info['device']} ({info['platform_version']}), "
          f"CPU {info['cpu_model']}, {info['cpu_threads']} threads", file=sys.stderr, flush=True)
    for number, case in enumerate(cases, 1):
        measure_case(case, queue, args.repeat)
        print(f"[{number}/{len(cases)}] {case.label}: {case.results['kernel']['median']:.1f} Ms/s kernel, "
              f"{case.results['e2e_reused']['median']:.1f} end-to-end", file=sys.stderr, flush=True)

    limits = {}
    for dtype in sorted({c.dtype for c in cases}):
        samples = max(int(np.prod(c.shape)) for c in cases if c.dtype == dtype)
        limits[dtype] = measure_limits(queue, dtype, samples, args.repeat)

    overhead = measure_overhead(queue, args.repeat)
    first_build = measure_first_build(args.device, sorted({c.octaves for c in cases}))
    shape_3d = next((c.shape for c in cases if c.dim == 3), None)
    side_by_side = ({} if shape_3d is None else
                    measure_side_by_side(queue, shape_3d, sorted({c.octaves for c in cases}), args.repeat))
    peers: dict[str, dict] = {}
    if not args.no_peers:
        for dim, octaves in sorted({(c.dim, c.octaves) for c in cases}):
            shape = next(c.shape for c in cases if c.dim == dim)
            key = f"{dim}D {octaves}oct"
            peers[key] = {}
            for name, (function, limit) in PEERS.items():
                result = function(dim, octaves, shape, limit, args.repeat)
                if result is not None:
                    peers[key][name] = result
            print(f"peers {key}: " + ", ".join(f"{n} {r['median']:.1f} Ms/s" for n, r in peers[key].items()),
                  file=sys.stderr, flush=True)

    for case in cases:
        lim = limits[case.dtype]
        roofline = lim["fma_rate_g"] * 1e3 / case.results["ops_per_sample"]  # Ms/s
        store = lim["store_kernel_gs"] * 1e3
        binding = min(roofline, store)
        case.results["roofline_ms"] = roofline
        case.results["binding_limit"] = "compute" if roofline < store else "store"
        case.results["fraction_of_limit"] = case.results["kernel"]["median"] / binding
        case.results["vs_peers"] = {}
        if case.variant == "improved":
            for name, peer in peers.get(f"{case.dim}D {case.octaves}oct", {}).items():
                case.results["vs_peers"][name] = {
                    "kernel": case.results["kernel"]["median"] / peer["median"],
                    "e2e_reused": case.results["e2e_reused"]["median"] / peer["median"]}
    return {"machine": info, "cells_per_axis": CELLS_PER_AXIS, "repeats": args.repeat, "limits": limits,
            "overhead_32cubed": overhead, "first_build": first_build, "side_by_side_3d": side_by_side,
            "peers": peers, "cases": [asdict(c) | {"label": c.label} for c in cases]}


def markdown(report: dict) -> str:
    """The report as markdown: machine line, limits, peers, then one row per case."""
    m = report["machine"]
    lines = [f"Device: {m['device']} ({m['platform_version']}); CPU: {m['cpu_model']}, {m['cpu_threads']} threads, "
             f"{m['compute_units']} compute units; {report['repeats']} runs after a warm-up, median [min–max]; "
             f"grids span {report['cells_per_axis']} cells per axis.", ""]
    for dtype, lim in report["limits"].items():
        lines.append(f"Limits ({dtype}): store-only kernel {lim['store_kernel_gs']:.2f} Gs/s, numpy fill "
                     f"{lim['numpy_fill_warm_gs']:.2f} Gs/s warm / {lim['numpy_fill_fresh_gs']:.2f} fresh, "
                     f"FMA rate {lim['fma_rate_g']:.1f} G/s")
    lines.append("")
    lines.append("32³ grid, improved float32: " + "; ".join(
        f"{impl}: new Noise's first grid {o['first_grid_s']:.3f} s, later calls {1e3 * o['per_call_s']:.2f} ms "
        f"(min {1e3 * o['per_call_min_s']:.2f})" for impl, o in report["overhead_32cubed"].items()))
    first = dict(report["first_build"])
    floor = first.pop("one_line_kernel", None)
    lines.append("First run on a machine (a process with empty compiler caches; improved float32, "
                 "default implementation, 32³): " + "; ".join(
                     f"{octaves} oct: import {b['import_s']:.2f} s, Noise {b['construct_s']:.2f} s, "
                     f"first grid {b['first_grid_s']:.2f} s" for octaves, b in first.items())
                 + ("" if floor is None else
                    f"; the compiler's floor, a one-line kernel: build {floor['build_s']:.2f} s, "
                    f"first launch {floor['first_launch_s']:.2f} s"))
    if report.get("side_by_side_3d"):
        lines.append("Side by side (3D, default implementation, kernel-only, calls alternating; median Ms/s, "
                     "× slower than improved float32): " + "; ".join(
                         f"{octaves} oct: " + ", ".join(
                             f"{label} {r['median']:.0f}" + ("" if label == "improved float32" else
                                                              f" ({r['slower_than_improved_float32']:.2f}×)")
                             for label, r in rates.items())
                         for octaves, rates in report["side_by_side_3d"].items()))
    if report["peers"]:
        lines.append("")
        lines.append("Peers (Ms/s): " + "; ".join(
            f"{key}: " + ", ".join(f"{n} {r['median']:.1f}" for n, r in ps.items()) for key, ps in report["peers"].items()))
    peer_names = [n for n in PEERS if any(n in ps for ps in report["peers"].values())]
    lines += ["", "| case | shape | kernel Ms/s | by CPU time | end-to-end reused | fresh | build cold / cached s | "
              "limit (fraction) | " + " | ".join(f"× {n} (kernel/e2e)" for n in peer_names) + " |",
              "|" + "---|" * (8 + len(peer_names))]
    for case in report["cases"]:
        r = case["results"]
        k, e, f = r["kernel"], r["e2e_reused"], r["e2e_fresh"]
        ratios = [f"{r['vs_peers'][n]['kernel']:.0f}× / {r['vs_peers'][n]['e2e_reused']:.0f}×"
                  if n in r["vs_peers"] else "" for n in peer_names]
        cpu = r.get("kernel_cpu_time")
        lines.append(
            f"| {case['label']} | {'×'.join(map(str, case['shape']))} | {k['median']:.0f} [{k['min']:.0f}–{k['max']:.0f}] | "
            f"{'' if cpu is None else format(cpu['median'], '.0f')} | "
            f"{e['median']:.0f} [{e['min']:.0f}–{e['max']:.0f}] | {f['median']:.0f} | "
            f"{r['build_cold_s']:.2f} / {r['build_cached_s']:.4f} | {r['binding_limit']} "
            f"({100 * r['fraction_of_limit']:.0f}%) | " + " | ".join(ratios) + " |")
    return "\n".join(lines)


def plot(report: dict, path: Path) -> None:
    """Kernel-only and end-to-end throughput per case (log scale), peers and limits marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = report["cases"]
    labels = [c["label"] for c in cases]
    y = np.arange(len(cases))
    fig, ax = plt.subplots(figsize=(10, 0.32 * len(cases) + 2.2))
    ax.barh(y, [c["results"]["kernel"]["median"] for c in cases], color="tab:blue", label="kernel only")
    ax.scatter([c["results"]["e2e_reused"]["median"] for c in cases], y, color="black", marker="|", s=120,
               label="end-to-end, reused out=", zorder=3)
    ax.scatter([c["results"]["roofline_ms"] for c in cases], y, color="tab:red", marker="x", s=30,
               label="compute roofline (counted ops)", zorder=3)
    markers = {"noise": "v", "pyfastnoiselite": "D", "vnoise": "s"}
    for name, marker in markers.items():
        xs, ys = [], []
        for i, c in enumerate(cases):
            peer = report["peers"].get(f"{c['dim']}D {c['octaves']}oct", {}).get(name)
            if peer is not None:
                xs.append(peer["median"])
                ys.append(i)
        if xs:
            ax.scatter(xs, ys, marker=marker, color="tab:orange", s=25, label=f"peer: {name}", zorder=3)
    for dtype, lim in report["limits"].items():
        ax.axvline(lim["store_kernel_gs"] * 1e3, color="tab:green", linestyle="--" if dtype == "float32" else ":",
                   label=f"store-only kernel ({dtype})")
    ax.set_xscale("log")
    ax.set_yticks(y, labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("Msamples/s (log)")
    m = report["machine"]
    ax.set_title(f"pyperlin-cl on {m['device']} ({m['cpu_threads']} threads)", fontsize=9)
    ax.grid(axis="x", which="both", linewidth=0.3, alpha=0.5)
    fig.legend(*ax.get_legend_handles_labels(), fontsize=7, loc="lower center", ncol=4, frameon=False)
    fig.tight_layout(rect=(0, 1.1 / fig.get_figheight(), 1, 1))
    fig.savefig(path, dpi=64)
    plt.close(fig)


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``bench`` command on a ``pyperlin-cl`` subparsers object."""
    parser = subparsers.add_parser(
        "bench", help="benchmark the grid kernels beside peer libraries and machine limits",
        description="Benchmark every grid kernel variant and implementation, beside peer libraries and the "
                    "machine's limits, in one run. Prints a markdown table; writes JSON and a PNG plot.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    configure_parser(parser)
    parser.set_defaults(run=command_bench)
    return parser


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true",
                        help="a small subset (3D 128^3, improved and original, 3 runs) that runs in about a minute")
    parser.add_argument("--preset", choices=sorted(PRESETS), default="standard",
                        help="which cases: 'standard' (every 3D variant and dtype; periodic, 2D and 1D for "
                             "improved float32), 'full' (every combination: long) or 'quick'; the options "
                             "below narrow it further")
    parser.add_argument("--dims", type=int, nargs="+", choices=(1, 2, 3), default=[3, 2, 1])
    parser.add_argument("--octaves", type=int, nargs="+", default=list(OCTAVE_CHOICES))
    parser.add_argument("--variants", nargs="+", help="presets or fade+gradients (default: all four)")
    parser.add_argument("--dtypes", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    parser.add_argument("--periodic", nargs="+", choices=("no", "yes"), default=["no", "yes"])
    parser.add_argument("--impls", nargs="+", choices=GRID_IMPLS, default=list(GRID_IMPLS))
    parser.add_argument("--shape-3d", type=int, nargs=3, default=list(FULL_SHAPES[3]), metavar="N")
    parser.add_argument("--shape-2d", type=int, nargs=2, default=list(FULL_SHAPES[2]), metavar="N")
    parser.add_argument("--shape-1d", type=int, nargs=1, default=list(FULL_SHAPES[1]), metavar="N")
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per measurement (after one warm-up)")
    parser.add_argument("--no-peers", action="store_true", help="skip the peer libraries")
    parser.add_argument("--device", help="gpu, cpu, pocl, or a platform/device name substring")
    parser.add_argument("--json", default="bench.json", help="where to write the JSON report")
    parser.add_argument("--plot", default="bench.png", help="where to write the PNG plot ('' for none)")


def command_bench(args) -> int:
    if args.quick:
        args.preset = "quick"
        defaults = configure_defaults()
        for key, value in QUICK.items():
            if getattr(args, key) == defaults[key]:
                setattr(args, key, value)
    if args.repeat < 1:
        raise ValueError(f"--repeat must be at least 1, got {args.repeat}")
    if any(o < 1 for o in args.octaves):
        raise ValueError(f"--octaves must be positive, got {args.octaves}")
    for name in ("shape_3d", "shape_2d", "shape_1d"):
        if any(n < 2 for n in getattr(args, name)):
            raise ValueError(f"--{name.replace('_', '-')} needs at least 2 samples per axis")
    report = run_benchmark(args)
    print(markdown(report))
    Path(args.json).write_text(json.dumps(report, indent=1))
    if args.plot:
        plot(report, Path(args.plot))
    print(f"\nwrote {args.json}" + (f" and {args.plot}" if args.plot else ""), file=sys.stderr)
    return 0


def configure_defaults() -> dict:
    parser = argparse.ArgumentParser()
    configure_parser(parser)
    return vars(parser.parse_args([]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench_kernels", description="Benchmark pyperlin-cl's grid kernels.")
    configure_parser(parser)
    args = parser.parse_args(argv)
    try:
        return command_bench(args)
    except (ValueError, TypeError) as error:
        print(f"bench_kernels: error: {error}", file=sys.stderr)
        return 2
