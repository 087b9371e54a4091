"""Device choice, queues, program reuse and the fp64 check."""

import numpy as np
import pyopencl as cl
import pytest

import pyperlin_cl as pn
from pyperlin_cl.engine import device as dev
from pyperlin_cl.engine import program


def test_default_device_is_never_a_simulator():
    chosen, reason = dev.default_device()
    assert not dev.is_simulator(chosen)
    assert reason


def test_default_prefers_gpu_then_pocl(monkeypatch):
    class Platform:
        def __init__(self, name):
            self.name = name

    class Device:
        def __init__(self, platform, kind):
            self.platform, self.type, self.name = Platform(platform), kind, platform

    simulator = Device("Oclgrind", cl.device_type.CPU)
    pocl = Device("Portable Computing Language", cl.device_type.CPU)
    gpu = Device("NVIDIA CUDA", cl.device_type.GPU)
    monkeypatch.setattr(dev, "all_devices", lambda: [simulator, pocl, gpu])
    assert dev.default_device()[0] is gpu
    monkeypatch.setattr(dev, "all_devices", lambda: [simulator, pocl])
    assert dev.default_device()[0] is pocl
    monkeypatch.setattr(dev, "all_devices", lambda: [simulator])
    with pytest.raises(RuntimeError, match="no usable OpenCL device"):
        dev.default_device()


def test_device_arguments(queue):
    assert dev.resolve_queue(queue) is queue
    from_context = dev.resolve_queue(queue.context)
    assert from_context.context == queue.context
    from_device = dev.resolve_queue(queue.device)
    assert from_device.device == queue.device
    assert dev.resolve_queue("cpu").device.type & cl.device_type.CPU


def test_device_string_without_match_lists_devices():
    with pytest.raises(ValueError, match="matches no OpenCL device.*available"):
        dev.resolve_queue("no-such-device-anywhere")
    with pytest.raises(TypeError, match="device must be"):
        dev.resolve_queue(3.5)


def test_default_and_named_devices_share_one_queue_per_process(monkeypatch):
    monkeypatch.delenv("PYOPENCL_CTX", raising=False)
    chosen, _ = dev.default_device()
    default = dev.resolve_queue(None)
    assert dev.resolve_queue(None) is default and dev.resolve_queue(chosen) is default
    a, b = pn.Noise(seed=1), pn.Noise(seed=2)
    assert a.queue is b.queue is default and a.program is b.program  # built once for both
    # three potentials made the ordinary way combine (they share the context)
    curl = pn.CurlNoise(potentials=(a, b, pn.Noise(seed=3)))
    assert curl.grid((3, 4, 5)).shape == (3, 3, 4, 5)
    # a context passed in stays the caller's own
    assert dev.resolve_queue(cl.Context([chosen])).context != default.context


def test_pyopencl_ctx_is_honoured(monkeypatch):
    monkeypatch.setenv("PYOPENCL_CTX", "0")
    queue = dev.resolve_queue(None)
    assert queue.device.platform == cl.get_platforms()[0]


def test_float64_on_a_device_without_it_is_refused(queue, monkeypatch):
    import pyperlin_cl.noise as noise_module

    monkeypatch.setattr(noise_module, "supports_fp64", lambda device: False)
    with pytest.raises(ValueError, match="dtype='float64' needs a device with double precision"):
        pn.Noise(dtype="float64", device=queue)


def test_programs_are_built_once_per_context_and_options(queue):
    program.clear_program_cache()
    assert program.cached_program_count() == 0
    a = pn.Noise("improved", device=queue)
    b = pn.Noise("improved", device=queue, seed=3)  # other tables, same build options
    c = pn.Noise("original", device=queue)
    assert a.program is b.program
    assert a.program is not c.program
    assert program.cached_program_count() == 2
    assert all(isinstance(k, cl.Kernel) for k in a.program.kernels.values())


def test_noise_pickles_by_parameters(queue):
    import pickle

    noise = pn.Noise("original", seed=5, octaves=3, period=(4, 4, 4), device=queue)
    clone = pickle.loads(pickle.dumps(noise))
    assert clone.parameters() == noise.parameters()
    assert np.array_equal(clone.grid((4, 5, 6), step=0.3), noise.grid((4, 5, 6), step=0.3))
    user = pn.Noise("original", perm=np.arange(256)[::-1], device=queue)
    assert np.array_equal(pickle.loads(pickle.dumps(user)).at([[0.3, 0.2, 0.1]]), user.at([[0.3, 0.2, 0.1]]))
