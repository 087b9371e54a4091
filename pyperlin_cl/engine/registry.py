"""Which engine evaluates an ``impl`` on a device, and the curl engine of each."""

from __future__ import annotations

import pyopencl as cl

from .base import Engine
from .direct import DirectCurlEngine, DirectEngine
from .fused_curl import FusedCurl, fusable
from .runs import RunsCurlEngine, RunsEngine

ENGINES: dict[str, type[Engine]] = {engine.name: engine for engine in (DirectEngine, RunsEngine)}

#: Each implementation's curl engine (:mod:`.fused_curl`: the potentials' gradients and the
#: velocity in one launch).
CURL_ENGINES: dict[type[Engine], type[FusedCurl]] = {DirectEngine: DirectCurlEngine, RunsEngine: RunsCurlEngine}


def engine_for(impl: str, device: cl.Device) -> type[Engine]:
    """The engine class for ``impl``; ``auto``: the run-walking kernels on CPUs (long loops per
    work-item suit them, and they measure fastest there: ``pyperlin-cl bench``), one work-item
    per sample elsewhere."""
    if impl == "auto":
        impl = "runs" if device.type & cl.device_type.CPU else "direct"
    return ENGINES[impl]


def fused_curl_engine(engines) -> "Engine | None":
    """One engine computing the curl of potentials ``engines`` in one launch per tile, or None
    where they differ in more than their tables or their implementation has no curl kernels."""
    curl_class = CURL_ENGINES.get(type(engines[0]))
    if curl_class is None or not fusable(engines):
        return None
    return curl_class.over(engines)


__all__ = ["CURL_ENGINES", "ENGINES", "fused_curl_engine", "engine_for"]
