"""Preview images: a slice, or a montage of slices, of a volume as a PNG with a colour bar.

Drawn with matplotlib's object API on the Agg canvas (no pyplot, no global figure state)
and written atomically.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..io.atomic import atomic_path
from ..io.slices import AXES, array_axis

#: PNG metadata without the matplotlib version: the same input gives the same bytes.
PNG_METADATA = {"Software": None}


def montage_indices(count: int, wanted: int) -> list[int]:
    """``wanted`` slice indices spread evenly over ``count`` slices, ends included."""
    if wanted < 1:
        raise ValueError(f"montage needs at least 1 slice, got {wanted}")
    wanted = min(wanted, count)
    if wanted == 1:
        return [count // 2]
    return sorted({round(i * (count - 1) / (wanted - 1)) for i in range(wanted)})


def _axis_labels(axis: str, dim: int) -> tuple[str, str]:
    """(column axis, row axis) names of the images of slices along ``axis``."""
    others = [a for a in AXES[:dim] if a != axis]
    return others[0], others[1]


#: Inches per panel side: one slice large enough to read, montage panels no smaller than this.
SINGLE_PANEL_INCHES = 5.0
MONTAGE_PANEL_INCHES = 3.4
#: Resolution of preview images (dots per inch).
PREVIEW_DPI = 110


def _format(value: float) -> str:
    return f"{value:.4g}"


def panel_title(volume, axis: str, index: int, w: int | None = None) -> str:
    """``z = 0.5312 (frame 1017)``: the slice's coordinate in lattice cells (its index where the
    volume does not record its grid) and EXR frame number; ``w = ...`` too for 4D volumes."""
    if getattr(volume, "atlas", None) is not None:       # a sequence of atlas images: one a frame
        frame = volume.frame(axis, index)
        return f"atlas {index}" + ("" if frame is None else f" (frame {frame})")
    coordinates = volume.coordinates(axis)
    title = f"{axis} = {_format(coordinates[index])}" if coordinates is not None else f"{axis} index {index}"
    frame = volume.frame(axis, index)
    if frame is not None:
        title += f" (frame {frame})"
    if w is not None:
        w_coordinates = volume.coordinates("w")
        title += f", w = {_format(w_coordinates[w])}" if w_coordinates is not None else f", w index {w}"
        frame = volume.frame("w", w)
        if frame is not None:
            title += f" (frame {frame})"
    return title


def colour_bar_label(volume) -> str:
    """``noise value`` (signed), or the remap the values hold: ``remap fit 0..1 from [a, b]``."""
    remap = getattr(volume, "remap", None)
    return "noise value" if remap is None else f"value: {remap}"


def draw_atlas_tiles(ax, layout: dict) -> None:
    """The tile grid of an atlas image, and each tile's slice: its index and z (or time step and w)."""
    columns, rows = int(layout["tilesX"]), int(layout["tilesY"])
    width, height = int(layout["tileWidth"]), int(layout["tileHeight"])
    for c in range(1, columns):
        ax.axvline(c * width - 0.5, color="white", linewidth=0.8, alpha=0.9)
    for r in range(1, rows):
        ax.axhline(r * height - 0.5, color="white", linewidth=0.8, alpha=0.9)
    over_time = layout.get("axis") == "w"
    where = layout.get("w" if over_time else "z")
    size = 7 if columns * rows > 16 else 9
    for k in range(int(layout["slices"])):
        r, c = divmod(k, columns)
        text = (f"t {k}" if over_time else f"{k}")
        if isinstance(where, list) and k < len(where):
            text += f"\n{'w' if over_time else 'z'} {where[k]:.4g}"
        ax.text(c * width + 1, r * height + 1, text, color="white", fontsize=size, va="top", ha="left",
                bbox=dict(boxstyle="square,pad=0.15", facecolor="black", alpha=0.55, linewidth=0))
    ax.set_xticks([c * width - 0.5 for c in range(columns + 1)], [str(c * width) for c in range(columns + 1)])
    ax.set_yticks([r * height - 0.5 for r in range(rows + 1)], [str(r * height) for r in range(rows + 1)])


def _extent(volume, column: str, row: str):
    """imshow's extent in lattice coordinates (pixel edges), or None where the grid is unknown."""
    xs, ys = volume.coordinates(column), volume.coordinates(row)
    if xs is None or ys is None or len(xs) < 1 or len(ys) < 1:
        return None
    dx = (xs[1] - xs[0]) if len(xs) > 1 else 1.0
    dy = (ys[1] - ys[0]) if len(ys) > 1 else 1.0
    return (xs[0] - dx / 2, xs[-1] + dx / 2, ys[-1] + dy / 2, ys[0] - dy / 2)


