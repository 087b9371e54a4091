"""The ``pyperlin-cl`` argument parser: every command's options, help and examples.

Each sub-command is registered by an ``add_parser(commands)`` function listed in
:data:`COMMANDS`, which sets ``run`` to the function that carries the command out, by its
dotted path (:class:`~pyperlin_cl.lazy.LazyFunction`): a command imports what it needs when it
runs, and ``--help`` loads neither numpy nor OpenCL. Limits and choices come from the
library's light modules (:mod:`pyperlin_cl.parameters`, :mod:`pyperlin_cl.io.formats`), never
typed again here.
"""

from __future__ import annotations

import argparse
import re
from typing import Callable

from ..bench.options import add_parser as add_bench_parser
from ..io.formats import (AXES, CHANNEL_PRESETS, COMPRESSION_NAMES, DEFAULT_CHANNEL, DEFAULT_COMPRESSION,
                          VECTOR_CHANNELS)
from ..lazy import LazyFunction
from ..parameters import DEFAULT_STEP, DTYPE_NAMES, FRACTALS, MAX_OCTAVES, REMAP_MAPS
from ..variants import FADES, GRADIENTS, PRESETS
from ..version import __version__
from .argument_types import domain_intervals, fraction, value_range
from .errors import EXIT_STATUS_HELP, EXIT_USAGE


#: What argparse takes for a value, not an option, where an argument starts with "-": a minus then a
#: digit, or a point and a digit. argparse itself takes only plain negative numbers (``-5``, ``-0.5``),
#: so ``--origin -5 -1/2``, ``--remap -1..1``, ``--step -1/32`` and ``--seed -1e3`` would read as
#: unknown options. No option of the command starts with "-" and a digit, so nothing is lost.
NEGATIVE_VALUE = re.compile(r"^-\.?\d")


