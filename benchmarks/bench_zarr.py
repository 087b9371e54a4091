"""Write noise volumes larger than the workers' memory to Zarr: time, peak memory, scheduler
overhead, and how soon very large stores start.

Throughput and memory: a LocalCluster of worker processes, each limited to ``--memory-limit``
(the nanny stops a worker that goes past it), writes one volume per ``--size`` through
``Noise.to_zarr``. For each it prints throughput, the peak resident memory of every worker
(VmHWM, read in the worker after the write; Linux) beside the volume's size, so one run shows
memory staying flat as the volume grows, and the scheduler overhead: the run's time against
the sum of the chunk tasks' own times (``ZarrWrite.chunk_seconds``) spread over the worker
threads. The same noise computed by ``Noise.grid`` into memory in this process, without Dask
or Zarr, is the throughput baseline. A few chunks of each store are read back and compared
with ``Noise.grid_region``.

Start-up: for each ``--startup`` size, ``pyperlin-cl generate --shape N N N --output
v.zarr`` runs as users run it, for ``--startup-seconds``, on the local threads (the
command's default) and on the cluster (``--scheduler ADDRESS``): the time from launching the
command to its first chunk on disk, the command's peak resident memory (VmHWM: it is the
Dask client), and the chunks on disk each second (the curve); then it is interrupted and its
store removed.

    python benchmarks/bench_zarr.py                      # 1024^3 float32 = 4 GiB; start-up of 1024^3, 4096^3, 8192^3
    python benchmarks/bench_zarr.py --size 128 256 --startup   # a quick run, no start-up measurements
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import zarr
from distributed import Client, LocalCluster

import pyperlin_cl as pn
from pyperlin_cl.io import zarr as zarr_io
from pyperlin_cl.regions import chunk_counts, chunk_region

GIB = 2**30
MIB = 2**20


def _peak_rss_bytes() -> int:
    """This process's peak resident memory: VmHWM of /proc/self/status (Linux).

    Not ``ru_maxrss``: that survives exec, so a spawned worker would report at least the
    parent's resident size at spawn time.
    """
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    raise RuntimeError("no VmHWM in /proc/self/status (this benchmark reads peak memory the Linux way)")


def _baseline(noise: pn.Noise, shape: tuple[int, int, int], step: float) -> float:
    """Msamples/s of Noise.grid on a slab of ``shape`` in this process (best of 3)."""
    out = np.empty(shape, dtype=noise.dtype)
    noise.grid((1, 8, 8), step=step)                     # build and first launch
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        noise.grid(shape, step=step, out=out)
        best = min(best, time.perf_counter() - start)
    return out.size / best / 1e6


def _spot_check(noise: pn.Noise, path: Path, shape, step: float, chunks) -> int:
    array = zarr_io.open_noise_array(path)
    counts = chunk_counts(shape, chunks)
    rng = np.random.default_rng(0)
    picks = {tuple(int(rng.integers(n)) for n in counts) for _ in range(3)} | {tuple(n - 1 for n in counts)}
    for coords in picks:
        region = chunk_region(coords, shape, chunks).slices
        if not np.array_equal(array[region], noise.grid_region(shape, region, 0.0, step)):
            raise SystemExit(f"chunk {coords} of {path} differs from Noise.grid_region")
    return len(picks)


def _overhead(result, threads: int) -> float:
    """The share of the run not spent in chunk tasks, on ``threads`` worker threads."""
    return 1 - result.chunk_seconds / threads / result.seconds if result.seconds > 0 else float("nan")


def _status_bytes(pid: int, field: str) -> int:
    """``field`` (VmRSS, VmHWM) of process ``pid``, from /proc/PID/status (Linux); 0 once it has ended."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def _chunks_on_disk(store: Path) -> int:
    return sum(1 for _, _, files in os.walk(store / zarr_io.DATA_ARRAY / "c") for f in files if not f.endswith(".partial"))


def _command() -> list[str]:
    script = shutil.which("pyperlin-cl", path=str(Path(sys.executable).parent))
    return [script] if script else [sys.executable, "-m", "pyperlin_cl"]


def _startup(folder: Path, size: int, seconds: float, octaves: int, chunks: int, scheduler: str | None) -> dict:
    """Run ``pyperlin-cl generate`` on a ``size``^3 store for ``seconds``; what its start looked like."""
    store = folder / f"startup-{size}.zarr"
    shutil.rmtree(store, ignore_errors=True)
    argv = [*_command(), "generate", "--shape", str(size), str(size), str(size), "--octaves", str(octaves),
            "--chunks", str(chunks), "--quiet", "--output", str(store)]
    if scheduler:
        argv += ["--scheduler", scheduler]
    launched = time.monotonic()
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first, curve, peak, next_sample = None, [], 0, launched + 1
    while time.monotonic() - launched < seconds and process.poll() is None:
        peak = max(peak, _status_bytes(process.pid, "VmHWM"))
        if first is None and (store / zarr_io.DATA_ARRAY / "c").is_dir() and _chunks_on_disk(store):
            first = time.monotonic() - launched
        if time.monotonic() >= next_sample:
            curve.append(_chunks_on_disk(store) if (store / zarr_io.DATA_ARRAY / "c").is_dir() else 0)
            next_sample += 1
        time.sleep(0.01)
    peak = max(peak, _status_bytes(process.pid, "VmHWM"))
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=300)
    shutil.rmtree(store, ignore_errors=True)
    return {"size": size, "first": first, "peak": peak, "curve": curve, "status": process.returncode,
            "line": stderr.strip().splitlines()[-1:] or [""]}


