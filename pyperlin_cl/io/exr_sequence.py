"""EXR frame sequences: one image per slice, frames numbered from the first frame, resumable.

:func:`write_sequence` writes the frames a :class:`SlicePlan` asks for, each atomically
(:func:`~.exr_files.write_image`). Resuming keeps the existing frames that hold this run's
slices (same recipe, slice, channel, pixel type and compression, and pixels with the
checksum their header records), writes a damaged one again, and refuses a frame of other
parameters. A run that stops says which frames are this run's, which are missing, and
which are still files from before it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..noise import Noise
from .errors import IncompleteOutput
from .exr_files import PREFIX, SliceFormat, compression_name, read_headers, read_parts, write_image
from .exr_headers import pixels_checksum, read_recipe, recipe, slice_attributes, with_checksum
from .frames import FramePattern, describe_frames
from .progress import progress_bar
from .slices import array_axis, slice_count, slice_grid
from .summary import ValueRange, Written

__all__ = ["SlicePlan", "write_sequence"]


@dataclass(frozen=True)
class SlicePlan:
    """A checked EXR output: ``kind`` is "sequence", "multipart", "single" or "time" (a 4D grid:
    one multi-part file per time step, :mod:`.exr_4d`); ``axis`` is None
    for a 1D or 2D grid written whole."""

    kind: str
    fmt: SliceFormat
    axis: str | None
    pattern: FramePattern | None
    first_frame: int


class _Damaged(Exception):
    """An existing frame that cannot be read back whole: resuming writes it again."""


def _existing_frame_problem(path: Path, expected_recipe: dict, fmt: SliceFormat, axis: str,
                            index: int) -> str | None:
    """Why the existing ``path`` is not the frame this run would write (None when it is).

    Raises :class:`_Damaged` for a file that cannot be read back whole: unreadable, truncated,
    or pixels whose checksum is not the one its header records.
    """
    try:
        parts = read_parts(path)
    except (ValueError, RuntimeError, OSError) as error:
        if _header_recipe(path) == expected_recipe:
            raise _Damaged(f"cannot be read ({error})") from None   # this run's frame, damaged
        return f"cannot be read ({error})"     # nothing tells it is a frame of this run: not ours to replace
    if len(parts) != 1:
        return f"has {len(parts)} parts"
    part = parts[0]
    try:
        found = read_recipe(part)
    except ValueError as error:
        raise _Damaged(str(error)) from None
    if found != expected_recipe:
        return "was written with other noise or grid parameters"
    if part.attribute("sliceAxis") != axis or part.attribute("sliceIndex") != index:
        return "holds another slice"
    if list(part.channels) != [fmt.channel] or part.pixels.dtype != fmt.pixel_dtype:
        return "has another channel name or pixel type"
    if compression_name(part.header.get("compression")) != fmt.compression:
        return "has another compression"
    recorded = part.attribute("pixelsCrc32")
    if recorded is not None and recorded != pixels_checksum(part.pixels):
        raise _Damaged("has pixels whose checksum is not the one its header records")
    return None


def _header_recipe(path: Path) -> dict | None:
    """The recipe in the only header of ``path`` when its headers can be read without its pixels."""
    try:
        headers = read_headers(path)
        text = headers[0].get(PREFIX + "parameters") if len(headers) == 1 else None
        return json.loads(text) if isinstance(text, str) else None
    except (ValueError, RuntimeError, OSError):
        return None


def _frames_to_keep(pattern: FramePattern, frames: dict, expected: dict, fmt: SliceFormat,
                    axis: str) -> tuple[list[int], list[int]]:
    """The existing frames that hold this run's slices (kept) and the damaged ones (written again);
    a frame of other parameters is a ValueError."""
    kept, damaged = [], []
    for frame in sorted(set(pattern.existing_frames()) & set(frames)):
        try:
            problem = _existing_frame_problem(pattern.path(frame), expected, fmt, axis, frames[frame])
        except _Damaged:
            damaged.append(frame)
            continue
        if problem:
            raise ValueError(f"resume=True: {pattern.path(frame)} {problem}; use overwrite=True to rewrite all frames")
        kept.append(frame)
    return kept, damaged


def _inode(path: Path) -> int | None:
    try:
        return os.stat(path).st_ino
    except OSError:
        return None


def write_sequence(plan: SlicePlan, noise: Noise, shape, origin, step, resume: bool, progress: bool) -> Written:
    """One EXR image per slice along the plan's axis, frames numbered from its first frame."""
    fmt, axis, pattern, first = plan.fmt, plan.axis, plan.pattern, plan.first_frame
    count = slice_count(shape, axis)
    frames = {first + index: index for index in range(count)}
    parameters = noise.parameters()
    expected = json.loads(json.dumps(recipe(parameters, shape, origin, step)))
    kept, damaged = _frames_to_keep(pattern, frames, expected, fmt, axis) if resume else ([], [])
    pending = sorted(set(frames) - set(kept))   # without resume: all (check refused existing frames unless overwrite)

    found = ValueRange()
    if not pending:
        return Written(f"all {count} frames of {pattern} exist", 0, 0, found)
    nbytes = 0
    done: list[int] = []
    current, before = None, None     # the frame being written, and the inode its name had before
    try:
        with progress_bar(len(pending), "slice", not progress, Path(str(pattern)).name) as bar:
            for frame in pending:
                index, path = frames[frame], pattern.path(frame)
                current, before = frame, _inode(path)
                pixels = fmt.pixels(slice_grid(noise, shape, origin, step, axis, index))
                attributes = slice_attributes(parameters, shape, origin, step, axis, index, frame)
                write_image(path, pixels, fmt, with_checksum(attributes, pixels, fmt))
                done.append(frame)
                found.update(pixels)
                nbytes += path.stat().st_size
                bar.update(1)
    except BaseException as error:
        if current is not None and current not in done and _inode(pattern.path(current)) not in (None, before):
            done.append(current)     # renamed into place before the interrupt landed
        raise _sequence_stopped(error, pattern, frames, pending, done, kept) from error
    last = first + count - 1
    what = f"{len(pending)} of {count} frames" if len(pending) != count else f"{count} frames"
    repaired = f", {len(damaged)} of them replacing damaged files" if damaged else ""
    pixel_count = int(np.prod(shape)) // count * len(pending)
    return Written(f"{what} {pattern} [{first}..{last}] ({axis} slices, {_slice_size(shape, axis)} "
                   f"{fmt.pixel_dtype.name} {fmt.compression}, {noise.variant.name}{repaired})", nbytes,
                   pixel_count, found)