class OneLineParser(argparse.ArgumentParser):
    """argparse, with usage errors reported as one line (exit status 2), and values that start with
    a minus sign (negative numbers, fractions and ranges) taken as values (:data:`NEGATIVE_VALUE`)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # argparse's own test for "a negative number, not an option" (an attribute of every parser
        # since Python 2.7; Python 3.13 widened it in the same way)
        self._negative_number_matcher = NEGATIVE_VALUE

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
    group.add_argument("--octaves", type=int, default=1,
                       help=f"octaves of the fractal sum, 1 to {MAX_OCTAVES} (default: 1)")
    group.add_argument("--lacunarity", type=float, default=2.0, help="frequency ratio between octaves (default: 2)")
    group.add_argument("--gain", type=float, default=0.5, help="amplitude ratio between octaves (default: 0.5)")
    group.add_argument("--fractal", choices=FRACTALS, default="fbm",
                       help="sum of values (fbm, default), of absolute values (turbulence), or Musgrave's "
                       "ridged multifractal (ridged)")
    group.add_argument("--offset", type=float,
                       help="ridged only: the ridge height, each octave's signal being (offset - |noise|)^2 "
                       "(default: 1)")
    group.add_argument("--ridge-gain", type=float,
                       help="ridged only: the weight of octave o+1 is clamp(signal_o * ridge_gain, 0, 1) "
                       "(default: 2)")
    group.add_argument("--period", type=int, nargs="+", metavar="P",
                       help="repeat every P cells: one value for all axes, or x y [z [w]]; a warning says where the "
                       "grid's extent is not a whole number of periods (use --tileable for a grid that tiles)")
    group.add_argument("--dtype", choices=DTYPE_NAMES, default="float32",
                       help="sample type (default: float32)")
    group.add_argument("--device", help="gpu, cpu, pocl, intel, or a platform/device name substring "
                       "(default: a GPU, else PoCL's CPU device)")
    group.add_argument("--remap", type=value_range, metavar="LO..HI",
                       help="map values to LO..HI (e.g. 0..1) by an affine map (--remap-by), recorded in the "
                       "headers with its inverse (default: signed values)")
    group.add_argument("--remap-by", choices=REMAP_MAPS,
                       help="with --remap, what is sent onto LO..HI: bound (default) the variant's bound [-B, B] "
                       "(turbulence [0, B], ridged its bounds): the same for every grid, a washed-out range (5-octave fbm "
                       "about 0.26-0.76 of 0..1); fit the grid's own exact min..max, found in a first pass (every "
                       "file of the run uses one map); sd mean ± K standard deviations of the noise (--remap-k), "
                       "values beyond clamped and counted in the summary")
    group.add_argument("--remap-k", type=float, metavar="K",
                       help="with --remap-by sd: standard deviations each side of the mean (default: 3)")


def _add_grid_options(parser: argparse.ArgumentParser, required: bool) -> None:
    group = parser.add_argument_group("grid")
    group.add_argument("--shape", type=int, nargs="+", required=required, metavar="N",
                       help="samples per axis, slowest first: NW NZ NY NX (4D: w is time), NZ NY NX, NY NX or NX")
    group.add_argument("--origin", type=fraction, nargs="+", default=[0.0], metavar="X",
                       help="coordinate of sample 0 in lattice cells: one value, or x y [z [w]] (default: 0)")
    group.add_argument("--step", type=fraction, nargs="+", default=[DEFAULT_STEP], metavar="D",
                       help="spacing of samples in cells: one value, or x y [z [w]] (default: "
                       f"1/{round(1 / DEFAULT_STEP)}, {round(1 / DEFAULT_STEP)} samples a cell, "
                       "as in the Python API)")
    group.add_argument("--tileable", action="store_true",
                       help="make the grid tile seamlessly: the period of each axis is the grid's extent, NX × "
                       "step cells (which must be whole), instead of --period; refused where --lacunarity makes an "
                       "octave's period a fraction of a cell (an integer lacunarity never does); with --loop "
                       "the space axes tile and the time axis loops")


# --- fields: derivatives and curl noise ------------------------------------------------------------


def _add_field_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group(
        "fields (every component written, per lattice unit; docs/fields.md)",
        "Components need derivative kernels: where the device's default implementation lacks\n"
        "the order, impl=direct computes them (the headers and records say which).")
    group.add_argument("--derivatives", type=int, metavar="K",
                       help="1: the value and its gradient, one component per axis of --shape (value, dx[, dy[, "
                       "dz[, dw]]]: 3D gives dx, dy, dz, 4D adds dw); 2: and the Hessian's distinct entries (3D: "
                       "dxx, dyy, dzz, dxy, dxz, dyz; 4D adds dww, dxw, dyw, dzw); .npy and Zarr get a leading "
                       "component axis, EXR a channel per component (value, gradient.X/Y/Z/W, hessian.XX/...), "
                       ".vti named arrays (the gradient as a vector)")
    group.add_argument("--curl", action="store_true",
                       help="write curl noise instead: the divergence-free velocity of --seed's potentials: 2D "
                       "(vx, vy), 3D (vx, vy, vz), or 4D, the 3D velocity animated over w (vx, vy, vz per time "
                       "step) (EXR channels velocity.X/Y/Z)")
    group.add_argument("--staggered", action="store_true",
                       help="with --curl: the velocity on a staggered (MAC) grid, vx, vy, vz on the cell faces as "
                       "the discrete curl of the potentials on the cell edges, so its discrete divergence is zero "
                       "to rounding (with --potential: the potential on those edges); the positions are recorded")
    group.add_argument("--potential", action="store_true",
                       help="with --curl: write the vector potential (psix, psiy, psiz; 2D: the stream function "
                       "psiz) whose curl the velocity is, instead of the velocity (EXR channels potential.X/Y/Z)")
    group.add_argument("--domain", type=domain_intervals, nargs="+", metavar="LO..HI",
                       help="physical coordinates: the grid spans [LO, HI) along each axis (one interval for all "
                       "or one per axis, x first; pi allowed: 0..2pi), recorded in Zarr coordinates, the .vti "
                       "origin and spacing, EXR headers and the .npy record (values stay per lattice unit); "
                       "intervals starting below zero follow an equals sign, several separated by commas: "
                       "--domain=-pi..pi,-pi..pi,-1..1")
    group.add_argument("--vector-channels", choices=VECTOR_CHANNELS,
                       help="EXR channels of the gradient or velocity: layers (gradient.X, velocity.X, ...; "
                       "default) or rgb (R, G, B, for tools that read colour only)")


# --- generate ----------------------------------------------------------------------------------

GENERATE_EXAMPLES = """\
examples:
  pyperlin-cl generate --shape 256 256 256 --output vol.npy
  pyperlin-cl generate --shape 128 512 512 --step 1/64 --octaves 5 --output slices/noise.####.exr
  pyperlin-cl generate --variant original --shape 64 256 256 --axis y --half --compression piz \\
      --first-frame 1001 --output out/n.%04d.exr
  pyperlin-cl generate --shape 32 256 256 --multipart --output vol.exr
  pyperlin-cl generate --shape 512 512 --tileable --output tile.exr        # one 2D image that tiles
  pyperlin-cl generate --shape 512 512 --period 4 --output rep.exr         # repeats every 4 cells: 4x4 in it
  pyperlin-cl generate --shape 256 256 --fractal ridged --octaves 6 --output ridges.npy
  pyperlin-cl generate ... --output slices/noise.####.exr --resume         # finish an interrupted export
  pyperlin-cl generate --shape 2048 2048 2048 --chunks 128 --output vol.zarr   # chunked, any size
  pyperlin-cl generate --shape 64 128 128 --atlas 8x8 --channel R --output atlas.exr  # game engines
  pyperlin-cl generate --shape 128 128 128 --output vol.vti                # ParaView (pip install 'pyperlin-cl[vtk]')
  pyperlin-cl generate --shape 128 128 128 --remap 0..1 --remap-by fit --output cloud.vdb   # Houdini, Blender ([vdb])
  pyperlin-cl generate --shape 16 1 256 256 --step 1/32 1/32 1 1/16 --tileable --loop 16 --atlas \
      --remap 0..1 --remap-by sd --output flipbook.exr                     # a tiling 2D flipbook that loops
  pyperlin-cl generate --shape 24 64 64 64 --step 1/16 --atlas --output vol.####.exr   # a volume atlas per time step
  pyperlin-cl generate --shape 24 64 128 128 --step 1/16 --output anim.####.exr   # 4D: a file per time step
  pyperlin-cl generate --shape 64 64 64 --derivatives 1 --output grad.npy  # (4, 64, 64, 64): value, dx, dy, dz
  pyperlin-cl generate --shape 64 128 128 --curl --seed 3 --output v.####.exr   # velocity.X/Y/Z channels
  pyperlin-cl generate --shape 128 128 128 --step 1/32 --period 4 --curl --staggered --domain 0..2pi \
      --output v0.zarr        # a solver's initial condition: MAC faces, discrete divergence 0, periodic

