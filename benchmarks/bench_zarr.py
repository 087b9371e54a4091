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
from pyperlin_cl import scale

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


def _baseline(noise: pn.Noise, size: int, depth: int, step: float) -> float:
    """Msamples/s of Noise.grid on a (depth, size, size) slab in this process (best of 3)."""
    shape = (depth, size, size)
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
    counts = scale.chunk_grid(shape, chunks)
    rng = np.random.default_rng(0)
    picks = {tuple(int(rng.integers(n)) for n in counts) for _ in range(3)} | {tuple(n - 1 for n in counts)}
    for coords in picks:
        region = scale.chunk_region(coords, shape, chunks)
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
    parser.add_argument("--compressor", default=scale.DEFAULT_COMPRESSOR, choices=scale.COMPRESSORS)
    parser.add_argument("--octaves", type=int, default=1)
    parser.add_argument("--step", type=float, default=1 / 32)
    parser.add_argument("--dir", help="where to write the stores (default: a temporary folder, removed)")
    args = parser.parse_args()

    noise = pn.Noise("improved", octaves=args.octaves)
    print(f"noise: {noise}")
    base_size = min(max(args.size), 1024)
    baseline = _baseline(noise, base_size, min(args.chunks, base_size), args.step)
    print(f"baseline Noise.grid in memory, ({min(args.chunks, base_size)}, {base_size}, {base_size}) slab, "
          f"this process: {baseline:.1f} Msamples/s")

    folder = Path(args.dir) if args.dir else Path(tempfile.mkdtemp(prefix="bench_zarr."))
    folder.mkdir(parents=True, exist_ok=True)
    with LocalCluster(n_workers=args.workers, threads_per_worker=args.threads_per_worker, processes=True,
                      memory_limit=args.memory_limit, dashboard_address=None) as cluster, Client(cluster) as client:
        limit = next(iter(client.scheduler_info()["workers"].values()))["memory_limit"]
        print(f"cluster: {args.workers} worker processes x {args.threads_per_worker} thread, memory limit "
              f"{limit / GIB:.2f} GiB each ({args.workers * limit / GIB:.2f} GiB in all); chunks {args.chunks}^3, "
              f"compressor {args.compressor}")
        warm = folder / "warm-up.zarr"
        noise.to_zarr(warm, (args.chunks,) * 3, step=args.step, chunks=args.chunks, progress=False)
        shutil.rmtree(warm)
        print(f"{'volume':>14} {'GiB':>7} {'x limit':>8} {'seconds':>8} {'Msamples/s':>11} {'MiB/s':>7} "
              f"{'vs grid':>8} {'stored GiB':>10} {'peak worker RSS MiB':>22} {'x limit':>8}")
        for size in args.size:
            shape = (size,) * 3
            path = folder / f"noise-{size}.zarr"
            result = noise.to_zarr(path, shape, step=args.step, chunks=args.chunks, compressor=args.compressor,
                                   overwrite=True, progress=False)
            peaks = client.run(_peak_rss_bytes)
            volume = int(np.prod(shape)) * noise.dtype.itemsize
            rate = np.prod(shape) / result.seconds / 1e6
            checked = _spot_check(noise, path, shape, args.step, result.chunks)
            peak = max(peaks.values())
            print(f"{'x'.join(map(str, shape)):>14} {volume / GIB:7.2f} {volume / limit:8.1f} {result.seconds:8.1f} "
                  f"{rate:11.1f} {volume / MIB / result.seconds:7.0f} {rate / baseline:8.2f} "
                  f"{result.stored_bytes() / GIB:10.2f} "
                  f"{' '.join(f'{p / MIB:.0f}' for p in peaks.values()):>22} {peak / limit:8.2f}"
                  f"   ({result.chunks_total} chunks, {checked} checked against Noise.grid_region)")
            shutil.rmtree(path)
    print(f"peak RSS of this (client) process: {_peak_rss_bytes() / MIB:.0f} MiB (includes the baseline slab)")
    if not args.dir:
        shutil.rmtree(folder)


if __name__ == "__main__":
    main()
