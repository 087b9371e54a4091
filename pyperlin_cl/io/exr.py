"""Noise slices as OpenEXR images, with the recipe that regenerates them in every header.

:func:`write_slices` writes the slices of a grid along one axis as a frame sequence
(``noise.####.exr`` or ``noise.%04d.exr``: one image per slice, resumable;
:mod:`.exr_sequence`), as one multi-part file (``multipart=True``: a part per slice), or a
1D/2D grid (or a single slice) as one image. A 4D grid is one multi-part file of z slices per
time step (:mod:`.exr_4d`; the frame number counts time steps). What the headers record is
:mod:`.exr_headers`; the file layer (pixel types, compression, reading parts) is
:mod:`.exr_files`. Their public names are re-exported here. The output's lock
(:mod:`.locks`) is held for the run, and the temporary files of killed runs are removed.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import checks, value_bounds
from ..noise import Noise

if TYPE_CHECKING:
    from ..curl import CurlNoise
from . import exr_4d, locks, space
from .atomic import check_folder_writable, check_writable, remove_files, remove_partial_files, temporaries_matching
from .exr_files import (CHANNEL_PRESETS, COMPRESSIONS, DEFAULT_CHANNEL, DEFAULT_COMPRESSION, EXR_MAGIC, LOSSY, PREFIX,
                        ExrPart, SliceFormat, check_channels, component_channels, compression_name, part_name,
                        read_parts, write_channels, write_image, write_multipart)
from .exr_headers import (noise_from_header, pixels_checksum, read_recipe, recipe, slice_attributes,
                          with_checksum)
from .exr_fields import write_field
from .exr_sequence import SlicePlan, write_sequence
from .domain import check_domain
from ..field import field_of, fitted
from .channels import exr_channels
from .frames import FramePattern, describe_frames
from .progress import progress_bar
from .slices import AXES, slice_count, slice_grid
from .summary import ValueRange, Written, human_bytes

#: EXR int attributes (``pyperlin:frame``) are 32-bit: the frame numbers a sequence can have.
FRAME_RANGE = (-2**31, 2**31 - 1)

__all__ = ["write_slices", "write_components", "check", "SlicePlan", "CHANNEL_PRESETS", "component_channels",
           "recipe", "slice_attributes", "read_recipe", "noise_from_header",
           "pixels_checksum", "FRAME_RANGE",
           "COMPRESSIONS", "DEFAULT_CHANNEL", "DEFAULT_COMPRESSION", "EXR_MAGIC", "LOSSY", "PREFIX", "ExrPart",
           "SliceFormat", "compression_name", "part_name", "read_parts", "write_image", "write_multipart",
           "write_channels"]


# --- what a write asks for --------------------------------------------------------------------

def check(path: "str | os.PathLike", shape, dtype="float32", *, axis: str | None = None, first_frame: int = 1,
          multipart: bool = False, half: bool = False, compression: str = DEFAULT_COMPRESSION,
          channel: str = DEFAULT_CHANNEL, resume: bool = False, overwrite: bool = False, derivatives: int = 0,
          vector_channels: str = "layers", components: bool = False, domain=None) -> SlicePlan:
    """What :func:`write_slices` with these arguments writes, checked against the file system
    before any noise is computed (the same errors it raises). ``components``: the noise is a
    CurlNoise (its field has components whatever ``derivatives``)."""
    check_domain(domain, len(checks.shape(shape)))
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file name or a frame pattern, got {type(path).__name__}")
    exr_channels((), vector_channels)
    if checks.derivatives(derivatives) or components:
        if channel != DEFAULT_CHANNEL:
            raise ValueError(f"channel={channel!r} names the channel of one value; a field's channels are named by "
                             "its components (vector_channels= picks layers or rgb for the vector)")

    shape = checks.shape(shape)
    if len(shape) == 4:  # one multi-part file of z slices per time step (exr_4d)
        if components and not checks.derivatives(derivatives):
            raise ValueError("curl noise is a 2D or 3D field: a 4D grid writes a Noise (derivatives 0, 1 or 2)")
        if checks.derivatives(derivatives):
            exr_channels(("dw",), vector_channels)  # refuses rgb: 4 gradient components
        _check_4d_options(axis, resume)
        exr_4d.check(path, shape, dtype, first_frame=first_frame, half=half, compression=compression,
                     channel=channel, overwrite=overwrite)
        return SlicePlan("time", SliceFormat(half=half, compression=compression, channel=channel), "z",
                         FramePattern.parse(str(path)), int(first_frame))
    if 0 in shape:
        raise ValueError(f"shape must have positive sizes for EXR images, got {shape}")
    if checks.dtype(dtype) != np.float32:
        raise ValueError("EXR stores 16- or 32-bit floats: use dtype='float32' (with half=True for 16-bit), "
                         "or write float64 to .npy")
    multipart, resume = checks.boolean("multipart", multipart), checks.boolean("resume", resume)
    overwrite = checks.boolean("overwrite", overwrite)
    if not checks.is_int(first_frame):
        raise TypeError(f"first_frame must be an int, got {first_frame!r}")
    fmt = SliceFormat(half=checks.boolean("half", half), compression=compression, channel=channel)
    dim = len(shape)
    if axis is not None and axis not in AXES[:dim]:
        raise ValueError(f"axis={axis!r}: a {dim}D grid has axes {', '.join(AXES[:dim])}")
    pattern = FramePattern.parse(str(path))
    if dim == 1 and (pattern is not None or multipart):
        raise ValueError("a 1D grid is a single row: write it to one .exr image, without a frame pattern "
                         "or multipart=True")
    sliced = dim == 3 or axis is not None or pattern is not None or multipart
    axis = (axis or AXES[dim - 1]) if dim > 1 and sliced else None
    count = slice_count(shape, axis) if axis is not None else 1
    low, high = FRAME_RANGE
    if not low <= first_frame <= high - max(count - 1, 0):
        raise ValueError(f"first_frame must be from {low} to {high - max(count - 1, 0)} for {count} slices (frame "
                         f"numbers are 32-bit ints in EXR headers), got {first_frame}")
    if pattern is not None:
        if multipart:
            raise ValueError(f"multipart=True writes one file: drop the frame field (#### or %04d) from {path}, "
                             "or drop multipart=True")
        check_folder_writable(pattern.folder)
        if not (resume or overwrite):
            frames = set(range(first_frame, first_frame + slice_count(shape, axis)))
            existing = sorted(set(pattern.existing_frames()) & frames)
            if existing:
                raise FileExistsError(f"{pattern} has frames {describe_frames(existing)} already (use resume=True "
                                      "to write the missing ones, overwrite=True to overwrite)")
        return SlicePlan("sequence", fmt, axis, pattern, int(first_frame))
    if resume:
        raise ValueError("resume=True applies to slice sequences (a path with #### or %04d)")
    check_writable(Path(path), overwrite)
    if multipart:
        _check_multipart_memory(shape, axis, fmt)
        return SlicePlan("multipart", fmt, axis, None, int(first_frame))
    if axis is not None and slice_count(shape, axis) > 1:   # a 3D grid, or a 2D one with an axis
        raise ValueError(f"path={str(path)!r} has no frame field (#### or %04d) for a "
                         f"{slice_count(shape, axis)}-slice export along {axis}: use a pattern such as "
                         f"{_example_pattern(path)} or multipart=True")
    return SlicePlan("single", fmt, axis, None, int(first_frame))


def _check_4d_options(axis, resume) -> None:
    if axis not in (None, "z"):
        raise ValueError(f"axis={axis!r}: a 4D grid is written as one file per time step, each holding the z slices "
                         "of that step (axis='z')")
    if checks.boolean("resume", resume):
        raise ValueError("resume=True is not available for 4D grids: write again with overwrite=True")


def _check_multipart_memory(shape, axis: str, fmt: SliceFormat) -> None:
    """A multi-part file is written at once, from every slice held in memory: refuse one that cannot fit."""
    count = slice_count(shape, axis)
    need = 2 * int(np.prod(shape, dtype=object)) * fmt.pixel_dtype.itemsize   # the parts, and OpenEXR's copy
    available = space.available_memory()
    if available is not None and need > available:
        raise MemoryError(f"multipart=True holds all {count} slices in memory until the file is written (about "
                          f"{human_bytes(need)}), more than the {human_bytes(available)} available: write a frame "
                          "sequence (a path with #### or %04d) instead")


def _example_pattern(path) -> str:
    path = Path(str(path))
    return str(path.with_name(f"{path.stem}.####{path.suffix}"))


# --- writing ------------------------------------------------------------------------------------

def write_slices(path: "str | os.PathLike", noise: "Noise | CurlNoise", shape, origin=0.0, step=checks.DEFAULT_STEP, *, axis: str | None = None,
                 first_frame: int = 1, multipart: bool = False, half: bool = False,
                 compression: str = DEFAULT_COMPRESSION, channel: str = DEFAULT_CHANNEL, resume: bool = False,
                 overwrite: bool = False, progress: bool = True, derivatives: int = 0,
                 vector_channels: str = "layers", domain=None) -> Written:
    """Write ``noise.grid(shape, origin, step)`` as EXR: slices along ``axis``, or one image.

    ``path`` with a frame field (``####`` or ``%04d``): one image per slice along ``axis``
    (default: the slowest axis, z in 3D), frames numbered from ``first_frame``; existing
    frames are refused unless ``resume`` (keep those that hold this run's slice, write the
    missing ones) or ``overwrite``. Without a frame field: all slices as parts of one file
    (``multipart``), or one image (a 1D or 2D grid, or a grid with one slice along
    ``axis``). ``half``: 16-bit pixels; ``compression`` one of :data:`COMPRESSIONS`;
    ``channel``: the channel name. ``progress``: a bar of slices on stderr (on a terminal).
    Every slice equals the same slice of :meth:`Noise.grid` bit for bit (before ``half``
    rounding and lossy compression). An interrupted or failed sequence raises
    :class:`IncompleteOutput` naming the missing frames; frames on disk are complete.

    ``derivatives`` 1 or 2, or a :class:`~pyperlin_cl.curl.CurlNoise` for ``noise``: every
    image holds a channel per component (:mod:`.exr_fields`; ``vector_channels="rgb"`` puts the
    gradient or velocity into R, G, B), and the headers list the components. ``domain``: physical
    coordinates, a (lo, hi) pair for every axis or one per axis (:mod:`.domain`), in the headers.
    """
    field = field_of(noise, len(checks.shape(shape)), derivatives, domain, grid=(shape, step))
    options = dict(axis=axis, first_frame=first_frame, multipart=multipart, half=half, compression=compression,
                   channel=channel, resume=resume, overwrite=overwrite, derivatives=derivatives,
                   vector_channels=vector_channels, components=field.components is not None)
    plan = check(path, shape, field.dtype, **options)
    value_bounds.check_fits(field.noise, len(checks.shape(shape)), half=plan.fmt.half)   # before any file
    noise = fitted(noise, shape, origin, step)
    field = field_of(noise, len(checks.shape(shape)), derivatives, domain, grid=(shape, step))
    if plan.kind == "time":
        return exr_4d.write_volumes(path, field.noise, shape, origin, step, first_frame=first_frame, half=half,
                                    compression=compression, channel=channel, overwrite=overwrite, progress=progress,
                                    derivatives=field.order, vector_channels=vector_channels, domain=domain)
    shape, origin, step = field.noise.check_grid(shape, origin, step)
    target = Path(str(plan.pattern)) if plan.kind == "sequence" else Path(path)   # #### and %04d alike
    with locks.hold(target):
        plan = check(path, shape, field.dtype, **options)        # again, now that no one else writes
        if field.components is not None:
            if plan.kind == "sequence":
                remove_files(temporaries_matching(plan.pattern.folder, plan.pattern.name_regex()))
            else:
                remove_partial_files(path)
            return write_field(path, plan, field, shape, origin, step, vector_channels, progress, resume)
        if plan.kind == "sequence":
            remove_files(temporaries_matching(plan.pattern.folder, plan.pattern.name_regex()))
            return write_sequence(plan, noise, shape, origin, step, resume, progress, field.domain)
        remove_partial_files(path)
        if plan.kind == "multipart":
            return _write_multipart(Path(path), plan, noise, shape, origin, step, overwrite, progress, field.domain)
        return _write_single(Path(path), plan, noise, shape, origin, step, overwrite, field.domain)


def _image_dims(pixels: np.ndarray) -> str:
    return f"{pixels.shape[1]}x{pixels.shape[0]}"


def _write_single(output: Path, plan: SlicePlan, noise: Noise, shape, origin, step, overwrite: bool,
                  domain=None) -> Written:
    """One image: a 1D or 2D grid, or the single slice of a 3D grid along the plan's axis."""
    check_writable(output, overwrite)
    fmt, axis = plan.fmt, plan.axis
    if len(shape) == 3:
        values = slice_grid(noise, shape, origin, step, axis, 0)
        attributes = slice_attributes(noise.parameters(), shape, origin, step, axis, 0, None, domain)
    else:
        values = noise.grid(shape, origin=origin, step=step)
        attributes = slice_attributes(noise.parameters(), shape, origin, step, axis or AXES[len(shape) - 1], 0, None,
                                      domain)
    pixels = fmt.pixels(values)
    write_image(output, pixels, fmt, with_checksum(attributes, pixels, fmt))
    found = ValueRange()
    found.update(pixels)
    return Written(f"{output} ({_image_dims(pixels)} {fmt.pixel_dtype.name} {fmt.compression}, "
                   f"{noise.variant.name})", output.stat().st_size, int(np.prod(shape)), found)


def _write_multipart(output: Path, plan: SlicePlan, noise: Noise, shape, origin, step, overwrite: bool,
                     progress: bool, domain=None) -> Written:
    """All slices along the plan's axis in one multi-part EXR file (held in memory until written)."""
    check_writable(output, overwrite)
    fmt, axis = plan.fmt, plan.axis
    count = slice_count(shape, axis)
    parameters = noise.parameters()
    found = ValueRange()
    parts = []
    with progress_bar(count, "slice", not progress, output.name) as bar:
        for index in range(count):
            pixels = fmt.pixels(slice_grid(noise, shape, origin, step, axis, index))
            found.update(pixels)
            attributes = slice_attributes(parameters, shape, origin, step, axis, index, None, domain)
            parts.append((index, pixels, with_checksum(attributes, pixels, fmt)))
            bar.update(1)
    write_multipart(output, parts, fmt)
    return Written(f"{output} ({count} parts along {axis}, {_image_dims(parts[0][1])} {fmt.pixel_dtype.name} "
                   f"{fmt.compression}, {noise.variant.name})", output.stat().st_size, int(np.prod(shape)), found)




# --- several components a sample ----------------------------------------------------------------

def write_components(path: "str | os.PathLike", stack: np.ndarray, channels, noise: Noise | None = None,
                     origin=0.0, step=checks.DEFAULT_STEP, *, first_frame: int = 1, half: bool = False,
                     compression: str = DEFAULT_COMPRESSION, overwrite: bool = False) -> Written:
    """Write a stack of components (a vector field, or a value and its derivatives) as EXR channels.

    ``stack`` has shape (C,) + grid shape: (C, ny, nx) is one image at ``path``; (C, nz, ny, nx)
    is one image per z slice, ``path`` a frame pattern (``v.####.exr``), frames from
    ``first_frame``. ``channels``: C names, such as :func:`component_channels` gives
    (``R, G, B`` or ``layer.X, layer.Y, layer.Z``). ``noise`` (with ``origin`` and ``step`` of
    the grid the stack was sampled on) adds its recipe to the headers. Every file is atomic.
    """
    stack = np.asarray(stack)
    if stack.ndim not in (3, 4):
        raise ValueError(f"stack must have shape (components, ny, nx) or (components, nz, ny, nx), got {stack.shape}")
    channels = check_channels(stack.reshape(stack.shape[0], -1, stack.shape[-1]), channels)
    fmt = SliceFormat(half=checks.boolean("half", half), compression=compression)
    overwrite = checks.boolean("overwrite", overwrite)
    shape = stack.shape[1:]
    grid = None if noise is None else noise.check_grid(shape, origin, step)
    pattern = FramePattern.parse(str(path))
    if (stack.ndim == 4) != (pattern is not None):
        raise ValueError(f"path={str(path)!r}: a (C, nz, ny, nx) stack needs a frame pattern (#### or %04d), and a "
                         "(C, ny, nx) stack a plain .exr name")
    if not checks.is_int(first_frame):
        raise TypeError(f"first_frame must be an int, got {first_frame!r}")
    targets = ([(Path(path), None, 0)] if pattern is None else
               [(pattern.path(first_frame + k), first_frame + k, k) for k in range(shape[0])])
    for target, _, _ in targets:
        check_writable(target, overwrite)
    found, nbytes = ValueRange(), 0
    for target, frame, index in targets:
        values = stack if pattern is None else stack[:, index]
        attributes = {PREFIX + "components": " ".join(channels)}
        if grid is not None:
            attributes.update(slice_attributes(noise.parameters(), *grid, AXES[len(shape) - 1], index, frame))
        write_channels(target, values, channels, fmt, attributes)
        found.update(fmt.pixels(values.reshape(-1, values.shape[-1])))
        nbytes += target.stat().st_size
    where = str(path) if pattern is None else f"{pattern} [{first_frame}..{first_frame + shape[0] - 1}]"
    return Written(f"{where} ({len(channels)} channels {', '.join(channels)}, {fmt.pixel_dtype.name} "
                   f"{fmt.compression})", nbytes, int(np.prod(shape)), found)