def _print_startup(results: list[dict], seconds: float) -> None:
    print(f"start-up of pyperlin-cl generate --output v.zarr ({seconds:.0f} s each, then SIGINT): time from "
          "launch to the first chunk on disk, peak RSS of the command (the Dask client), chunks on disk after "
          "each second")
    print(f"{'volume':>16} {'scheduler':>10} {'first chunk s':>13} {'client MiB':>10}   chunks on disk at 1, 2, ... s")
    for where, row in results:
        first = "none" if row["first"] is None else f"{row['first']:.2f}"
        print(f"{'x'.join([str(row['size'])] * 3):>16} {where:>10} {first:>13} {row['peak'] / MIB:10.0f}   "
              f"{', '.join(map(str, row['curve']))}   (exit {row['status']})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, nargs="*", default=[1024], help="edge of each cubic volume written whole")
    parser.add_argument("--startup", type=int, nargs="*", default=[1024, 4096, 8192],
                        help="edge of each cubic store whose start-up is measured (none: skip)")
    parser.add_argument("--startup-seconds", type=float, default=20, help="how long each start-up run lasts")
    parser.add_argument("--chunks", type=int, default=128, help="chunk edge (default 128: 8 MiB float32)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--threads-per-worker", type=int, default=1)
    parser.add_argument("--memory-limit", default="1GiB", help="per worker (default 1GiB)")
    parser.add_argument("--compressor", default=zarr_io.DEFAULT_COMPRESSOR, choices=zarr_io.COMPRESSORS)
    parser.add_argument("--octaves", type=int, default=1)
    parser.add_argument("--step", type=float, default=1 / 32)
    parser.add_argument("--dir", help="where to write the stores (default: a temporary folder, removed)")
    args = parser.parse_args()

    noise = pn.Noise("improved", octaves=args.octaves)
    print(f"noise: {noise}")
    folder = Path(args.dir) if args.dir else Path(tempfile.mkdtemp(prefix="bench_zarr."))
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    with LocalCluster(n_workers=args.workers, threads_per_worker=args.threads_per_worker, processes=True,
                      memory_limit=args.memory_limit, dashboard_address=None) as cluster, Client(cluster) as client:
        limit = next(iter(client.scheduler_info()["workers"].values()))["memory_limit"]
        print(f"cluster: {args.workers} worker processes x {args.threads_per_worker} thread, memory limit "
              f"{limit / GIB:.2f} GiB each ({args.workers * limit / GIB:.2f} GiB in all); chunks {args.chunks}^3, "
              f"compressor {args.compressor}")
        warm = folder / "warm-up.zarr"
        noise.to_zarr(warm, (args.chunks,) * 3, step=args.step, chunks=args.chunks, progress=False)
        shutil.rmtree(warm)
        for size in args.size:
            shape = (size,) * 3
            path = folder / f"noise-{size}.zarr"
            result = noise.to_zarr(path, shape, step=args.step, chunks=args.chunks, compressor=args.compressor,
                                   overwrite=True, progress=False)
            peaks = client.run(_peak_rss_bytes)
            checked = _spot_check(noise, path, shape, args.step, result.chunks)
            rows.append((shape, result, result.stored_bytes(), list(peaks.values()), checked))
            shutil.rmtree(path)
        client_peak = _peak_rss_bytes()
        threads = sum(client.nthreads().values())
        startup = []
        for size in args.startup:
            for where, scheduler in (("threads", None), ("cluster", cluster.scheduler_address)):
                startup.append((where, _startup(folder, size, args.startup_seconds, args.octaves, args.chunks,
                                                scheduler)))
        # Measured after the writes, so this process's peak above does not include its slab.
        slab = (min(args.chunks, 512), 512, 512)
        baseline = _baseline(noise, slab, args.step)

    if rows:
        print(f"baseline: Noise.grid of a {slab} slab into memory in this process, no Dask or Zarr: "
              f"{baseline:.1f} Msamples/s")
    print(f"{'volume':>14} {'GiB':>6} {'x worker limit':>14} {'seconds':>8} {'Msamples/s':>11} {'MiB/s':>6} "
          f"{'vs grid':>8} {'stored GiB':>10} {'peak RSS per worker MiB':>24} {'x limit':>8} {'overhead':>8}")
    for shape, result, stored, peaks, checked in rows:
        volume = int(np.prod(shape)) * noise.dtype.itemsize
        rate = np.prod(shape) / result.seconds / 1e6
        print(f"{'x'.join(map(str, shape)):>14} {volume / GIB:6.2f} {volume / limit:14.1f} {result.seconds:8.1f} "
              f"{rate:11.1f} {volume / MIB / result.seconds:6.0f} {rate / baseline:8.2f} {stored / GIB:10.2f} "
              f"{' '.join(f'{p / MIB:.0f}' for p in peaks):>24} {max(peaks) / limit:8.2f} "
              f"{_overhead(result, threads):8.1%}"
              f"   ({result.chunks_total} chunks, {checked} checked against Noise.grid_region; chunk tasks "
              f"{result.chunk_seconds:.1f} s in all on {threads} worker threads)")
    print(f"peak RSS of this (client) process during the writes: {client_peak / MIB:.0f} MiB")
    print("overhead: 1 - (sum of the chunk tasks' own times / worker threads) / run time: the share of the "
          "run the workers spent waiting for work, scheduling and the write's own start and end")
    if startup:
        _print_startup(startup, args.startup_seconds)
    if not args.dir:
        shutil.rmtree(folder)


if __name__ == "__main__":
    main()
