"""End to end: ``pyperlin-cl generate`` to .npy, Zarr and EXR beside the machine's own limits, in one run.

Every job is a grid written by the command as users run it (``pyperlin-cl generate --quiet
--shape ... --output ...``, the console script next to this Python, a fresh process each
time) and by the same writer called in this process (``npy.write``, ``zarr.write``,
``exr.write_slices`` with a Noise built and warmed beforehand: the write alone, without the
command's start-up). Beside them, for each grid, the limits it is measured against:

* **kernel**: the device time of the kernels of ``noise.grid(shape, out=array)`` (OpenCL
  event times, as the command's summary line reports them);
* **raw write**: ``numpy.ndarray.tofile`` of the same bytes into a new file, then ``fsync``
  (taken :data:`RAW_TRIES` times a round: on a virtual disk the same write can take 5× longer
  from one try to the next).

The .npy targets compare the write with kernel + raw write (the best a writer that computes
and stores every sample could do with neither waiting for the other); Zarr and EXR compare
with the .npy write of the same grid. Jobs are taken in turn, round after round (best of
``--rounds``), so that a busy spell of the machine falls on all of them alike; before each
timed step the outputs of the step before are removed and ``os.sync`` flushes what they left
in the page cache. The load average before and after the run shows how quiet it was.

    python benchmarks/bench_e2e.py                          # 256³ and 512³, and the 4D animation; 3 rounds
    python benchmarks/bench_e2e.py --sizes 256 --rounds 5 --out-dir /mnt/fast/tmp
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import pyperlin_cl as pn
from pyperlin_cl.io import exr, npy
from pyperlin_cl.io import zarr as zarr_io
from pyperlin_cl.io.exr_files import image_file, multipart_file

#: The 4D animation: time steps of 64³, 4 octaves, half-float EXR, one multi-part file per step.
ANIMATION = (48, 64, 64, 64)
ANIMATION_OCTAVES = 4
#: Targets: the .npy write within this many times kernel + raw write (by edge length).
NPY_TARGETS = {256: 1.5, 512: 1.2}
#: Zarr (default scheduler) and EXR slices (zip, float32) of a grid, within this many times its .npy write.
ZARR_TARGETS = {512: 1.5}
EXR_TARGETS = {512: 2.0}
ANIMATION_TARGET = 2.0
#: Raw writes a round: a virtual disk's write rate swings with where the file system puts the blocks.
RAW_TRIES = 2


@dataclass
class Job:
    """One output of one grid: its command-line options and the same write through the API."""

    name: str
    shape: tuple[int, ...]
    output: str                      # a file name, a store or a frame pattern under the job's folder
    options: tuple[str, ...] = ()
    octaves: int = 1
    api_options: dict = field(default_factory=dict)
    best_cli: float = float("inf")
    best_api: float = float("inf")
    best_cpu: float = float("inf")   # CPU seconds of the in-process write (every thread of this process)

    def argv(self, folder: Path) -> list[str]:
        return ["generate", "--quiet", "--shape", *map(str, self.shape), "--octaves", str(self.octaves),
                *self.options, "--output", str(folder / self.output)]

    def write(self, noise: pn.Noise, folder: Path) -> None:
        target = folder / self.output
        if self.output.endswith(".npy"):
            npy.write(target, noise, self.shape, progress=False)
        elif self.output.endswith(".zarr"):
            zarr_io.write(target, noise, self.shape, progress=False)
        else:
            exr.write_slices(target, noise, self.shape, progress=False, **self.api_options)


@dataclass
class Limits:
    """The limits of one grid: kernel time and raw write of its bytes, best of the rounds."""

    shape: tuple[int, ...]
    octaves: int
    kernel: float = float("inf")
    raw: float = float("inf")


def _command() -> str:
    command = Path(sys.executable).with_name("pyperlin-cl")
    if not command.exists():
        raise SystemExit(f"{command} not found: run this with the Python of the environment pyperlin-cl is "
                         "installed in")
    return str(command)


def _clean(folder: Path) -> None:
    """An empty ``folder``, and the page cache's dirty pages written out (not charged to the next step)."""
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    os.sync()


