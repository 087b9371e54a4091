"""The ``pyperlin-cl`` command: generate noise volumes, preview them, draw the figures, list devices.

Each sub-command is registered by an ``add_parser(commands)`` function listed in
:data:`COMMANDS`; ``generate`` picks its writer from :data:`OUTPUT_FORMATS` by the form of
``--output`` (one function per format, signature ``(noise, shape, origin, step, args)``).
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import pyopencl as cl

from . import __version__, exr, outputs
from .atomic import check_writable
from .bench import add_parser as add_bench_parser
from .errors import IncompleteOutput, UsageError
from .noise import FRACTALS, Noise
from .slices import AXES, array_axis
from .summary import Written
from .variants import FADES, GRADIENTS, PRESETS, Variant

EXIT_USAGE = 2
EXIT_FAILURE = 1
EXIT_INTERRUPTED = 130

EXIT_STATUS_HELP = f"""\
exit status:
  0    done
  {EXIT_FAILURE}    the run failed (device, memory or file-system error such as a full disk)
  {EXIT_USAGE}    bad usage (options, paths, existing outputs); nothing was written
  {EXIT_INTERRUPTED}  interrupted (Ctrl-C, SIGTERM); files under their final names are complete
       (rerun with --resume to finish)"""

__all__ = ["main", "build_parser", "UsageError", "OutputFormat", "OUTPUT_FORMATS", "COMMANDS",
           "noise_from_args", "grid_from_args"]


class OneLineParser(argparse.ArgumentParser):
    """argparse, with usage errors reported as one line (exit status 2)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Keep the hand-laid-out examples of the epilogs."""


# --- shared options ------------------------------------------------------------------------


def _add_noise_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("noise")
    group.add_argument("--variant", default="improved",
                       help=f"preset {', '.join(sorted(PRESETS))}, or fade+gradients (e.g. cubic+edges); "
                       "default: improved")
    group.add_argument("--fade", choices=FADES, help="override the variant's fade curve")
    group.add_argument("--gradients", choices=GRADIENTS, help="override the variant's gradient set")
    group.add_argument("--seed", type=int, help="draw tables from this seed (default: Perlin's published tables)")
    group.add_argument("--octaves", type=int, default=1, help="octaves of the fractal sum (default: 1)")
    group.add_argument("--lacunarity", type=float, default=2.0, help="frequency ratio between octaves (default: 2)")
    group.add_argument("--gain", type=float, default=0.5, help="amplitude ratio between octaves (default: 0.5)")
    group.add_argument("--fractal", choices=FRACTALS, default="fbm",
                       help="sum of values (fbm, default) or of absolute values")
    group.add_argument("--period", type=int, nargs="+", metavar="P",
                       help="repeat every P cells: one value for all axes, or x y [z]")
    group.add_argument("--dtype", choices=("float32", "float64"), default="float32",
                       help="sample type (default: float32)")
    group.add_argument("--device", help="gpu, cpu, pocl, or a platform/device name substring "
                       "(default: a GPU, else PoCL's CPU device)")


def _fraction(text: str) -> float:
    """A float, also written as a fraction such as 1/32."""
    numerator, slash, denominator = text.partition("/")
    try:
        return float(numerator) / float(denominator) if slash else float(text)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"expected a number or a fraction such as 1/32, got {text!r}") from None


def _add_grid_options(parser: argparse.ArgumentParser, required: bool) -> None:
    group = parser.add_argument_group("grid")
    group.add_argument("--shape", type=int, nargs="+", required=required, metavar="N",
                       help="samples per axis, slowest first: NZ NY NX, NY NX or NX")
    group.add_argument("--origin", type=_fraction, nargs="+", default=[0.0], metavar="X",
                       help="coordinate of sample 0 in lattice cells: one value, or x y [z] (default: 0)")
    group.add_argument("--step", type=_fraction, nargs="+", default=[1 / 32], metavar="D",
                       help="spacing of samples in cells: one value, or x y [z] (default: 1/32, 32 samples a cell)")


def _variant_from_args(args) -> Variant:
    try:
        base = Variant.parse(args.variant)
    except ValueError as error:
        raise UsageError(f"--variant: {error}") from None
    return Variant(args.fade or base.fade, args.gradients or base.gradients)


def _period_from_args(values: Sequence[int] | None):
    if values is None:
        return None
    if not 1 <= len(values) <= 3 or any(p < 1 for p in values):
        raise UsageError(f"--period takes 1 to 3 positive cell counts (all axes, or x y [z]), got "
                         f"{' '.join(map(str, values))}")
    return values[0] if len(values) == 1 else tuple(values)


def noise_from_args(args) -> Noise:
    """The Noise the command-line options describe; bad values are usage errors naming the option."""
    variant = _variant_from_args(args)
    period = _period_from_args(args.period)
    for name in ("lacunarity", "gain"):
        value = getattr(args, name)
        if not math.isfinite(value) or value <= 0:
            raise UsageError(f"--{name} must be a positive finite number, got {value}")
    if not 1 <= args.octaves <= 64:
        raise UsageError(f"--octaves must be between 1 and 64, got {args.octaves}")
    if args.seed is not None and not 0 <= args.seed < 2**64:
        raise UsageError(f"--seed must be in [0, 2**64), got {args.seed}")
    return Noise(variant, seed=args.seed, octaves=args.octaves, lacunarity=args.lacunarity, gain=args.gain,
                 fractal=args.fractal, period=period, dtype=args.dtype, device=args.device)


def _per_axis(values: list[float], dim: int, name: str, nonzero: bool) -> tuple[float, ...]:
    if len(values) not in (1, dim):
        raise UsageError(f"--{name} takes 1 or {dim} values (x y z order) for a {dim}D shape, got {len(values)}")
    for value in values:
        if not math.isfinite(value) or (nonzero and value == 0):
            expected = "finite non-zero numbers" if nonzero else "finite numbers"
            raise UsageError(f"--{name} takes {expected}, got {value}")
    return tuple(values) * dim if len(values) == 1 else tuple(values)


def grid_from_args(args) -> tuple[tuple[int, ...], tuple[float, ...], tuple[float, ...]]:
    """(shape, origin, step) from ``--shape``, ``--origin`` and ``--step``; origin/step in x, y, z order."""
    shape = tuple(args.shape)
    if not 1 <= len(shape) <= 3 or any(n < 1 for n in shape):
        raise UsageError(f"--shape takes 1 to 3 positive sizes (NZ NY NX, NY NX or NX), got "
                         f"{' '.join(map(str, shape))}")
    dim = len(shape)
    return shape, _per_axis(args.origin, dim, "origin", False), _per_axis(args.step, dim, "step", True)


def _say(args, text: str) -> None:
    if not getattr(args, "quiet", False):
        print(text, flush=True)


# --- generate ----------------------------------------------------------------------------------

Writer = Callable[[Noise, tuple, tuple, tuple, argparse.Namespace], Written]


@dataclass(frozen=True)
class OutputFormat:
    """An output format of ``generate``.

    ``matches(path)`` says whether ``--output path`` is this format; ``check(shape, args)``
    raises usage errors before any OpenCL work; ``write`` writes; ``options`` are the
    format-specific options (``FORMAT_OPTIONS`` dests) it accepts.
    """

    name: str
    matches: Callable[[str], bool]
    check: Callable[[tuple, argparse.Namespace], None]
    write: Writer
    options: frozenset = frozenset()


#: Options that only some formats read (their ``dest``); a format lists those it accepts.
FORMAT_OPTIONS = ("axis", "first_frame", "multipart", "half", "compression", "channel", "resume",
                  "chunks", "compressor", "scheduler")

#: ``--output`` forms, tried in order. A new format adds an entry here.
OUTPUT_FORMATS: tuple[OutputFormat, ...] = (
    OutputFormat("npy", lambda path: path.endswith(".npy"), outputs.check_npy, outputs.write_npy,
                 frozenset({"resume"})),
    OutputFormat("exr", lambda path: path.lower().endswith(".exr"), outputs.check_exr, outputs.write_exr,
                 frozenset({"axis", "first_frame", "multipart", "half", "compression", "channel", "resume"})),
    OutputFormat("zarr", lambda path: path.rstrip("/").endswith(".zarr"), outputs.check_zarr, outputs.write_zarr,
                 frozenset({"resume", "chunks", "compressor", "scheduler"})),
)


def output_format(path: str) -> OutputFormat:
    """The format ``--output path`` asks for."""
    for fmt in OUTPUT_FORMATS:
        if fmt.matches(path):
            return fmt
    raise UsageError(f"--output {path}: expected vol.npy, slices.####.exr (or %04d), vol.exr "
                     "(one image, or all slices with --multipart), or vol.zarr")


def _check_format_options(fmt: OutputFormat, args) -> None:
    for dest in FORMAT_OPTIONS:
        value = getattr(args, dest, None)
        if value not in (None, False) and dest not in fmt.options:
            raise UsageError(f"--{dest.replace('_', '-')} does not apply to {fmt.name} output")


def command_generate(args) -> int:
    fmt = output_format(str(args.output))
    _check_format_options(fmt, args)
    shape, origin, step = grid_from_args(args)
    fmt.check(shape, args)
    noise = noise_from_args(args)
    start = time.perf_counter()
    written = fmt.write(noise, shape, origin, step, args)
    _say(args, written.line(time.perf_counter() - start, noise.device.name.strip()))
    return 0


GENERATE_EXAMPLES = """\
examples:
  pyperlin-cl generate --shape 256 256 256 --output vol.npy
  pyperlin-cl generate --shape 128 512 512 --step 1/64 --octaves 5 --output slices/noise.####.exr
  pyperlin-cl generate --variant original --shape 64 256 256 --axis y --half --compression piz \\
      --first-frame 1001 --output out/n.%04d.exr
  pyperlin-cl generate --shape 32 256 256 --multipart --output vol.exr
  pyperlin-cl generate --shape 512 512 --period 4 --output tile.exr        # one 2D image that tiles
  pyperlin-cl generate ... --output slices/noise.####.exr --resume         # finish an interrupted export
  pyperlin-cl generate --shape 2048 2048 2048 --chunks 128 --output vol.zarr   # chunked, any size

