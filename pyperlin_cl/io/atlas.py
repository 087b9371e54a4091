"""The z slices of a 3D grid tiled into one 2D EXR image: a flipbook (Unity) or pseudo-volume (Unreal) texture.

Game engines build volume textures from a 2D image holding every z slice as a tile.
:func:`write_atlas` lays slice ``k`` (z = ``origin_z + k * step_z``) in tile column
``k % tiles_x`` and tile row ``k // tiles_x``, row-major from the top-left tile (the first
scanline of the image), each tile an x-by-y slice (image columns x, rows y, as every slice
this package writes). A layout with more tiles than slices leaves the last tiles unfilled:
they hold 0 and the header counts them.

The header holds, besides the recipe every EXR of this package carries (``pyperlin:`` noise
parameters, grid, ``pyperlin:parameters``), the layout: ``pyperlin:atlasTilesX`` /
``atlasTilesY`` (columns, rows), ``atlasTileWidth`` / ``atlasTileHeight`` (pixels),
``atlasSlices``, ``atlasEmptyTiles``, ``atlasFill``, ``atlasOrder``, ``atlasZOrigin`` and
``atlasZStep``, ``atlasZ`` (the z of each slice, 32-bit), and ``atlasLayout``, a JSON text of
the same with exact (float64) values. Slices are computed a row of tiles at a time; the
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

from .. import checks
from ..noise import Noise
from ..regions import Region
from . import locks, space
from .atomic import check_writable, remove_partial_files
from .exr_files import DEFAULT_CHANNEL, DEFAULT_COMPRESSION, PREFIX, SliceFormat, write_image
from .exr_headers import slice_attributes, with_checksum
from .frames import FramePattern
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


def atlas_layout(shape, tiles="auto") -> AtlasLayout:
    """The layout of a 3D grid's z slices: ``tiles`` "auto" (near-square: ceil(sqrt(n)) columns, as
    few rows as hold the n slices), "COLSxROWS" such as "16x8", or a (columns, rows) pair."""
    shape = checks.shape(shape)
    if len(shape) != 3:
        raise ValueError(f"an atlas tiles the z slices of a 3D grid, got shape {shape}")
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
            raise ValueError(f"atlas {columns}x{rows} has {columns * rows} tiles for {count} z slices: give a "
                             f"layout with at least {count} tiles, or 'auto'")
    return AtlasLayout(columns, rows, width, height, count)


def check(path: "str | os.PathLike", shape, dtype="float32", *, tiles="auto", half: bool = False,
          compression: str = DEFAULT_COMPRESSION, channel: str = DEFAULT_CHANNEL,
          overwrite: bool = False) -> AtlasLayout:
    """The layout :func:`write_atlas` with these arguments writes, checked (the same errors) before
    any noise is computed."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file name, got {type(path).__name__}")
    if not str(path).lower().endswith(".exr"):
        raise ValueError(f"path must name an .exr file for an atlas, got {str(path)!r}")
    if FramePattern.parse(str(path)) is not None:
        raise ValueError(f"an atlas is one image: drop the frame field (#### or %04d) from {path}")
    if checks.dtype(dtype) != np.float32:
        raise ValueError("EXR stores 16- or 32-bit floats: use dtype='float32' (with half=True for 16-bit)")
    layout = atlas_layout(shape, tiles)
    fmt = SliceFormat(half=checks.boolean("half", half), compression=compression, channel=channel)
    check_writable(Path(path), checks.boolean("overwrite", overwrite))
    height, width = layout.image_shape
    need = 2 * height * width * fmt.pixel_dtype.itemsize       # the image, and OpenEXR's copy while writing
    available = space.available_memory()
    if available is not None and need > available:
        raise MemoryError(f"the {width}x{height} atlas is held in memory while it is written (about "
                          f"{human_bytes(need)}), more than the {human_bytes(available)} available: write a "
                          "frame sequence (a path with #### or %04d) instead")
    return layout


