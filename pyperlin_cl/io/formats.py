"""The writers' named choices: slice axes, vector channel layouts, EXR compressions and channel names.

Kept in a module that imports nothing, so that the ``pyperlin-cl`` parser lists them
(``--axis``, ``--vector-channels``, ``--compression``, ``--channel``) without loading numpy or
OpenEXR. :mod:`.slices`, :mod:`.channels` and :mod:`.exr_files` check against and re-export them.
"""

from __future__ import annotations

#: Slice axes of a 3D grid, fastest first.
AXES = ("x", "y", "z")
#: How a vector (gradient, velocity) goes into EXR channels: OpenEXR layers, or the colour channels.
VECTOR_CHANNELS = ("layers", "rgb")
DEFAULT_CHANNEL = "Y"
#: Channel names for one value a sample, by the readers that look for them (any other name is taken too).
CHANNEL_PRESETS = {
    "Y": "luminance (the default), greyscale in EXR viewers",
    "R": "red, for readers that take only colour channels (game engines' texture import)",
    "density": "the name volume tools give a scalar field (Houdini, Blender)",
}
DEFAULT_COMPRESSION = "zip"
#: EXR compression names, as ``--compression`` takes them: OpenEXR 3.5's methods, in its order.
#: :data:`.exr_files.COMPRESSIONS` maps those the installed OpenEXR has to its enum; a name it
#: lacks is refused when an image is written.
COMPRESSION_NAMES = ("none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab", "htj2k256",
                     "htj2k32", "lj2k", "zstd")
