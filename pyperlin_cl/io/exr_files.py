"""OpenEXR files: pixel format and compression, images and multi-part files written atomically, parts read back.

A slice image has one channel (default ``Y``; :data:`CHANNEL_PRESETS` lists the names readers
look for) of 32-bit float or, with ``half``, 16-bit float pixels. :func:`write_channels` writes
an image of several channels (the components of a vector field: ``R``, ``G``, ``B`` or
``layer.X``, ``layer.Y``, ``layer.Z``; :func:`component_channels`). What the headers record
about the noise is :mod:`pyperlin_cl.io.exr`'s concern; here a header is a mapping of
attributes passed through.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Mapping, Sequence

import numpy as np
import OpenEXR

from ..value_bounds import HALF_MAX, check_finite
from .atomic import atomic_path
from .formats import CHANNEL_PRESETS, DEFAULT_CHANNEL, DEFAULT_COMPRESSION  # re-exported here

#: Attribute names this package writes start with this prefix.
PREFIX = "pyperlin:"
#: Channel name suffixes of a vector's components in a layer (``layer.X``, ...), and the colour channels.
LAYER_COMPONENTS = ("X", "Y", "Z", "W")
COLOUR_COMPONENTS = ("R", "G", "B", "A")


def _compression_table() -> dict[str, "OpenEXR.Compression"]:
    table = {}
    for name, member in OpenEXR.Compression.__members__.items():
        if name.startswith("NUM_"):
            continue
        short = name.removesuffix("_COMPRESSION").lower()
        table["none" if short == "no" else short] = member
    return table


#: Compression names (as ``--compression`` takes them) -> OpenEXR's enum, as this OpenEXR offers
#: (:data:`.formats.COMPRESSION_NAMES` lists them for the parser).
COMPRESSIONS: dict[str, "OpenEXR.Compression"] = _compression_table()
#: Methods that change float32 values (pxr24 rounds to 24 bits, dwaa/dwab quantise Y/R/G/B),
#: or half values (b44, b44a): the others give back exactly what was written.
LOSSY = {"float32": {"pxr24", "dwaa", "dwab"}, "float16": {"b44", "b44a"}}


def compression_name(value) -> str:
    """The ``--compression`` name of an OpenEXR compression enum value."""
    for name, member in COMPRESSIONS.items():
        if member == value:
            return name
    raise ValueError(f"unknown EXR compression {value!r}")


@dataclass(frozen=True)
class SliceFormat:
    """How slices are stored: pixel type, compression and channel name."""

    half: bool = False
    compression: str = DEFAULT_COMPRESSION
    channel: str = DEFAULT_CHANNEL

    def __post_init__(self) -> None:
        if self.compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {sorted(COMPRESSIONS)}, got {self.compression!r}")
        if not isinstance(self.channel, str) or not self.channel.strip() or "\0" in self.channel:
            raise ValueError(f"channel must be a non-empty name, got {self.channel!r}")

    @property
    def pixel_dtype(self) -> np.dtype:
        return np.dtype(np.float16 if self.half else np.float32)

    def pixels(self, values: np.ndarray) -> np.ndarray:
        """``values`` as this format's pixel type, 2D (a stack of components: 3D) and C-contiguous;
        :class:`~pyperlin_cl.value_bounds.ValuesOverflow` where a value is too large for half pixels."""
        if not self.half:
            image = np.ascontiguousarray(values, dtype=self.pixel_dtype)
        else:
            with np.errstate(over="ignore"):          # found below, with a message that says what to do
                image = np.ascontiguousarray(values, dtype=self.pixel_dtype)
            check_finite(image, f"half=True (16-bit pixels, at most {HALF_MAX:g} in magnitude)",
                         "leave out half=True, or remap to a smaller range")
        return image.reshape(1, -1) if image.ndim == 1 else image


def _header(fmt: SliceFormat, attributes: Mapping) -> dict:
    return {"compression": COMPRESSIONS[fmt.compression], "type": OpenEXR.scanlineimage, **attributes}


def save(path: "str | os.PathLike", image: "OpenEXR.File") -> None:
    """Write ``image`` (from :func:`image_file` and the like) atomically to ``path``."""
    with atomic_path(path) as temporary:
        image.write(str(temporary))


def image_file(values: np.ndarray, fmt: SliceFormat, attributes: Mapping) -> "OpenEXR.File":
    """The single-part EXR image of ``values``, to write (the file holds ``values`` itself: keep it unchanged)."""
    return OpenEXR.File(_header(fmt, attributes), {fmt.channel: fmt.pixels(values)})


def write_image(path: "str | os.PathLike", values: np.ndarray, fmt: SliceFormat, attributes: Mapping) -> None:
    """One single-part EXR image of ``values``, written atomically to ``path``."""
    save(path, image_file(values, fmt, attributes))


def component_channels(count: int, layer: str | None = None) -> tuple[str, ...]:
    """Channel names for ``count`` components (1 to 4): ``R, G, B, A`` without ``layer``, else
    ``layer.X, layer.Y, layer.Z, layer.W`` (the EXR convention for a named layer)."""
    if not isinstance(count, int) or isinstance(count, bool) or not 1 <= count <= 4:
        raise ValueError(f"count must be 1 to 4 components for named channels, got {count!r}")
    if layer is None:
        return COLOUR_COMPONENTS[:count]
    if not isinstance(layer, str) or not layer.strip() or "\0" in layer or layer.endswith("."):
        raise ValueError(f"layer must be a non-empty name such as 'velocity', got {layer!r}")
    return tuple(f"{layer}.{c}" for c in LAYER_COMPONENTS[:count])


def check_channels(stack: np.ndarray, channels: Sequence[str]) -> tuple[str, ...]:
    """``channels`` checked against a (C, height, width) ``stack``: C distinct non-empty names."""
    if not isinstance(stack, np.ndarray) or stack.ndim != 3:
        raise ValueError(f"stack must be a (components, height, width) array, got "
                         f"{getattr(stack, 'shape', type(stack).__name__)}")
    if isinstance(channels, str) or not all(isinstance(c, str) and c.strip() and "\0" not in c for c in channels):
        raise TypeError(f"channels must be a sequence of channel names, got {channels!r}")
    channels = tuple(channels)
    if len(channels) != stack.shape[0]:
        raise ValueError(f"channels must name each of the {stack.shape[0]} components, got {len(channels)} names")
    if len(set(channels)) != len(channels):
        raise ValueError(f"channels must be distinct names, got {channels}")
    return channels


def channels_file(stack: np.ndarray, channels: Sequence[str], fmt: SliceFormat, attributes: Mapping) -> "OpenEXR.File":
    """The single-part EXR image whose channel ``channels[c]`` holds ``stack[c]`` (a (C, height,
    width) stack), to write; ``fmt.channel`` is not used."""
    channels = check_channels(stack, channels)
    return OpenEXR.File(_header(fmt, attributes), {name: fmt.pixels(stack[c]) for c, name in enumerate(channels)})


def write_channels(path: "str | os.PathLike", stack: np.ndarray, channels: Sequence[str], fmt: SliceFormat,
                   attributes: Mapping) -> None:
    """:func:`channels_file`, written atomically to ``path``."""
    save(path, channels_file(stack, channels, fmt, attributes))


def part_name(index: int) -> str:
    """The part name of slice ``index`` in a multi-part file."""
    return f"slice.{index:04d}"


def multipart_file(slices: Sequence[tuple[int, np.ndarray, Mapping]], fmt: SliceFormat) -> "OpenEXR.File":
    """The multi-part EXR file with a part per ``(index, values, attributes)``, to write."""
    return OpenEXR.File([OpenEXR.Part(_header(fmt, attributes), {fmt.channel: fmt.pixels(values)}, part_name(index))
                         for index, values, attributes in slices])


def write_multipart(path: "str | os.PathLike", slices: Sequence[tuple[int, np.ndarray, Mapping]],
                    fmt: SliceFormat) -> None:
    """:func:`multipart_file`, written atomically to ``path``."""
    save(path, multipart_file(slices, fmt))


def multipart_channels_file(slices: Sequence[tuple[int, np.ndarray, Mapping]], channels: Sequence[str],
                            fmt: SliceFormat) -> "OpenEXR.File":
    """The multi-part EXR file with a part per ``(index, stack, attributes)``, each part holding
    ``stack[c]`` (a (C, height, width) stack) in channel ``channels[c]``, to write."""
    return OpenEXR.File([OpenEXR.Part(_header(fmt, attributes),
                                      {name: fmt.pixels(stack[c])
                                       for c, name in enumerate(check_channels(stack, channels))},
                                      part_name(index))
                         for index, stack, attributes in slices])


def write_multipart_channels(path: "str | os.PathLike", slices: Sequence[tuple[int, np.ndarray, Mapping]],
                             channels: Sequence[str], fmt: SliceFormat) -> None:
    """:func:`multipart_channels_file`, written atomically to ``path``."""
    save(path, multipart_channels_file(slices, channels, fmt))


@dataclass
class ExrPart:
    """One part of an EXR file as read back: its pixels (by channel), header and name."""

    name: str
    channels: dict[str, np.ndarray]
    header: dict

    @property
    def pixels(self) -> np.ndarray:
        """The pixels of the only channel (an error when there are several)."""
        if len(self.channels) != 1:
            raise ValueError(f"EXR part {self.name!r} has channels {sorted(self.channels)}; expected one")
        return next(iter(self.channels.values()))

    def attribute(self, key: str, default=None):
        return self.header.get(PREFIX + key, default)


#: The first four bytes of every OpenEXR file (the format's magic number 20000630, little-endian).
EXR_MAGIC = bytes((0x76, 0x2F, 0x31, 0x01))


def _check_readable(path: Path) -> None:
    if not path.is_file():
        raise FileNotFoundError(f"{path} does not exist")
    with open(path, "rb") as handle:
        if handle.read(4) != EXR_MAGIC:
            raise ValueError(f"{path} is not an OpenEXR file")


@contextlib.contextmanager
def _captured_library_output() -> Iterator[list[str]]:
    """Collect what the OpenEXR library prints on file descriptors 1 and 2 while the block runs
    (directly, or through Python's streams, flushed before the descriptors are restored).

    The library reports damaged files by printing; captured, its words go into our one-line
    error instead of around it.
    """
    lines: list[str] = []
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    with tempfile.TemporaryFile(mode="w+b") as sink:
        for fd in saved:
            os.dup2(sink.fileno(), fd)
        try:
            yield lines
        finally:
            sys.stdout.flush()  # the library also prints through Python's own (buffered) streams
            sys.stderr.flush()
            for fd, copy in saved.items():
                os.dup2(copy, fd)
                os.close(copy)
            sink.seek(0)
            lines.extend(line.strip() for line in sink.read().decode(errors="replace").splitlines() if line.strip())


def read_parts(path: "str | os.PathLike") -> list[ExrPart]:
    """Every part of an EXR file (one for a single-part image); a damaged file is a ValueError."""
    path = Path(path)
    _check_readable(path)
    parts = []
    with _captured_library_output() as messages:
        try:
            image = OpenEXR.File(str(path), separate_channels=True)
            for part in image.parts:
                channels = {name: c.pixels for name, c in part.channels.items()}
                parts.append(ExrPart(part.name() or "", channels, dict(part.header)))
        except (RuntimeError, IndexError, ValueError) as error:
            messages.append(str(error))
    problem = "; ".join(messages)
    for part in parts:
        for name, pixels in part.channels.items():
            if not isinstance(pixels, np.ndarray) or pixels.ndim != 2:
                problem = problem or f"channel {name!r} has no pixel data"
    if problem or not parts or any(not part.channels for part in parts):
        raise ValueError(f"{path} is damaged or truncated: {problem or 'no pixel data'}")
    return parts


def read_headers(path: "str | os.PathLike") -> list[dict]:
    """The header of every part of an EXR file, without its pixels (a truncated file often still has
    them); a file whose headers cannot be read is a ValueError."""
    path = Path(path)
    _check_readable(path)
    headers = []
    with _captured_library_output() as messages:
        try:
            headers = [dict(part.header) for part in OpenEXR.File(str(path), header_only=True).parts]
        except (RuntimeError, IndexError, ValueError) as error:
            messages.append(str(error))
    if not headers:
        raise ValueError(f"{path}: no readable EXR header ({'; '.join(messages) or 'no parts'})")
    return headers
