"""Choosing an OpenCL device and making its command queue.

``resolve_queue(device)`` turns what a user passes as ``device=`` into a command queue:

* ``None`` -- ``PYOPENCL_CTX`` if set (pyopencl's own selection syntax), else the default:
  a GPU first, then PoCL's CPU device, then any other CPU (Intel's CPU runtime, say: on the same
  CPU PoCL computes grids faster, 1.3-2x from 4 octaves on: docs/benchmarks.md); never a simulator
  (Oclgrind registers itself as a platform and may come first in the list).
* a string -- ``"gpu"``, ``"cpu"``, ``"pocl"``, ``"intel"`` (Intel's OpenCL platforms: its CPU
  runtime, or its GPU driver), ``"oclgrind"``, or any other text matched against "platform name /
  device name" (case-insensitive substring).
* a ``pyopencl.Device`` -- that device.
* a ``pyopencl.Context`` or ``CommandQueue`` -- used as given.

A device reached by the first three ways gets one context and queue per process, shared by
every noise object that names it so (programs are built per context, so objects with contexts
of their own would each build them again, and could not be combined: ``CurlNoise`` of three
``Noise``).
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass
from typing import Union

import pyopencl as cl

from . import runtimes
from .pocl_cpu import POCL_PLATFORM, ensure_buildable

# before any platform list: the loader reads OCL_ICD_FILENAMES then (see .runtimes)
runtimes.register()

DeviceLike = Union[None, str, cl.Device, cl.Context, cl.CommandQueue]

SIMULATOR_PLATFORMS = ("oclgrind",)
#: Short names of platforms for ``device=`` (matched against the platform's name only).
PLATFORM_ALIASES = {"pocl": POCL_PLATFORM, "intel": "intel(r) opencl"}


@dataclass(frozen=True)
class DeviceInfo:
    """What the package reports about a device (``pyperlin-cl devices``)."""

    platform: str
    name: str
    kind: str
    fp64: bool
    max_alloc_bytes: int
    global_mem_bytes: int
    compute_units: int
    simulator: bool


def describe(device: cl.Device) -> DeviceInfo:
    """A plain summary of ``device``."""
    platform = device.platform.name.strip()
    return DeviceInfo(
        platform=platform,
        name=device.name.strip(),
        kind="gpu" if device.type & cl.device_type.GPU else "cpu" if device.type & cl.device_type.CPU else "other",
        fp64=supports_fp64(device),
        max_alloc_bytes=int(device.max_mem_alloc_size),
        global_mem_bytes=int(device.global_mem_size),
        compute_units=int(device.max_compute_units),
        simulator=is_simulator(device),
    )


def supports_fp64(device: cl.Device) -> bool:
    """True when the device does double precision (cl_khr_fp64 or a non-zero fp64 config)."""
    try:
        if device.double_fp_config:
            return True
    except cl.Error:
        pass
    return "cl_khr_fp64" in device.extensions


def shares_host_memory(device: cl.Device) -> bool:
    """Whether ``device`` computes in the host's own memory: a CPU device (not a simulator) that
    reports its memory unified with the host's. On such a device a ``USE_HOST_PTR`` buffer over a
    host array is that array (PoCL's and Intel's CPU runtimes), so kernels write a grid in place,
    with no device buffer to allocate and fault in and no copy after. A simulator keeps memory of
    its own to check accesses, so it copies."""
    if not device.type & cl.device_type.CPU or is_simulator(device):
        return False
    try:
        return bool(device.host_unified_memory)
    except cl.Error:  # deprecated query (OpenCL 2.0): a runtime may refuse it
        return False


def is_simulator(device: cl.Device) -> bool:
    """True for devices of simulator platforms such as Oclgrind."""
    return any(name in device.platform.name.lower() for name in SIMULATOR_PLATFORMS)


def all_devices() -> list[cl.Device]:
    """Every device of every platform, in platform order; an empty list without any ICD."""
    try:
        platforms = cl.get_platforms()
    except cl.Error:
        return []
    devices = []
    for platform in platforms:
        try:
            devices.extend(platform.get_devices())
        except cl.Error:
            continue
    return devices


def _default_rank(device: cl.Device) -> int | None:
    """Rank for the default choice (lower is better; ties go to the first listed); None rules
    the device out."""
    if is_simulator(device):
        return None
    if device.type & cl.device_type.GPU:
        return 0
    if POCL_PLATFORM in device.platform.name.lower():
        return 1
    if device.type & cl.device_type.CPU:
        return 2
    return 3


_DEFAULT_REASONS = ("first GPU", "PoCL CPU device (no GPU found; before other CPU runtimes: faster for grids)",
                    "first CPU device (no GPU or PoCL)", "first non-simulator device")


def default_device() -> tuple[cl.Device, str]:
    """The device chosen when none is given, and why it was chosen."""
    ranked = [(rank, index, d) for index, d in enumerate(all_devices())
              if (rank := _default_rank(d)) is not None]
    if not ranked:
        raise RuntimeError("no usable OpenCL device found: install the 'pocl-binary-distribution' "
                           "package (pip) for a CPU device, or a GPU vendor's OpenCL driver")
    rank, _, device = min(ranked, key=lambda item: (item[0], item[1]))
    return device, _DEFAULT_REASONS[rank]


def find_device(text: str) -> cl.Device:
    """The first device matching ``text``: a type (gpu/cpu), a platform alias, or a name substring."""
    wanted = text.strip().lower()
    if not wanted:    # an empty substring would match every device, the simulator first
        raise ValueError(f"device must be gpu, cpu, pocl, intel or part of a device's name, got {text!r}")
    devices = all_devices()
    if wanted in ("gpu", "cpu", "accelerator"):
        kind = {"gpu": cl.device_type.GPU, "cpu": cl.device_type.CPU,
                "accelerator": cl.device_type.ACCELERATOR}[wanted]
        # in the default's order: "cpu" is PoCL's device where the default would be
        matches = sorted((d for d in devices if d.type & kind and not is_simulator(d)), key=_default_rank)
    elif wanted in PLATFORM_ALIASES:  # by platform: on an Intel CPU, PoCL's device name holds "Intel" too
        matches = [d for d in devices if PLATFORM_ALIASES[wanted] in d.platform.name.lower()]
    else:
        matches = [d for d in devices if wanted in f"{d.platform.name} / {d.name}".lower()]
    if not matches:
        available = "; ".join(f"{d.platform.name.strip()} / {d.name.strip()}" for d in devices) or "none"
        raise ValueError(f"device {text!r} matches no OpenCL device (available: {available})")
    return matches[0]


def make_queue(context: cl.Context, device: cl.Device | None = None) -> cl.CommandQueue:
    """An in-order queue with profiling enabled (benchmarks read kernel times from events).

    Its device is made able to build programs first (:func:`ensure_buildable`).
    """
    device = device or context.devices[0]
    ensure_buildable(device)
    return cl.CommandQueue(context, device,
                           properties=cl.command_queue_properties.PROFILING_ENABLE)


def resolve_queue(device: DeviceLike = None) -> cl.CommandQueue:
    """The command queue for ``device=`` (see the module docstring for what it accepts).

    A device chosen by default, by name or as a ``pyopencl.Device`` gets one context and queue
    per process (:func:`shared_queue`): noise objects made the ordinary way share them, and with
    them their built programs. A context or queue passed in is used as it is."""
    if isinstance(device, cl.CommandQueue):
        return device
    if isinstance(device, cl.Context):
        return make_queue(device)
    if isinstance(device, cl.Device):
        return shared_queue(device)
    if device is None:
        selection = os.environ.get("PYOPENCL_CTX")
        if selection:
            return _shared(("PYOPENCL_CTX", selection), lambda: _queue_of(cl.create_some_context(interactive=False)))
        chosen, _ = default_device()
        return shared_queue(chosen)
    if isinstance(device, str):
        return shared_queue(find_device(device))
    raise TypeError("device must be None, a string such as 'gpu', 'cpu' or 'pocl', or a pyopencl "
                    f"Device, Context or CommandQueue; got {type(device).__name__}")


#: Each shared queue with its context: the context is held too, as Intel's CPU runtime refuses a
#: context that its queue alone keeps (``clRetainContext`` on it fails with INVALID_CONTEXT).
_shared_queues: dict[tuple, tuple[cl.CommandQueue, cl.Context]] = {}
_shared_lock = threading.Lock()


def shared_queue(device: cl.Device) -> cl.CommandQueue:
    """This process's queue on ``device`` (an in-order queue of a context of its own), made on first use."""
    return _shared(("device", device.int_ptr), lambda: _queue_of(cl.Context([device]), device))


def _queue_of(context: cl.Context, device: cl.Device | None = None) -> tuple[cl.CommandQueue, cl.Context]:
    return make_queue(context, device), context


def _shared(key: tuple, make) -> cl.CommandQueue:
    # keyed by process too: a forked child cannot use its parent's context
    key = (os.getpid(), *key)
    with _shared_lock:
        held = _shared_queues.get(key)
        if held is None:
            held = _shared_queues[key] = make()
        return held[0]


def clear_shared_queues() -> None:
    """Forget the shared queues: the next default, named or ``Device`` choice makes new ones."""
    with _shared_lock:
        _shared_queues.clear()


def host_memory_bytes() -> int | None:
    """This machine's physical memory, or None where the system does not say."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None
