"""Resource limits and device faults: refused before allocating, or a clear error, and nothing broken after."""

from __future__ import annotations

import time
import tracemalloc

import numpy as np
import pyopencl as cl
import pytest

import pyperlin_cl as pn
from faults import failing_allocation_after, failing_launch, out_of_resources


@pytest.fixture
def buffer_calls(monkeypatch):
    """Count device buffer creations (the real pyopencl.Buffer is still called)."""
    calls = []
    real = cl.Buffer

    def counting(*args, **kwargs):
        calls.append(args)
        return real(*args, **kwargs)

    monkeypatch.setattr(cl, "Buffer", counting)
    return calls


@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("shape", [(100_000,) * 3, (10**13,), (3 * 10**6, 10**6)])
def test_output_larger_than_host_memory_is_refused_before_allocating(queue, shape, dtype, buffer_calls):
    noise = pn.Noise(dtype=dtype, device=queue)
    buffer_calls.clear()
    tracemalloc.start()
    started = time.perf_counter()
    with pytest.raises(MemoryError) as caught:
        noise.grid(shape)
    elapsed = time.perf_counter() - started
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    message = str(caught.value)
    assert "out=" in message and "memmap" in message and "chunked" in message and str(shape) in message
    assert buffer_calls == [] and peak < 2**20 and elapsed < 1.0


def test_device_resident_output_beyond_the_device_limit_is_refused(queue, buffer_calls):
    noise = pn.Noise(device=queue)
    side = int(round((queue.device.max_mem_alloc_size / 4 * 2) ** (1 / 3))) + 1
    buffer_calls.clear()
    with pytest.raises(ValueError, match="device-resident grid"):
        noise.grid((side, side, side), on_device=True)
    assert buffer_calls == []


def test_huge_grid_into_a_memmap_is_accepted(queue, tmp_path):
    # The remedy the error suggests works: a grid bigger than the tile limit, tile by tile into a file.
    noise = pn.Noise(device=queue, max_tile_bytes=2**16)
    out = np.lib.format.open_memmap(tmp_path / "g.npy", mode="w+", dtype=np.float32, shape=(8, 64, 96))
    noise.grid(out.shape, step=0.1, out=out)
    out.flush()
    assert np.load(tmp_path / "g.npy").tobytes() == pn.Noise(device=queue).grid(out.shape, step=0.1).tobytes()


def runner(queue, call: str):
    noise = pn.Noise(octaves=2, device=queue, max_tile_bytes=4 * 64)  # many tiles / point chunks
    points = np.random.default_rng(1).uniform(-9, 9, size=(500, 3))
    return (lambda: noise.grid((6, 7, 64), step=0.1)) if call == "grid" else (lambda: noise.at(points))


@pytest.mark.parametrize("call", ["grid", "at"])
def test_device_allocation_failure_mid_run_is_a_clear_error(queue, call, monkeypatch):
    run = runner(queue, call)
    clean = run()
    failing_allocation_after(monkeypatch, successes=12)  # the first tiles succeed, then the device is full
    with pytest.raises(MemoryError) as caught:
        run()
    message = str(caught.value)
    assert "ran out of memory" in message and "max_tile_bytes" in message and queue.device.name.strip() in message
    assert "clCreateBuffer" in message and isinstance(caught.value.__cause__, cl.MemoryError)
    monkeypatch.undo()
    assert run().tobytes() == clean.tobytes()  # the Noise is intact afterwards


@pytest.mark.parametrize("call", ["grid", "at"])
def test_driver_error_mid_run_is_a_clear_error(queue, call, monkeypatch):
    run = runner(queue, call)
    clean = run()
    failing_allocation_after(monkeypatch, successes=12, oversize=True)
    with pytest.raises(RuntimeError) as caught:
        run()
    assert "failed on" in str(caught.value) and "INVALID_BUFFER_SIZE" in str(caught.value)
    assert isinstance(caught.value.__cause__, cl.Error)
    monkeypatch.undo()
    assert run().tobytes() == clean.tobytes()


def test_kernel_launch_failure_is_a_clear_error(queue, monkeypatch):
    noise = pn.Noise(device=queue, max_tile_bytes=4 * 64)
    clean = noise.grid((5, 64), step=0.1)
    failing_launch(monkeypatch, at=3, error=out_of_resources)  # simulated: the device cannot run the third tile
    with pytest.raises(MemoryError) as caught:
        noise.grid((5, 64), step=0.1)
    assert "computing the grid ran out of memory" in str(caught.value) and "clEnqueueNDRangeKernel" in str(caught.value)
    monkeypatch.undo()
    assert noise.grid((5, 64), step=0.1).tobytes() == clean.tobytes()
