"""pyperlin-cl: Perlin noise (1985 original, 2002 improved, and each change alone) in OpenCL.

>>> import pyperlin_cl as pn
>>> volume = pn.Noise("improved").grid((64, 64, 64), step=1 / 16)   # float32, [z, y, x]
"""

from . import reference
from .checks import DEFAULT_STEP
from .engine.device import default_device, describe, resolve_queue
from .engine.program import clear_program_cache
from .curl import CurlNoise
from .loops import loop_period
from .noise import Noise
from .tables import EDGE_GRADIENTS, EDGE_GRADIENTS_4D, PERLIN_PERMUTATION, Tables
from .variants import ALL_VARIANTS, PRESETS, Variant

from .version import __version__

__all__ = [
    "Noise", "CurlNoise", "Variant", "Tables", "PRESETS", "ALL_VARIANTS", "EDGE_GRADIENTS", "EDGE_GRADIENTS_4D",
    "PERLIN_PERMUTATION", "DEFAULT_STEP", "loop_period",
    "reference", "default_device", "describe", "resolve_queue", "clear_program_cache", "__version__",
]