def save_png(figure: Figure, path: "str | Path", dpi: int = 100) -> None:
    """Write ``figure`` to ``path`` as PNG, atomically and without a version stamp."""
    FigureCanvasAgg(figure)
    with atomic_path(path) as temporary:
        figure.savefig(temporary, format="png", dpi=dpi, metadata=PNG_METADATA)


def render_preview(volume, path: "str | Path", axis: str = "z", indices: Sequence[int] | None = None,
                   cmap: str = "gray", title: str | None = None, dpi: int = PREVIEW_DPI,
                   w: int | None = None) -> list[int]:
    """Draw slices ``indices`` along ``axis`` of ``volume`` (1D: a line plot; 2D: the image) into ``path``.

    Returns the slice indices drawn. All panels share one colour scale and one colour bar;
    each is titled by its coordinate (and EXR frame), its axes in lattice cells where the
    volume records its grid. A 4D volume is drawn at w index ``w`` (default: the middle).
    """
    dim = len(volume.shape)
    title = title or volume.label
    figure = Figure(figsize=(7, 4.5), layout="constrained")
    if dim == 1:
        values = volume.slice(axis, 0)
        ax = figure.add_subplot()
        xs = volume.coordinates("x")
        ax.plot(np.arange(values.size) if xs is None else xs, values, linewidth=1.0)
        ax.set_xlabel("x index" if xs is None else "x (lattice cells)", fontsize=11)
        ax.set_ylabel("value", fontsize=11)
        ax.set_title(title, fontsize=11)
        save_png(figure, path, dpi)
        return [0]
    if dim == 4:
        w = volume.shape[0] // 2 if w is None else w
        if not 0 <= w < volume.shape[0]:
            raise ValueError(f"--w {w} is outside 0..{volume.shape[0] - 1}")
    else:
        w = None
    if dim == 2:
        indices, axis = [0], "z"
        column, row = "x", "y"
    else:
        count = volume.shape[array_axis(axis, 3) + dim - 3]
        indices = list(indices) if indices is not None else [count // 2]
        for index in indices:
            if not 0 <= index < count:
                raise ValueError(f"--index {index} is outside 0..{count - 1} along {axis}")
        column, row = _axis_labels(axis, 3)
    images = [volume.slice(axis, index, w) for index in indices]
    low = min(float(np.min(image)) for image in images)
    high = max(float(np.max(image)) for image in images)
    mapped = getattr(volume, "remap_range", None)
    if mapped is not None:                 # remapped values: the bar spans the map's whole range
        low, high = min(low, mapped[0]), max(high, mapped[1])
    columns = math.ceil(math.sqrt(len(images)))
    rows = math.ceil(len(images) / columns)
    side = SINGLE_PANEL_INCHES if len(images) == 1 else MONTAGE_PANEL_INCHES
    figure.set_size_inches(side * columns + 1.4, side * rows + 0.8)
    axes = figure.subplots(rows, columns, squeeze=False)
    atlas = getattr(volume, "atlas", None)
    extent = None if atlas is not None else _extent(volume, column, row)
    unit = "index" if extent is None else "(lattice cells)"
    picture = None
    for n, ax in enumerate(axes.flat):
        if n >= len(images):
            ax.set_axis_off()
            continue
        picture = ax.imshow(images[n], cmap=cmap, vmin=low, vmax=high, origin="upper", interpolation="nearest",
                            extent=extent)
        if dim >= 3:
            ax.set_title(panel_title(volume, axis, indices[n], w), fontsize=11)
        if atlas is not None:
            draw_atlas_tiles(ax, atlas)
            what = "time step" if atlas.get("axis") == "w" else "z slice"
            ax.set_xlabel(f"pixel column (tiles of {atlas['tileWidth']}x{atlas['tileHeight']}, "
                          f"{atlas['tilesX']}x{atlas['tilesY']}, row-major: the {what} in each tile's corner)",
                          fontsize=9)
            ax.set_ylabel("pixel row", fontsize=10)
        else:
            ax.set_xlabel(f"{column} {unit}", fontsize=10)
            ax.set_ylabel(f"{row} {unit}", fontsize=10)
        ax.tick_params(labelsize=9)
    bar = figure.colorbar(picture, ax=axes, shrink=0.85)
    bar.set_label(colour_bar_label(volume), fontsize=10)
    bar.ax.tick_params(labelsize=9)
    figure.suptitle(title, fontsize=12)
    save_png(figure, path, dpi)
    return indices
