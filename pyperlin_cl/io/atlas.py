"""Slices tiled into one 2D EXR image: a flipbook (Unity) or pseudo-volume (Unreal) texture.

Three forms, by the grid's shape and the path:

* a 3D grid: its z slices in one image (a volume atlas; with ``--loop`` z is time, a flipbook);
* a 4D grid (w = time) and a path with a frame field (``vol.####.exr``): one volume atlas of
  each time step's z slices, the sequence's frame ``first_frame + t`` holding time step ``t``
  (Houdini and Unreal read a numbered image sequence as an animated volume);
* a 4D grid with one z slice (``shape = (nw, 1, ny, nx)``) and a single name: one flipbook of
  that slice over time, tile ``t`` holding time step ``t``.

Game engines build volume textures from a 2D image holding every z slice as a tile.
:func:`write_atlas` lays slice ``k`` (z = ``origin_z + k * step_z``; a flipbook: time step ``k``) in tile column
``k % tiles_x`` and tile row ``k // tiles_x``, row-major from the top-left tile (the first
scanline of the image), each tile an x-by-y slice (image columns x, rows y, as every slice
this package writes). A layout with more tiles than slices leaves the last tiles unfilled:
they hold 0 and the header counts them.

The header holds, besides the recipe every EXR of this package carries (``pyperlin:`` noise
parameters, grid, ``pyperlin:parameters``), the layout: ``pyperlin:atlasTilesX`` /
``atlasTilesY`` (columns, rows), ``atlasTileWidth`` / ``atlasTileHeight`` (pixels),
``atlasSlices``, ``atlasEmptyTiles``, ``atlasFill``, ``atlasOrder``, ``atlasZOrigin`` and
``atlasZStep``, ``atlasZ`` (the z of each slice, 32-bit), ``atlasAxis`` (``z``, or ``w`` for a
flipbook over time, with ``atlasWOrigin``, ``atlasWStep``, ``atlasW``), ``atlasLayout``, a JSON
text of the same with exact (float64) values, and in a 4D sequence ``pyperlin:timeIndex`` and
``pyperlin:timeCoordinate`` (the step's w). Slices are computed a row of tiles at a time; the
image itself is held whole (OpenEXR writes an image from one buffer) and written atomically.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import checks, value_bounds
from ..noise import Noise
from . import locks, space
from .atomic import (check_folder_writable, check_writable, remove_files, remove_partial_files,
                     temporaries_matching)
from .exr_files import DEFAULT_CHANNEL, DEFAULT_COMPRESSION, PREFIX, SliceFormat, write_image
from .exr_headers import recipe, slice_attributes, with_checksum
from .frames import FramePattern, describe_frames
from .progress import progress_bar
from .summary import ValueRange, Written, human_bytes

__all__ = ["AtlasLayout", "atlas_layout", "check", "write_atlas", "ORDER", "FILL"]

#: How slices are placed, in the words the header records.
ORDER = "row-major: slice k in tile column k % tilesX, tile row k // tilesX; tile row 0 at the image top"
#: The value of the pixels of unfilled tiles.
FILL = 0.0
_TILES = re.compile(r"\s*(\d+)\s*[xX]\s*(\d+)\s*")


@dataclass(frozen=True)
class AtlasLayout:
    """``tiles_x`` columns by ``tiles_y`` rows of ``tile_width`` x ``tile_height`` pixel tiles,
    holding ``slices`` z slices (the rest unfilled)."""

    tiles_x: int
    tiles_y: int
    tile_width: int
    tile_height: int
    slices: int

    @property
    def empty_tiles(self) -> int:
        return self.tiles_x * self.tiles_y - self.slices

    @property
    def image_shape(self) -> tuple[int, int]:
        """(height, width) of the whole image in pixels."""
        return self.tiles_y * self.tile_height, self.tiles_x * self.tile_width

    def tile(self, index: int) -> tuple[slice, slice]:
        """The (rows, columns) of the image that tile ``index`` covers."""
        row, column = divmod(index, self.tiles_x)
        return (slice(row * self.tile_height, (row + 1) * self.tile_height),
                slice(column * self.tile_width, (column + 1) * self.tile_width))


def atlas_layout(shape, tiles="auto", sequence: bool = False) -> AtlasLayout:
    """The layout of a grid's tiles: ``tiles`` "auto" (near-square: ceil(sqrt(n)) columns, as
    few rows as hold the n slices), "COLSxROWS" such as "16x8", or a (columns, rows) pair.

    A 3D grid's tiles are its z slices; a 4D grid's, each time step's z slices (``sequence``: an
    image per time step) or, with one z slice, its time steps (a flipbook)."""
    shape = checks.shape(shape)
    if len(shape) == 4:
        nw, nz, height, width = shape
        if not sequence and nz != 1:
            raise ValueError(f"a 4D grid of {nz} z slices makes one atlas per time step: give a path with a frame "
                             "field (vol.####.exr); or shape (nw, 1, ny, nx) for one flipbook of a z slice over time")
        count = nz if sequence else nw
    elif len(shape) != 3:
        raise ValueError(f"an atlas tiles the z slices of a 3D grid (or a 4D grid's), got shape {shape}")
    else:
        count, height, width = shape
    if tiles is None or tiles == "auto":
        columns = math.isqrt(count - 1) + 1 if count > 1 else 1
        rows = -(-count // columns)
    else:
        if isinstance(tiles, str):
            found = _TILES.fullmatch(tiles)
            if not found:
                raise ValueError(f"atlas must be 'auto' or COLUMNSxROWS such as '16x8', got {tiles!r}")
            tiles = (int(found.group(1)), int(found.group(2)))
        if isinstance(tiles, (bytes, str)) or not hasattr(tiles, "__len__") or len(tiles) != 2:
            raise TypeError(f"atlas must be 'auto', 'COLUMNSxROWS' or a (columns, rows) pair, got {tiles!r}")
        columns, rows = (checks.positive_int("atlas columns", tiles[0]), checks.positive_int("atlas rows", tiles[1]))
        if columns * rows < count:
            what = "time steps" if len(shape) == 4 and not sequence else "z slices"
            raise ValueError(f"atlas {columns}x{rows} has {columns * rows} tiles for {count} {what}: give a "
                             f"layout with at least {count} tiles, or 'auto'")
    return AtlasLayout(columns, rows, width, height, count)


def check(path: "str | os.PathLike", shape, dtype="float32", *, tiles="auto", half: bool = False,
          compression: str = DEFAULT_COMPRESSION, channel: str = DEFAULT_CHANNEL,
          overwrite: bool = False, first_frame: int = 1) -> AtlasLayout:
    """The layout :func:`write_atlas` with these arguments writes, checked (the same errors) before
    any noise is computed."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file name, got {type(path).__name__}")
    if not str(path).lower().endswith(".exr"):
        raise ValueError(f"path must name an .exr file for an atlas, got {str(path)!r}")
    pattern = FramePattern.parse(str(path))
    shape = checks.shape(shape)
    if pattern is not None and len(shape) != 4:
        raise ValueError(f"an atlas of a {len(shape)}D grid is one image: drop the frame field (#### or %04d) from "
                         f"{path} (a 4D grid gets one atlas per time step)")
    if checks.dtype(dtype) != np.float32:
        raise ValueError("EXR stores 16- or 32-bit floats: use dtype='float32' (with half=True for 16-bit)")
    layout = atlas_layout(shape, tiles, sequence=pattern is not None)
    fmt = SliceFormat(half=checks.boolean("half", half), compression=compression, channel=channel)
    overwrite = checks.boolean("overwrite", overwrite)
    if pattern is None:
        check_writable(Path(path), overwrite)
    else:
        if not checks.is_int(first_frame):
            raise TypeError(f"first_frame must be an int, got {first_frame!r}")
        check_folder_writable(pattern.folder)
        existing = sorted(set(pattern.existing_frames()) & set(range(first_frame, first_frame + shape[0])))
        if existing and not overwrite:
            raise FileExistsError(f"{pattern} has frames {describe_frames(existing)} already (use "
                                  "overwrite=True to overwrite)")
    height, width = layout.image_shape
    need = 2 * height * width * fmt.pixel_dtype.itemsize       # the image, and OpenEXR's copy while writing
    available = space.available_memory()
    if available is not None and need > available:
        raise MemoryError(f"the {width}x{height} atlas is held in memory while it is written (about "
                          f"{human_bytes(need)}), more than the {human_bytes(available)} available: write a "
                          "frame sequence (a path with #### or %04d) instead")
    return layout


