"""Fields of several components as EXR: one channel per component, in every EXR layout.

:func:`write_field` is what :func:`pyperlin_cl.io.exr.write_slices` runs for a
:class:`~pyperlin_cl.field.Field` with components (``derivatives=1|2``, or a CurlNoise): a 2D grid is
one image, a 3D grid a frame sequence or one multi-part file, as for the value alone, but
every image has a channel per component, named by OpenEXR's layer convention
(:func:`~.channels.exr_channels`: ``value``, ``gradient.X``, ``hessian.XY``, ``velocity.Z``;
``vector_channels="rgb"``: the gradient or velocity in ``R``, ``G``, ``B``).

Headers add to the usual recipe (:mod:`.exr_headers`, from the noise or, for curl noise,
the first potential): ``pyperlin:field`` (derivatives or curl), ``pyperlin:components``
(the names in order, such as ``value dx dy dz``), ``pyperlin:channels`` (their channels in
the same order: OpenEXR itself lists channels alphabetically), ``pyperlin:derivatives``,
``pyperlin:units`` (per lattice unit), and ``pyperlin:parameters`` holds the whole field's
recipe (every potential's for curl noise). ``pyperlin:pixelsCrc32`` is the CRC-32 of the
stored pixels of all channels, in component order. Every file appears under its name only
when complete; an interrupted sequence says which frames are missing, and ``resume=True``
keeps the frames that hold this run's slices (recipe, slice, channels, pixel type,
compression, and pixels with their checksum) and writes the others.
"""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import numpy as np

from ..regions import slab
from ..value_bounds import ValuesOverflow
from .errors import IncompleteOutput
from .exr_files import (PREFIX, SliceFormat, channels_file, compression_name, read_parts, write_channels,
                        write_multipart_channels)
from .exr_headers import pixels_checksum, read_recipe, recipe, slice_attributes, with_checksum
from .exr_sequence import SlicePlan, frames_in_flight, slice_bytes, slice_runs, slice_size
from ..field import Field
from .channels import exr_channels
from .frame_files import FrameFiles
from .frames import describe_frames
from .progress import progress_bar
from .slices import AXES, array_axis, slice_count, slice_region
from .summary import ValueRange, Written

__all__ = ["write_field", "field_attributes", "field_slice"]


def field_slice(field: Field, shape, origin, step, axis: str, index: int) -> np.ndarray:
    """Slice ``index`` along ``axis`` of every component: a (C, height, width) stack (2D grids:
    the grid itself, as (C, ny, nx); 1D: (C, 1, nx))."""
    if axis is None:
        values = field.region(tuple(shape), tuple(slice(0, n) for n in shape), tuple(origin), tuple(step))
    else:
        region = slice_region(shape, axis, index)
        values = field.region(tuple(shape), region.slices, tuple(origin), tuple(step))
        values = np.take(values, 0, axis=1 + array_axis(axis, len(shape)))
    return values.reshape(values.shape[0], -1, values.shape[-1]) if values.ndim == 2 else values


def field_attributes(field: Field, channels, shape, origin, step, axis: str, index: int,
                     frame: int | None) -> dict:
    """The header attributes of one image of ``field``: the slice's, the components', the recipe."""
    attributes = slice_attributes(field.noise.parameters(), shape, origin, step, axis, index, frame, field.domain)
    attributes[PREFIX + "parameters"] = json.dumps(recipe(field.parameters(), shape, origin, step, field.domain),
                                                   sort_keys=True)
    attributes[PREFIX + "field"] = field.kind
    attributes[PREFIX + "components"] = " ".join(field.names)
    attributes[PREFIX + "channels"] = " ".join(channels)
    attributes[PREFIX + "derivatives"] = int(field.order)
    attributes[PREFIX + "units"] = field.parameters()["units"]
    if field.layout is not None:
        attributes[PREFIX + "layout"] = field.layout["layout"]
        attributes[PREFIX + "positions"] = json.dumps(field.layout["positions"], sort_keys=True)
    if field.curl:
        attributes[PREFIX + "seed"] = "none" if field.source.seed is None else str(field.source.seed)
        attributes[PREFIX + "potentialSeeds"] = " ".join(str(p.parameters()["seed"]) for p in field.source.potentials)
    return attributes


