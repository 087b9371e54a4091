"""4D grids (w, z, y, x) as OpenEXR: one file per time step, each a multi-part image of z slices.

Frame ``first_frame + l`` holds time step ``l`` (the w index): its parts are the z slices of
that step's 3D volume, named and attributed as :func:`pyperlin_cl.io.exr.write_slices` names
the parts of a 3D multi-part file, with the 4D recipe (shape, origin and step in x, y, z, w) in
``pyperlin:parameters`` and the step's ``pyperlin:timeIndex`` and ``pyperlin:timeCoordinate``
(its w). Every pixel equals the same sample of :meth:`Noise.grid` over the 4D shape, bit for
bit (before ``half`` rounding and lossy compression). The path needs a frame field (``####`` or
``%04d``); each file appears complete under its name. Consecutive time steps are computed in
one launch, and their files written several at once and renamed into place in time order
(:class:`~.frame_files.FrameFiles`).

With ``derivatives`` 1 or 2 every part holds a channel per component, as a 3D field's parts do
(:mod:`.exr_fields`: ``value``, ``gradient.X/Y/Z/W``, ``hessian.XX`` .. ``hessian.ZW``), and its
headers add the field's attributes (``pyperlin:components``, ``pyperlin:channels``,
``pyperlin:derivatives``, ``pyperlin:units``), ``pyperlin:parameters`` then holding the 4D
field's recipe.
"""

from __future__ import annotations

import json
import os
from dataclasses import replace
from functools import partial
from pathlib import Path

import numpy as np

from .. import checks, value_bounds
from ..noise import Noise
from . import locks
from .atomic import check_folder_writable, remove_files, temporaries_matching
from .domain import Domain
from .exr_fields import field_attributes
from .exr_files import (DEFAULT_CHANNEL, DEFAULT_COMPRESSION, PREFIX, SliceFormat, multipart_channels_file,
                        multipart_file)
from .exr_headers import recipe, slice_attributes, with_checksum
from .exr_sequence import frames_in_flight, slice_runs
from ..field import field_of
from .channels import exr_channels
from .frame_files import FrameFiles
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


def write_volumes(path: "str | os.PathLike", noise: Noise, shape, origin=0.0, step=checks.DEFAULT_STEP, *, first_frame: int = 1,
                  half: bool = False, compression: str = DEFAULT_COMPRESSION, channel: str = DEFAULT_CHANNEL,
                  overwrite: bool = False, progress: bool = True, derivatives: int = 0,
                  vector_channels: str = "layers", domain=None) -> Written:
    """Write the 4D ``noise.grid(shape, origin, step)`` as one multi-part EXR file per time step
    (with ``derivatives`` 1 or 2, every component of ``noise.grid(..., derivatives=)`` as channels)."""
    options = dict(first_frame=first_frame, half=half, compression=compression, channel=channel, overwrite=overwrite)
    check(path, shape, noise.dtype, **options)
    field = field_of(noise, 4, derivatives, domain)
    channels = exr_channels(field.names, vector_channels) if field.components else None
    shape, origin, step = noise.check_grid(shape, origin, step)
    value_bounds.check_fits(noise, 4, half=checks.boolean("half", half))      # before any file is touched
    noise = noise.fitted(shape, origin, step)
    field = field_of(noise, 4, derivatives, domain)
    nw, nz, ny, nx = shape
    parameters = noise.parameters()
    whole_recipe = json.dumps(recipe(field.parameters(), shape, origin, step, field.domain), sort_keys=True)
    space = None if field.domain is None else Domain(field.domain.bounds[:3])   # each file's z slices
    found = ValueRange()
    total = [0]

    def placed(output: Path, values: ValueRange) -> None:       # in order, once the time step's file is in place
        found.merge(values)
        total[0] += output.stat().st_size
        bar.update(1)

    def parts_of(volume: np.ndarray, t: int, values: ValueRange) -> list:
        """The parts (z slices) of time step ``t`` of ``volume`` (its components first, if any)."""
        frame, parts = first_frame + t, []
        for k in range(nz):
            if channels is None:
                pixels = fmt.pixels(volume[k])
                attributes = slice_attributes(parameters, (nz, ny, nx), origin[:3], step[:3], "z", k, frame, space)
            else:
                pixels = fmt.pixels(volume[:, k])
                attributes = field_attributes(replace(field, domain=space), channels, (nz, ny, nx), origin[:3],
                                              step[:3], "z", k, frame)
            values.update(pixels)
            attributes.update({PREFIX + "parameters": whole_recipe, PREFIX + "shape": " ".join(map(str, shape)),
                               PREFIX + "timeIndex": int(t), PREFIX + "timeCoordinate": float(origin[3] + t * step[3])})
            parts.append((k, pixels, with_checksum(attributes, pixels, fmt)))
        return parts

    with locks.hold(Path(str(FramePattern.parse(str(path))))):
        pattern, fmt = check(path, shape, noise.dtype, **options)     # again, now that no one else writes
        remove_files(temporaries_matching(pattern.folder, pattern.name_regex()))
        per_step = nz * ny * nx * np.dtype(noise.dtype).itemsize * (field.components or 1)
        runs = slice_runs(list(range(nw)), per_step)
        with progress_bar(nw, "time step", not progress, pattern.folder.name) as bar, \
                FrameFiles(window=frames_in_flight(runs)) as files:
            for run in runs:              # consecutive time steps, computed in one launch
                volumes = field.region(shape, (slice(run[0], run[-1] + 1), slice(None), slice(None), slice(None)),
                                       origin, step)
                for k, t in enumerate(run):
                    volume = volumes[k] if channels is None else volumes[:, k]
                    output = pattern.path(first_frame + t)
                    files.submit(t, output, partial(_write_step, volume, t, parts_of, channels, fmt),
                                 partial(placed, output))
    frames = describe_frames(range(first_frame, first_frame + nw))
    what = noise.variant.name if channels is None else f"channels {', '.join(channels)}, {field.describe()}"
    return Written(f"{pattern} (frames {frames}: {nw} time steps of {nz} parts, {nx}x{ny} "
                   f"{fmt.pixel_dtype.name} {fmt.compression}, {what})", total[0], int(np.prod(shape)), found)


def _write_step(volume: np.ndarray, t: int, parts_of, channels, fmt: SliceFormat, temporary: Path) -> ValueRange:
    """Time step ``t``'s multi-part file, written to ``temporary`` (in a thread of
    :class:`~.frame_files.FrameFiles`); the range of its values."""
    values = ValueRange()
    parts = parts_of(volume, t, values)
    image = multipart_file(parts, fmt) if channels is None else multipart_channels_file(parts, channels, fmt)
    image.write(str(temporary))
    return values
