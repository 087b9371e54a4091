"""The device-facing tests on every OpenCL CPU implementation present: one pytest run each.

    python tests/cpu_runtimes.py [--only PLATFORM] [pytest options]

Each run pins the tests' device, and every ``Noise()`` built without ``device=``, to one
implementation (``PYPERLIN_TEST_DEVICE``, :mod:`conftest`). The files below compare each device
with the pure-Python reference and, in ``test_output_hashes.py``, with the digests recorded on
PoCL: the implementations must give PoCL's bits, and do, with the same checks as on PoCL
(bitwise where they are bitwise there). Intel's CPU runtime (its AVX-512 code against PoCL's
AVX2 code for ``znver3``) rounds the same operations in the same order and fuses the same
multiply-adds in its vector code; its scalar code contracts ``a * b + c`` otherwise (OpenCL C
allows either), and a CPU runtime runs a work-group's last partial vector of work-items through
it: the host split's launches therefore cover whole work-groups of points, padded
(``pyperlin_cl.engine.groups.whole_groups``), so that no point lands in a partial vector. No
check here needs a tolerance of its own on Intel's runtime.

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

#: The tests that exercise the kernels and their launches, chosen so that a run on a fresh
#: machine stays short: on a runtime other than PoCL most of a first run's time is building
#: programs (Intel's builds a program's every kernel at once, 5-20 s each on 2 cores, 4D
#: derivative programs the longest), so each check below is one that reuses the build options
#: of the others where it can (141 tests, 10 min cold on 2 busy cores). The output bits matrices (grids and points of every variant;
#: gradients, Hessians, 4D and the curl, fused and from potentials: against the digests
#: recorded on PoCL); both implementations against the reference, with tiles, periods and the
#: runs paths; grids' tiling, periods, ``out=`` and device outputs; derivatives' tiles, chunks,
#: regions and device outputs, the host and kernel split; the curl against the reference
#: potentials, its outputs and device arrays; 4D grids and points against the reference and each other,
#: tiled, with regions and device outputs, 4D derivatives' host and kernel split and tiles;
#: every point-set test (layouts, chunks, partial blocks, the float32 split, device arrays);
#: the registration of the runtimes with the real ICD loader and what it lists. Left to the
#: main suite on PoCL: the larger sweeps of the same checks (more build options, the same code
#: paths), a grid of 2**31 cells (a minute of one core), and the tests that touch no device (the
#: registration's logic on fake folders, the default device's ranking of fake devices, which a
#: pinned run's default device overrides). A file named alone runs whole.
DEVICE_FACING = (
    "test_output_hashes.py",
    "engine/test_impl.py",
    "test_grid.py::test_layout_is_z_y_x_with_x_fastest",
    "test_grid.py::test_tiling_never_changes_a_value",
    "test_grid.py::test_period_repeats_exactly_including_negative_coordinates",
    "test_grid.py::test_out_numpy_and_memmap",
    "test_grid.py::test_out_with_non_contiguous_tiles",
    "test_grid.py::test_device_resident_output",
    "test_grid.py::test_empty_grids_and_point_sets",
    "test_derivatives.py::test_tiles_chunks_regions_and_device_outputs_give_the_same_bits",
    "test_derivatives.py::test_host_split_and_kernel_split_give_the_same_bits",
    "test_curl.py::test_the_field_is_the_curl_of_the_reference_potentials",
    "test_curl.py::test_outputs_slabs_and_device_points_give_the_same_bits",
    "test_curl_fused.py::test_points_the_split_kernels_cannot_take_go_to_the_potentials",
    "test_curl_fused.py::test_points_out_and_device_arrays_keep_the_bits",
    "test_curl_fused.py::test_tiles_regions_out_and_device_arrays_keep_the_bits",
    "test_grid_4d.py::test_grid_4d_matches_reference",
    "test_grid_4d.py::test_at_equals_grid_bitwise_4d",
    "test_grid_4d.py::test_tiling_never_changes_a_value_4d",
    "test_grid_4d.py::test_grid_region_and_device_output_4d",
    "test_derivatives_4d.py::test_4d_host_split_and_kernel_split_give_the_same_bits",
    "test_derivatives_4d.py::test_4d_tiles_regions_and_device_outputs_give_the_same_bits",
    "engine/test_points.py",
    "engine/test_runtimes.py::test_the_real_loader_lists_the_installed_runtime_or_devices_says_it_is_missing",
    "engine/test_runtimes.py::test_cpu_devices_in_host_memory_write_in_place_and_simulators_do_not",
    "engine/test_runtimes.py::test_intel_names_intels_platform_never_a_device_named_for_an_intel_cpu",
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
