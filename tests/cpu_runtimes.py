"""The device-facing tests on every OpenCL CPU implementation present: one pytest run each.

    python tests/cpu_runtimes.py [--only PLATFORM] [pytest options]

Each run pins the tests' device, and every ``Noise()`` built without ``device=``, to one
implementation (``PYPERLIN_TEST_DEVICE``, :mod:`conftest`). The files below compare each device
with the pure-Python reference and, in ``test_output_hashes.py``, with the digests recorded on
PoCL: the implementations must give PoCL's bits. Intel's CPU runtime does (its AVX-512 code
against PoCL's AVX2 code for ``znver3``): the kernels round the same operations in the same
order, and both compilers fuse the same multiply-adds. OpenCL C allows a compiler to contract
``a * b + c`` into one rounding or not; one that contracted differently would differ in the
last bits, and pass the reference comparisons (``pyperlin_cl.accuracy``'s tolerances, which
allow for it) but not the digests: the digests would then have to be recorded per compiler.
On Intel's runtime the grids and the digests' points give PoCL's bits, but variants of the
point kernels (host or kernel split, C or Fortran order, chunks, partial blocks) differ from
each other in their last bits: ``test_grid_4d.py`` holds the 4D one to one machine epsilon of
the grid's there; ten other checks in test_points.py and test_derivatives_4d.py still fail.

It needs a second implementation: with fewer than two OpenCL CPU implementations it fails
(install one: ``pip install '.[intel-cpu]'``, Intel's CPU runtime from PyPI). Exit status:
the first failing run's, else 0.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parent

#: The tests that exercise the kernels and their launches: the output hash matrix, the
#: reference agreement of both implementations (tiles, periods, runs paths), grids and their
#: outputs (tiling, ``out=``, ``on_device``), derivatives, curl, 4D and point sets; and the
#: registration of the runtimes with the real ICD loader.
DEVICE_FACING = (
    "test_output_hashes.py",
    "engine/test_impl.py",
    "test_grid.py",
    "test_derivatives.py",
    "test_curl.py",
    "test_curl_fused.py",
    "test_grid_4d.py",
    "test_derivatives_4d.py",
    "engine/test_points.py",
    "engine/test_runtimes.py",
)


def cpu_implementations() -> list[tuple[str, str]]:
    """(selector, description) of one CPU device per OpenCL platform, simulators left out."""
    from pyperlin_cl.engine.device import all_devices, describe, is_simulator

    chosen, seen = [], set()
    for device in all_devices():
        info = describe(device)
        if info.kind != "cpu" or is_simulator(device) or info.platform in seen:
            continue
        seen.add(info.platform)
        chosen.append((info.platform, f"{info.platform} / {info.name}"))
    return chosen


def parse(argv: list[str]) -> tuple[list[str], list[str]]:
    """(``--only`` texts, the rest for pytest) of the command line; ``--only TEXT`` (repeatable,
    or ``--only=TEXT``) keeps the implementations whose platform's name contains ``TEXT``."""
    only, rest, args = [], [], iter(argv)
    for arg in args:
        if arg == "--only":
            value = next(args, None)
            if value is None:
                raise SystemExit("cpu_runtimes: --only needs a platform name (e.g. --only intel)")
            only.append(value)
        elif arg.startswith("--only="):
            only.append(arg.split("=", 1)[1])
        else:
            rest.append(arg)
    return only, rest


def main(argv: list[str]) -> int:
    only, argv = parse(argv)
    implementations = cpu_implementations()
    names = ", ".join(text for _, text in implementations) or "none"
    if len(implementations) < 2:
        print(f"cpu_runtimes: found {len(implementations)} OpenCL CPU implementation(s) ({names}); this profile "
              "needs two or more: pip install '.[intel-cpu]' adds Intel's CPU runtime", file=sys.stderr)
        return 1
    if only:
        implementations = [(s, t) for s, t in implementations if any(o.lower() in s.lower() for o in only)]
        if not implementations:
            print(f"cpu_runtimes: no OpenCL CPU implementation matches --only {' '.join(only)} (found {names})",
                  file=sys.stderr)
            return 1
        names = ", ".join(text for _, text in implementations)
    print(f"cpu_runtimes: the device-facing tests on {names}", flush=True)
    status = 0
    for selector, text in implementations:
        print(f"cpu_runtimes: on {text}", flush=True)
        environment = dict(os.environ, PYPERLIN_TEST_DEVICE=selector)
        command = [sys.executable, "-m", "pytest", *(str(TESTS / name) for name in DEVICE_FACING), *argv]
        done = subprocess.run(command, env=environment, cwd=TESTS.parent)
        status = status or done.returncode
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