def layout_attributes(layout: AtlasLayout, origin, step) -> dict:
    """The ``pyperlin:atlas*`` header attributes of ``layout`` for a grid of ``origin`` and ``step``."""
    z = [float(origin[2] + k * step[2]) for k in range(layout.slices)]
    exact = {"tilesX": layout.tiles_x, "tilesY": layout.tiles_y, "tileWidth": layout.tile_width,
             "tileHeight": layout.tile_height, "slices": layout.slices, "emptyTiles": layout.empty_tiles,
             "fill": FILL, "order": ORDER, "zOrigin": float(origin[2]), "zStep": float(step[2]), "z": z}
    attributes = {"atlas" + key[0].upper() + key[1:]: value for key, value in exact.items()}
    attributes["atlasLayout"] = json.dumps(exact)
    return {PREFIX + key: value for key, value in attributes.items()}


def write_atlas(path: "str | os.PathLike", noise: Noise, shape, origin=0.0, step=checks.DEFAULT_STEP, *, tiles="auto",
                half: bool = False, compression: str = DEFAULT_COMPRESSION, channel: str = DEFAULT_CHANNEL,
                overwrite: bool = False, progress: bool = True) -> Written:
    """Write the z slices of ``noise.grid(shape, origin, step)`` (a 3D grid) tiled in one EXR image.

    ``tiles``: "auto" (near-square), "COLSxROWS" ("16x8") or (columns, rows). ``half``,
    ``compression``, ``channel`` as for :func:`~.exr.write_slices`. Tile ``k`` equals z slice
    ``k`` of :meth:`Noise.grid` bit for bit (before ``half`` rounding and lossy compression);
    unfilled tiles hold 0. The file appears under its name only complete.
    """
    options = dict(tiles=tiles, half=half, compression=compression, channel=channel, overwrite=overwrite)
    check(path, shape, noise.dtype, **options)
    shape, origin, step = noise.check_grid(shape, origin, step)
    noise = noise.fitted(shape, origin, step)
    output = Path(path)
    with locks.hold(output):
        layout = check(path, shape, noise.dtype, **options)         # again, now that no one else writes
        remove_partial_files(output)
        fmt = SliceFormat(half=half, compression=compression, channel=channel)
        image = np.full(layout.image_shape, FILL, dtype=fmt.pixel_dtype)
        found = ValueRange()
        with progress_bar(layout.tiles_y, "row", not progress, output.name) as bar:
            for row in range(layout.tiles_y):
                first = row * layout.tiles_x
                count = min(layout.tiles_x, layout.slices - first)
                if count > 0:
                    region = Region((first, 0, 0), (count, shape[1], shape[2]))
                    slab = fmt.pixels(noise.grid_region(shape, region.slices, origin, step).reshape(-1, shape[2]))
                    slab = slab.reshape(count, shape[1], shape[2])
                    found.update(slab)
                    for k in range(count):
                        image[layout.tile(first + k)] = slab[k]
                bar.update(1)
        attributes = slice_attributes(noise.parameters(), shape, origin, step, "z", 0, None)
        for key in ("sliceAxis", "sliceIndex", "sliceCoordinate", "sliceOrigin"):
            attributes.pop(PREFIX + key, None)
        attributes.update(layout_attributes(layout, origin, step))
        write_image(output, image, fmt, with_checksum(attributes, image, fmt))
    height, width = layout.image_shape
    plural = "s" if layout.empty_tiles > 1 else ""
    empty = f", {layout.empty_tiles} empty tile{plural} (0)" if layout.empty_tiles else ""
    return Written(f"{output} (atlas {layout.tiles_x}x{layout.tiles_y} tiles of {layout.tile_width}x"
                   f"{layout.tile_height}, {layout.slices} z slices{empty}; {width}x{height} {fmt.pixel_dtype.name} "
                   f"{fmt.compression}, {noise.variant.name})", output.stat().st_size, int(np.prod(shape)), found)