def write_field(path, plan: SlicePlan, field: Field, shape, origin, step, vector_channels: str,
                progress: bool, resume: bool = False) -> Written:
    """Write ``field``'s components as the EXR output ``plan`` describes (checked beforehand)."""
    channels = exr_channels(field.names, vector_channels)
    fmt, axis = plan.fmt, plan.axis
    found = ValueRange()
    if plan.kind == "single":
        index_axis = axis or AXES[len(shape) - 1]
        stack = _pixels(fmt, field_slice(field, shape, origin, step, axis if len(shape) == 3 else None, 0)
                        ).reshape(_stack_shape(field, shape, axis))
        attributes = field_attributes(field, channels, shape, origin, step, index_axis, 0, None)
        write_channels(path, stack, channels, fmt, with_checksum(attributes, stack, fmt))
        found.update(stack)
        return _written(Path(path), f"{_dims(stack)}", channels, fmt, field, found, int(np.prod(shape)))
    count = slice_count(shape, axis)
    if plan.kind == "multipart":
        parts = []
        with progress_bar(count, "slice", not progress, Path(path).name) as bar:
            for index in range(count):
                stack = _pixels(fmt, field_slice(field, shape, origin, step, axis, index))
                found.update(stack)
                attributes = field_attributes(field, channels, shape, origin, step, axis, index, None)
                parts.append((index, stack, with_checksum(attributes, stack, fmt)))
                bar.update(1)
        write_multipart_channels(path, parts, channels, fmt)
        return _written(Path(path), f"{count} parts along {axis}, {_dims(parts[0][1])}", channels, fmt, field,
                        found, int(np.prod(shape)))
    return _write_frames(plan, field, channels, shape, origin, step, progress, resume)


def _frame_problem(path: Path, expected: dict, channels, fmt: SliceFormat, axis: str, index: int) -> str | None:
    """Why the existing frame ``path`` is not this run's (None: it is, and its pixels verify);
    :class:`_Damaged` for one of this run that does not read back whole."""
    try:
        parts = read_parts(path)
    except (ValueError, RuntimeError, OSError) as error:
        raise _Damaged(str(error)) from None
    if len(parts) != 1:
        return f"has {len(parts)} parts"
    part = parts[0]
    if read_recipe(part) != expected:
        return "was written with other noise, grid or components"
    if part.attribute("sliceAxis") != axis or part.attribute("sliceIndex") != index:
        return "holds another slice"
    if sorted(part.channels) != sorted(channels) or any(part.channels[c].dtype != fmt.pixel_dtype for c in channels):
        return "has other channels or another pixel type"
    if compression_name(part.header.get("compression")) != fmt.compression:
        return "has another compression"
    recorded = part.attribute("pixelsCrc32")
    if recorded is not None and recorded != pixels_checksum(np.stack([part.channels[c] for c in channels])):
        raise _Damaged("pixels do not have the checksum its header records")
    return None


class _Damaged(Exception):
    """An existing frame of this run that does not read back whole: resuming writes it again."""


def _kept_frames(plan: SlicePlan, field: Field, channels, shape, origin, step) -> set[int]:
    """The existing frames a resumed sequence keeps; a frame of other parameters is a ValueError."""
    expected = json.loads(json.dumps(recipe(field.parameters(), shape, origin, step, field.domain)))
    wanted = {plan.first_frame + index: index for index in range(slice_count(shape, plan.axis))}
    kept = set()
    for frame in sorted(set(plan.pattern.existing_frames()) & set(wanted)):
        path = plan.pattern.path(frame)
        try:
            problem = _frame_problem(path, expected, channels, plan.fmt, plan.axis, wanted[frame])
        except _Damaged:
            continue
        if problem:
            raise ValueError(f"resume=True: {path} {problem}; use overwrite=True to rewrite all frames")
        kept.add(frame)
    return kept


