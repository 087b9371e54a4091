"""Write noise volumes larger than the workers' memory to Zarr, and measure time and peak memory.

A LocalCluster of worker processes, each limited to ``--memory-limit`` (the nanny stops a
worker that goes past it), writes one volume per ``--size`` through ``Noise.to_zarr``. For
each it prints throughput and the peak resident memory of every worker (VmHWM, read in the
worker after the write; Linux), beside the volume's size, so one run shows memory staying
flat as the volume grows. The same noise computed by ``Noise.grid`` into memory in this
process, without Dask or Zarr, is the throughput baseline. A few chunks of each store are
read back and compared with ``Noise.grid_region``.

    python benchmarks/bench_zarr.py                      # 1024^3 float32 = 4 GiB, workers 1 GiB each
    python benchmarks/bench_zarr.py --size 128 256       # a quick run
"""

from __future__ import annotations

import argparse
import shutil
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
    array = zarr.open_array(str(path), mode="r")
    counts = chunk_counts(shape, chunks)
    rng = np.random.default_rng(0)
    picks = {tuple(int(rng.integers(n)) for n in counts) for _ in range(3)} | {tuple(n - 1 for n in counts)}
    for coords in picks:
        region = chunk_region(coords, shape, chunks).slices
        if not np.array_equal(array[region], noise.grid_region(shape, region, 0.0, step)):
            raise SystemExit(f"chunk {coords} of {path} differs from Noise.grid_region")
    return len(picks)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, nargs="+", default=[1024], help="edge of each cubic volume")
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
        # Measured after the writes, so this process's peak above does not include its slab.
        slab = (min(args.chunks, 512), 512, 512)
        baseline = _baseline(noise, slab, args.step)

    print(f"baseline: Noise.grid of a {slab} slab into memory in this process, no Dask or Zarr: "
          f"{baseline:.1f} Msamples/s")
    print(f"{'volume':>14} {'GiB':>6} {'x worker limit':>14} {'seconds':>8} {'Msamples/s':>11} {'MiB/s':>6} "
          f"{'vs grid':>8} {'stored GiB':>10} {'peak RSS per worker MiB':>24} {'x limit':>8}")
    for shape, result, stored, peaks, checked in rows:
        volume = int(np.prod(shape)) * noise.dtype.itemsize
        rate = np.prod(shape) / result.seconds / 1e6
        print(f"{'x'.join(map(str, shape)):>14} {volume / GIB:6.2f} {volume / limit:14.1f} {result.seconds:8.1f} "
              f"{rate:11.1f} {volume / MIB / result.seconds:6.0f} {rate / baseline:8.2f} {stored / GIB:10.2f} "
              f"{' '.join(f'{p / MIB:.0f}' for p in peaks):>24} {max(peaks) / limit:8.2f}"
              f"   ({result.chunks_total} chunks, {checked} checked against Noise.grid_region)")
    print(f"peak RSS of this (client) process during the writes: {client_peak / MIB:.0f} MiB")
    if not args.dir:
        shutil.rmtree(folder)


if __name__ == "__main__":
    main()
