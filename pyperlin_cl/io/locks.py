"""One writer per output at a time: an exclusive lock held for the whole run.

Every writer takes :func:`hold` on its output before it creates, removes or replaces
anything there, and keeps it until it is done. The lock is ``fcntl.flock`` on a hidden
file beside the output (``.<name>.lock``): the operating system releases it when the
process ends in any way, SIGKILL included, so a killed run never leaves a lock that
blocks the next one. A second run on the same output while the first holds the lock is
refused at once with :class:`~pyperlin_cl.io.errors.OutputBusy`.

The lock file is removed when the lock is released. A run that opened the file just
before it was removed finds, once it holds the lock, that the name no longer leads to the
file it locked, and starts again with a fresh one; so two runs never both believe they
hold the lock. A lock file left by a killed run is reused (nobody holds it).
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Iterator

from .atomic import make_folders
from .errors import OutputBusy

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no locking (documented in docs/reliability.md)
    fcntl = None

__all__ = ["hold", "lock_path", "OutputBusy"]


def lock_path(output: "str | os.PathLike") -> Path:
    """The lock file of ``output``: ``.<name>.lock`` in the same folder."""
    output = Path(output)
    return output.parent / f".{output.name}.lock"


def _same_file(handle: int, path: Path) -> bool:
    try:
        named = os.stat(path)
    except FileNotFoundError:
        return False
    held = os.fstat(handle)
    return (held.st_dev, held.st_ino) == (named.st_dev, named.st_ino)


def _holder(path: Path) -> str:
    """`` (process N)`` from the pid the holder wrote into the lock file, or nothing."""
    try:
        text = path.read_text().strip()
    except OSError:
        return ""
    return f" (process {text})" if text.isdigit() else ""


def _acquire(path: Path, shown: str) -> int:
    while True:
        handle = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(handle)
            raise OutputBusy(f"another pyperlin-cl run is writing {shown}{_holder(path)}: wait for it to end, "
                             "or stop it") from None
        except BaseException:
            os.close(handle)
            raise
        if _same_file(handle, path):
            os.ftruncate(handle, 0)
            os.write(handle, f"{os.getpid()}\n".encode())
            return handle
        os.close(handle)      # the file was removed by the run that held it: lock a fresh one


def _unwritable(folder: Path, shown: str, parameter: str, error: OSError) -> PermissionError:
    """The error for a folder in which no file can be created, though it looked writable (a
    read-only or virtual file system such as /proc): it names the parameter and the folder."""
    reason = error.strerror or type(error).__name__
    return PermissionError(f"{parameter} must be in a folder where files can be created, got {shown}: creating "
                           f"files in {folder} failed ({reason}); choose another folder")


@contextlib.contextmanager
def hold(output: "str | os.PathLike", shown: str | None = None, parameter: str = "path") -> Iterator[Path]:
    """Hold the lock of ``output`` while the block runs; :class:`OutputBusy` if another run holds it.

    ``shown`` is how the refusal names the output (default: the path); ``parameter`` the caller's
    name for it, which a :class:`PermissionError` names where the lock file (the first file the
    write creates) cannot be made. Yields the lock file's path.
    """
    path = lock_path(output)
    shown = str(output) if shown is None else shown
    try:
        make_folders(path.parent)     # the output's missing parent folders are made when its write begins
        if fcntl is None:  # pragma: no cover
            handle = None
        else:
            handle = _acquire(path, shown)
    except OSError as error:
        raise _unwritable(path.parent, shown, parameter, error) from error
    if handle is None:  # pragma: no cover
        yield path
        return
    try:
        yield path
    finally:
        # Remove the name while still holding the lock, then release it (closing the file).
        with contextlib.suppress(OSError):
            if _same_file(handle, path):
                os.unlink(path)
        os.close(handle)