def layout_attributes(layout: AtlasLayout, origin, step, over_time: bool = False) -> dict:
    """The ``pyperlin:atlas*`` header attributes of ``layout`` for a grid of ``origin`` and ``step``
    (``over_time``: the tiles are time steps of one z slice, a 4D flipbook)."""
    exact = {"tilesX": layout.tiles_x, "tilesY": layout.tiles_y, "tileWidth": layout.tile_width,
             "tileHeight": layout.tile_height, "slices": layout.slices, "emptyTiles": layout.empty_tiles,
             "fill": FILL, "order": ORDER, "axis": "w" if over_time else "z"}
    if over_time:
        exact.update(wOrigin=float(origin[3]), wStep=float(step[3]),
                     w=[float(origin[3] + t * step[3]) for t in range(layout.slices)], z=float(origin[2]))
    else:
        exact.update(zOrigin=float(origin[2]), zStep=float(step[2]),
                     z=[float(origin[2] + k * step[2]) for k in range(layout.slices)])
    attributes = {"atlas" + key[0].upper() + key[1:]: value for key, value in exact.items()}
    attributes["atlasLayout"] = json.dumps(exact)
    return {PREFIX + key: value for key, value in attributes.items()}


def write_atlas(path: "str | os.PathLike", noise: Noise, shape, origin=0.0, step=checks.DEFAULT_STEP, *, tiles="auto",
                half: bool = False, compression: str = DEFAULT_COMPRESSION, channel: str = DEFAULT_CHANNEL,
                overwrite: bool = False, progress: bool = True, first_frame: int = 1) -> Written:
    """Write the z slices of ``noise.grid(shape, origin, step)`` tiled in one EXR image (a 3D grid),
    in one image per time step (a 4D grid and a ``path`` with a frame field, the frames numbered
    from ``first_frame``), or the time steps of a 4D grid's one z slice in one image (a flipbook).

    ``tiles``: "auto" (near-square), "COLSxROWS" ("16x8") or (columns, rows). ``half``,
    ``compression``, ``channel`` as for :func:`~.exr.write_slices`. Tile ``k`` equals z slice
    ``k`` (flipbook: time step ``k``) of :meth:`Noise.grid` bit for bit (before ``half`` rounding
    and lossy compression); unfilled tiles hold 0. Every file appears under its name only complete,
    and every file of a run has the same remap (a ``fit`` is found over the whole 4D grid).
    """
    options = dict(tiles=tiles, half=half, compression=compression, channel=channel, overwrite=overwrite,
                   first_frame=first_frame)
    check(path, shape, noise.dtype, **options)
    shape, origin, step = noise.check_grid(shape, origin, step)
    value_bounds.check_fits(noise, len(shape), half=checks.boolean("half", half))   # before any file is touched
    noise = noise.fitted(shape, origin, step)
    pattern = FramePattern.parse(str(path))
    fmt = SliceFormat(half=half, compression=compression, channel=channel)
    if pattern is not None:
        return _write_sequence(pattern, noise, shape, origin, step, fmt, options, progress)
    output = Path(path)
    with locks.hold(output):
        layout = check(path, shape, noise.dtype, **options)         # again, now that no one else writes
        remove_partial_files(output)
        over_time = len(shape) == 4
        found = ValueRange()
        if over_time:                 # tile t: time step t of the one z slice
            nw, _, ny, nx = shape
            image = _atlas_image(noise, shape, origin, step, layout, fmt, found, progress, output.name,
                                 lambda first, count: (slice(first, first + count), slice(0, 1), slice(None), slice(None)))
        else:
            image = _atlas_image(noise, shape, origin, step, layout, fmt, found, progress, output.name,
                                 lambda first, count: (slice(first, first + count), slice(None), slice(None)))
        attributes = _attributes(noise, shape, origin, step, layout, over_time)
        write_image(output, image, fmt, with_checksum(attributes, image, fmt))
    height, width = layout.image_shape
    what = "time steps of one z slice" if len(shape) == 4 else "z slices"
    return Written(f"{output} (atlas {layout.tiles_x}x{layout.tiles_y} tiles of {layout.tile_width}x"
                   f"{layout.tile_height}, {layout.slices} {what}{_empty(layout)}; {width}x{height} "
                   f"{fmt.pixel_dtype.name} {fmt.compression}, {noise.variant.name})", output.stat().st_size,
                   int(np.prod(shape)), found)


