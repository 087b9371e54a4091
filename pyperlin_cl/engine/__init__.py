"""The engines that evaluate noise on an OpenCL device, one per implementation of the kernels.

:data:`ENGINES` maps each ``impl`` name to its engine class (:mod:`.direct`, :mod:`.runs`);
:func:`engine_for` picks one for a device (:mod:`.registry`). The modules beside them choose the device
(:mod:`.device`), build the program (:mod:`.program`, with the kernels' argument lists of
:mod:`.signature`), split coordinates into lattice tables (:mod:`.lattice`) and evaluate point
sets, split in the kernel or on the host (:mod:`.points`).

The names are imported on first use (:mod:`pyperlin_cl.lazy`): choosing a device
(``pyperlin-cl devices``) loads no engine.
"""

from ..lazy import package_names
from ..parameters import GRID_IMPLS

_NAMES = {
    "CURL_ENGINES": ".registry:CURL_ENGINES",
    "ENGINES": ".registry:ENGINES",
    "fused_curl_engine": ".registry:fused_curl_engine",
    "engine_for": ".registry:engine_for",
    "Engine": ".base:Engine",
    "NoiseSpec": ".base:NoiseSpec",
}

__all__ = ["CURL_ENGINES", "ENGINES", "fused_curl_engine", "GRID_IMPLS", "Engine", "NoiseSpec", "engine_for"]

__getattr__, __dir__ = package_names(globals(), _NAMES)