--output picks the format: .npy (memory-mapped, any size), an .exr name with #### or %04d
(one EXR image per slice along --axis, frames from --first-frame), or .exr with --multipart
(one part per slice), or .zarr (a chunked Zarr v3 store written through Dask, resumable;
needs pip install 'pyperlin-cl[scale]'). EXR headers and Zarr attributes record every
parameter needed to regenerate the data.

""" + EXIT_STATUS_HELP


def add_generate_parser(commands) -> None:
    parser = commands.add_parser("generate", help="render a noise grid to .npy or EXR slices",
                                 description="Render a noise grid to a file or a sequence of EXR slices.",
                                 epilog=GENERATE_EXAMPLES, formatter_class=_Formatter)
    _add_noise_options(parser)
    _add_grid_options(parser, required=True)
    group = parser.add_argument_group("output")
    group.add_argument("--output", required=True, metavar="PATH",
                       help="vol.npy, slices.####.exr / slices.%%04d.exr, vol.exr, or vol.zarr")
    group.add_argument("--force", action="store_true", help="overwrite existing files")
    group.add_argument("--resume", action="store_true",
                       help="finish an interrupted export: EXR sequences and Zarr stores get only the frames or "
                       "chunks that are missing; a .npy (only ever complete under its name) is kept if its "
                       "header has this shape and dtype and its corner and centre samples, recomputed, equal "
                       "this run's bit for bit (no record of the parameters is kept beside it), and written "
                       "otherwise; temporary files of a killed run are removed"),
    group.add_argument("--quiet", action="store_true", help="no progress bar or summary line")
    ex = parser.add_argument_group("EXR")
    ex.add_argument("--axis", choices=AXES, help="slice axis (default: z, the slowest)")
    ex.add_argument("--first-frame", type=int, help="frame number of slice 0 (default: 1)")
    ex.add_argument("--multipart", action="store_true", help="all slices as parts of one .exr file")
    ex.add_argument("--half", action="store_true", help="16-bit float pixels (default: 32-bit float)")
    ex.add_argument("--compression", choices=sorted(exr.COMPRESSIONS),
                    help=f"EXR compression (default: {exr.DEFAULT_COMPRESSION}); pxr24, dwaa and dwab "
                    "change float32 values, b44/b44a half values")
    ex.add_argument("--channel", help=f"channel name (default: {exr.DEFAULT_CHANNEL})")
    chunked = parser.add_argument_group("Zarr (needs pip install 'pyperlin-cl[scale]')")
    chunked.add_argument("--chunks", type=int, nargs="+", metavar="N",
                         help="chunk shape, NZ NY NX or one size for all axes (default: 128 per axis in 3D)")
    chunked.add_argument("--compressor", choices=("blosc", "zstd", "gzip", "none"),
                         help="chunk compressor (default: blosc, LZ4 with byte shuffle)")
    chunked.add_argument("--scheduler", metavar="ADDRESS",
                         help="dask.distributed scheduler address, or threads/processes/sync (default: an "
                         "active distributed client, else threads)")
    parser.set_defaults(run=command_generate)


# --- preview -------------------------------------------------------------------------------------

PREVIEW_EXAMPLES = """\
examples:
  pyperlin-cl preview vol.npy --output vol.png                    # the middle z slice
  pyperlin-cl preview 'slices/noise.####.exr' --montage 9 --output montage.png
  pyperlin-cl preview vol.exr --axis y --index 10 --output y10.png
  pyperlin-cl preview --variant original --shape 3 256 256 --step 1/32 --montage 3 --output look.png"""


def command_preview(args) -> int:
    from .study.preview import montage_indices, render_preview
    from .volumes import GeneratedVolume, open_volume

    if args.index is not None and args.montage is not None:
        raise UsageError("give --index or --montage, not both")
    if args.montage is not None and args.montage < 1:
        raise UsageError(f"--montage takes a positive slice count, got {args.montage}")
    output = Path(args.output)
    if output.suffix.lower() != ".png":
        raise UsageError(f"--output {output}: previews are PNG images (name.png)")
    check_writable(output, args.force)
    if args.input is not None:
        if args.shape is not None:
            raise UsageError("give an input volume or --shape (to generate one), not both")
        volume = open_volume(args.input)
    else:
        if args.shape is None:
            raise UsageError("give an input volume (.npy, .exr, name.####.exr) or --shape to generate one")
        shape, origin, step = grid_from_args(args)
        noise = noise_from_args(args)
        volume = GeneratedVolume(noise, shape, origin, step)
    axis = args.axis
    if len(volume.shape) == 3:
        count = volume.shape[array_axis(axis, 3)]
        indices = montage_indices(count, args.montage) if args.montage else [
            count // 2 if args.index is None else args.index]
    else:
        indices = [0]
    drawn = render_preview(volume, output, axis=axis, indices=indices, cmap=args.cmap)
    what = f"slices {', '.join(map(str, drawn))} along {axis}" if len(volume.shape) == 3 else "the grid"
    _say(args, f"wrote {output}: {what} of {volume.label}")
    return 0


def add_preview_parser(commands) -> None:
    parser = commands.add_parser("preview", help="a PNG of a slice or a montage of slices, with a colour bar",
                                 description="Draw a slice (or a montage of slices) of a volume as a PNG with "
                                 "a colour bar: read from .npy / .exr / an EXR frame pattern, or generated "
                                 "from the noise and grid options.",
                                 epilog=PREVIEW_EXAMPLES, formatter_class=_Formatter)
    parser.add_argument("input", nargs="?", help="vol.npy, vol.exr or 'slices.####.exr' (omit to generate)")
    parser.add_argument("--output", required=True, metavar="PNG", help="the image to write")
    parser.add_argument("--axis", choices=AXES, default="z", help="slice axis of a 3D volume (default: z)")
    parser.add_argument("--index", type=int, help="slice to draw (default: the middle one)")
    parser.add_argument("--montage", type=int, metavar="N", help="draw N slices spread over the volume")
    parser.add_argument("--cmap", default="gray", help="matplotlib colour map (default: gray)")
    parser.add_argument("--force", action="store_true", help="overwrite an existing image")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    _add_noise_options(parser)
    _add_grid_options(parser, required=False)
    parser.set_defaults(run=command_preview)


# --- figures -------------------------------------------------------------------------------------

FIGURES_EXAMPLES = """\
examples:
  pyperlin-cl figures --output figures/
  pyperlin-cl figures --output small/ --size 128      # quicker, coarser images

