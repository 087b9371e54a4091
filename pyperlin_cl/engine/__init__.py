"""The engines that evaluate noise on an OpenCL device, one per implementation of the kernels.

:data:`ENGINES` maps each ``impl`` name to its engine class (:mod:`.direct`, :mod:`.runs`);
:func:`engine_for` picks one for a device. The modules beside them choose the device
(:mod:`.device`), build the program (:mod:`.program`, with the kernels' argument lists of
:mod:`.signature`), split coordinates into lattice tables (:mod:`.lattice`) and evaluate point
sets, split in the kernel or on the host (:mod:`.points`).
"""

from __future__ import annotations

import pyopencl as cl

from .base import Engine, NoiseSpec
from .direct import DirectCurlEngine, DirectEngine
from .fused_curl import FusedCurl, fusable
from .runs import RunsCurlEngine, RunsEngine

ENGINES: dict[str, type[Engine]] = {engine.name: engine for engine in (DirectEngine, RunsEngine)}

#: Each implementation's curl engine (:mod:`.fused_curl`: the potentials' gradients and the
#: velocity in one launch).
CURL_ENGINES: dict[type[Engine], type[FusedCurl]] = {DirectEngine: DirectCurlEngine, RunsEngine: RunsCurlEngine}

#: Grid kernel implementations: one work-item per sample, or one per run of samples along x
#: that hashes each lattice cell once.
GRID_IMPLS = tuple(ENGINES)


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


__all__ = ["CURL_ENGINES", "ENGINES", "fused_curl_engine", "GRID_IMPLS", "Engine", "NoiseSpec", "engine_for"]
