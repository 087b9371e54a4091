"""Concurrency and steady memory: one Noise shared by 8 threads; many Noise objects created and dropped."""

from __future__ import annotations

import gc
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import psutil
import pyopencl as cl
import pytest

import pyperlin_cl as pn
from pyperlin_cl.accuracy import noise_tolerance
from pyperlin_cl.engine.program import cached_program_count
from reference_values import reference_grid


def live_buffers() -> int:
    gc.collect()
    return sum(1 for obj in gc.get_objects() if isinstance(obj, cl.MemoryObjectHolder))


def rss_mib() -> float:
    return psutil.Process().memory_info().rss / 2**20


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("variant", [pn.PRESETS["original"], pn.PRESETS["improved"]], ids=lambda v: v.name)
def test_one_noise_from_eight_threads(queue, variant, dtype):
    # Small tiles, so every call is many launches and copies that interleave between threads.
    noise = pn.Noise(variant, dtype=dtype, octaves=3, seed=9, max_tile_bytes=4096, device=queue)
    jobs = [((6, 20, 33), (0.5 * k, -1.25 * k, 3.0 + k), 0.21) if k % 3 == 0 else
            ((40, 70), (k, -k), (0.13, 0.17)) if k % 3 == 1 else
            ((2500,), -k * 7.5, 0.05) for k in range(24)]
    points = [np.random.default_rng(k).uniform(-50, 50, size=(700, 1 + k % 3)) for k in range(8)]
    serial_grids = [noise.grid(*job) for job in jobs]
    serial_points = [noise.at(p) for p in points]

    def work(k: int):
        return noise.grid(*jobs[k]) if k < len(jobs) else noise.at(points[k - len(jobs)])

    with ThreadPoolExecutor(max_workers=8) as pool:
        for _ in range(3):
            results = list(pool.map(work, range(len(jobs) + len(points))))
            for got, expected in zip(results, serial_grids + serial_points):
                assert got.tobytes() == expected.tobytes()
    # ... and the serial results are right, not merely repeatable.
    shape, origin, step = jobs[0]
    np.testing.assert_allclose(serial_grids[0], reference_grid(noise, shape, origin, step),
                               rtol=0, atol=noise_tolerance(noise, 3))


def test_many_noise_objects_on_one_queue_keep_memory_flat(queue):
    # 1,000 grids, each from a Noise created and dropped: no growth in RSS, buffers or programs.
    def one(i: int) -> np.ndarray:
        noise = pn.Noise("improved", octaves=2, device=queue)
        return noise.grid((128, 128), origin=(i, -i), step=0.05)

    for i in range(100):  # warm-up: program build, allocator pools
        one(i)
    buffers, programs, start = live_buffers(), cached_program_count(), rss_mib()
    first = one(0)
    for i in range(1, 1000):
        one(i)
    gc.collect()
    grown = rss_mib() - start
    assert one(0).tobytes() == first.tobytes()
    assert live_buffers() == buffers and cached_program_count() == programs
    assert grown < 16, f"RSS grew by {grown:.1f} MiB over 1,000 grids of 64 KiB each"


def test_noise_objects_with_their_own_contexts_release_their_programs(queue):
    # Every Noise given a context of its own; dropping it must drop its program.
    gc.collect()
    programs, buffers = cached_program_count(), live_buffers()
    for i in range(10):  # warm-up
        pn.Noise(device=cl.Context([queue.device])).grid((64, 64), origin=i)
    gc.collect()
    start = rss_mib()
    for i in range(60):
        noise = pn.Noise(device=cl.Context([queue.device]))
        noise.grid((64, 64), origin=i)
        del noise
    gc.collect()
    assert cached_program_count() == programs and live_buffers() == buffers
    grown = rss_mib() - start
    assert grown < 16, f"RSS grew by {grown:.1f} MiB over 60 contexts"
