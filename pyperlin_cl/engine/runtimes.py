"""OpenCL runtimes installed as Python packages, made visible to pyopencl's ICD loader.

pyopencl's wheels carry the ocl-icd loader, which finds PoCL's wheel (``pocl-binary-distribution``)
in a folder of its own and system drivers through ``/etc/OpenCL/vendors`` (or ``OCL_ICD_VENDORS``).
Intel's OpenCL CPU runtime from PyPI (``intel-opencl-rt``, with ``intel-cmplr-lib-rt`` and
``tbb``: the ``intel-cpu`` extra) puts ``libintelocl.so`` in ``<prefix>/lib``, but the ``.icd``
file of its wheel names a placeholder path and lies in ``<prefix>/etc``, where no loader looks:
installed, it is not listed.

:func:`register` makes it listed without touching a system folder: it appends the library's
path to ``OCL_ICD_FILENAMES``, which ocl-icd reads (besides its vendors folders, not instead of
them) when the process first asks for the platforms (``clGetPlatformIDs``), not when pyopencl is
imported. ``LD_LIBRARY_PATH`` is not needed: ``libintelocl.so`` finds its libraries through its
own run path (``$ORIGIN``: the same ``lib`` folder). :mod:`.device` calls it on import, so it is
in time whenever pyperlin-cl is asked for a device before anything else in the process has
listed the platforms; :func:`registrations` says what it found and why it skipped what it
skipped (``pyperlin-cl devices`` prints it). ``PYPERLIN_CL_WHEEL_RUNTIMES=0`` turns it off.

This module imports nothing but the standard library and looks only at a few paths: it costs
nothing measurable at start-up.
"""

from __future__ import annotations

import os
import sys
import threading
from dataclasses import dataclass
from pathlib import Path

#: The setting that turns the registration off ("0", "no", "off", "false").
SWITCH = "PYPERLIN_CL_WHEEL_RUNTIMES"
#: The ocl-icd setting that lists extra ICD libraries by path (colon-separated).
ICD_FILENAMES = "OCL_ICD_FILENAMES"
SYSTEM_VENDORS = "/etc/OpenCL/vendors"


@dataclass(frozen=True)
class WheelRuntime:
    """An OpenCL runtime that a Python package installs into ``<prefix>/lib``."""

    #: what ``pyperlin-cl devices`` calls it
    title: str
    #: its OpenCL platform's name, lower case
    platform: str
    #: the pip requirement that installs it (the extra, for the message)
    install: str
    #: the ICD library the loader must open
    library: str
    #: the libraries it needs beside it, each with the package that brings it
    needs: tuple[tuple[str, str], ...]


INTEL_CPU = WheelRuntime(
    title="Intel(R) OpenCL CPU runtime",
    platform="intel(r) opencl",
    install="pip install 'pyperlin-cl[intel-cpu]'",
    library="libintelocl.so",
    needs=(("libcommon_clang.so", "intel-opencl-rt"), ("libimf.so", "intel-cmplr-lib-rt"),
           ("libsvml.so", "intel-cmplr-lib-rt"), ("libintlc.so.5", "intel-cmplr-lib-rt"),
           ("libtbb.so.12", "tbb")),
)

WHEEL_RUNTIMES = (INTEL_CPU,)


@dataclass(frozen=True)
class Registration:
    """What :func:`register` did about one runtime: ``path`` is the library (None: not found),
    ``registered`` whether it was added to the loader's list, ``reason`` why (or why not)."""

    runtime: WheelRuntime
    path: str | None
    registered: bool
    reason: str


def library_folders() -> list[Path]:
    """The ``<prefix>/lib`` folders a wheel's ``../../`` paths land in: this interpreter's
    prefix's, and the parent of every ``site-packages`` on ``sys.path`` (a user install,
    a virtual environment's), without repeats."""
    folders: list[Path] = []
    candidates = [Path(sys.prefix) / "lib"]
    for entry in sys.path:
        path = Path(entry)
        if path.name in ("site-packages", "dist-packages"):
            candidates.append(path.parent.parent)
    for folder in candidates:
        if folder not in folders:
            folders.append(folder)
    return folders


def find_library(runtime: WheelRuntime, folders: list[Path] | None = None) -> Path | None:
    """The first ``runtime.library`` in :func:`library_folders`, or None."""
    for folder in library_folders() if folders is None else folders:
        path = folder / runtime.library
        if path.is_file():
            return path
    return None


def missing_libraries(runtime: WheelRuntime, library: Path) -> list[str]:
    """The packages whose libraries are not beside ``library`` (the loader would fail to open it)."""
    missing = []
    for name, package in runtime.needs:
        if not (library.parent / name).exists() and package not in missing:
            missing.append(package)
    return missing