def _empty(layout: AtlasLayout) -> str:
    plural = "s" if layout.empty_tiles > 1 else ""
    return f", {layout.empty_tiles} empty tile{plural} (0)" if layout.empty_tiles else ""


def _attributes(noise: Noise, shape, origin, step, layout: AtlasLayout, over_time: bool) -> dict:
    """The header of an atlas: the recipe of the whole grid and the layout."""
    three = 3 if len(shape) == 4 else len(shape)
    attributes = slice_attributes(noise.parameters(), shape[-three:], origin[:three], step[:three], "z", 0, None)
    for key in ("sliceAxis", "sliceIndex", "sliceCoordinate", "sliceOrigin"):
        attributes.pop(PREFIX + key, None)
    if len(shape) == 4:         # the recipe of the whole 4D grid
        attributes[PREFIX + "parameters"] = json.dumps(recipe(noise.parameters(), shape, origin, step), sort_keys=True)
        attributes[PREFIX + "shape"] = " ".join(map(str, shape))
    attributes.update(layout_attributes(layout, origin, step, over_time))
    return attributes


def _atlas_image(noise: Noise, shape, origin, step, layout: AtlasLayout, fmt: SliceFormat, found: ValueRange,
                 progress: bool, name: str, region_of) -> np.ndarray:
    """The atlas image: tiles ``first .. first + count`` of each row computed as one region
    (``region_of(first, count)``: its slices of the grid, the tiles along its first axis)."""
    ny, nx = shape[-2], shape[-1]
    image = np.full(layout.image_shape, FILL, dtype=fmt.pixel_dtype)
    with progress_bar(layout.tiles_y, "row", not progress, name) as bar:
        for row in range(layout.tiles_y):
            first = row * layout.tiles_x
            count = min(layout.tiles_x, layout.slices - first)
            if count > 0:
                values = noise.grid_region(shape, region_of(first, count), origin, step)
                slab = fmt.pixels(values.reshape(-1, nx)).reshape(count, ny, nx)
                found.update(slab)
                for k in range(count):
                    image[layout.tile(first + k)] = slab[k]
            bar.update(1)
    return image