Writes the four comparisons (fade 1.1 vs 1.2, random vs edge gradients), the second
derivative along a line crossing cell faces, value histograms, and figures.md with the
measured numbers. The same options give the same files."""


def command_figures(args) -> int:
    from .study.figures import write_figures

    if args.size < 32:
        raise UsageError(f"--size must be at least 32 pixels, got {args.size}")
    folder = Path(args.output)
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"--output {folder} is a file; figures go into a folder")
    if not folder.parent.is_dir():
        raise UsageError(f"folder {folder.parent} does not exist")
    folder.mkdir(exist_ok=True)
    start = time.perf_counter()
    written = write_figures(folder, size=args.size, device=args.device, force=args.force)
    _say(args, f"wrote {len(written)} files to {folder}: {', '.join(p.name for p in written)} "
               f"({time.perf_counter() - start:.1f} s)")
    return 0


def add_figures_parser(commands) -> None:
    parser = commands.add_parser("figures", help="reproduce the four fade/gradient comparisons, with numbers",
                                 description="Reproduce the comparisons of Perlin's 2002 changes: fade (1.1) "
                                 "vs (1.2) and random vs edge gradients, as PNG images plus figures.md.",
                                 epilog=FIGURES_EXAMPLES, formatter_class=_Formatter)
    parser.add_argument("--output", required=True, metavar="DIR", help="folder for the images and figures.md")
    parser.add_argument("--size", type=int, default=384, help="pixels per side of the rendered slices (default: 384)")
    parser.add_argument("--device", help="OpenCL device (as for generate)")
    parser.add_argument("--force", action="store_true", help="overwrite existing files in DIR")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    parser.set_defaults(run=command_figures)


# --- devices -------------------------------------------------------------------------------------


def command_devices(args) -> int:
    from .device import all_devices, default_device, describe

    try:
        chosen, reason = default_device()
    except RuntimeError as error:
        chosen, reason = None, str(error)
    devices = all_devices()
    if not devices:
        print("no OpenCL platforms found (install pocl-binary-distribution for a CPU device)")
    for device in devices:
        info = describe(device)
        mark = "*" if chosen is not None and device.int_ptr == chosen.int_ptr else " "
        print(f"{mark} {info.platform} / {info.name}: {info.kind}, {info.compute_units} compute units, "
              f"fp64 {'yes' if info.fp64 else 'no'}, max allocation {info.max_alloc_bytes / 2**30:.1f} GiB, "
              f"global memory {info.global_mem_bytes / 2**30:.1f} GiB{', simulator' if info.simulator else ''}")
    print(f"default (*): {reason}")
    return 0


def add_devices_parser(commands) -> None:
    parser = commands.add_parser("devices", help="list OpenCL devices and the default choice",
                                 description="List OpenCL platforms and devices: kind, compute units, fp64, "
                                 "largest allocation; * marks the default device and the last line says why.",
                                 epilog="examples:\n  pyperlin-cl devices\n"
                                 "  PYOPENCL_CTX=0 pyperlin-cl generate ...   # pyopencl's own selection",
                                 formatter_class=_Formatter)
    parser.set_defaults(run=command_devices)


# --- entry point ---------------------------------------------------------------------------------

#: Sub-command registrations, in the order ``--help`` lists them. A new command adds its
#: ``add_parser(commands)`` here.
COMMANDS: tuple[Callable, ...] = (add_generate_parser, add_preview_parser, add_figures_parser, add_devices_parser,
                                  add_bench_parser)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="pyperlin-cl", formatter_class=argparse.RawDescriptionHelpFormatter,
                           description="Perlin noise (1985 original, 2002 improved, and each change alone) "
                           "on OpenCL devices.",
                           epilog="examples:\n  pyperlin-cl generate --shape 128 128 128 --output vol.npy\n"
                           "  pyperlin-cl preview vol.npy --output vol.png\n"
                           "  pyperlin-cl figures --output figures/\n"
                           "  pyperlin-cl devices\n\n'pyperlin-cl COMMAND --help' describes each command.\n\n"
                           + EXIT_STATUS_HELP)
    parser.add_argument("--version", action="version", version=f"pyperlin-cl {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add_parser in COMMANDS:
        add_parser(commands)
    return parser


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C so that temporary files are cleaned up."""


