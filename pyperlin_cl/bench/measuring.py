"""Timing our kernels: kernel events, CPU time, limits, overheads, first builds (cases measured
together in rounds: :mod:`.grouped`; their verdicts: :mod:`.verdicts`).

Every measurement goes through one profiling queue, made once (:func:`profiling_queue`) and
given to each :class:`~pyperlin_cl.Noise` as ``device=``, so kernel events carry their
device times. :func:`kernel_timers` is the one place that uses Noise's profiling interface.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Callable

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array

from .. import clear_program_cache, resolve_queue
from ..noise import Noise
from ..engine import GRID_IMPLS
from ..engine.program import kernel_source_dir, program_source
from .cases import grid_spacing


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
    """Wall-clock seconds of one call of ``function``."""
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


# --- the machine ---------------------------------------------------------------------------


def profiling_queue(device) -> cl.CommandQueue:
    """The run's one queue: the ``--device`` queue, which must have event profiling enabled."""
    queue = resolve_queue(device)
    if not queue.properties & cl.command_queue_properties.PROFILING_ENABLE:
        raise ValueError("the benchmark needs a command queue with profiling enabled")
    return queue


def is_cpu_device(queue: cl.CommandQueue) -> bool:
    return bool(queue.device.type & cl.device_type.CPU)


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


# --- our kernels ---------------------------------------------------------------------------


def kernel_timers(noise: Noise, shape: tuple[int, ...], origin, step, cpu: bool,
                  out=None) -> dict[str, Callable[[], float]]:
    """Kernel-only timers of one grid; each call runs it once and returns seconds.

    ``"kernel"``: the OpenCL profiling times of the grid's kernel launches, into a device
    array made once (a host array where the grid exceeds the device's largest allocation:
    then every tile's launch counts). ``"cpu"`` (only if ``cpu``, for CPU devices): the
    process CPU time of one whole-grid launch into that device array, with its small
    host-side table preparation; 1D grids only where the kernel splits the coordinates,
    since per-sample host tables are not small. The bench's only use of Noise's profiling
    interface (``record_events``, ``engine.splits_in_kernel``). ``out``: the array to write
    (one made here by default), which several noises of one dtype and shape may share.
    """
    nbytes = int(np.prod(shape)) * noise.dtype.itemsize
    if out is None:
        on_device = nbytes <= noise.device.max_mem_alloc_size
        out = cl_array.empty(noise.queue, shape, noise.dtype) if on_device else np.empty(shape, dtype=noise.dtype)
    on_device = isinstance(out, cl_array.Array)

    def launch() -> list[cl.Event]:
        with noise.record_events() as events:
            noise.grid(shape, origin=origin, step=step, out=out)
        if events:
            cl.wait_for_events(events)
        return events

    def kernel() -> float:
        return sum((e.profile.end - e.profile.start) * 1e-9 for e in launch())

    timers = {"kernel": kernel}
    small_preparation = len(shape) > 1 or noise.engine.splits_in_kernel(origin[0], step[0], 0, shape[0])
    if cpu and on_device and small_preparation and nbytes <= noise.max_tile_bytes:
        def cpu_seconds() -> float:
            start = process_cpu_seconds()
            launch()
            return process_cpu_seconds() - start

        timers["cpu"] = cpu_seconds
    return timers


def cpu_time_rate(samples: int, cpu_seconds: list[float], queue: cl.CommandQueue) -> dict:
    """Ms/s the kernel would reach with all compute units to itself: samples over its CPU
    time spread on the device's threads. Robust to other jobs sharing the cores, though
    hyper-threads and caches shared with them still cost something."""
    threads = int(queue.device.max_compute_units)
    return {"median": samples * threads / statistics.median(cpu_seconds) / 1e6, "threads": threads}


# --- limits and overheads ------------------------------------------------------------------


def measure_limits(queue: cl.CommandQueue, dtype: str, samples: int, repeats: int) -> dict:
    """Store-only kernel, numpy fill (warm and fresh) in Gsamples/s; FMA rate in G FMA/s."""
    np_dtype = np.dtype(dtype)
    source, include = program_source(kernel_source_dir(), "limits.cl")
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


def measure_overhead(queue: cl.CommandQueue, repeats: int, variant: str = "improved", dtype: str = "float32",
                     impls=GRID_IMPLS) -> dict:
    """A new Noise's first 32^3 grid (program build included) and the per-call time of later
    32^3 grids into a reused array, per implementation of ``impls`` (1 octave)."""
    shape = (32, 32, 32)
    origin, step = grid_spacing(shape)
    result = {}
    for impl in impls:
        clear_program_cache()
        out = np.empty(shape, dtype=dtype)
        start = time.perf_counter()
        noise = Noise(variant, impl=impl, dtype=dtype, device=queue)
        noise.grid(shape, origin=origin, step=step, out=out)
        first = time.perf_counter() - start
        calls = repeat(lambda: wall(lambda: noise.grid(shape, origin=origin, step=step, out=out)),
                       max(repeats, 20), warmup=3)
        result[impl] = {"first_grid_s": first, "per_call_s": statistics.median(calls),
                        "per_call_min_s": min(calls)}
    return result