def _time_cli(command: str, job: Job, folder: Path) -> float:
    _clean(folder)
    start = time.perf_counter()
    done = subprocess.run([command, *job.argv(folder)], capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"pyperlin-cl {' '.join(job.argv(folder))} failed ({done.returncode}): {done.stderr}")
    return seconds


def _time_api(job: Job, noise: pn.Noise, folder: Path) -> tuple[float, float]:
    """Wall and CPU seconds of the job's write in this process."""
    _clean(folder)
    cpu, start = _cpu_seconds(), time.perf_counter()
    job.write(noise, folder)
    return time.perf_counter() - start, _cpu_seconds() - cpu


def _cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _time_limits(limits: Limits, noise: pn.Noise, array: np.ndarray, folder: Path) -> None:
    with noise.record_events() as events:
        noise.grid(limits.shape, out=array)
    limits.kernel = min(limits.kernel, sum((e.profile.end - e.profile.start) * 1e-9 for e in events))
    for _ in range(RAW_TRIES):
        _clean(folder)
        start = time.perf_counter()
        with open(folder / "raw.bin", "wb") as handle:
            array.tofile(handle)
            handle.flush()
            os.fsync(handle.fileno())
        limits.raw = min(limits.raw, time.perf_counter() - start)


def exr_encoding_floor(noise: pn.Noise, shape: tuple[int, ...], half: bool, folder: Path, frames: int = 8) -> float:
    """CPU seconds of OpenEXR's own encoding of one frame like the job's (zip, the headers the
    writer gives it, into a file of ``folder`` without syncing it, one thread): what OpenEXR alone
    takes a frame, whatever the writer around it does."""
    fmt = exr.SliceFormat(half=half)
    grid, origin, step = shape[-3:], (0.0,) * 3, (1 / 32,) * 3
    planes = noise.grid((1, *shape[-3:]))[0] if len(shape) == 4 else noise.grid((1, *shape[1:]))
    extra = {exr.PREFIX + "shape": " ".join(map(str, shape)), exr.PREFIX + "timeIndex": 0,
             exr.PREFIX + "timeCoordinate": 0.0} if len(shape) == 4 else {}

    def encode() -> None:
        parts = []
        for k, plane in enumerate(planes):
            pixels = fmt.pixels(plane)
            attributes = {**exr.slice_attributes(noise.parameters(), grid, origin, step, "z", k, 1), **extra}
            parts.append((k, pixels, exr.with_checksum(attributes, pixels, fmt)))
        image = multipart_file(parts, fmt) if len(parts) > 1 else image_file(parts[0][1], fmt, parts[0][2])
        image.write(str(folder / "floor.exr"))

    encode()
    start = time.process_time()
    for _ in range(frames):
        encode()
    return (time.process_time() - start) / frames


def _load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "?"


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return f"{line.split(':', 1)[1].strip()}, {os.cpu_count()} threads"
    except OSError:
        pass
    return f"{platform.processor() or platform.machine()}, {os.cpu_count()} threads"


def _jobs(sizes: list[int], animation: bool) -> list[Job]:
    jobs = []
    for n in sizes:
        grid = (n, n, n)
        jobs += [Job(f"{n}³ → .npy", grid, f"v{n}.npy"), Job(f"{n}³ → Zarr", grid, f"v{n}.zarr"),
                 Job(f"{n}³ → EXR slices", grid, f"s{n}/s.####.exr")]
    if animation:
        label = f"4D {ANIMATION[0]} × {ANIMATION[1]}³, {ANIMATION_OCTAVES} octaves"
        jobs += [Job(f"{label} → .npy", ANIMATION, "a.npy", octaves=ANIMATION_OCTAVES),
                 Job(f"{label} → half EXR per step", ANIMATION, "a/a.####.exr", ("--half",), ANIMATION_OCTAVES,
                     {"half": True})]
    return jobs


