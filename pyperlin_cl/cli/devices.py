"""``pyperlin-cl devices``: the OpenCL devices, and which one is the default and why."""

from __future__ import annotations

import argparse

from ..engine.device import all_devices, default_device, describe
from ..engine.pocl_cpu import ensure_buildable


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
    print(f"default (*): {reason}")
    return 0