def vendor_folders(environ) -> list[Path]:
    """The folders of ``.icd`` files the loader reads: ``OCL_ICD_VENDORS`` (or ``OPENCL_VENDOR_PATH``)
    where set, else the system's."""
    given = environ.get("OCL_ICD_VENDORS") or environ.get("OPENCL_VENDOR_PATH")
    return [Path(given)] if given else [Path(SYSTEM_VENDORS)]


def listed_elsewhere(runtime: WheelRuntime, environ) -> str | None:
    """Where the loader already finds ``runtime`` (an ``.icd`` naming its library, or its path in
    ``OCL_ICD_FILENAMES``), or None: registering it again would list its platform twice."""
    for entry in filter(None, environ.get(ICD_FILENAMES, "").split(":")):
        if Path(entry).name == runtime.library:
            return f"{ICD_FILENAMES} names {entry}"
    for folder in vendor_folders(environ):
        if folder.is_dir():
            icds = sorted(folder.glob("*.icd"))
        elif folder.suffix == ".icd" and folder.is_file():
            icds = [folder]
        else:
            continue
        for path in icds:
            try:
                if Path(path.read_text(errors="replace").strip()).name == runtime.library:
                    return f"{path} names it"
            except OSError:
                continue
    return None


def switched_off(environ) -> bool:
    return environ.get(SWITCH, "").strip().lower() in ("0", "no", "off", "false")


_lock = threading.Lock()
_registrations: list[Registration] | None = None


def register(environ=None) -> list[Registration]:
    """Add the installed wheel runtimes to ``OCL_ICD_FILENAMES`` (once per process; see the
    module docstring). Returns what was done for each, as :func:`registrations` does later."""
    global _registrations
    with _lock:
        if _registrations is None:
            _registrations = register_into(os.environ if environ is None else environ)
        return list(_registrations)


def registrations() -> list[Registration]:
    """What :func:`register` did (registering now if it has not run yet)."""
    return register()


def register_into(environ) -> list[Registration]:
    """Register the installed wheel runtimes in ``environ`` (a mapping of settings), now."""
    done = []
    for runtime in WHEEL_RUNTIMES:
        path = find_library(runtime)
        if path is None:
            done.append(Registration(runtime, None, False, f"not installed ({runtime.install})"))
            continue
        if switched_off(environ):
            done.append(Registration(runtime, str(path), False, f"{SWITCH}={environ[SWITCH]} turns registration off"))
            continue
        elsewhere = listed_elsewhere(runtime, environ)
        if elsewhere is not None:
            done.append(Registration(runtime, str(path), False, f"the ICD loader finds it already: {elsewhere}"))
            continue
        missing = missing_libraries(runtime, path)
        if missing:
            done.append(Registration(runtime, str(path), False, "its libraries are incomplete: install "
                                     + ", ".join(missing) + f" ({runtime.install})"))
            continue
        listed = environ.get(ICD_FILENAMES, "")
        environ[ICD_FILENAMES] = f"{listed}:{path}" if listed else str(path)
        done.append(Registration(runtime, str(path), True, f"added to {ICD_FILENAMES}"))
    return done


def load_error(path: str) -> str | None:
    """Why the dynamic loader cannot open ``path`` (its message), or None when it can: for a
    registered runtime whose platform did not appear."""
    import ctypes

    try:
        ctypes.CDLL(path)
    except OSError as error:
        return str(error)
    return None


def host_pointer_alignment(device) -> int:
    """Bytes to which host memory is aligned for a ``USE_HOST_PTR`` buffer over it to be that
    memory (no copy) on ``device``: its ``CL_DEVICE_MEM_BASE_ADDR_ALIGN`` (128 bytes on PoCL's and
    Intel's CPU devices here).

    Intel's CPU runtime copies host memory off that alignment into memory of its own: a million
    float64 3D points (numpy's arrays are 16-byte aligned) then took 115 ms through a 1-octave
    ``at()`` against 45-50 ms aligned (the kernel ~45 ms); a ``COPY_HOST_PTR`` buffer took 105 ms,
    a copy to aligned memory on the host 60 ms. The point kernels therefore read the caller's
    points through a buffer starting at the aligned address below them
    (:meth:`.points.PointSets.input_buffer`), on every device that reads host memory in place
    (PoCL uses it as it is at any alignment, 21 ms; the aligned start costs it nothing). Grids are
    written into the caller's array in place at any alignment (output buffers are not copied)."""
    return max(1, int(device.mem_base_addr_align) // 8)
