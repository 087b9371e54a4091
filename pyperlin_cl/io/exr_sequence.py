"""EXR frame sequences: one image per slice, frames numbered from the first frame, resumable.

:func:`write_sequence` writes the frames a :class:`SlicePlan` asks for, each atomically
(:func:`~.atomic.staged_path`), several at once, and renames them into place in frame order
(:class:`~.frame_files.FrameFiles`); consecutive slices are computed in one launch. Resuming
keeps the existing frames that hold this run's slices (same recipe, slice, channel, pixel type
and compression, and pixels with the checksum their header records), writes a damaged one
again, and refuses a frame of other parameters. A run that stops says which frames are this
run's, which are missing, and which are still files from before it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from ..noise import Noise
from ..regions import slab
from .errors import IncompleteOutput
from .exr_files import PREFIX, SliceFormat, compression_name, image_file, read_headers, read_parts
from .exr_headers import pixels_checksum, read_recipe, recipe, slice_attributes, with_checksum
from .frame_files import FrameFiles, writer_threads
from .frames import FramePattern, describe_frames
from .pipeline import batch_length
from .progress import progress_bar
from .slices import array_axis, slice_count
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


def write_sequence(plan: SlicePlan, noise: Noise, shape, origin, step, resume: bool, progress: bool,
                   domain=None) -> Written:
    """One EXR image per slice along the plan's axis, frames numbered from its first frame (``domain``:
    physical coordinates for the headers)."""
    fmt, axis, pattern, first = plan.fmt, plan.axis, plan.pattern, plan.first_frame
    count = slice_count(shape, axis)
    frames = {first + index: index for index in range(count)}
    parameters = noise.parameters()
    expected = json.loads(json.dumps(recipe(parameters, shape, origin, step, domain)))
    kept, damaged = _frames_to_keep(pattern, frames, expected, fmt, axis) if resume else ([], [])
    pending = sorted(set(frames) - set(kept))   # without resume: all (check refused existing frames unless overwrite)

    found = ValueRange()
    if not pending:
        return Written(f"all {count} frames of {pattern} exist", 0, 0, found)
    nbytes = [0]
    files = None
    numpy_axis = array_axis(axis, len(shape))

    def placed(path: Path, pixels: np.ndarray, _) -> None:      # in order, once the frame is in place
        found.update(pixels)
        nbytes[0] += path.stat().st_size
        bar.update(1)

    try:
        with progress_bar(len(pending), "slice", not progress, Path(str(pattern)).name) as bar:
            runs = slice_runs([frames[frame] for frame in pending], slice_bytes(shape, axis, noise.dtype))
            with FrameFiles(window=frames_in_flight(runs)) as files:
                for run in runs:          # consecutive slices, computed in one launch
                    values = noise.grid_region(tuple(shape), slab(shape, numpy_axis, run[0], len(run)).slices,
                                               tuple(origin), tuple(step))
                    for k, index in enumerate(run):
                        frame, path = first + index, pattern.path(first + index)
                        pixels = fmt.pixels(values[(slice(None),) * numpy_axis + (k,)])
                        attributes = slice_attributes(parameters, shape, origin, step, axis, index, frame, domain)
                        files.submit(frame, path, partial(_write_frame, pixels, fmt, attributes),
                                     partial(placed, path, pixels))
    except BaseException as error:
        done = [] if files is None else list(files.committed)
        raise _sequence_stopped(error, pattern, frames, pending, done, kept) from error
    nbytes = nbytes[0]
    last = first + count - 1
    what = f"{len(pending)} of {count} frames" if len(pending) != count else f"{count} frames"
    repaired = f", {len(damaged)} of them replacing damaged files" if damaged else ""
    pixel_count = int(np.prod(shape)) // count * len(pending)
    return Written(f"{what} {pattern} [{first}..{last}] ({axis} slices, {slice_size(shape, axis)} "
                   f"{fmt.pixel_dtype.name} {fmt.compression}, {noise.variant.name}{repaired})", nbytes,
                   pixel_count, found)


def _write_frame(pixels: np.ndarray, fmt: SliceFormat, attributes: dict, temporary: Path) -> None:
    """One frame's image, written to ``temporary`` (in a thread of :class:`~.frame_files.FrameFiles`)."""
    image_file(pixels, fmt, with_checksum(attributes, pixels, fmt)).write(str(temporary))


def slice_runs(indices: list[int], slice_bytes: int) -> list[list[int]]:
    """``indices`` (ascending) in runs of consecutive slices, each computed by one launch
    (:func:`~.pipeline.batch_length` slices at most, ``slice_bytes`` each)."""
    most = batch_length(len(indices), slice_bytes)
    runs: list[list[int]] = []
    for index in indices:
        if runs and runs[-1][-1] == index - 1 and len(runs[-1]) < most:
            runs[-1].append(index)
        else:
            runs.append([index])
    return runs


def frames_in_flight(runs: list[list[int]]) -> int:
    """Frames a sequence has computed and not yet in place at most: two runs and the writing threads' own."""
    return 2 * max(map(len, runs), default=1) + 2 * writer_threads()


def slice_bytes(shape, axis: str, dtype, components: int = 1) -> int:
    """Bytes of one slice along ``axis`` of a grid of ``shape`` (every component)."""
    return int(np.prod(shape, dtype=object)) // slice_count(shape, axis) * np.dtype(dtype).itemsize * components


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


def slice_size(shape, axis: str) -> str:
    """Width x height of the images of slices along ``axis`` (a slice of a 2D grid is one row or
    one column: an image one pixel high)."""
    dims = list(shape)
    del dims[array_axis(axis, len(shape))]
    return f"{dims[-1] if dims else 1}x{dims[0] if len(dims) == 2 else 1}"