--output picks the format: .npy (written slab by slab, any size), an .exr name with #### or %04d
(one EXR image per slice along --axis, frames from --first-frame), or .exr with --multipart
(one part per slice), or .zarr (a chunked Zarr v3 store written through Dask, resumable;
needs pip install 'pyperlin-cl[scale]'; a group with x, y, z (and w) coordinates and OME-NGFF metadata that
xarray and napari open), or .vti (VTK image data for ParaView; spacing = --step, origin = --origin).
A 4D --shape NW NZ NY NX (w: time) goes to .npy, .zarr (dimensions w, z, y, x) or an .exr
pattern: one multi-part file of z slices per time step, the frame number counting time steps.
--atlas tiles the z slices row-major in one .exr image; a 4D grid gets one atlas per time step
(name.####.exr, frame = time step), or with one z slice (NW 1 NY NX) a single flipbook over time.
.vdb writes one OpenVDB float grid (pip install 'pyperlin-cl[vdb]'), named density by default. EXR headers, Zarr attributes and VTK field
data record every parameter needed to regenerate the data. docs/tools.md: opening them in Nuke,
Houdini, Blender, Unreal, Unity, ParaView, napari and xarray.

""" + EXIT_STATUS_HELP


def add_generate_parser(commands) -> None:
    parser = commands.add_parser("generate", help="render a noise grid to .npy or EXR slices",
                                 description="Render a noise grid to a file or a sequence of EXR slices.",
                                 epilog=GENERATE_EXAMPLES, formatter_class=_Formatter)
    _add_noise_options(parser)
    _add_grid_options(parser, required=True)
    parser.add_argument("--loop", type=int, metavar="N",
                        help="seamless loop: the slowest axis (w of a 4D grid, z of a 3D one: time) repeats every "
                             "N frames, frame N equal to frame 0 bit for bit (N x step whole cells; integer "
                             "lacunarity); --period (or --tileable) then gives the other axes")
    group = parser.add_argument_group("output")
    group.add_argument("--output", required=True, metavar="PATH",
                       help="vol.npy, slices.####.exr / slices.%%04d.exr, vol.exr, vol.zarr, vol.vti, or vol.vdb")
    group.add_argument("--force", action="store_true", help="overwrite existing files")
    group.add_argument("--resume", action="store_true",
                       help="finish an interrupted export, keeping only what verifies: EXR sequences and Zarr "
                       "stores get the frames or chunks that are missing or damaged (checksums); a .npy (only "
                       "ever complete under its name) is kept if its record (NAME.json) holds this run's "
                       "parameters and its data the recorded checksums, and an interrupted run's temporary file "
                       "is finished; temporary files of a killed run are removed")
    group.add_argument("--quiet", action="store_true", help="no progress bar or summary line")
    ex = parser.add_argument_group("EXR")
    ex.add_argument("--axis", choices=AXES, help="slice axis (default: z, the slowest)")
    ex.add_argument("--first-frame", type=int, help="frame number of slice 0 (default: 1)")
    ex.add_argument("--multipart", action="store_true", help="all slices as parts of one .exr file")
    ex.add_argument("--atlas", nargs="?", const="auto", metavar="COLSxROWS",
                    help="all z slices tiled row-major in one .exr image, for game engines (Unreal pseudo-volume, "
                    "Unity flipbook): near-square without a value, or a layout such as 16x8; tiles beyond the "
                    "last slice hold 0; the header records the layout. 4D: one atlas per time step (an .exr "
                    "name with #### or %%04d, frames from --first-frame), or with --shape NW 1 NY NX one flipbook "
                    "of the z slice over time")
    ex.add_argument("--half", action="store_true", help="16-bit float pixels (default: 32-bit float)")
    ex.add_argument("--compression", choices=sorted(COMPRESSION_NAMES),
                    help=f"EXR compression (default: {DEFAULT_COMPRESSION}); pxr24, dwaa and dwab "
                    "change float32 values, b44/b44a half values")
    ex.add_argument("--channel", metavar="NAME",
                    help=f"EXR channel name (default: {DEFAULT_CHANNEL}) or .vti array name (default: noise); "
                    "presets: " +
                    "; ".join(f"{name}: {use}" for name, use in CHANNEL_PRESETS.items()) + "; or any other name")
    _add_field_options(parser)
    chunked = parser.add_argument_group("Zarr (needs pip install 'pyperlin-cl[scale]')")
    chunked.add_argument("--chunks", type=int, nargs="+", metavar="N",
                         help="chunk shape, [NW] NZ NY NX or one size for all axes (default: 128 per axis in "
                         "3D, 8 64 64 64 in 4D)")
    chunked.add_argument("--compressor", metavar="NAME",
                         help="chunk compressor: blosc (default, LZ4 with byte shuffle), zstd, gzip or none")
    chunked.add_argument("--scheduler", metavar="ADDRESS",
                         help="dask.distributed scheduler address, or threads/processes/sync (default: an "
                         "active distributed client, else threads)")
    parser.set_defaults(run=LazyFunction("pyperlin_cl.cli.generate:command_generate"))


# --- preview, figures, devices ---------------------------------------------------------------------

PREVIEW_EXAMPLES = """\
examples:
  pyperlin-cl preview vol.npy --output vol.png                    # the middle z slice
  pyperlin-cl preview 'slices/noise.####.exr' --montage 9 --output montage.png
  pyperlin-cl preview vol.exr --axis y --index 10 --output y10.png
  pyperlin-cl preview vol.zarr --montage 4 --output vol.png       # a Zarr store, read slice by slice
  pyperlin-cl preview --variant original --shape 3 256 256 --step 1/32 --montage 3 --output look.png"""


def add_preview_parser(commands) -> None:
    parser = commands.add_parser("preview", help="a PNG of a slice or a montage of slices, with a colour bar",
                                 description="Draw a slice (or a montage of slices) of a volume as a PNG with "
                                 "a colour bar, panels titled by their coordinate in lattice cells (and EXR frame): read from "
                                 ".npy / .exr / an EXR frame pattern / a Zarr store, or generated "
                                 "from the noise and grid options.",
                                 epilog=PREVIEW_EXAMPLES, formatter_class=_Formatter)
    parser.add_argument("input", nargs="?",
                        help="vol.npy, vol.exr, 'slices.####.exr' or vol.zarr (omit to generate)")
    parser.add_argument("--output", required=True, metavar="PNG", help="the image to write")
    parser.add_argument("--axis", choices=AXES, default="z", help="slice axis of a 3D volume (default: z)")
    parser.add_argument("--index", type=int, help="slice to draw (default: the middle one)")
    parser.add_argument("--montage", type=int, metavar="N", help="draw N slices spread over the volume")
    parser.add_argument("--w", type=int, metavar="INDEX", help="w index of 4D data (default: the middle one)")
    parser.add_argument("--component", metavar="NAME",
                        help="of a file of several components (--derivatives, --curl): the one to draw, such as "
                        "dx or vz (default: value, or the first)")
    parser.add_argument("--cmap", default="gray", help="matplotlib colour map (default: gray)")
    parser.add_argument("--force", action="store_true", help="overwrite an existing image")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    _add_noise_options(parser)
    _add_grid_options(parser, required=False)
    parser.set_defaults(run=LazyFunction("pyperlin_cl.cli.preview:command_preview"))


FIGURES_EXAMPLES = """\
examples:
  pyperlin-cl figures --output figures/
  pyperlin-cl figures --output small/ --size 128 --tables 4   # quicker, coarser

Writes the four comparisons (fade 1.1 vs 1.2, random vs edge gradients), the second
derivative along a line crossing cell faces, value histograms, the gradient claim measured
on --tables tables (gradient-claim.png), and figures.md with the measured numbers. The
same options give the same files."""


def add_figures_parser(commands) -> None:
    parser = commands.add_parser("figures", help="reproduce the four fade/gradient comparisons, with numbers",
                                 description="Reproduce the comparisons of Perlin's 2002 changes: fade (1.1) "
                                 "vs (1.2) and random vs edge gradients, as PNG images plus figures.md.",
                                 epilog=FIGURES_EXAMPLES, formatter_class=_Formatter)
    parser.add_argument("--output", required=True, metavar="DIR", help="folder for the images and figures.md")
    parser.add_argument("--size", type=int, default=384, help="pixels per side of the rendered slices (default: 384)")
    parser.add_argument("--tables", type=int, default=16, metavar="N",
                        help="gradient tables the gradient claim is measured on: Perlin's and seeds 1..N-1 "
                        "(default: 16; a few seconds each)")
    parser.add_argument("--device", help="OpenCL device (as for generate)")
    parser.add_argument("--force", action="store_true", help="overwrite existing files in DIR")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    parser.set_defaults(run=LazyFunction("pyperlin_cl.cli.figures:command_figures"))


def add_devices_parser(commands) -> None:
    parser = commands.add_parser("devices", help="list OpenCL devices and the default choice",
                                 description="List OpenCL platforms and devices: kind, compute units, fp64, "
                                 "largest allocation; * marks the default device and the last line says why.",
                                 epilog="examples:\n  pyperlin-cl devices\n"
                                 "  PYOPENCL_CTX=0 pyperlin-cl generate ...   # pyopencl's own selection",
                                 formatter_class=_Formatter)
    parser.set_defaults(run=LazyFunction("pyperlin_cl.cli.devices:command_devices"))


# --- the whole command ---------------------------------------------------------------------------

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
