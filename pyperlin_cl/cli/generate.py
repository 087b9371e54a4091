"""``pyperlin-cl generate``: the output format ``--output`` names, written by its :mod:`pyperlin_cl.io` writer.

Each format of :data:`OUTPUT_FORMATS` names its writer module (``check`` and a write
function, both taking the same keywords) and the options it reads. The writer's checks run
before the noise is built, so bad usage costs no OpenCL work.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import re
import time
from dataclasses import dataclass, field
from types import ModuleType
from typing import Callable, Mapping

import pyopencl as cl

from .arguments import field_source_from_args, grid_from_args, loop_from_args, say
from .errors import UsageError


@dataclass(frozen=True)
class OutputFormat:
    """An output format of ``generate``.

    ``matches(path)`` says whether ``--output path`` is this format; ``module`` is the
    writer module under :mod:`pyperlin_cl.io` (imported when used: Zarr needs an extra) and
    ``writer`` its write function; ``options`` maps the ``dest`` of each option the format
    reads to the writer's keyword.
    """

    name: str
    matches: Callable[[str], bool]
    module: str
    writer: str
    options: Mapping[str, str] = field(default_factory=dict)

    def load(self) -> ModuleType:
        try:
            return importlib.import_module(f"..io.{self.module}", __package__)
        except ImportError as error:        # the 'scale' or 'vtk' extra is missing
            raise UsageError(str(error)) from None

    def keywords(self, args: argparse.Namespace) -> dict:
        """The writer's keyword arguments the command line gives (options left out keep its defaults)."""
        found = {}
        for dest, keyword in self.options.items():
            value = getattr(args, dest, None)
            if value is not None:
                found[keyword] = tuple(value) if isinstance(value, list) else value
        if isinstance(found.get("chunks"), tuple) and len(found["chunks"]) == 1:
            found["chunks"] = found["chunks"][0]         # one size for every axis
        return found


#: Options that only some formats read (their ``dest``); a format lists those it accepts.
FORMAT_OPTIONS = ("axis", "first_frame", "multipart", "atlas", "half", "compression", "channel", "resume",
                  "chunks", "compressor", "scheduler", "derivatives", "vector_channels", "domain")

_EVERY_FORMAT = {"force": "overwrite", "resume": "resume", "domain": "domain"}
#: Formats that store components (``--derivatives``; ``--curl`` hands them a CurlNoise).
_FIELDS = {"derivatives": "derivatives"}

#: ``--output`` forms, tried in order. A new format adds an entry here.
OUTPUT_FORMATS: tuple[OutputFormat, ...] = (
    OutputFormat("npy", lambda path: path.endswith(".npy"), "npy", "write", {**_EVERY_FORMAT, **_FIELDS}),
    OutputFormat("exr", lambda path: path.lower().endswith(".exr"), "exr", "write_slices",
                 {**_EVERY_FORMAT, **_FIELDS, **{dest: dest for dest in ("axis", "first_frame", "multipart", "half",
                                                                         "compression", "channel",
                                                                         "vector_channels")}}),
    OutputFormat("zarr", lambda path: path.rstrip("/").endswith(".zarr"), "zarr", "write",
                 {**_EVERY_FORMAT, **_FIELDS, "chunks": "chunks", "compressor": "compressor",
                  "scheduler": "scheduler"}),
    OutputFormat("vti", lambda path: path.lower().endswith(".vti"), "vti", "write",
                 {"force": "overwrite", "channel": "channel", "domain": "domain", **_FIELDS}),
    OutputFormat("vdb", lambda path: path.lower().endswith(".vdb"), "vdb", "write",
                 {"force": "overwrite", "channel": "channel"}),
)


#: ``--atlas`` with an .exr name: the z slices tiled in one image (:mod:`pyperlin_cl.io.atlas`).
ATLAS_FORMAT = OutputFormat("atlas", lambda path: path.lower().endswith(".exr"), "atlas", "write_atlas",
                            {"force": "overwrite", "atlas": "tiles", "half": "half", "compression": "compression",
                             "channel": "channel", "first_frame": "first_frame"})


#: A frame field of an EXR pattern (``####``, ``%04d``), left out when telling a name from an extension.
_FRAME_FIELD = re.compile(r"#+|%0?\d*d")
_EXTENSIONS = {"npy", "exr", "zarr", "vti"}


