"""Shared fixtures: one command queue for the whole run (``PYPERLIN_TEST_DEVICE`` or ``PYOPENCL_CTX``
if set, else the default device)."""

from __future__ import annotations

import functools
import os
import re
import zlib

import pyopencl as cl
import pytest

import pyperlin_cl as pn


#: A device for the whole run (``pn.find_device`` text: ``pocl``, ``intel``), made every test's
#: default device too, so that tests building ``Noise()`` without ``device=`` run there as well
#: (tests/cpu_runtimes.py runs the device-facing tests once per OpenCL CPU implementation so).
TEST_DEVICE = os.environ.get("PYPERLIN_TEST_DEVICE", "").strip()


def pytest_configure(config):
    if TEST_DEVICE:
        from pyperlin_cl.engine import device as device_module

        chosen = device_module.find_device(TEST_DEVICE)
        device_module.default_device = lambda: (chosen, f"PYPERLIN_TEST_DEVICE={TEST_DEVICE}")


@functools.cache
def _session_queue() -> cl.CommandQueue:
    """``pn.resolve_queue(None)``, made once: the queue of ``PYOPENCL_CTX``, else of ``pn.default_device()``
    (``PYPERLIN_TEST_DEVICE``'s where set)."""
    return pn.resolve_queue(None)


@pytest.fixture(scope="session")
def queue() -> cl.CommandQueue:
    """The queue every test uses, so programs are built once per option set for the run."""
    return _session_queue()


@pytest.fixture(scope="session")
def fp64(queue) -> bool:
    return pn.describe(queue.device).fp64


def pytest_report_header(config):
    info = pn.describe(_session_queue().device)
    return [f"pyperlin-cl {pn.__version__} on OpenCL device: {info.platform} / {info.name} "
            f"({info.kind}, fp64 {'yes' if info.fp64 else 'no'}, max allocation {info.max_alloc_bytes / 2**30:.1f} GiB)"]


#: Parameter sweeps that the default run samples, and ``PYPERLIN_TESTS=full pytest`` runs whole
#: (see :func:`sample_sweep`). Each sweep has the same checks in every case; their every-variant,
#: every-dtype matrices are what a full run is for (a change to the kernels). The default run
#: keeps, of each, cases that hold every value of every parameter, so that no variant, dtype,
#: dimension or implementation goes untested.
SAMPLED_SWEEPS = {
    "tests/engine/test_ridged.py::test_ridged_agrees_with_reference",
    "tests/engine/test_ridged_4d.py::test_ridged_4d_agrees_with_reference",
    "tests/test_derivatives_4d.py::test_4d_derivatives_match_reference",
    "tests/test_grid_4d.py::test_points_4d_match_reference",
    "tests/test_grid_4d.py::test_grid_4d_matches_reference",
    "tests/test_grid_4d.py::test_tiling_never_changes_a_value_4d",
    "tests/engine/test_runs_derivatives.py::test_grids_against_the_analytic_formula",
    "tests/engine/test_oclgrind.py::test_kernels_clean_under_oclgrind",
    "tests/engine/test_oclgrind.py::test_derivative_kernels_clean_under_oclgrind",
    "tests/engine/test_oclgrind.py::test_ridged_kernels_clean_under_oclgrind",
    "tests/engine/test_oclgrind.py::test_4d_kernels_clean_under_oclgrind",
    "tests/engine/test_points.py::test_at_equals_grid_bitwise",
    "tests/engine/test_kernels.py::test_points_and_grid_agree_with_reference",
    "tests/engine/test_gathers.py::test_direct_kernels_give_the_same_bits_with_and_without_hash_tables",
    "tests/engine/test_gathers.py::test_split_modulo_256_gives_the_bits_of_the_general_split",
    "tests/engine/test_impl.py::test_grid_matches_reference",
    "tests/engine/test_split.py::test_kernel_split_equals_host_tables",
    "tests/test_derivatives.py::test_grids_match_the_reference_and_keep_the_values_bits",
    "tests/test_derivatives.py::test_points_match_the_reference",
    "tests/test_derivatives_4d.py::test_at_4d_lattice_points_the_value_is_zero_and_the_gradient_the_corners",
    "tests/test_grid_4d.py::test_at_equals_grid_bitwise_4d",
    "tests/test_curl_fused.py::test_one_launch_gives_the_bits_of_the_potentials_gradients",
    "tests/test_curl.py::test_the_field_is_the_curl_of_the_reference_potentials",
    "tests/test_grid.py::test_tiling_never_changes_a_value",
    "tests/io/test_scale.py::test_grid_region_equals_grid",
    "tests/io/test_scale.py::test_to_dask_blocks_equal_grid",
    "tests/engine/test_points.py::test_float32_split_gives_the_float64_splits_bits",
    "tests/engine/test_points.py::test_float32_split_keeps_the_derivatives_bits",
    "tests/engine/test_points.py::test_derivatives_in_blocks_equal_host_split",
    "tests/test_grid.py::test_period_repeats_exactly_including_negative_coordinates",
    "tests/engine/test_impl.py::test_periodic_seeded_grid_matches_reference",
    "tests/test_grid_4d.py::test_runs_4d_paths_match_reference",
    "tests/test_loops.py::test_frame_n_equals_frame_0",
    "tests/test_grid_4d.py::test_period_repeats_exactly_on_all_four_axes",
    "tests/test_derivatives.py::test_at_lattice_points_the_value_is_zero_and_the_gradient_the_corners",
    "tests/engine/test_ridged.py::test_ridged_stays_within_its_bounds",
    "tests/engine/test_runs_derivatives.py::test_gradient_and_hessian_against_central_differences",
    "tests/engine/test_runs_derivatives.py::test_points_against_the_analytic_formula_and_the_grids",
    "tests/engine/test_kernels.py::test_large_coordinates_float32_match_float64_reference",
    "tests/engine/test_impl.py::test_runs_paths_bitwise_equal",
    "tests/engine/test_impl.py::test_points_match_reference_and_grid_bitwise",
    "tests/engine/test_ridged_4d.py::test_ridged_4d_loop_frame_n_equals_frame_0",
    "tests/engine/test_ridged.py::test_ridged_loop_frame_n_equals_frame_0",
    "tests/engine/test_kernels.py::test_thousands_of_points",
    "tests/test_grid_4d.py::test_lattice_points_give_zero_4d",
    "tests/test_bad_input.py::test_far_coordinates_follow_the_reference",
    "tests/test_grid_4d.py::test_user_4d_gradients",
    "tests/test_curl_fused.py::test_points_in_one_launch_give_the_bits_of_the_potentials_gradients",
    "tests/engine/test_runs_derivatives.py::test_periodic_rows",
    "tests/engine/test_runs_derivatives.py::test_far_grid_origins",
}