def _on_sigterm(signum, frame):
    raise _Terminated()


def _fail(message: str, status: int) -> int:
    print(f"pyperlin-cl: error: {message}", file=sys.stderr)
    return status


def _run_command(args: argparse.Namespace) -> int:
    """Run the parsed command; every error it raises becomes one line and an exit status
    (an interrupt that no writer turned into IncompleteOutput is :func:`main`'s)."""
    try:
        return args.run(args)
    except IncompleteOutput as error:
        return _fail(str(error), EXIT_INTERRUPTED if error.interrupted else EXIT_FAILURE)
    except (UsageError, ValueError, TypeError, IndexError, FileExistsError, FileNotFoundError,
            IsADirectoryError, NotADirectoryError, PermissionError) as error:
        return _fail(str(error), EXIT_USAGE)
    except (MemoryError, RuntimeError, OSError, cl.Error) as error:
        return _fail(str(error) or type(error).__name__, EXIT_FAILURE)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm) if in_main_thread else None
        try:
            return _run_command(args)
        finally:
            if in_main_thread:
                signal.signal(signal.SIGTERM, previous)
    except KeyboardInterrupt:
        # Ctrl-C or SIGTERM anywhere: in the command, while the SIGTERM handler is set or
        # restored, or while an error line is printed. Files under final names are complete
        # all the same (each writer renames only complete files).
        print("pyperlin-cl: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
