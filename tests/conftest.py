"""Shared fixtures: one command queue for the whole run (the default device, or PYOPENCL_CTX)."""

from __future__ import annotations

import pytest

import pyperlin_cl as pn
from pyperlin_cl.engine.device import describe, resolve_queue


@pytest.fixture(scope="session")
def queue():
    """The queue every test uses, so programs are built once per option set for the run."""
    return resolve_queue(None)


@pytest.fixture(scope="session")
def fp64(queue) -> bool:
    return describe(queue.device).fp64


def pytest_report_header(config):
    info = describe(resolve_queue(None).device)
    return [f"pyperlin-cl {pn.__version__} on OpenCL device: {info.platform} / {info.name} "
            f"({info.kind}, fp64 {'yes' if info.fp64 else 'no'}, max allocation {info.max_alloc_bytes / 2**30:.1f} GiB)"]
