"""The ``pyperlin-cl`` command: generate noise volumes and list OpenCL devices."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from . import __version__
from .atomic import atomic_path, check_writable
from .noise import FRACTALS, Noise
from .variants import FADES, GRADIENTS, PRESETS, Variant

EXIT_USAGE = 2
EXIT_FAILURE = 1


class UsageError(Exception):
    """Bad command-line input: reported as one line, exit status 2."""


def _variant_from_args(args) -> Variant:
    base = Variant.parse(args.variant)
    return Variant(args.fade or base.fade, args.gradients or base.gradients)


def noise_from_args(args) -> Noise:
    """The Noise the command-line options describe."""
    return Noise(_variant_from_args(args), seed=args.seed, octaves=args.octaves, lacunarity=args.lacunarity,
                 gain=args.gain, fractal=args.fractal, period=args.period, dtype=args.dtype, device=args.device)


def _add_noise_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("noise")
    group.add_argument("--variant", default="improved", help=f"preset {sorted(PRESETS)} or 'fade+gradients' "
                       "(default: improved)")
    group.add_argument("--fade", choices=FADES, help="override the variant's fade curve")
    group.add_argument("--gradients", choices=GRADIENTS, help="override the variant's gradient set")
    group.add_argument("--seed", type=int, help="draw tables from this seed (default: Perlin's tables)")
    group.add_argument("--octaves", type=int, default=1)
    group.add_argument("--lacunarity", type=float, default=2.0)
    group.add_argument("--gain", type=float, default=0.5)
    group.add_argument("--fractal", choices=FRACTALS, default="fbm")
    group.add_argument("--period", type=int, nargs="+", metavar="P", help="period in cells, x [y [z]]")
    group.add_argument("--dtype", choices=("float32", "float64"), default="float32")
    group.add_argument("--device", help="gpu, cpu, pocl, or a platform/device name substring")


def _add_grid_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("grid")
    group.add_argument("--shape", type=int, nargs="+", required=True, metavar="N",
                       help="samples per axis, slowest first: NZ NY NX, NY NX or NX")
    group.add_argument("--origin", type=float, nargs="+", default=[0.0], metavar="X",
                       help="coordinate of sample 0, x [y [z]] in lattice cells (default 0)")
    group.add_argument("--step", type=float, nargs="+", default=[1 / 32], metavar="D",
                       help="spacing between samples, x [y [z]] in cells (default 1/32: 32 samples a cell)")


def _per_axis(values: list[float], dim: int, name: str):
    if len(values) == 1:
        return values[0]
    if len(values) != dim:
        raise UsageError(f"--{name} takes 1 or {dim} values for a {dim}D shape, got {len(values)}")
    return tuple(values)


def command_generate(args) -> int:
    output = Path(args.output)
    if output.suffix == ".zarr":
        return _generate_zarr(args, output)
    if output.suffix != ".npy":
        raise UsageError(f"--output {output}: supported formats are .npy and .zarr")
    check_writable(output, args.force)
    noise = noise_from_args(args)
    shape = tuple(args.shape)
    dim = len(shape)
    origin, step = _per_axis(args.origin, dim, "origin"), _per_axis(args.step, dim, "step")
    print(f"device: {noise.device.name.strip()} ({noise.device.platform.name.strip()})", flush=True)
    start = time.perf_counter()
    with atomic_path(output) as temporary:
        volume = np.lib.format.open_memmap(temporary, mode="w+", dtype=noise.dtype, shape=shape)
        noise.grid(shape, origin=origin, step=step, out=volume)
        volume.flush()
        low, high = float(volume.min()), float(volume.max())
        del volume
    seconds = time.perf_counter() - start
    samples = int(np.prod(shape))
    print(f"wrote {output} {shape} {noise.dtype.name}, {output.stat().st_size / 2**20:.1f} MiB, "
          f"range [{low:.4f}, {high:.4f}], {seconds:.2f} s ({samples / seconds / 1e6:.1f} Msamples/s)")
    return 0


def _generate_zarr(args, output: Path) -> int:
    """--output *.zarr: a chunked store written through Dask (needs the 'scale' extra)."""
    try:
        from .scale import write_zarr_cli
    except ImportError as error:
        raise RuntimeError(str(error)) from None
    noise = noise_from_args(args)
    shape = tuple(args.shape)
    origin, step = _per_axis(args.origin, len(shape), "origin"), _per_axis(args.step, len(shape), "step")
    chunks = None if args.chunks is None else _per_axis(args.chunks, len(shape), "chunks")
    return write_zarr_cli(noise, shape, origin, step, output, chunks=chunks, compressor=args.compressor,
                          scheduler=args.scheduler, resume=args.resume, force=args.force, quiet=args.quiet)


def command_devices(args) -> int:
    from .device import all_devices, default_device, describe

    try:
        chosen, reason = default_device()
    except RuntimeError as error:
        chosen, reason = None, str(error)
    for device in all_devices():
        info = describe(device)
        mark = "*" if chosen is not None and device.int_ptr == chosen.int_ptr else " "
        print(f"{mark} {info.platform} / {info.name}: {info.kind}, {info.compute_units} compute units, "
              f"fp64 {'yes' if info.fp64 else 'no'}, max allocation {info.max_alloc_bytes / 2**30:.1f} GiB"
              f"{', simulator' if info.simulator else ''}")
    print(f"default (*): {reason}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pyperlin-cl", description="Perlin noise on OpenCL devices.")
    parser.add_argument("--version", action="version", version=f"pyperlin-cl {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    generate = commands.add_parser(
        "generate", help="render a noise grid to a file",
        description="Render a noise grid to a file.",
        epilog="example: pyperlin-cl generate --shape 256 256 256 --output vol.npy",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    _add_noise_options(generate)
    _add_grid_options(generate)
    generate.add_argument("--output", required=True, help="output path (.npy)")
    generate.add_argument("--force", action="store_true", help="overwrite an existing output")
    chunked = generate.add_argument_group(".zarr output (needs pip install 'pyperlin-cl[scale]')")
    chunked.add_argument("--chunks", type=int, nargs="+", metavar="N", help="chunk shape, NZ NY NX or one "
                         "size for all axes (default 128 per axis in 3D)")
    chunked.add_argument("--compressor", choices=("blosc", "zstd", "gzip", "none"),
                         help="default blosc (LZ4, byte shuffle)")
    chunked.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler address, or "
                         "threads/processes/sync (default: threads)")
    chunked.add_argument("--resume", action="store_true", help="finish an interrupted write")
    chunked.add_argument("--quiet", action="store_true", help="no progress bar")
    generate.set_defaults(run=command_generate)

    devices = commands.add_parser("devices", help="list OpenCL devices and the default choice")
    devices.set_defaults(run=command_devices)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (UsageError, ValueError, TypeError, FileExistsError, FileNotFoundError, PermissionError) as error:
        print(f"pyperlin-cl: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except (MemoryError, RuntimeError, OSError) as error:
        print(f"pyperlin-cl: error: {error}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print("pyperlin-cl: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
