"""``pyperlin-cl preview``: a PNG of a slice, or a montage of slices, of a volume read back or generated."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..io.atomic import check_writable
from ..io.slices import array_axis
from .arguments import grid_from_args, noise_from_args, say
from .errors import UsageError


def command_preview(args: argparse.Namespace) -> int:
    # matplotlib (the drawing) and the readers load only for this command
    from ..io.volumes import GeneratedVolume, open_volume
    from ..study.preview import montage_indices, panel_title, render_preview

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
        volume = open_volume(args.input, args.component)
    else:
        if args.shape is None:
            raise UsageError("give an input volume (.npy, .exr, name.####.exr) or --shape to generate one")
        if args.component is not None:
            raise UsageError("--component picks a component of an input file; a generated preview draws the value")
        shape, origin, step = grid_from_args(args)
        noise = noise_from_args(args, (shape, origin, step))
        volume = GeneratedVolume(noise, *noise.check_grid(shape, origin, step))
    axis = args.axis
    dim = len(volume.shape)
    if args.w is not None and dim != 4:
        raise UsageError(f"--w picks the w index of 4D data; {volume.label} is {dim}D")
    if dim >= 3:
        count = volume.shape[array_axis(axis, 3) + dim - 3]
        indices = montage_indices(count, args.montage) if args.montage else [
            count // 2 if args.index is None else args.index]
    else:
        indices = [0]
    w = (volume.shape[0] // 2 if args.w is None else args.w) if dim == 4 else None
    drawn = render_preview(volume, output, axis=axis, indices=indices, cmap=args.cmap, w=w)
    what = ("slice" + ("s " if len(drawn) > 1 else " ") + "; ".join(panel_title(volume, axis, i, w) for i in drawn)
            + f" (ind{'ices' if len(drawn) > 1 else 'ex'} {', '.join(map(str, drawn))} along {axis})"
            if dim >= 3 else "the grid")
    say(args, f"wrote {output}: {what} of {volume.label}")
    return 0
