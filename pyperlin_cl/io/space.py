"""Room for an output: reserving disk space before a long write, telling a full disk from other
failures, and the memory a write that must hold its output whole can count on.

A file written a block at a time fails where the disk fills, after the work before it was
done. :func:`reserve` asks the file system for all of a file's blocks at once
(``posix_fallocate``), so a write that cannot fit fails before any noise is computed. Where
the file system cannot reserve (``EOPNOTSUPP``, or no ``posix_fallocate`` at all), nothing
is reserved and the writes themselves report the full disk: the writers here write with
``os.pwrite``, never through a memory map, whose faults on a full disk kill the process
(SIGBUS) instead of raising an error.
"""

from __future__ import annotations

import errno
import os

__all__ = ["reserve", "write_at", "write_back", "is_disk_full", "available_memory", "DISK_FULL"]

#: errno values that mean "no room for this file": a full disk, a quota, a file-size limit.
DISK_FULL = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG})
#: posix_fallocate answers for a file system that cannot reserve space (nothing is reserved).
_CANNOT_RESERVE = frozenset({errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL})


def reserve(handle: int, offset: int, length: int) -> bool:
    """Allocate ``length`` bytes from ``offset`` of the open file ``handle`` on disk.

    Returns True when the space is reserved, False when the file system cannot reserve
    space (then later writes report a full disk themselves). A full disk, a quota or a file
    size limit raises ``OSError`` with its errno, before anything was written.
    """
    if length <= 0:
        return True
    allocate = getattr(os, "posix_fallocate", None)
    if allocate is None:  # pragma: no cover - macOS, Windows
        return False
    try:
        allocate(handle, offset, length)
    except OSError as error:
        if error.errno in _CANNOT_RESERVE:
            return False
        raise OSError(error.errno, f"{os.strerror(error.errno)}: cannot reserve {length} bytes for the file "
                      "on disk") from None
    return True


def write_at(handle: int, data, offset: int) -> None:
    """Write all of ``data`` (a buffer) at ``offset`` of ``handle`` (``os.pwrite`` until done)."""
    view = memoryview(data).cast("B")
    while view:
        done = os.pwrite(handle, view, offset)
        if done == 0:  # pragma: no cover - pwrite reports errors by raising
            raise OSError(errno.EIO, "write made no progress")
        view, offset = view[done:], offset + done


def write_back(handle: int, offset: int, length: int) -> None:
    """Start writing ``length`` bytes from ``offset`` of ``handle`` to disk now, without waiting, and
    let the page cache drop them once they are written (``posix_fadvise(POSIX_FADV_DONTNEED)``:
    on Linux it starts the write-back of those pages and frees the clean ones). A writer that
    never reads back what it wrote calls it as it goes: the disk works while the next data is
    computed, the final ``fsync`` has little left to wait for, and a volume larger than memory
    does not push everything else out of the page cache. Where the platform has no such advice
    this does nothing."""
    advise = getattr(os, "posix_fadvise", None)
    if advise is None or length <= 0:  # pragma: no cover - macOS, Windows
        return
    try:
        advise(handle, offset, length, os.POSIX_FADV_DONTNEED)
    except OSError:                    # advice only: a file system that takes none writes as usual
        pass


def is_disk_full(error: BaseException) -> bool:
    """Whether ``error`` says there is no room for the file (:data:`DISK_FULL`)."""
    return isinstance(error, OSError) and error.errno in DISK_FULL


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (Linux's MemAvailable; else free pages), or None."""
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None