def _verdict(ratio: float, target: float | None) -> tuple[str, str]:
    if target is None:
        return "", ""
    return f"≤ {target:g}×", "pass" if ratio <= target else "FAIL"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="rounds of every job, taken in turn (best kept)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512], help="edge lengths of the 3D grids")
    parser.add_argument("--no-animation", action="store_true", help="leave out the 4D animation")
    parser.add_argument("--out-dir", type=Path, default=None, help="where outputs go (default: a temporary folder)")
    args = parser.parse_args(argv)
    command = _command()
    root = Path(tempfile.mkdtemp(prefix="bench-e2e-", dir=args.out_dir))
    jobs = _jobs(args.sizes, not args.no_animation)
    noises = {octaves: pn.Noise(octaves=octaves) for octaves in sorted({job.octaves for job in jobs})}
    limits = {(job.shape, job.octaves): Limits(job.shape, job.octaves) for job in jobs if job.output.endswith(".npy")}
    arrays = {key: np.empty(key[0], dtype=np.float32) for key in limits}
    load_before = _load()
    print(f"CPU: {_cpu()}; device: {noises[1].device.name.strip()}; outputs in {root} "
          f"({shutil.disk_usage(root).free / 2**30:.0f} GiB free); best of {args.rounds} rounds; "
          f"load average before: {load_before}", flush=True)
    try:
        for job in jobs:                                  # warm-up: programs built, kernels compiled, first pages
            _clean(root / "warm")
            job.write(noises[job.octaves], root / "warm")
        shutil.rmtree(root / "warm")
        for noise in noises.values():
            noise.grid((2, 2, 2))
        for round_number in range(args.rounds):
            for key, limit in limits.items():
                _time_limits(limit, noises[key[1]], arrays[key], root / "raw")
            for job in jobs:
                job.best_cli = min(job.best_cli, _time_cli(command, job, root / "cli"))
                wall, cpu = _time_api(job, noises[job.octaves], root / "api")
                job.best_api, job.best_cpu = min(job.best_api, wall), min(job.best_cpu, cpu)
            print(f"  round {round_number + 1} of {args.rounds} done", file=sys.stderr, flush=True)
        _clean(root / "floor")
        floors = {job.name: exr_encoding_floor(noises[job.octaves], job.shape, "half" in job.api_options,
                                               root / "floor") for job in jobs if ".exr" in job.output}
    finally:
        shutil.rmtree(root, ignore_errors=True)
    _report(jobs, limits, floors)
    print(f"load average after: {_load()} (before: {load_before})")
    return 0


def _report(jobs: list[Job], limits: dict, floors: dict) -> None:
    npy_of = {(job.shape, job.octaves): job for job in jobs if job.output.endswith(".npy")}
    header = (f"{'job':42s} {'command':>8s} {'write':>7s} {'cpu':>6s} {'start-up':>8s}  {'limit (write against)':42s} "
              f"{'ratio':>6s} {'target':>7s} {'':4s}")
    print(header)
    print("-" * len(header))
    for job in jobs:
        key = (job.shape, job.octaves)
        if job.output.endswith(".npy"):
            limit = limits[key]
            against = limit.kernel + limit.raw
            what = f"kernel {limit.kernel:.3f} + raw write {limit.raw:.3f} = {against:.3f}"
            target = NPY_TARGETS.get(job.shape[0]) if len(job.shape) == 3 else None
        else:
            against = npy_of[key].best_api
            what = f".npy write {against:.3f}"
            targets = ZARR_TARGETS if job.output.endswith(".zarr") else EXR_TARGETS
            target = ANIMATION_TARGET if len(job.shape) == 4 else targets.get(job.shape[0])
        ratio = job.best_api / against
        shown, verdict = _verdict(ratio, target)
        print(f"{job.name:42s} {job.best_cli:7.2f}s {job.best_api:6.3f}s {job.best_cpu:5.2f}s "
              f"{job.best_cli - job.best_api:7.2f}s  {what:42s} {ratio:5.2f}× {shown:>7s} {verdict:4s}")
    print("command: wall time of `pyperlin-cl generate` (a new process: imports, program build, the write); write: "
          "the same writer called in a warm process; cpu: that write's CPU time, every thread (least of the rounds); "
          "start-up: command - write. Ratios are of the write.")
    for name, seconds in floors.items():
        job = next(j for j in jobs if j.name == name)
        frames = job.shape[0]
        cores = os.cpu_count() or 1
        print(f"{name}: OpenEXR's own encoding of one such frame takes {seconds * 1000:.1f} ms of CPU (one thread, "
              f"file not synced): {frames} frames are at least {seconds * frames / cores:.2f} s on {cores} threads.")


if __name__ == "__main__":
    sys.exit(main())
