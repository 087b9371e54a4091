"""Writing files so that the final name only ever holds a complete file.

Data goes to a hidden temporary file in the destination folder, which is renamed over the
final name (``os.replace``, atomic on POSIX) only after it was written and flushed; on any
error or interruption the temporary file is removed and the final name is untouched.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
from pathlib import Path
from typing import Iterator


def check_writable(path: Path, overwrite: bool, parameter: str = "overwrite") -> None:
    """Refuse an existing ``path`` unless ``overwrite``, and a folder that cannot be written or made.

    ``parameter`` is the caller's name for ``overwrite``, as the message names it.
    """
    if path.is_dir():
        raise IsADirectoryError(f"{path} is a folder, not a file name")
    if path.exists() and not overwrite:
        raise FileExistsError(f"{path} exists (use {parameter}=True to overwrite)")
    check_folder_writable(path.parent)


def check_folder_writable(folder: Path) -> None:
    """Refuse a folder this process cannot write into, or, where it is missing, cannot create.

    A missing folder is fine when its nearest existing ancestor is a writable folder:
    :func:`make_folders` creates it (and the folders between) when the write begins.
    """
    folder = Path(folder)
    if folder.is_dir():
        if not os.access(folder, os.W_OK):
            raise PermissionError(f"folder {folder} is not writable")
        return
    ancestor = folder
    while not ancestor.exists() and ancestor.parent != ancestor:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise NotADirectoryError(f"cannot create folder {folder}: {ancestor} is a file")
    if not os.access(ancestor, os.W_OK):
        raise PermissionError(f"cannot create folder {folder}: folder {ancestor} is not writable")


def make_folders(folder: "str | os.PathLike") -> None:
    """Create ``folder`` and any missing folders above it (as ``mkdir -p``); an existing one is kept."""
    Path(folder).mkdir(parents=True, exist_ok=True)


#: The name :func:`temporary_name` gives; group 1 is the final name.
_TEMPORARY = re.compile(r"\.(.+)\.[0-9a-f]{16}\.partial")


def temporary_name(final: Path) -> Path:
    """A fresh name ``.<name>.<random>.partial`` beside ``final`` (64 random bits)."""
    return final.parent / f".{final.name}.{secrets.token_hex(8)}.partial"


def _create_exclusive(candidate: Path) -> None:
    """Create the empty file ``candidate`` (FileExistsError if it exists), with the
    permissions the umask gives ordinary new files (``tempfile.mkstemp`` makes them 0600)."""
    os.close(os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))


def fsync_folder(folder: Path) -> None:
    """Make a rename in ``folder`` durable (where the platform allows opening folders)."""
    try:
        handle = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(handle)
    except OSError:
        pass
    finally:
        os.close(handle)


@contextlib.contextmanager
def atomic_path(path: "str | os.PathLike") -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it to ``path`` when the block succeeds."""
    final = Path(path)
    temporary = None
    try:
        with staged_path(final) as temporary:
            yield temporary
        commit(temporary, final)
    except BaseException:
        if temporary is not None:        # an interrupt between the two steps: the file is not left behind
            with contextlib.suppress(FileNotFoundError):
                temporary.unlink()
        raise


@contextlib.contextmanager
def staged_path(path: "str | os.PathLike") -> Iterator[Path]:
    """Yield a fresh temporary path beside ``path`` (its folders made); flush the file written
    there to disk when the block succeeds, and remove it when the block fails. The file stays
    under its temporary name: :func:`commit` puts it in place (this is :func:`atomic_path` in
    two steps, for files written several at once and renamed in order)."""
    final = Path(path)
    make_folders(final.parent)
    # The name is chosen before the file exists and the file is created inside the try: an
    # interruption (SIGINT, or SIGTERM turned into an exception) landing just after the
    # creation still removes it.
    temporary = temporary_name(final)
    try:
        while True:
            try:
                _create_exclusive(temporary)
                break
            except FileExistsError:
                temporary = temporary_name(final)
        yield temporary
        with open(temporary, "rb+") as handle:
            os.fsync(handle.fileno())
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()
        raise


def commit(temporary: Path, final: "str | os.PathLike") -> None:
    """Rename the flushed ``temporary`` (from :func:`staged_path`) over ``final`` and make the rename
    durable; on a failure before the rename, ``temporary`` is removed."""
    final = Path(final)
    try:
        os.replace(temporary, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()
        raise
    fsync_folder(final.parent)


def partial_files(path: "str | os.PathLike") -> list[Path]:
    """Temporary files :func:`atomic_path` left beside ``path`` (a killed process cannot clean up)."""
    final = Path(path)
    if not final.parent.is_dir():
        return []
    return sorted(final.parent.glob(f".{glob_escape(final.name)}.*.partial"))


def remove_partial_files(path: "str | os.PathLike") -> int:
    """Delete the leftovers :func:`partial_files` finds for ``path``; returns how many.

    Call it only while holding ``path``'s lock (:mod:`.locks`): then no live writer owns them.
    """
    return remove_files(partial_files(path))


def temporaries_matching(folder: "str | os.PathLike", name: "re.Pattern[str]") -> list[Path]:
    """Temporary files :func:`atomic_path` left in ``folder`` for any final name ``name`` matches
    (such as every frame of a sequence)."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    found = []
    for entry in folder.iterdir():
        match = _TEMPORARY.fullmatch(entry.name)
        if match and name.fullmatch(match.group(1)):
            found.append(entry)
    return sorted(found)


def remove_files(paths) -> int:
    """Delete ``paths`` (those already gone are skipped); returns how many were deleted."""
    removed = 0
    for path in paths:
        with contextlib.suppress(FileNotFoundError):
            Path(path).unlink()
            removed += 1
    return removed


def glob_escape(name: str) -> str:
    """``name`` with glob wildcards taken literally."""
    return "".join(f"[{c}]" if c in "*?[" else c for c in name)
