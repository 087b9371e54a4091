"""PoCL 3.0 on CPUs newer than its LLVM: naming the CPU so that kernels build at all.

PoCL from PyPI (``pocl-binary-distribution`` 3.0) carries LLVM 14, which names an x86 CPU it
does not know (AMD Zen 5, CPU family 26, for one) ``"generic"``. PoCL passes that name to clang
as the target CPU, clang refuses it, and every build fails with ``unknown target CPU
'generic'`` (pocl/pocl#1049). PoCL 3.0 reads no setting that changes the name.

:func:`ensure_buildable` mends this before a build: on a PoCL CPU device whose LLVM CPU name
is ``"generic"`` it points the name at a CPU LLVM 14 knows whose instructions this CPU has
(:func:`known_cpu_name`): ``znver3`` on an AMD CPU with Zen 3's instructions (LLVM 14 names
Zen 4 so too), else the newest x86-64 micro-architecture level the CPU's flags allow. The name
lives in PoCL's device record, beside the target triple; it is found by reading that record
through ``/proc/self/mem`` (a read of an unmapped address fails with an error there, never a
crash) and changed only where the pair is exactly (``x86_64-...``, ``"generic"``). Any other
device, platform or layout is left as it is.
"""

from __future__ import annotations

import ctypes
import os
import struct
import threading

import pyopencl as cl

POCL_PLATFORM = "portable computing language"
GENERIC = b"generic\0"
#: How far into PoCL's device record to look for the (triple, cpu) pair (it sits at 632/640 in
#: PoCL 3.0's layout; the margin covers other builds of the same record).
RECORD_SCAN_BYTES = 4096
#: x86-64 micro-architecture levels (the psABI's), newest first, with the /proc/cpuinfo flags
#: each needs.
X86_64_LEVELS = (
    ("x86-64-v4", ("avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl", "avx2", "fma", "bmi2")),
    ("x86-64-v3", ("avx2", "fma", "bmi1", "bmi2", "movbe", "f16c")),
    ("x86-64-v2", ("sse4_2", "ssse3", "popcnt", "cx16")),
    ("x86-64", ()),
)

_lock = threading.Lock()
_checked: dict[int, str | None] = {}
#: The replacement names, owned here for the life of the process (PoCL keeps the pointer).
_names: list[ctypes.Array] = []


def cpu_flags(cpuinfo: str = "/proc/cpuinfo") -> frozenset[str]:
    """The instruction-set flags of this machine's first CPU (empty where the file is absent)."""
    try:
        with open(cpuinfo, encoding="ascii", errors="replace") as handle:
            for line in handle:
                if line.startswith("flags"):
                    return frozenset(line.partition(":")[2].split())
    except OSError:
        pass
    return frozenset()


def x86_64_level(flags: frozenset[str]) -> str:
    """The newest x86-64 level whose flags are all in ``flags`` (the last level needs none)."""
    return next(name for name, needed in X86_64_LEVELS if all(flag in flags for flag in needed))


def known_cpu_name(flags: frozenset[str], vendor: str) -> str:
    """The LLVM 14 CPU name to build for on a CPU it names "generic".

    An unknown AMD CPU is a Zen newer than Zen 3, which has every Zen 3 instruction: ``znver3``
    schedules for it, with faster kernels than ``x86-64-v4`` (docs/benchmarks.md, Engine notes)
    and the same bits (``tests/test_output_hashes.py``).
    """
    if "AMD" in vendor.upper() and {"avx2", "fma", "bmi2", "sha_ni", "vaes", "vpclmulqdq"} <= flags:
        return "znver3"
    return x86_64_level(flags)


def _read(memory: int, address: int, size: int) -> bytes | None:
    if not 4096 <= address < 1 << 47:
        return None
    try:
        return os.pread(memory, size, address)
    except OSError:
        return None


def _cpu_name_slot(record: int) -> int | None:
    """The address of the LLVM CPU name pointer in PoCL's device record at ``record``, when it
    holds ``"generic"`` right after an x86-64 target triple; else None."""
    try:
        memory = os.open("/proc/self/mem", os.O_RDONLY)
    except OSError:
        return None
    try:
        words = _read(memory, record, RECORD_SCAN_BYTES)
        if words is None:
            return None
        for offset in range(8, len(words) - 7, 8):
            (name,) = struct.unpack_from("<Q", words, offset)
            if _read(memory, name, len(GENERIC)) != GENERIC:
                continue
            (triple,) = struct.unpack_from("<Q", words, offset - 8)
            if (_read(memory, triple, 7) or b"") == b"x86_64-":
                return record + offset
        return None
    finally:
        os.close(memory)


def ensure_buildable(device: cl.Device) -> str | None:
    """Give a PoCL CPU device that LLVM names ``"generic"`` a target CPU clang accepts.

    Returns the name set (once per device and process), or None where nothing was changed.
    """
    key = device.int_ptr
    with _lock:
        if key in _checked:
            return _checked[key]
        chosen = None
        if (POCL_PLATFORM in device.platform.name.lower() and device.type & cl.device_type.CPU
                and device.version.rstrip().endswith("-generic")):
            slot = _cpu_name_slot(key)
            if slot is not None:
                name = ctypes.create_string_buffer(known_cpu_name(cpu_flags(), device.vendor).encode())
                _names.append(name)
                ctypes.c_uint64.from_address(slot).value = ctypes.addressof(name)
                chosen = name.value.decode()
        _checked[key] = chosen
        return chosen