#: A child process's script for :func:`measure_first_build`: import, construct, first 32^3 grid.
FIRST_BUILD_SCRIPT = """
import json, sys, time
start = time.perf_counter()
from pyperlin_cl import Noise  # the package's names load on first use: import the class itself
imported = time.perf_counter()
noise = Noise(sys.argv[3], octaves=int(sys.argv[2]), dtype=sys.argv[4], device=sys.argv[1] or None)
built = time.perf_counter()
noise.grid((32, 32, 32), step=1 / 8)
print(json.dumps({"import_s": imported - start, "construct_s": built - imported,
                  "first_grid_s": time.perf_counter() - built}))
"""

#: The same for a one-line kernel: the floor that the OpenCL compiler itself sets for a
#: first build and launch in a fresh process, on the same device.
FLOOR_BUILD_SCRIPT = """
import json, sys, time
import pyopencl as cl
from pyperlin_cl import resolve_queue
queue = resolve_queue(sys.argv[1] or None)
start = time.perf_counter()
program = cl.Program(queue.context, "__kernel void fill(__global float *out) { out[get_global_id(0)] = 0.0f; }").build()
built = time.perf_counter()
out = cl.Buffer(queue.context, cl.mem_flags.WRITE_ONLY, 4 * 32768)
program.fill(queue, (32768,), None, out)
queue.finish()
print(json.dumps({"build_s": built - start, "first_launch_s": time.perf_counter() - built}))
"""


def measure_first_build(device: str | None, octave_counts: list[int], variant: str = "improved",
                        dtype: str = "float32") -> dict:
    """The first grid of a machine's first run: in a child process whose OpenCL compiler
    caches are empty (a fresh PoCL cache directory, pyopencl's and NVIDIA's caches off), the
    seconds to import, to construct an improved float32 Noise, and for its first 32^3 grid
    (where PoCL compiles the kernel for its launch). Later processes find their kernels in
    the caches (the ``build cold`` column). Key ``one_line_kernel``: the same compiler's
    first build and launch of a one-line kernel, the floor of any first grid."""
    def child(script: str, *args: str) -> dict:
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, POCL_CACHE_DIR=cache, PYOPENCL_NO_CACHE="1", CUDA_CACHE_DISABLE="1")
            run = subprocess.run([sys.executable, "-c", script, device or "", *args],
                                 capture_output=True, text=True, env=env, timeout=600)
        if run.returncode != 0:
            raise RuntimeError(f"the first-build probe failed: {run.stderr.strip()[-2000:]}")
        return json.loads(run.stdout.strip().splitlines()[-1])

    result = {str(octaves): child(FIRST_BUILD_SCRIPT, str(octaves), variant, dtype) for octaves in octave_counts}
    result["one_line_kernel"] = child(FLOOR_BUILD_SCRIPT)
    return result


#: Work-items of the yardstick kernel (FMA chains of :func:`yardstick_timers`).
YARDSTICK_ITEMS = 1 << 17


def yardstick_timers(queue: cl.CommandQueue) -> dict[str, Callable[[], float]]:
    """A fixed kernel that no change to the noise code touches (``limits.cl``'s FMA chains,
    float32), timed like a case: ``"kernel"`` (event time) and, on CPU devices, ``"cpu"``
    (process CPU time). Timed in every round beside the cases, it measures the machine's
    speed at that moment, so that a run compared with a saved one minutes or days later can
    divide out what the machine's state (its other jobs, its clock) changed in between."""
    source, include = program_source(kernel_source_dir(), "limits.cl")
    program = cl.Program(queue.context, source).build(options=["-DREAL_DOUBLE=0", "-DFMA_STEPS=128", *include])
    fma = cl.Kernel(program, "fma_peak")
    fma.set_scalar_arg_dtypes([None, np.float32, np.float32])
    out = cl.Buffer(queue.context, cl.mem_flags.WRITE_ONLY, YARDSTICK_ITEMS * 4)

    def launch() -> cl.Event:
        event = fma(queue, (YARDSTICK_ITEMS,), None, out, np.float32(0.999), np.float32(1e-3))
        event.wait()
        return event

    def kernel() -> float:
        event = launch()
        return (event.profile.end - event.profile.start) * 1e-9

    timers = {"kernel": kernel}
    if is_cpu_device(queue):
        def cpu_seconds() -> float:
            start = process_cpu_seconds()
            launch()
            return process_cpu_seconds() - start
        timers["cpu"] = cpu_seconds
    return timers
