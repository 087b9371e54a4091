"""Frame-numbered file names, VFX style: ``noise.####.exr`` or ``noise.%04d.exr``.

A pattern holds exactly one frame field: a run of ``#`` (one digit each, zero-padded) or a
printf field ``%d`` / ``%0Nd``. :class:`FramePattern` turns frame numbers into paths and back.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

_FIELD = re.compile(r"#+|%0?(\d*)d")


@dataclass(frozen=True)
class FramePattern:
    """A path with one frame field between ``prefix`` and ``suffix``, padded to ``width`` digits."""

    prefix: str
    suffix: str
    width: int

    @classmethod
    def parse(cls, text: str) -> "FramePattern | None":
        """The pattern in ``text``, or None when it has no frame field; more than one is an error."""
        fields = list(_FIELD.finditer(text))
        if not fields:
            return None
        if len(fields) > 1:
            raise ValueError(f"output pattern {text!r} has {len(fields)} frame fields; use exactly one "
                             "(#### or %04d)")
        field = fields[0]
        if field.group(0).startswith("#"):
            width = len(field.group(0))
        else:
            width = int(field.group(1) or 1)
        if "/" in text[field.end():] or "/" in field.group(0):
            raise ValueError(f"output pattern {text!r}: the frame field must be in the file name, not a folder")
        return cls(text[: field.start()], text[field.end():], width)

    def path(self, frame: int) -> Path:
        """The file name of ``frame`` (negative frames keep their sign before the padding)."""
        sign = "-" if frame < 0 else ""
        return Path(f"{self.prefix}{sign}{abs(frame):0{self.width}d}{self.suffix}")

    @property
    def folder(self) -> Path:
        return self.path(0).parent

    def name_regex(self) -> "re.Pattern[str]":
        """The file names of this pattern's frames (group 1: the frame number, as written)."""
        name_prefix = Path(self.prefix + "x").name[:-1]
        return re.compile(re.escape(name_prefix) + r"(-?\d{%d,})" % self.width + re.escape(self.suffix))

    def existing_frames(self) -> list[int]:
        """Frame numbers of the files matching this pattern that exist now, sorted."""
        matcher = self.name_regex()
        folder = self.folder
        if not folder.is_dir():
            return []
        frames = []
        for entry in folder.iterdir():
            found = matcher.fullmatch(entry.name)
            if found and entry.is_file():
                frames.append(int(found.group(1)))
        return sorted(frames)

    def __str__(self) -> str:
        return f"{self.prefix}{'#' * self.width}{self.suffix}"


def describe_frames(frames: Iterable[int]) -> str:
    """Frame numbers as compact ranges: ``1-4, 7, 9-10``."""
    ordered = sorted(set(frames))
    runs: list[list[int]] = []
    for frame in ordered:
        if runs and frame == runs[-1][1] + 1:
            runs[-1][1] = frame
        else:
            runs.append([frame, frame])
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in runs)
