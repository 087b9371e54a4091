"""Noise slices as OpenEXR images, with the recipe that regenerates them in every header.

:func:`write_slices` writes the slices of a grid along one axis as a frame sequence
(``noise.####.exr`` or ``noise.%04d.exr``: one image per slice, resumable), as one
multi-part file (``multipart=True``: a part per slice), or a 1D/2D grid (or a single slice)
as one image. The header records, under the ``pyperlin:`` prefix, the noise parameters
(variant, fade, gradients, tables, seed, octaves, lacunarity, gain, fractal, period), the
grid (shape, origin, step), the slice (axis, index, world coordinate, the world position
of pixel (0, 0)) and the package version; and ``pyperlin:parameters``, a JSON text holding
the exact values (EXR float attributes are 32-bit) that :func:`noise_from_header` rebuilds
the Noise from. The file layer (pixel types, compression, reading parts) is
:mod:`pyperlin_cl.io.exr_files`; its public names are re-exported here.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .. import __version__, checks
from ..noise import Noise
from .atomic import check_folder_writable, check_writable, remove_partial_files
from .errors import IncompleteOutput
from .exr_files import (COMPRESSIONS, DEFAULT_CHANNEL, DEFAULT_COMPRESSION, EXR_MAGIC, LOSSY, PREFIX, ExrPart,
                        SliceFormat, compression_name, part_name, read_parts, write_image, write_multipart)
from .frames import FramePattern, describe_frames
from .progress import progress_bar
from .slices import AXES, array_axis, slice_coordinate, slice_count, slice_grid, slice_origin
from .summary import ValueRange, Written

__all__ = ["write_slices", "check", "SlicePlan", "recipe", "slice_attributes", "read_recipe", "noise_from_header",
           "COMPRESSIONS", "DEFAULT_CHANNEL", "DEFAULT_COMPRESSION", "EXR_MAGIC", "LOSSY", "PREFIX", "ExrPart",
           "SliceFormat", "compression_name", "part_name", "read_parts", "write_image", "write_multipart"]


# --- the recipe in the header ---------------------------------------------------------------

def _exr_text(value) -> str:
    return "none" if value is None else " ".join(map(str, value)) if isinstance(value, (list, tuple)) else str(value)


def recipe(parameters: Mapping, shape: Sequence[int], origin: Sequence[float], step: Sequence[float]) -> dict:
    """The JSON-ready description of a grid: noise parameters plus shape, origin and step (x, y, z)."""
    return {"noise": dict(parameters), "shape": list(shape), "origin": list(origin), "step": list(step),
            "version": __version__}


def slice_attributes(parameters: Mapping, shape: Sequence[int], origin: Sequence[float],
                     step: Sequence[float], axis: str, index: int, frame: int | None) -> dict:
    """The ``pyperlin:`` header attributes of slice ``index`` along ``axis``."""
    def vector(values):
        values = [float(v) for v in values]
        return np.array(values, dtype=np.float64) if len(values) in (2, 3) else values[0]

    attributes = {
        "version": __version__,
        "variant": parameters["variant"], "fade": parameters["fade"], "gradients": parameters["gradients_set"],
        "tables": parameters["tables"], "seed": _exr_text(parameters["seed"]),
        "octaves": int(parameters["octaves"]), "lacunarity": float(parameters["lacunarity"]),
        "gain": float(parameters["gain"]), "fractal": parameters["fractal"],
        "period": _exr_text(parameters["period"]), "dtype": parameters["dtype"],
        "shape": _exr_text(list(shape)), "origin": vector(origin), "step": vector(step),
        "sliceAxis": axis, "sliceIndex": int(index),
        "sliceCoordinate": float(slice_coordinate(origin, step, axis, index)),
        "sliceOrigin": vector(slice_origin(origin, step, axis, index)),
        "parameters": json.dumps(recipe(parameters, shape, origin, step), sort_keys=True),
    }
    if frame is not None:
        attributes["frame"] = int(frame)
    return {PREFIX + key: value for key, value in attributes.items()}


def read_recipe(part: ExrPart) -> dict | None:
    """The ``pyperlin:parameters`` recipe of a part, or None when the file was not written by this package."""
    text = part.attribute("parameters")
    if text is None:
        return None
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        raise ValueError(f"EXR part {part.name!r}: the {PREFIX}parameters attribute is not valid JSON") from None


def noise_from_header(part: ExrPart, device=None) -> Noise:
    """The Noise that produced ``part``, rebuilt from its recipe."""
    found = read_recipe(part)
    if found is None:
        raise ValueError(f"EXR part {part.name!r} has no {PREFIX}parameters attribute")
    return Noise.from_parameters(found["noise"], device=device)


# --- what a write asks for --------------------------------------------------------------------

@dataclass(frozen=True)
class SlicePlan:
    """A checked EXR output: ``kind`` is "sequence", "multipart" or "single"; ``axis`` is None
    for a 1D or 2D grid written whole."""

    kind: str
    fmt: SliceFormat
    axis: str | None
    pattern: FramePattern | None
    first_frame: int


def check(path: "str | os.PathLike", shape, dtype="float32", *, axis: str | None = None, first_frame: int = 1,
          multipart: bool = False, half: bool = False, compression: str = DEFAULT_COMPRESSION,
          channel: str = DEFAULT_CHANNEL, resume: bool = False, overwrite: bool = False) -> SlicePlan:
    """What :func:`write_slices` with these arguments writes, checked against the file system
    before any noise is computed (the same errors it raises)."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file name or a frame pattern, got {type(path).__name__}")
    shape = checks.shape(shape)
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
        return SlicePlan("multipart", fmt, axis, None, int(first_frame))
    if axis is not None and slice_count(shape, axis) > 1:   # a 3D grid, or a 2D one with an axis
        raise ValueError(f"path={str(path)!r} has no frame field (#### or %04d) for a "
                         f"{slice_count(shape, axis)}-slice export along {axis}: use a pattern such as "
                         f"{_example_pattern(path)} or multipart=True")
    return SlicePlan("single", fmt, axis, None, int(first_frame))


