"""4D grids (w, z, y, x) as OpenEXR: one file per time step, each a multi-part image of z slices.

Frame ``first_frame + l`` holds time step ``l`` (the w index): its parts are the z slices of
that step's 3D volume, named and attributed as :func:`pyperlin_cl.io.exr.write_slices` names
the parts of a 3D multi-part file, with the 4D recipe (shape, origin and step in x, y, z, w) in
``pyperlin:parameters`` and the step's ``pyperlin:timeIndex`` and ``pyperlin:timeCoordinate``
(its w). Every pixel equals the same sample of :meth:`Noise.grid` over the 4D shape, bit for
bit (before ``half`` rounding and lossy compression). The path needs a frame field (``####`` or
``%04d``); each file appears complete under its name.

With ``derivatives`` 1 or 2 every part holds a channel per component, as a 3D field's parts do
(:mod:`.exr_fields`: ``value``, ``gradient.X/Y/Z/W``, ``hessian.XX`` .. ``hessian.ZW``), and its
headers add the field's attributes (``pyperlin:components``, ``pyperlin:channels``,
``pyperlin:derivatives``, ``pyperlin:units``), ``pyperlin:parameters`` then holding the 4D
field's recipe.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .. import checks
from ..noise import Noise
from . import locks
from .atomic import check_folder_writable, remove_files, temporaries_matching
from .exr_fields import field_attributes
from .exr_files import (DEFAULT_CHANNEL, DEFAULT_COMPRESSION, PREFIX, SliceFormat, write_multipart,
                        write_multipart_channels)
from .exr_headers import recipe, slice_attributes, with_checksum
from .fields import exr_channels, field_of
from .frames import FramePattern, describe_frames
from .progress import progress_bar
from .summary import ValueRange, Written

#: EXR int attributes are 32-bit: the frame numbers a sequence can have.
FRAME_RANGE = (-2**31, 2**31 - 1)


def check(path: "str | os.PathLike", shape, dtype="float32", *, first_frame: int = 1, half: bool = False,
          compression: str = DEFAULT_COMPRESSION, channel: str = DEFAULT_CHANNEL,
          overwrite: bool = False) -> tuple[FramePattern, SliceFormat]:
    """The frame pattern and pixel format :func:`write_volumes` uses, checked before any noise is computed."""
    shape = checks.shape(shape)
    if len(shape) != 4 or 0 in shape:
        raise ValueError(f"shape must be 4 positive sizes (nw, nz, ny, nx) for 4D EXR output, got {shape}")
    if checks.dtype(dtype) != np.float32:
        raise ValueError("EXR stores 16- or 32-bit floats: use dtype='float32' (with half=True for 16-bit), "
                         "or write float64 to .npy")
    overwrite = checks.boolean("overwrite", overwrite)
    if not checks.is_int(first_frame):
        raise TypeError(f"first_frame must be an int, got {first_frame!r}")
    low, high = FRAME_RANGE
    if not low <= first_frame <= high - (shape[0] - 1):
        raise ValueError(f"first_frame must be from {low} to {high - (shape[0] - 1)} for {shape[0]} time steps, "
                         f"got {first_frame}")
    fmt = SliceFormat(half=checks.boolean("half", half), compression=compression, channel=channel)
    pattern = FramePattern.parse(str(path))
    if pattern is None:
        raise ValueError(f"path={str(path)!r}: a 4D grid is written as one EXR file per time step; give a frame "
                         "field (#### or %04d), such as vol.####.exr")
    check_folder_writable(pattern.folder)
    if not overwrite:
        frames = set(range(first_frame, first_frame + shape[0]))
        existing = sorted(set(pattern.existing_frames()) & frames)
        if existing:
            raise FileExistsError(f"{pattern} has frames {describe_frames(existing)} already (use "
                                  "overwrite=True to overwrite)")
    return pattern, fmt


def write_volumes(path: "str | os.PathLike", noise: Noise, shape, origin=0.0, step=1.0, *, first_frame: int = 1,
                  half: bool = False, compression: str = DEFAULT_COMPRESSION, channel: str = DEFAULT_CHANNEL,
                  overwrite: bool = False, progress: bool = True, derivatives: int = 0,
                  vector_channels: str = "layers") -> Written:
    """Write the 4D ``noise.grid(shape, origin, step)`` as one multi-part EXR file per time step
    (with ``derivatives`` 1 or 2, every component of ``noise.grid(..., derivatives=)`` as channels)."""
    options = dict(first_frame=first_frame, half=half, compression=compression, channel=channel, overwrite=overwrite)
    check(path, shape, noise.dtype, **options)
    field = field_of(noise, 4, derivatives)
    channels = exr_channels(field.names, vector_channels) if field.components else None
    shape, origin, step = noise.check_grid(shape, origin, step)
    nw, nz, ny, nx = shape
    parameters = noise.parameters()
    whole_recipe = json.dumps(recipe(field.parameters(), shape, origin, step), sort_keys=True)
    found = ValueRange()
    total = 0
    with locks.hold(Path(str(FramePattern.parse(str(path))))):
        pattern, fmt = check(path, shape, noise.dtype, **options)     # again, now that no one else writes
        remove_files(temporaries_matching(pattern.folder, pattern.name_regex()))
        with progress_bar(nw, "time step", not progress, pattern.folder.name) as bar:
            for t in range(nw):
                frame = first_frame + t
                volume = field.region(shape, (slice(t, t + 1), slice(None), slice(None), slice(None)), origin, step)
                parts = []
                for k in range(nz):
                    if channels is None:
                        pixels = fmt.pixels(volume[0, k])
                        attributes = slice_attributes(parameters, (nz, ny, nx), origin[:3], step[:3], "z", k, frame)
                    else:
                        pixels = np.ascontiguousarray(volume[:, 0, k], dtype=fmt.pixel_dtype)
                        attributes = field_attributes(field, channels, (nz, ny, nx), origin[:3], step[:3], "z", k,
                                                      frame)
                    found.update(pixels)
                    attributes.update({PREFIX + "parameters": whole_recipe, PREFIX + "shape": " ".join(map(str, shape)),
                                       PREFIX + "timeIndex": int(t),
                                       PREFIX + "timeCoordinate": float(origin[3] + t * step[3])})
                    parts.append((k, pixels, with_checksum(attributes, pixels, fmt)))
                output = pattern.path(frame)
                if channels is None:
                    write_multipart(output, parts, fmt)
                else:
                    write_multipart_channels(output, parts, channels, fmt)
                total += output.stat().st_size
                bar.update(1)
    frames = describe_frames(range(first_frame, first_frame + nw))
    what = noise.variant.name if channels is None else f"channels {', '.join(channels)}, {field.describe()}"
    return Written(f"{pattern} (frames {frames}: {nw} time steps of {nz} parts, {nx}x{ny} "
                   f"{fmt.pixel_dtype.name} {fmt.compression}, {what})", total, int(np.prod(shape)), found)
