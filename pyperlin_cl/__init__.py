"""pyperlin-cl: Perlin noise (1985 original, 2002 improved, and each change alone) in OpenCL.

>>> import pyperlin_cl as pn
>>> volume = pn.Noise("improved").grid((64, 64, 64), step=1 / 16)   # float32, [z, y, x]

The public names are imported on first use (:mod:`.lazy`): ``import pyperlin_cl`` alone
loads neither numpy nor OpenCL, and no public name loads the writers' or the plots' libraries
(OpenEXR, Dask, Zarr, VTK, matplotlib).
"""

from .lazy import package_names
from .version import __version__

#: Each public name and the module that defines it.
_NAMES = {
    "Noise": ".noise:Noise",
    "CurlNoise": ".curl:CurlNoise",
    "Variant": ".variants:Variant",
    "Remap": ".remap:Remap",
    "Tables": ".tables:Tables",
    "PRESETS": ".variants:PRESETS",
    "ALL_VARIANTS": ".variants:ALL_VARIANTS",
    "EDGE_GRADIENTS": ".tables:EDGE_GRADIENTS",
    "EDGE_GRADIENTS_4D": ".tables:EDGE_GRADIENTS_4D",
    "PERLIN_PERMUTATION": ".tables:PERLIN_PERMUTATION",
    "DEFAULT_STEP": ".parameters:DEFAULT_STEP",
    "loop_period": ".loops:loop_period",
    "reference": ".reference",
    "default_device": ".engine.device:default_device",
    "describe": ".engine.device:describe",
    "resolve_queue": ".engine.device:resolve_queue",
    "clear_program_cache": ".engine.program:clear_program_cache",
}

__all__ = [
    "Noise", "CurlNoise", "Variant", "Remap", "Tables", "PRESETS", "ALL_VARIANTS", "EDGE_GRADIENTS", "EDGE_GRADIENTS_4D",
    "PERLIN_PERMUTATION", "DEFAULT_STEP", "loop_period",
    "reference", "default_device", "describe", "resolve_queue", "clear_program_cache", "__version__",
]

__getattr__, __dir__ = package_names(globals(), _NAMES)
del package_names