def _write_sequence(pattern: FramePattern, noise: Noise, shape, origin, step, fmt: SliceFormat, options: dict,
                    progress: bool) -> Written:
    """One volume atlas per time step of a 4D grid: frame ``first_frame + t`` holds step ``t``."""
    first_frame = options["first_frame"]
    nw = shape[0]
    found, nbytes = ValueRange(), 0
    with locks.hold(Path(str(pattern))):
        layout = check(str(pattern), shape, noise.dtype, **options)     # again, now that no one else writes
        remove_files(temporaries_matching(pattern.folder, pattern.name_regex()))
        for t in range(nw):
            output = pattern.path(first_frame + t)
            image = _atlas_image(noise, shape, origin, step, layout, fmt, found, False, output.name,
                                 lambda first, count, t=t: (slice(t, t + 1), slice(first, first + count),
                                                            slice(None), slice(None)))
            attributes = _attributes(noise, shape, origin, step, layout, False)
            attributes.update({PREFIX + "frame": int(first_frame + t), PREFIX + "timeIndex": int(t),
                               PREFIX + "timeCoordinate": float(origin[3] + t * step[3])})
            write_image(output, image, fmt, with_checksum(attributes, image, fmt))
            nbytes += output.stat().st_size
    height, width = layout.image_shape
    return Written(f"{pattern} (frames {describe_frames(range(first_frame, first_frame + nw))}: {nw} time steps, "
                   f"each an atlas {layout.tiles_x}x{layout.tiles_y} tiles of {layout.tile_width}x"
                   f"{layout.tile_height}, {layout.slices} z slices{_empty(layout)}; {width}x{height} "
                   f"{fmt.pixel_dtype.name} {fmt.compression}, {noise.variant.name})", nbytes, int(np.prod(shape)),
                   found)
