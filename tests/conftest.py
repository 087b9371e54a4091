"""Shared fixtures: one command queue for the whole run (``PYOPENCL_CTX`` if set, else the default device)."""

from __future__ import annotations

import functools
import os
import zlib

import pyopencl as cl
import pytest

import pyperlin_cl as pn


@functools.cache
def _session_queue() -> cl.CommandQueue:
    """``pn.resolve_queue(None)``, made once: the queue of ``PYOPENCL_CTX``, else of ``pn.default_device()``."""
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


#: Parameter sweeps that the default run samples (a deterministic third of their cases, chosen
#: by a hash of each case's id, so every parameter's values still appear) and that
#: ``PYPERLIN_TESTS=full pytest`` runs whole. Each has the same checks in every case; their
#: every-variant, every-dtype sweeps are what a full run is for (a change to the kernels).
SAMPLED_SWEEPS = frozenset({
    "tests/engine/test_ridged.py::test_ridged_agrees_with_reference",
    "tests/engine/test_ridged_4d.py::test_ridged_4d_agrees_with_reference",
    "tests/test_derivatives_4d.py::test_4d_derivatives_match_reference",
    "tests/test_grid_4d.py::test_points_4d_match_reference",
    "tests/test_grid_4d.py::test_grid_4d_matches_reference",
    "tests/test_grid_4d.py::test_tiling_never_changes_a_value_4d",
})
SAMPLE_ONE_IN = 3


def full_profile() -> bool:
    """Whether this run is the full profile (``PYPERLIN_TESTS=full``)."""
    return os.environ.get("PYPERLIN_TESTS", "").lower() == "full"


def pytest_collection_modifyitems(config, items):
    if full_profile():
        return
    kept, sampled_out = [], []
    for item in items:
        sweep = item.nodeid.split("[", 1)[0]
        if sweep in SAMPLED_SWEEPS and "[" in item.nodeid and zlib.crc32(item.nodeid.encode()) % SAMPLE_ONE_IN:
            sampled_out.append(item)
        else:
            kept.append(item)
    if sampled_out:
        config.hook.pytest_deselected(items=sampled_out)
        items[:] = kept
