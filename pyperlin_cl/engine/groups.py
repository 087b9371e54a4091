"""Work-group sizes of the kernel launches: one size per kernel on CPU devices, the runtime's
choice elsewhere.

PoCL compiles a kernel again for every work-group size it is launched with (a second or more
each on a small CPU). A launch that leaves the size to the runtime gets one picked from the
global size, so a kernel launched over many grid shapes would be compiled once per shape. On
CPU devices every launch of a kernel therefore takes the same size, and its global size is
rounded up to a multiple of it: the kernels skip the work-items past their data. Kernels whose
loop over a group's work-items PoCL vectorises only without such a test (the direct grid
kernels: docs/benchmarks.md, Engine notes) take up to three launches instead, of three widths
(:func:`column_launches`): the columns up to a multiple of 64, then of 8, then the rest one wide.
Elsewhere (GPUs, where a size costs no compile) the runtime chooses, over the exact global size.
"""

from __future__ import annotations

import pyopencl as cl

#: The CPU work-group of one-dimensional launches (points, 1D grids split in the kernel).
LINE_GROUP = (256,)


def fixed_groups(device: cl.Device) -> bool:
    """Whether launches on ``device`` take fixed work-group sizes (CPU devices)."""
    return bool(device.type & cl.device_type.CPU)


def rounded_up(work: tuple[int, ...], local: tuple[int, ...]) -> tuple[int, ...]:
    """``work`` with each size rounded up to a multiple of ``local``'s."""
    return tuple(-(-int(n) // size) * size for n, size in zip(work, local))


def launch_groups(device: cl.Device, work: tuple[int, ...],
                  cpu_local: tuple[int, ...]) -> tuple[tuple[int, ...], tuple[int, ...] | None]:
    """(global, local) sizes of a launch over ``work`` work-items: ``cpu_local`` on CPU devices,
    with the global size rounded up to it; elsewhere the exact size and the runtime's choice."""
    if not fixed_groups(device):
        return tuple(int(n) for n in work), None
    return rounded_up(work, cpu_local), tuple(cpu_local)


def whole_groups(device: cl.Device, count: int, cpu_local: tuple[int, ...]) -> int:
    """How many work-items a one-dimensional launch over ``count`` items of data should take so
    that no work-item of a group falls past the data: ``count`` rounded up to ``cpu_local`` on CPU
    devices (the caller pads its data to it), ``count`` elsewhere.

    Why: CPU compilers vectorise a kernel across a group's work-items, and a vector of work-items
    of which some leave early (``if (p >= n) return``) may run through the kernel's scalar code
    instead. Intel's CPU compiler contracts ``a * b + c`` into fused multiply-adds otherwise in
    its scalar code than in its vector code (OpenCL C allows either): the last partial vector's
    points differ from the grid's in their last bit (up to a few per hundred points), where its
    vector code gives PoCL's bits. Over whole groups of data every work-item takes the vector code.
    """
    if not fixed_groups(device):
        return int(count)
    return rounded_up((count,), cpu_local[:1])[0]


#: The CPU work-group widths along x of the launches split by columns, widest first: 64, then 8
#: (the vector width the compiler takes across work-items), then single columns.
COLUMN_GROUPS = (64, 8, 1)


def column_launches(device: cl.Device, work: tuple[int, ...], widths: tuple[int, ...] = COLUMN_GROUPS
                    ) -> list[tuple[tuple[int, ...], tuple[int, ...] | None, tuple[int, ...] | None]]:
    """(global, local, offset) of the launches that cover ``work`` exactly, x first. On CPU devices
    at most one launch per width of ``widths`` (which ends in 1), whatever the grid: the first
    columns in groups of the widest, the rest in groups of the next width that fits, each from
    its offset; elsewhere one launch of the runtime's choice."""
    work = tuple(int(n) for n in work)
    if not fixed_groups(device):
        return [(work, None, None)]
    rest = (1,) * (len(work) - 1)
    launches, start = [], 0
    if all(work[1:]):
        for width in widths:
            columns = (work[0] - start) // width * width
            if columns:
                offset = None if start == 0 else (start, *(0,) * len(rest))
                launches.append(((columns, *work[1:]), (width, *rest), offset))
                start += columns
    return launches