def _example_pattern(path) -> str:
    path = Path(str(path))
    return str(path.with_name(f"{path.stem}.####{path.suffix}"))


# --- writing ------------------------------------------------------------------------------------

def write_slices(path: "str | os.PathLike", noise: Noise, shape, origin=0.0, step=1.0, *, axis: str | None = None,
                 first_frame: int = 1, multipart: bool = False, half: bool = False,
                 compression: str = DEFAULT_COMPRESSION, channel: str = DEFAULT_CHANNEL, resume: bool = False,
                 overwrite: bool = False, progress: bool = True) -> Written:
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
    """
    plan = check(path, shape, noise.dtype, axis=axis, first_frame=first_frame, multipart=multipart, half=half,
                 compression=compression, channel=channel, resume=resume, overwrite=overwrite)
    shape, origin, step = noise.check_grid(shape, origin, step)
    if plan.kind == "sequence":
        return _write_sequence(plan, noise, shape, origin, step, resume, progress)
    if plan.kind == "multipart":
        return _write_multipart(Path(path), plan, noise, shape, origin, step, overwrite, progress)
    return _write_single(Path(path), plan, noise, shape, origin, step, overwrite)


def _image_dims(pixels: np.ndarray) -> str:
    return f"{pixels.shape[1]}x{pixels.shape[0]}"


def _write_single(output: Path, plan: SlicePlan, noise: Noise, shape, origin, step, overwrite: bool) -> Written:
    """One image: a 1D or 2D grid, or the single slice of a 3D grid along the plan's axis."""
    check_writable(output, overwrite)
    fmt, axis = plan.fmt, plan.axis
    if len(shape) == 3:
        values = slice_grid(noise, shape, origin, step, axis, 0)
        attributes = slice_attributes(noise.parameters(), shape, origin, step, axis, 0, None)
    else:
        values = noise.grid(shape, origin=origin, step=step)
        attributes = slice_attributes(noise.parameters(), shape, origin, step, axis or AXES[len(shape) - 1], 0, None)
    pixels = fmt.pixels(values)
    write_image(output, pixels, fmt, attributes)
    found = ValueRange()
    found.update(pixels)
    return Written(f"{output} ({_image_dims(pixels)} {fmt.pixel_dtype.name} {fmt.compression}, "
                   f"{noise.variant.name})", output.stat().st_size, int(np.prod(shape)), found)


