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


def save_png(figure: Figure, path: "str | Path", dpi: int = 100) -> None:
    """Write ``figure`` to ``path`` as PNG, atomically and without a version stamp."""
    FigureCanvasAgg(figure)
    with atomic_path(path) as temporary:
        figure.savefig(temporary, format="png", dpi=dpi, metadata=PNG_METADATA)


def render_preview(volume, path: "str | Path", axis: str = "z", indices: Sequence[int] | None = None,
                   cmap: str = "gray", title: str | None = None, dpi: int = 100) -> list[int]:
    """Draw slices ``indices`` along ``axis`` of ``volume`` (1D: a line plot; 2D: the image) into ``path``.

    Returns the slice indices drawn. All panels share one colour scale and one colour bar.
    """
    dim = len(volume.shape)
    title = title or volume.label
    figure = Figure(figsize=(6, 5), layout="constrained")
    if dim == 1:
        values = volume.slice(axis, 0)
        ax = figure.add_subplot()
        ax.plot(np.arange(values.size), values, linewidth=0.8)
        ax.set_xlabel("x index")
        ax.set_ylabel("value")
        ax.set_title(title)
        save_png(figure, path, dpi)
        return [0]
    if dim == 2:
        indices, axis = [0], "z"
        column, row = "x", "y"
    else:
        count = volume.shape[array_axis(axis, 3)]
        indices = list(indices) if indices is not None else [count // 2]
        for index in indices:
            if not 0 <= index < count:
                raise ValueError(f"--index {index} is outside 0..{count - 1} along {axis}")
        column, row = _axis_labels(axis, 3)
    images = [volume.slice(axis, index) for index in indices]
    low = min(float(np.min(image)) for image in images)
    high = max(float(np.max(image)) for image in images)
    columns = math.ceil(math.sqrt(len(images)))
    rows = math.ceil(len(images) / columns)
    figure.set_size_inches(2.6 * columns + 1.2, 2.6 * rows + 0.6)
    axes = figure.subplots(rows, columns, squeeze=False)
    picture = None
    for n, ax in enumerate(axes.flat):
        if n >= len(images):
            ax.set_axis_off()
            continue
        picture = ax.imshow(images[n], cmap=cmap, vmin=low, vmax=high, origin="upper", interpolation="nearest")
        if dim == 3:
            ax.set_title(f"{axis} = {indices[n]}", fontsize=9)
        ax.set_xlabel(f"{column} index", fontsize=8)
        ax.set_ylabel(f"{row} index", fontsize=8)
        ax.tick_params(labelsize=7)
    figure.colorbar(picture, ax=axes, shrink=0.85, label="noise value")
    figure.suptitle(title, fontsize=10)
    save_png(figure, path, dpi)
    return indices
