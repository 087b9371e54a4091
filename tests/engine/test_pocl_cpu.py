"""The LLVM CPU name given to a PoCL CPU device whose LLVM does not know the CPU."""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pytest

from pyperlin_cl.engine import pocl_cpu

ZEN5_FLAGS = frozenset("fpu sse2 ssse3 sse4_1 sse4_2 popcnt cx16 movbe f16c avx avx2 fma bmi1 bmi2 "
                       "sha_ni vaes vpclmulqdq avx512f avx512bw avx512cd avx512dq avx512vl".split())


@pytest.mark.parametrize("flags, vendor, expected", [
    (ZEN5_FLAGS, "AuthenticAMD", "znver3"),
    (ZEN5_FLAGS, "GenuineIntel", "x86-64-v4"),
    (ZEN5_FLAGS - {"avx512bw"}, "GenuineIntel", "x86-64-v3"),
    (ZEN5_FLAGS - {"sha_ni"}, "AuthenticAMD", "x86-64-v4"),
    (frozenset("sse2 ssse3 sse4_2 popcnt cx16".split()), "AuthenticAMD", "x86-64-v2"),
    (frozenset({"sse2"}), "GenuineIntel", "x86-64"),
])
def test_known_cpu_name_follows_the_flags(flags, vendor, expected):
    assert pocl_cpu.known_cpu_name(flags, vendor) == expected


def test_cpu_flags_reads_the_flags_line(tmp_path):
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nvendor_id\t: AuthenticAMD\nflags\t\t: fpu avx2 fma\n\nflags\t: other\n")
    assert pocl_cpu.cpu_flags(str(info)) == {"fpu", "avx2", "fma"}
    assert pocl_cpu.cpu_flags(str(tmp_path / "absent")) == frozenset()


def test_the_record_scan_finds_only_the_triple_and_generic_pair():
    import ctypes
    triple, generic, other = (ctypes.create_string_buffer(s) for s in
                              (b"x86_64-unknown-linux-gnu", b"generic", b"aarch64-linux-gnu"))
    record = (ctypes.c_uint64 * 8)(0, ctypes.addressof(other), ctypes.addressof(generic),
                                   ctypes.addressof(triple), ctypes.addressof(generic), 1, 2, 3)
    slot = pocl_cpu._cpu_name_slot(ctypes.addressof(record))
    assert slot == ctypes.addressof(record) + 4 * 8    # not index 2: its neighbour is no triple
    lone = (ctypes.c_uint64 * 4)(ctypes.addressof(generic), 0, 0, 0)
    assert pocl_cpu._cpu_name_slot(ctypes.addressof(lone)) is None


def test_the_session_device_builds_and_runs_a_kernel(queue):
    # On a CPU this PoCL's LLVM names "generic", every build fails without the new name.
    pocl_cpu.ensure_buildable(queue.device)
    assert pocl_cpu.ensure_buildable(queue.device) == pocl_cpu._checked[queue.device.int_ptr]
    program = cl.Program(queue.context, "__kernel void twice(__global float *a) "
                                        "{ a[get_global_id(0)] = 2.0f * get_global_id(0); }").build()
    out = np.empty(16, np.float32)
    buffer = cl.Buffer(queue.context, cl.mem_flags.WRITE_ONLY, out.nbytes)
    program.twice(queue, out.shape, None, buffer)
    cl.enqueue_copy(queue, out, buffer)
    assert np.array_equal(out, 2 * np.arange(16, dtype=np.float32))
    if "-generic" not in queue.device.version:
        assert pocl_cpu.ensure_buildable(queue.device) is None