def _write_multipart(output: Path, plan: SlicePlan, noise: Noise, shape, origin, step, overwrite: bool,
                     progress: bool) -> Written:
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
            parts.append((index, pixels, slice_attributes(parameters, shape, origin, step, axis, index, None)))
            bar.update(1)
    write_multipart(output, parts, fmt)
    return Written(f"{output} ({count} parts along {axis}, {_image_dims(parts[0][1])} {fmt.pixel_dtype.name} "
                   f"{fmt.compression}, {noise.variant.name})", output.stat().st_size, int(np.prod(shape)), found)


def _existing_frame_problem(path: Path, expected_recipe: dict, fmt: SliceFormat, axis: str,
                            index: int) -> str | None:
    """Why the existing ``path`` is not the frame this run would write (None when it is)."""
    try:
        parts = read_parts(path)
    except (ValueError, RuntimeError, OSError) as error:
        return f"cannot be read ({error})"
    if len(parts) != 1:
        return f"has {len(parts)} parts"
    part = parts[0]
    if read_recipe(part) != expected_recipe:
        return "was written with other noise or grid parameters"
    if part.attribute("sliceAxis") != axis or part.attribute("sliceIndex") != index:
        return "holds another slice"
    if list(part.channels) != [fmt.channel] or part.pixels.dtype != fmt.pixel_dtype:
        return "has another channel name or pixel type"
    if compression_name(part.header.get("compression")) != fmt.compression:
        return "has another compression"
    return None


def _write_sequence(plan: SlicePlan, noise: Noise, shape, origin, step, resume: bool, progress: bool) -> Written:
    """One EXR image per slice along the plan's axis, frames numbered from its first frame."""
    fmt, axis, pattern, first = plan.fmt, plan.axis, plan.pattern, plan.first_frame
    count = slice_count(shape, axis)
    frames = {first + index: index for index in range(count)}
    existing = sorted(set(pattern.existing_frames()) & set(frames))
    parameters = noise.parameters()
    expected = json.loads(json.dumps(recipe(parameters, shape, origin, step)))
    if existing and resume:
        for frame in existing:
            problem = _existing_frame_problem(pattern.path(frame), expected, fmt, axis, frames[frame])
            if problem:
                raise ValueError(f"resume=True: {pattern.path(frame)} {problem}; use overwrite=True to rewrite "
                                 "all frames")
        pending = sorted(set(frames) - set(existing))
    else:  # no frames there, or overwrite (check refused existing frames otherwise)
        pending = list(frames)

    found = ValueRange()
    if not pending:
        return Written(f"all {count} frames of {pattern} exist", 0, 0, found)
    nbytes = 0
    done = []
    try:
        with progress_bar(len(pending), "slice", not progress, Path(str(pattern)).name) as bar:
            for frame in pending:
                index = frames[frame]
                path = pattern.path(frame)
                pixels = fmt.pixels(slice_grid(noise, shape, origin, step, axis, index))
                remove_partial_files(path)
                write_image(path, pixels, fmt, slice_attributes(parameters, shape, origin, step, axis, index, frame))
                found.update(pixels)
                done.append(frame)
                nbytes += path.stat().st_size
                bar.update(1)
    except BaseException as error:
        interrupted = isinstance(error, KeyboardInterrupt)
        missing = [frame for frame in frames if not pattern.path(frame).exists()]
        stopped = "interrupted" if interrupted else f"failed ({error})"
        if not missing:     # the fault came after the last frame's rename (syncing the folder)
            raise IncompleteOutput(f"{stopped} after the last frame was written; all {count} frames of {pattern} "
                                   "are complete", interrupted=interrupted) from error
        raise IncompleteOutput(
            f"{stopped} after writing {len(done)} of {len(pending)} frames; {pattern} is missing frames "
            f"{describe_frames(missing)} (the others are complete); rerun with resume=True to write only those",
            interrupted=interrupted) from error
    last = first + count - 1
    what = f"{len(pending)} of {count} frames" if len(pending) != count else f"{count} frames"
    pixel_count = int(np.prod(shape)) // count * len(pending)
    return Written(f"{what} {pattern} [{first}..{last}] ({axis} slices, {_slice_size(shape, axis)} "
                   f"{fmt.pixel_dtype.name} {fmt.compression}, {noise.variant.name})", nbytes, pixel_count, found)


def _slice_size(shape, axis: str) -> str:
    """Width x height of the images of slices along ``axis``."""
    dims = list(shape)
    del dims[array_axis(axis, len(shape))]
    return f"{dims[-1]}x{dims[0] if len(dims) == 2 else 1}"