def _sequence_stopped(error: BaseException, pattern: FramePattern, frames: dict, pending: list[int],
                      done: list[int], kept: list[int]) -> IncompleteOutput:
    """What a sequence stopped by ``error`` left, in words: the frames of this run (written or kept),
    the frames missing, and the files from before it that it did not get to replace."""
    interrupted = isinstance(error, KeyboardInterrupt)
    stopped = "interrupted" if interrupted else f"failed ({error})"
    ours = set(done) | set(kept)
    others = [frame for frame in frames if frame not in ours]
    if not others:     # the fault came after the last frame's rename (syncing the folder)
        return IncompleteOutput(f"{stopped} after the last frame was written; all {len(frames)} frames of {pattern} "
                                "are complete", interrupted=interrupted)
    missing = [frame for frame in others if not pattern.path(frame).exists()]
    earlier = [frame for frame in others if frame not in missing]
    told = f"{stopped} after writing {len(done)} of {len(pending)} frames; {pattern} "
    if not earlier:
        return IncompleteOutput(f"{told}is missing frames {describe_frames(missing)} (the others are complete); "
                                "rerun with resume=True to write only those", interrupted=interrupted)
    gaps = f"is missing frames {describe_frames(missing)}, and " if missing else ""
    return IncompleteOutput(f"{told}{gaps}frames {describe_frames(earlier)} are still the files that were there "
                            "before this run (not this run's slices); rerun with overwrite=True to write them again",
                            interrupted=interrupted)


def _slice_size(shape, axis: str) -> str:
    """Width x height of the images of slices along ``axis``."""
    dims = list(shape)
    del dims[array_axis(axis, len(shape))]
    return f"{dims[-1]}x{dims[0] if len(dims) == 2 else 1}"
