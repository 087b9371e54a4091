"""Writing a generated grid to files, one function per output format.

Every writer has the signature ``write(noise, shape, origin, step, args) -> Written``
(``origin``/``step`` per axis in x, y, z order, ``args`` the parsed command line), writes
each file atomically (:mod:`pyperlin_cl.atomic`) and reports what it wrote
(:class:`~pyperlin_cl.summary.Written`).
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import exr
from .atomic import atomic_path, check_folder_writable, check_writable, remove_partial_files
from .errors import IncompleteOutput, UsageError
from .frames import FramePattern, describe_frames
from .progress import progress_bar
from .slices import AXES, array_axis, slice_count, slice_grid, slice_origin
from .summary import ValueRange, Written


def _dims(shape) -> str:
    return "x".join(map(str, shape))


# --- .npy -----------------------------------------------------------------------------------


def write_npy(noise, shape, origin, step, args: argparse.Namespace) -> Written:
    """One ``.npy`` file, written through a memory map (volumes larger than RAM work).

    3D grids are computed one z slice at a time straight into the map (the progress bar
    counts slices); 1D and 2D grids in one call. The file appears under its name only when
    complete, so ``--resume`` keeps a file that is there (once :func:`npy_mismatch` finds it
    is this grid) and otherwise writes it, removing the temporary files of a killed run.
    """
    output = Path(args.output)
    check_npy(shape, args)
    if args.resume:
        remove_partial_files(output)
        if output.exists():
            problem = npy_mismatch(output, noise, shape, origin, step)
            if problem:
                raise UsageError(f"--resume: {output} {problem}; use --force to rewrite it")
            return Written(f"{output} is complete ({_dims(shape)} {noise.dtype.name}; its corner and centre "
                           "samples equal this run's)", 0, 0)
    values = ValueRange()
    replaced = output.exists()           # with --force: the file there before stays until the rename
    written_inode = None
    try:
        with atomic_path(output) as temporary:
            written_inode = os.stat(temporary).st_ino
            volume = np.lib.format.open_memmap(temporary, mode="w+", dtype=noise.dtype, shape=tuple(shape))
            if len(shape) == 3:
                with progress_bar(shape[0], "slice", args.quiet, output.name) as bar:
                    for k in range(shape[0]):
                        slab = volume[k:k + 1]
                        noise.grid((1, *shape[1:]), origin=slice_origin(origin, step, "z", k), step=step,
                                   out=slab)
                        values.update(slab)
                        bar.update(1)
            else:
                noise.grid(tuple(shape), origin=origin, step=step, out=volume)
                values.update(volume)
            volume.flush()
            del volume
    except (KeyboardInterrupt, OSError, MemoryError, RuntimeError) as error:   # after the checks: a fault
        interrupted = isinstance(error, KeyboardInterrupt)
        stopped = "interrupted" if interrupted else f"failed ({error})"
        if _holds_file(output, written_inode):       # the fault came after the rename (syncing the folder)
            raise IncompleteOutput(f"{stopped} after {output} was complete under its name; rerun with --resume "
                                   "to check it", interrupted=interrupted) from error
        left = "the file there before is unchanged" if replaced else "no file is left under that name"
        raise IncompleteOutput(f"{stopped}: {output} was not written ({left}); rerun to write it",
                               interrupted=interrupted) from error
    return Written(f"{output} ({_dims(shape)} {noise.dtype.name}, {noise.variant.name})",
                   output.stat().st_size, int(np.prod(shape)), values)


def _holds_file(path: Path, inode: int | None) -> bool:
    """Whether ``path`` is the file whose inode was ``inode`` (the temporary file, once renamed)."""
    try:
        return inode is not None and os.stat(path).st_ino == inode
    except OSError:
        return False


def probe_indices(shape) -> list[tuple[int, ...]]:
    """The grid's corners and centre: the samples :func:`npy_mismatch` recomputes."""
    corners = itertools.product(*[sorted({0, n - 1}) for n in shape])
    return sorted(set(corners) | {tuple(n // 2 for n in shape)})


def npy_mismatch(path: Path, noise, shape, origin, step) -> str | None:
    """Why the ``.npy`` at ``path`` is not this run's grid (None when it is).

    The header must give the shape and dtype, and the samples at :func:`probe_indices`
    must equal, bit for bit, those :meth:`Noise.grid_region` computes now. No record of the
    parameters is kept beside the file: a few recomputed samples tell other noise or another
    grid apart, at the cost of a few tiny grids.
    """
    try:
        stored = np.load(path, mmap_mode="r", allow_pickle=False)
    except (ValueError, OSError, EOFError) as error:
        return f"is not a complete .npy file ({error})"
    if stored.shape != tuple(shape) or stored.dtype != noise.dtype:
        return (f"holds a {_dims(stored.shape)} {stored.dtype} array, this run writes "
                f"{_dims(shape)} {noise.dtype.name}")
    for index in probe_indices(shape):
        region = tuple(slice(i, i + 1) for i in index)
        if stored[region].tobytes() != noise.grid_region(tuple(shape), region, origin, step).tobytes():
            return f"was written with other noise or grid parameters (sample {list(index)} differs)"
    return None


# --- .exr -----------------------------------------------------------------------------------


def slice_format(args: argparse.Namespace) -> exr.SliceFormat:
    """The EXR pixel type, compression and channel the command line asks for."""
    return exr.SliceFormat(half=bool(args.half), compression=args.compression or exr.DEFAULT_COMPRESSION,
                           channel=exr.DEFAULT_CHANNEL if args.channel is None else args.channel)


def slice_axis(shape, args: argparse.Namespace) -> str:
    """``--axis``, by default the slowest axis of the grid (z for 3D)."""
    dim = len(shape)
    axis = args.axis or AXES[dim - 1]
    if axis not in AXES[:dim]:
        raise UsageError(f"--axis {axis}: a {dim}D grid has axes {', '.join(AXES[:dim])}")
    return axis


@dataclass(frozen=True)
class ExrPlan:
    """What an EXR ``--output`` asks for: ``kind`` is "sequence", "multipart" or "single"."""

    kind: str
    fmt: exr.SliceFormat
    axis: str | None
    pattern: FramePattern | None


def plan_exr(shape, args: argparse.Namespace) -> ExrPlan:
    """Check the EXR options against the grid and the file system, before any noise is computed."""
    if args.dtype != "float32":
        raise UsageError("EXR stores 16- or 32-bit floats: use --dtype float32 (with --half for 16-bit) "
                         "or write float64 to .npy")
    fmt = slice_format(args)
    pattern = FramePattern.parse(str(args.output))
    if len(shape) == 1 and (pattern is not None or args.multipart):
        raise UsageError("a 1D grid is a single row: write it to one .exr image, without a frame "
                         "pattern or --multipart")
    sliced = len(shape) == 3 or args.axis or pattern or args.multipart
    axis = slice_axis(shape, args) if len(shape) > 1 and sliced else None
    if pattern is not None:
        if args.multipart:
            raise UsageError(f"--output {args.output}: --multipart writes one file; drop the frame field "
                             "(#### or %04d) or --multipart")
        check_folder_writable(pattern.folder)
        if not (args.resume or args.force):
            first = 1 if args.first_frame is None else args.first_frame
            frames = set(range(first, first + slice_count(shape, axis)))
            existing = sorted(set(pattern.existing_frames()) & frames)
            if existing:
                raise UsageError(f"{pattern} has frames {describe_frames(existing)} already (use --resume to "
                                 "write the missing ones, --force to overwrite)")
        return ExrPlan("sequence", fmt, axis, pattern)
    if args.resume:
        raise UsageError("--resume applies to slice sequences (an --output pattern with #### or %04d)")
    check_writable(Path(args.output), args.force)
    if args.multipart:
        return ExrPlan("multipart", fmt, axis, None)
    if axis is not None and slice_count(shape, axis) > 1:   # a 3D grid, or a 2D one with --axis
        raise UsageError(f"--output {args.output} has no frame field (#### or %04d) for a "
                         f"{slice_count(shape, axis)}-slice export along {axis}: use a pattern such as "
                         f"{_example_pattern(args.output)} or --multipart")
    return ExrPlan("single", fmt, axis, None)


def check_exr(shape, args: argparse.Namespace) -> None:
    """Usage errors of an EXR output, found without building the noise."""
    plan_exr(shape, args)


def check_npy(shape, args: argparse.Namespace) -> None:
    """Usage errors of a .npy output, found without building the noise."""
    output = Path(args.output)
    if args.resume:
        if args.force:
            raise UsageError("give either --resume or --force, not both")
        if output.is_dir():
            raise IsADirectoryError(f"{output} is a folder, not a file name")
        check_folder_writable(output.parent)
    else:
        check_writable(output, args.force)


def write_exr(noise, shape, origin, step, args: argparse.Namespace) -> Written:
    """EXR output: a slice sequence (frame pattern), one multi-part file, or one image."""
    plan = plan_exr(shape, args)
    if noise.dtype != np.float32:
        raise UsageError(f"EXR stores 16- or 32-bit floats; this noise computes {noise.dtype.name}")
    if plan.kind == "sequence":
        return _write_sequence(noise, shape, origin, step, args, plan.fmt, plan.axis, plan.pattern)
    if plan.kind == "multipart":
        return _write_multipart(noise, shape, origin, step, args, plan.fmt, plan.axis)
    return _write_single(noise, shape, origin, step, args, plan.fmt, plan.axis)


def _example_pattern(output) -> str:
    path = Path(str(output))
    return str(path.with_name(f"{path.stem}.####{path.suffix}"))


def _write_single(noise, shape, origin, step, args, fmt: exr.SliceFormat, axis: str | None) -> Written:
    """One image: a 1D or 2D grid, or the single slice of a 3D grid along ``axis``."""
    output = Path(args.output)
    check_writable(output, args.force)
    if len(shape) == 3:
        values = slice_grid(noise, shape, origin, step, axis, 0)
        attributes = exr.slice_attributes(noise.parameters(), shape, origin, step, axis, 0, None)
    else:
        values = noise.grid(tuple(shape), origin=origin, step=step)
        attributes = exr.slice_attributes(noise.parameters(), shape, origin, step, axis or AXES[len(shape) - 1],
                                          0, None)
    pixels = fmt.pixels(values)
    exr.write_image(output, pixels, fmt, attributes)
    found = ValueRange()
    found.update(pixels)
    return Written(f"{output} ({_image_dims(pixels)} {fmt.pixel_dtype.name} {fmt.compression}, "
                   f"{noise.variant.name})", output.stat().st_size, int(np.prod(shape)), found)


def _image_dims(pixels: np.ndarray) -> str:
    return f"{pixels.shape[1]}x{pixels.shape[0]}"


def _write_multipart(noise, shape, origin, step, args, fmt: exr.SliceFormat, axis: str) -> Written:
    """All slices along ``axis`` in one multi-part EXR file (held in memory until written)."""
    output = Path(args.output)
    check_writable(output, args.force)
    count = slice_count(shape, axis)
    parameters = noise.parameters()
    found = ValueRange()
    parts = []
    with progress_bar(count, "slice", args.quiet, output.name) as bar:
        for index in range(count):
            pixels = fmt.pixels(slice_grid(noise, shape, origin, step, axis, index))
            found.update(pixels)
            parts.append((index, pixels, exr.slice_attributes(parameters, shape, origin, step, axis, index, None)))
            bar.update(1)
    exr.write_multipart(output, parts, fmt)
    return Written(f"{output} ({count} parts along {axis}, {_image_dims(parts[0][1])} {fmt.pixel_dtype.name} "
                   f"{fmt.compression}, {noise.variant.name})", output.stat().st_size, int(np.prod(shape)), found)


def _existing_frame_problem(path: Path, expected_recipe: dict, fmt: exr.SliceFormat, axis: str,
                            index: int) -> str | None:
    """Why the existing ``path`` is not the frame this run would write (None when it is)."""
    try:
        parts = exr.read_parts(path)
    except (ValueError, RuntimeError, OSError) as error:
        return f"cannot be read ({error})"
    if len(parts) != 1:
        return f"has {len(parts)} parts"
    part = parts[0]
    if exr.read_recipe(part) != expected_recipe:
        return "was written with other noise or grid parameters"
    if part.attribute("sliceAxis") != axis or part.attribute("sliceIndex") != index:
        return "holds another slice"
    if list(part.channels) != [fmt.channel] or part.pixels.dtype != fmt.pixel_dtype:
        return "has another channel name or pixel type"
    if exr.compression_name(part.header.get("compression")) != fmt.compression:
        return "has another compression"
    return None


def _write_sequence(noise, shape, origin, step, args, fmt: exr.SliceFormat, axis: str,
                    pattern: FramePattern) -> Written:
    """One EXR image per slice along ``axis``, frames numbered from ``--first-frame``."""
    count = slice_count(shape, axis)
    first = args.first_frame if args.first_frame is not None else 1
    frames = {first + index: index for index in range(count)}
    existing = sorted(set(pattern.existing_frames()) & set(frames))
    parameters = noise.parameters()
    expected = json.loads(json.dumps(exr.recipe(parameters, shape, origin, step)))
    if existing and args.resume:
        for frame in existing:
            problem = _existing_frame_problem(pattern.path(frame), expected, fmt, axis, frames[frame])
            if problem:
                raise UsageError(f"--resume: {pattern.path(frame)} {problem}; use --force to rewrite all frames")
        pending = sorted(set(frames) - set(existing))
    else:  # no frames there, or --force (plan_exr refused existing frames otherwise)
        pending = list(frames)

    found = ValueRange()
    if not pending:
        return Written(f"all {count} frames of {pattern} exist", 0, 0, found)
    nbytes = 0
    done = []
    try:
        with progress_bar(len(pending), "slice", args.quiet, Path(str(pattern)).name) as bar:
            for frame in pending:
                index = frames[frame]
                path = pattern.path(frame)
                pixels = fmt.pixels(slice_grid(noise, shape, origin, step, axis, index))
                remove_partial_files(path)
                exr.write_image(path, pixels, fmt,
                                exr.slice_attributes(parameters, shape, origin, step, axis, index, frame))
                found.update(pixels)
                done.append(frame)
                nbytes += path.stat().st_size
                bar.update(1)
    except BaseException as error:
        missing = [frame for frame in frames if not pattern.path(frame).exists()]
        stopped = "interrupted" if isinstance(error, KeyboardInterrupt) else f"failed ({error})"
        if not missing:     # the fault came after the last frame's rename (syncing the folder)
            raise IncompleteOutput(f"{stopped} after the last frame was written; all {count} frames of {pattern} "
                                   "are complete", interrupted=isinstance(error, KeyboardInterrupt)) from error
        raise IncompleteOutput(
            f"{stopped} after writing {len(done)} of {len(pending)} frames; {pattern} is missing frames "
            f"{describe_frames(missing)} (the others are complete); rerun with --resume to write only those",
            interrupted=isinstance(error, KeyboardInterrupt)) from error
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


# --- .zarr ----------------------------------------------------------------------------------


def _zarr_chunks(shape, args: argparse.Namespace):
    if args.chunks is None:
        return None
    if len(args.chunks) not in (1, len(shape)) or any(c < 1 for c in args.chunks):
        raise UsageError(f"--chunks takes 1 or {len(shape)} values (positive sizes, slowest axis first), got "
                         f"{' '.join(map(str, args.chunks))}")
    return tuple(args.chunks) * len(shape) if len(args.chunks) == 1 else tuple(args.chunks)


def check_zarr(shape, args: argparse.Namespace) -> None:
    """Usage errors of a .zarr output, found without building the noise."""
    import importlib

    try:
        importlib.import_module(".scale", __package__)  # dask and zarr are the optional 'scale' extra
    except ImportError as error:
        raise UsageError(str(error)) from None
    _zarr_chunks(shape, args)


def write_zarr(noise, shape, origin, step, args: argparse.Namespace) -> Written:
    """A chunked Zarr v3 store written through Dask (see :func:`pyperlin_cl.scale.to_zarr`)."""
    from .scale import to_zarr

    try:
        result = to_zarr(noise, args.output, tuple(shape), origin, step, chunks=_zarr_chunks(shape, args),
                         compressor=args.compressor, scheduler=args.scheduler, resume=args.resume,
                         overwrite=args.force, progress=not args.quiet, _hints=("--force", "--resume"))
    except KeyboardInterrupt as error:
        raise IncompleteOutput(f"interrupted before {args.output} was complete (the chunks stored are whole "
                               "and kept; its 'complete' attribute stays false); rerun with --resume to write "
                               "the missing chunks", interrupted=True) from error
    description = (f"{result.path} ({_dims(result.shape)} {result.dtype.name}, {noise.variant.name}, chunks "
                   f"{_dims(result.chunks)}, {result.chunks_written} of {result.chunks_total} chunks this run)")
    return Written(description, result.stored_bytes(), int(np.prod(result.shape)), values=None)