def _write_frames(plan: SlicePlan, field: Field, channels, shape, origin, step, progress: bool,
                  resume: bool) -> Written:
    fmt, axis, pattern, first = plan.fmt, plan.axis, plan.pattern, plan.first_frame
    count = slice_count(shape, axis)
    kept = _kept_frames(plan, field, channels, shape, origin, step) if resume else set()
    found, nbytes, files = ValueRange(), [0], None
    numpy_axis = array_axis(axis, len(shape))

    def placed(path: Path, stack: np.ndarray, _) -> None:      # in order, once the frame is in place
        found.update(stack)
        nbytes[0] += path.stat().st_size
        bar.update(1)

    try:
        with progress_bar(count - len(kept), "slice", not progress, Path(str(pattern)).name) as bar:
            todo = [index for index in range(count) if first + index not in kept]
            runs = slice_runs(todo, slice_bytes(shape, axis, field.dtype, len(field.names)))
            with FrameFiles(window=frames_in_flight(runs)) as files:
                for run in runs:          # consecutive slices of every component, computed in one launch
                    values = field.region(tuple(shape), slab(shape, numpy_axis, run[0], len(run)).slices,
                                          tuple(origin), tuple(step))
                    for k, index in enumerate(run):
                        frame, path = first + index, pattern.path(first + index)
                        stack = values[(slice(None),) * (1 + numpy_axis) + (k,)]
                        stack = _pixels(fmt, stack.reshape(stack.shape[0], -1, stack.shape[-1]))
                        attributes = field_attributes(field, channels, shape, origin, step, axis, index, frame)
                        files.submit(frame, path, partial(_write_frame, stack, channels, fmt, attributes),
                                     partial(placed, path, stack))
    except (KeyboardInterrupt, OSError, MemoryError, RuntimeError) as error:
        interrupted = isinstance(error, KeyboardInterrupt)
        stopped = "interrupted" if interrupted else f"failed ({error})"
        done = [] if files is None else list(files.committed)
        missing = [first + index for index in range(count) if first + index not in done and first + index not in kept]
        advice = ("the options that overflow must change before it is written again" if isinstance(error, ValuesOverflow)
                  else "rerun with resume=True to write only those")
        raise IncompleteOutput(f"{stopped} after writing {len(done)} of {count} frames; {pattern} is missing frames "
                               f"{describe_frames(missing)} (the frames written are complete); {advice}",
                               interrupted=interrupted) from error
    size = slice_size(shape, axis)          # as each frame's stack is shaped: (C, -1, last axis left)
    this_run = f"{len(files.committed)} of {count}" if kept else f"{count}"
    return _written(Path(str(pattern)), f"{this_run} frames [{first}..{first + count - 1}], {axis} slices {size}",
                    channels, fmt, field, found, int(np.prod(shape)), nbytes[0])


def _write_frame(stack: np.ndarray, channels, fmt: SliceFormat, attributes: dict, temporary: Path) -> None:
    """One frame's image, written to ``temporary`` (in a thread of :class:`~.frame_files.FrameFiles`)."""
    channels_file(stack, channels, fmt, with_checksum(attributes, stack, fmt)).write(str(temporary))


def _pixels(fmt: SliceFormat, stack: np.ndarray) -> np.ndarray:
    """The stored pixels of a (C, height, width) stack, C-contiguous in the pixel type (a value too
    large for half pixels: :class:`~pyperlin_cl.value_bounds.ValuesOverflow`)."""
    return fmt.pixels(stack)


def _stack_shape(field: Field, shape, axis) -> tuple[int, ...]:
    dims = list(shape)
    if len(shape) == 3:
        del dims[array_axis(axis, 3)]
    return (len(field.names), dims[0] if len(dims) == 2 else 1, dims[-1])


def _dims(stack: np.ndarray) -> str:
    return f"{stack.shape[-1]}x{stack.shape[-2]}" if stack.ndim >= 2 and stack.size else ""


def _written(path: Path, layout: str, channels, fmt: SliceFormat, field: Field, found: ValueRange, samples: int,
             nbytes: int | None = None) -> Written:
    size = path.stat().st_size if nbytes is None else nbytes
    return Written(f"{path} ({layout}, channels {', '.join(channels)}, {fmt.pixel_dtype.name} {fmt.compression}, "
                   f"{field.describe()})", size, samples, found)
