"""``pyperlin-cl devices``: the OpenCL devices, the runtimes registered from Python packages, and
which device is the default and why."""

from __future__ import annotations

import argparse

from ..engine.device import all_devices, default_device, describe
from ..engine.pocl_cpu import ensure_buildable
from ..engine.runtimes import Registration, load_error, registrations


def command_devices(args: argparse.Namespace) -> int:
    try:
        chosen, reason = default_device()
    except RuntimeError as error:
        chosen, reason = None, str(error)
    devices = all_devices()
    if not devices:
        print("no OpenCL platforms found (install pocl-binary-distribution for a CPU device)")
    for device in devices:
        info = describe(device)
        mark = "*" if chosen is not None and device.int_ptr == chosen.int_ptr else " "
        print(f"{mark} {info.platform} / {info.name}: {info.kind}, {info.compute_units} compute units, "
              f"fp64 {'yes' if info.fp64 else 'no'}, max allocation {info.max_alloc_bytes / 2**30:.1f} GiB, "
              f"global memory {info.global_mem_bytes / 2**30:.1f} GiB{', simulator' if info.simulator else ''}")
        if (cpu := ensure_buildable(device)) is not None:
            print(f"    builds for LLVM CPU {cpu!r}: this PoCL's LLVM does not know the CPU and names it "
                  "'generic', which its compiler refuses (pocl/pocl#1049)")
    platforms = {device.platform.name.strip().lower() for device in devices}
    for registration in registrations():
        print(f"runtime: {registration_line(registration, platforms)}")
    print(f"default (*): {reason}")
    return 0


def registration_line(registration: Registration, platforms: set[str]) -> str:
    """What became of one runtime from a Python package (:mod:`pyperlin_cl.engine.runtimes`)."""
    runtime = registration.runtime
    if not registration.registered:
        where = f" at {registration.path}" if registration.path else ""
        return f"{runtime.title}{where}: skipped, {registration.reason}"
    if any(runtime.platform in name for name in platforms):
        return f"{runtime.title}: {registration.path} {registration.reason}, listed above"
    error = load_error(registration.path)
    why = f"the dynamic loader cannot open it: {error}" if error else \
        "the process had listed the OpenCL platforms before pyperlin-cl registered it"
    return f"{runtime.title}: {registration.path} {registration.reason}, but not listed: {why}"
