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
from .direct import DirectEngine
from .runs import RunsEngine

ENGINES: dict[str, type[Engine]] = {engine.name: engine for engine in (DirectEngine, RunsEngine)}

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


__all__ = ["ENGINES", "GRID_IMPLS", "Engine", "NoiseSpec", "engine_for"]