def _check_not_only_an_extension(path: str) -> None:
    """Refuse ``--output .npy`` (or ``out/.zarr``, ``.####.exr``): a name that is only the format's
    extension would be written as a hidden file (``.npy`` and ``.npy.json``), which ``ls`` does not show."""
    name = os.path.basename(path.rstrip("/"))
    if name.startswith(".") and _FRAME_FIELD.sub("", name).strip(".").lower() in _EXTENSIONS:
        raise UsageError(f"--output {path}: the name is only an extension, which would make a hidden file; give a "
                         f"name before it, such as vol{name.lstrip('.') and '.' + name.lstrip('.')}")


def output_format(path: str, atlas: bool = False) -> OutputFormat:
    """The format ``--output path`` asks for (``atlas``: ``--atlas`` was given)."""
    _check_not_only_an_extension(path)
    if atlas:
        if not ATLAS_FORMAT.matches(path):
            raise UsageError(f"--atlas writes one .exr image, got --output {path}")
        return ATLAS_FORMAT
    for fmt in OUTPUT_FORMATS:
        if fmt.matches(path):
            return fmt
    raise UsageError(f"--output {path}: expected vol.npy, slices.####.exr (or %04d), vol.exr "
                     "(one image, all slices with --multipart, or tiled with --atlas), vol.zarr, vol.vti or vol.vdb")


def _check_format_options(fmt: OutputFormat, args: argparse.Namespace) -> None:
    for dest in FORMAT_OPTIONS:
        value = getattr(args, dest, None)
        if value not in (None, False) and dest not in fmt.options:
            raise UsageError(f"--{dest.replace('_', '-')} does not apply to {fmt.name} output")


def command_generate(args: argparse.Namespace) -> int:
    fmt = output_format(str(args.output), atlas=getattr(args, "atlas", None) is not None)
    if fmt is ATLAS_FORMAT and (args.curl or args.derivatives):
        raise UsageError("--atlas tiles the slices of one component; for --derivatives or --curl write an EXR "
                         "sequence (name.####.exr, a channel per component), .npy, .zarr or .vti")
    _check_format_options(fmt, args)
    if args.vector_channels is not None and not (args.curl or args.derivatives):
        raise UsageError("--vector-channels applies to --derivatives or --curl (the channels of the gradient or "
                         "velocity)")
    shape, origin, step = grid_from_args(args)
    if getattr(args, "domain", None):           # each value may hold several comma-separated intervals
        args.domain = [interval for value in args.domain for interval in value]
    options = fmt.keywords(args)
    writer = fmt.load()
    writer.check(args.output, shape, args.dtype, **options)
    build_start = time.perf_counter()
    source, derivatives = field_source_from_args(args, (shape, origin, step), loop_from_args(args, shape, origin, step))
    if "derivatives" in options:
        options["derivatives"] = derivatives
    build_seconds = time.perf_counter() - build_start
    if getattr(source, "remap", None) is not None:
        source = source.fitted(shape, origin, step)        # one map for every file of the run (a fit's first pass)
    noises = getattr(source, "potentials", (source,))
    start = time.perf_counter()
    with contextlib.ExitStack() as stack:
        recorded = [stack.enter_context(noise.record_events()) for noise in noises]
        written = getattr(writer, fmt.writer)(args.output, source, shape, origin, step, progress=not args.quiet,
                                              **options)
    seconds = time.perf_counter() - start
    say(args, written.line(seconds, noises[0].device.name.strip(), build_seconds=build_seconds,
                           kernel_seconds=kernel_seconds([event for events in recorded for event in events]))
        + remap_note(getattr(source, "remap", None), written, len(shape)))
    return 0


def remap_note(remap, written, dim: int) -> str:
    """The summary's words on the remap: the map, the interval it sent onto the range, and for
    ``sd`` how many samples it clamped (where the writer tracks values)."""
    if remap is None:
        return ""
    note = f"; remap {remap.describe()}"
    if remap.source is not None:
        note += f" from [{remap.source[0]:.6g}, {remap.source[1]:.6g}]"
    if remap.clamps and written.values is not None:
        count = written.values.clamped(remap)
        share = count / written.samples if written.samples else 0.0
        note += f", {count} samples clamped ({share:.3%}, at or beyond mean ± {remap.k:g} sd)"
    return note


def kernel_seconds(events: list) -> float | None:
    """Device time of the kernels behind ``events`` (None: none recorded, as for writers whose
    workers build their own Noise, or a queue without profiling)."""
    if not events:
        return None
    try:
        return sum((event.profile.end - event.profile.start) * 1e-9 for event in events)
    except cl.Error:
        return None
