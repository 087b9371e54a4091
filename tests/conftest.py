"""Shared fixtures: one command queue for the whole run (``PYOPENCL_CTX`` if set, else the default device)."""

from __future__ import annotations

import functools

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
