"""The ``.npy`` writer: one file, through a memory map (volumes larger than memory work), atomic, resumable.

A 3D grid is computed one z slab (:func:`pyperlin_cl.regions.slabs`) at a time straight
into the map of a temporary file, which is renamed to the final name only when complete
(:mod:`pyperlin_cl.io.atomic`); 1D and 2D grids in one call. So a file under its name is
always whole, and resuming keeps one that is there once :func:`mismatch` finds it is this
grid (no record of the parameters is kept beside it: a few recomputed samples tell).
"""

from __future__ import annotations

import itertools
import os
from pathlib import Path

import numpy as np

from .. import checks
from ..noise import Noise
from ..regions import slabs
from .atomic import atomic_path, check_folder_writable, check_writable, remove_partial_files
from .errors import IncompleteOutput
from .progress import progress_bar
from .summary import ValueRange, Written

__all__ = ["write", "check", "mismatch", "probe_indices"]


def _dims(shape) -> str:
    return "x".join(map(str, shape))


def check(path: "str | os.PathLike", shape, dtype="float32", *, resume: bool = False,
          overwrite: bool = False) -> None:
    """The errors :func:`write` raises for its target and options, found before any noise is computed."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file name, got {type(path).__name__}")
    checks.shape(shape)
    checks.dtype(dtype)
    resume, overwrite = checks.boolean("resume", resume), checks.boolean("overwrite", overwrite)
    output = Path(path)
    if resume:
        if overwrite:
            raise ValueError("give either resume=True or overwrite=True, not both")
        if output.is_dir():
            raise IsADirectoryError(f"{output} is a folder, not a file name")
        check_folder_writable(output.parent)
    else:
        check_writable(output, overwrite)


def write(path: "str | os.PathLike", noise: Noise, shape, origin=0.0, step=1.0, *, resume: bool = False,
          overwrite: bool = False, progress: bool = True) -> Written:
    """Write ``noise.grid(shape, origin, step)`` to the ``.npy`` file ``path``, bitwise equal to it.

    An existing file is refused unless ``overwrite`` (it stays until the new one is complete)
    or ``resume``: then a file there is kept if :func:`mismatch` finds it is this grid (a
    ValueError otherwise), and written if missing; temporary files of a killed run are
    removed. ``progress``: a bar of z slices on stderr (on a terminal). A run stopped by an
    interrupt or a failure raises :class:`IncompleteOutput` saying what is on disk.
    """
    check(path, shape, noise.dtype, resume=resume, overwrite=overwrite)
    shape, origin, step = noise.check_grid(shape, origin, step)
    output = Path(path)
    if resume:
        remove_partial_files(output)
        if output.exists():
            problem = mismatch(output, noise, shape, origin, step)
            if problem:
                raise ValueError(f"resume=True: {output} {problem}; use overwrite=True to rewrite it")
            return Written(f"{output} is complete ({_dims(shape)} {noise.dtype.name}; its corner and centre "
                           "samples equal this run's)", 0, 0)
    values = ValueRange()
    replaced = output.exists()           # when overwriting: the file there before stays until the rename
    written_inode = None
    try:
        with atomic_path(output) as temporary:
            written_inode = os.stat(temporary).st_ino
            volume = np.lib.format.open_memmap(temporary, mode="w+", dtype=noise.dtype, shape=shape)
            if len(shape) == 3:
                with progress_bar(shape[0], "slice", not progress, output.name) as bar:
                    for region in slabs(shape, axis=0):
                        slab = volume[region.slices]
                        noise.grid_region(shape, region.slices, origin, step, out=slab)
                        values.update(slab)
                        bar.update(1)
            else:
                noise.grid(shape, origin=origin, step=step, out=volume)
                values.update(volume)
            volume.flush()
            del volume
    except (KeyboardInterrupt, OSError, MemoryError, RuntimeError) as error:   # after the checks: a fault
        interrupted = isinstance(error, KeyboardInterrupt)
        stopped = "interrupted" if interrupted else f"failed ({error})"
        if _holds_file(output, written_inode):       # the fault came after the rename (syncing the folder)
            raise IncompleteOutput(f"{stopped} after {output} was complete under its name; rerun with "
                                   "resume=True to check it", interrupted=interrupted) from error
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
    """The grid's corners and centre: the samples :func:`mismatch` recomputes."""
    corners = itertools.product(*[sorted({0, n - 1}) for n in shape])
    return sorted(set(corners) | {tuple(n // 2 for n in shape)})


def mismatch(path: "str | os.PathLike", noise: Noise, shape, origin, step) -> str | None:
    """Why the ``.npy`` at ``path`` is not this grid (None when it is).

    The header must give the shape and dtype, and the samples at :func:`probe_indices`
    must equal, bit for bit, those :meth:`Noise.grid_region` computes now: a few tiny grids
    tell other noise or another grid apart.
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
