"""Resident memory, live OpenCL buffers and cached programs over 1,000 grids from Noise objects created and dropped.

Run: ``python benchmarks/steady_memory.py [--grids 1000] [--contexts 60]``. Prints one line per
100 grids and the growth after the warm-up; a flat line means nothing is leaked per grid.
"""

from __future__ import annotations

import argparse
import gc

import psutil
import pyopencl as cl

import pyperlin_cl as pn
from pyperlin_cl.engine.device import describe, resolve_queue
from pyperlin_cl.engine.program import cached_program_count


def live_buffers() -> int:
    gc.collect()
    return sum(1 for obj in gc.get_objects() if isinstance(obj, cl.MemoryObjectHolder))


def rss_mib() -> float:
    return psutil.Process().memory_info().rss / 2**20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, default=1000)
    parser.add_argument("--contexts", type=int, default=60)
    args = parser.parse_args()
    queue = resolve_queue(None)
    info = describe(queue.device)
    print(f"device: {info.platform} / {info.name}")
    print("one shared queue, a new Noise per 128x128 float32 grid (64 KiB):")
    for i in range(100):
        pn.Noise(octaves=2, device=queue).grid((128, 128), origin=i)
    start = rss_mib()
    for i in range(args.grids):
        pn.Noise(octaves=2, device=queue).grid((128, 128), origin=(i, -i), step=0.05)
        if (i + 1) % 100 == 0:
            print(f"  after {i + 1:5d} grids: RSS {rss_mib():7.1f} MiB, buffers {live_buffers()}, "
                  f"programs {cached_program_count()}")
    print(f"  growth over {args.grids} grids: {rss_mib() - start:+.1f} MiB "
          f"({args.grids * 64 / 1024:.0f} MiB of output computed)")
    print(f"a new context per Noise ({args.contexts} of them), each dropped:")
    for i in range(10):
        pn.Noise().grid((64, 64), origin=i)
    gc.collect()
    start = rss_mib()
    for i in range(args.contexts):
        pn.Noise().grid((64, 64), origin=i)
    gc.collect()
    print(f"  growth {rss_mib() - start:+.1f} MiB, buffers {live_buffers()}, programs {cached_program_count()}")


if __name__ == "__main__":
    main()