def full_profile() -> bool:
    """Whether this run is the full profile (``PYPERLIN_TESTS=full``)."""
    return os.environ.get("PYPERLIN_TESTS", "").lower() == "full"


def _stable_text(value) -> str:
    """A parameter value as text that is the same in every run (no memory addresses)."""
    if isinstance(value, (str, int, float, bool, type(None))):
        return repr(value)
    if isinstance(getattr(value, "name", None), str):
        return f"{type(value).__name__}:{value.name}"
    return re.sub(r" at 0x[0-9a-f]+", "", repr(value))


def pairwise_cover(keys: list[tuple], pairs_of_values: bool = True, rank=None) -> list[tuple]:
    """A few of ``keys`` (tuples of one length) that hold, between them, every value and every pair
    of values that any of ``keys`` holds at one position and at two (only every value, without
    ``pairs_of_values``): greedily, the key bringing the most not yet held first (ties: the lowest
    ``rank(key)`` first where given, then in the order of a hash of the key, the same every run)."""
    def pairs(key: tuple) -> set:
        return {(a, key[a], b, key[b]) for a in range(len(key))
                for b in (range(a, len(key)) if pairs_of_values else (a,))}
    wanted = set().union(*map(pairs, keys)) if keys else set()
    ordered = sorted(keys, key=lambda key: ((rank(key) if rank else 0), zlib.crc32(repr(key).encode())))
    chosen = []
    while wanted:
        best = max(ordered, key=lambda key: len(pairs(key) & wanted))
        chosen.append(best)
        wanted -= pairs(best)
    return chosen


#: Parameter values (as :func:`_stable_text` writes them) that sampled sweeps prefer wherever a
#: case may hold any value, lowest first: the library's defaults, then one fixed order of the
#: others. Cases of many sweeps then build the same programs (a program is built once per
#: build-option set for the run) rather than each sweep its own; a value not named here ranks 1.
PREFERRED_VALUES = {
    **dict.fromkeys(("'float32'", "'runs'", "'improved'", "Variant:improved", "'fbm'", "None", "1", "3"), 0),
    **dict.fromkeys(("'float64'", "'direct'", "'original'", "Variant:original"), 1),
    **dict.fromkeys(("'quintic+random'", "Variant:quintic+random"), 2),
    **dict.fromkeys(("'cubic+edges'", "Variant:cubic+edges"), 3),
}


def _preference(key: tuple) -> int:
    """How far a sampled case's parameter values are from :data:`PREFERRED_VALUES`' first choices."""
    return sum(PREFERRED_VALUES.get(text, 1) for text in key)


def sample_sweep(items: list) -> set[str]:
    """The node ids a default run keeps of one sweep's cases: a few that hold, between them, every
    value of every parameter (:func:`pairwise_cover` without pairs: each case is a program or
    more to compile, and on PoCL compiling is most of a first run's time), preferring the cases
    whose other parameters take :data:`PREFERRED_VALUES`."""
    first_of = {}
    for item in items:
        params = item.callspec.params
        first_of.setdefault(tuple(_stable_text(params[name]) for name in sorted(params)), item.nodeid)
    return {first_of[key] for key in pairwise_cover(list(first_of), pairs_of_values=False, rank=_preference)}


def pytest_collection_modifyitems(config, items):
    if full_profile():
        return
    sweeps: dict[str, list] = {}
    for item in items:
        sweep = item.nodeid.split("[", 1)[0]
        if sweep in SAMPLED_SWEEPS and "[" in item.nodeid:
            sweeps.setdefault(sweep, []).append(item)
    kept = set().union(*map(sample_sweep, sweeps.values()))
    sampled_out = [item for cases in sweeps.values() for item in cases if item.nodeid not in kept]
    if sampled_out:
        dropped = {id(item) for item in sampled_out}
        config.hook.pytest_deselected(items=sampled_out)
        items[:] = [item for item in items if id(item) not in dropped]
