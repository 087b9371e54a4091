"""Volumes to look at: generated on the fly, or read back from .npy files, EXR slices and Zarr stores.

A volume answers ``shape`` (C order, [w,] [z,] [y,] x), ``slice(axis, index, w)`` (a 2D image,
or the line or image of a 1D or 2D volume), ``coordinates(axis)`` (the lattice coordinate of
every sample along an axis, where the file records its grid) and ``frames`` (EXR frame
numbers of the z slices of a frame sequence). Generated volumes compute only the slices asked
for; ``.npy`` files are memory-mapped and Zarr stores read slice by slice; EXR slice sequences
and multi-part files are stacked back in the layout they were written from (their
``pyperlin:`` attributes say which axis; images without them are taken as z slices). A 4D
volume (a w axis before z) is sliced at one ``w`` index.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import numpy as np

from . import exr
from .frames import FramePattern, describe_frames
from .npy_records import final_record_path, read_record
from .slices import AXES, array_axis, slice_grid

#: Axis names in x, y, z, w order (the order of origin and step).
AXES_4D = AXES + ("w",)


class Volume:
    """What a preview needs of a volume; subclasses give ``values`` or override :meth:`slice`."""

    label: str
    shape: tuple[int, ...]
    origin: tuple[float, ...] | None = None      # x, y, z[, w] order, where the source records it
    step: tuple[float, ...] | None = None
    frames: list[int] | None = None              # EXR frame number of each slice along ``frame_axis``
    frame_axis: str | None = None
    remap: str | None = None                     # the remap the values hold (its label), None: signed values
    remap_range: tuple[float, float] | None = None   # that remap's (lo, hi)
    atlas: dict | None = None                    # an atlas image's layout (pyperlin:atlasLayout), else None

    def coordinates(self, axis: str) -> np.ndarray | None:
        """The lattice coordinate of each sample along ``axis`` (None: the grid is not recorded)."""
        index = AXES_4D.index(axis)
        if self.origin is None or self.step is None or index >= len(self.shape) or index >= len(self.origin):
            return None
        count = self.shape[len(self.shape) - 1 - index]
        return self.origin[index] + self.step[index] * np.arange(count)

    def frame(self, axis: str, index: int) -> int | None:
        """The EXR frame number of slice ``index`` along ``axis`` (None: not a frame sequence)."""
        if self.frames is None or axis != self.frame_axis or not 0 <= index < len(self.frames):
            return None
        return self.frames[index]


def _check_index(shape: Sequence[int], numpy_axis: int, index: int, name: str) -> None:
    if not 0 <= index < shape[numpy_axis]:
        raise ValueError(f"{name} {index} is outside 0..{shape[numpy_axis] - 1}")


class GeneratedVolume(Volume):
    """The grid a Noise would produce, computed slice by slice."""

    def __init__(self, noise, shape: Sequence[int], origin: Sequence[float], step: Sequence[float]) -> None:
        self.noise, self.shape, self.origin, self.step = noise, tuple(shape), tuple(origin), tuple(step)
        octaves = f", {noise.octaves} octaves {noise.fractal}" if noise.octaves > 1 else ""
        self.label = f"{noise.variant.name} noise{octaves}, {'x'.join(map(str, shape))}"
        if noise.remap is not None:
            self.noise = noise = noise.fitted(self.shape, self.origin, self.step)
            self.remap, self.remap_range = remap_label(noise.remap.as_parameter())

    def slice(self, axis: str, index: int, w: int | None = None) -> np.ndarray:
        if len(self.shape) < 3:
            return self.noise.grid(self.shape, origin=self.origin, step=self.step)
        return slice_grid(self.noise, self.shape, self.origin, self.step, axis, index)


class ArrayVolume(Volume):
    """An array-like (numpy, a memory map of a ``.npy`` file, a Zarr array) in [w,] [z,] [y,] x layout."""

    def __init__(self, values, label: str, origin=None, step=None) -> None:
        if len(values.shape) not in (1, 2, 3, 4):
            raise ValueError(f"{label}: expected a 1D to 4D array, got {len(values.shape)}D")
        self.values, self.shape, self.label = values, tuple(values.shape), label
        self.origin = None if origin is None else tuple(float(v) for v in origin)
        self.step = None if step is None else tuple(float(v) for v in step)

    def slice(self, axis: str, index: int, w: int | None = None) -> np.ndarray:
        dim = len(self.shape)
        if dim < 3:
            return np.asarray(self.values[...])
        key: list = [slice(None)] * dim
        if dim == 4:
            w = self.shape[0] // 2 if w is None else w
            _check_index(self.shape, 0, w, "w index")
            key[0] = w
        numpy_axis = array_axis(axis, 3) + dim - 3
        _check_index(self.shape, numpy_axis, index, f"slice along {axis}:")
        key[numpy_axis] = index
        return np.asarray(self.values[tuple(key)])


def remap_label(remap) -> tuple[str | None, tuple[float, float] | None]:
    """``remap fit 0..1 from [-0.49, 0.56]``: what a recorded remap (a recipe's ``remap``) did, and
    its range (lo, hi); (None, None) for signed values."""
    if remap is None:
        return None, None
    from ..remap import Remap

    found = Remap.parse(remap)
    source = "" if found.source is None else f" from [{found.source[0]:.4g}, {found.source[1]:.4g}]"
    return f"remap {found.describe()}{source}", (found.lo, found.hi)


def _time_step(parts: list[exr.ExrPart]) -> bool:
    """Whether ``parts`` are the z slices of one time step of a 4D grid (:mod:`.exr_4d`)."""
    return parts[0].attribute("timeIndex") is not None and parts[0].attribute("atlasLayout") is None


def _stack(parts: list[exr.ExrPart]) -> np.ndarray:
    """The array the slices of ``parts`` were cut from (or the image of a single 2D part); the
    parts of one time step of a 4D grid give that step's 3D volume."""
    recipe = exr.read_recipe(parts[0])
    axis = parts[0].attribute("sliceAxis")
    if recipe is None or axis not in AXES:
        images = [part.pixels.astype(np.float32) for part in parts]
        return images[0] if len(images) == 1 else np.stack(images)
    shape = tuple(recipe["shape"])
    if len(shape) == 4 and _time_step(parts):
        shape = shape[1:]
    dim = len(shape)
    if len(parts) == 1 and dim < 3:
        return parts[0].pixels.astype(np.float32).reshape(shape)
    numpy_axis = array_axis(axis, dim)
    thin = list(shape)
    del thin[numpy_axis]
    images = [part.pixels.astype(np.float32).reshape(thin) for part in parts]
    return np.stack(images, axis=numpy_axis)


def _chosen(names: Sequence[str], component: str | None, label: str) -> int:
    """The index of ``component`` among a file's ``names`` (None: the value, else the first)."""
    if component is None:
        return list(names).index("value") if "value" in names else 0
    if component not in names:
        raise ValueError(f"component={component!r}: {label} holds the components {', '.join(names)}")
    return list(names).index(component)


def _single(component: str | None, label: str) -> None:
    if component is not None:
        raise ValueError(f"component={component!r}: {label} holds one value a sample, not several components")


class _ComponentArray:
    """One component of an array whose leading axis is the components, read lazily (a Zarr array)."""

    def __init__(self, array, index: int) -> None:
        self.array, self.index = array, index
        self.shape, self.dtype = tuple(array.shape[1:]), array.dtype

    def __getitem__(self, key):
        key = key if isinstance(key, tuple) else (key,)
        return self.array[(self.index, *key)]


def _exr_component(parts: list[exr.ExrPart], component: str | None, label: str) -> tuple[list[exr.ExrPart], str]:
    """The parts with only the chosen component's channel (``pyperlin:components`` / ``channels``)."""
    names = parts[0].attribute("components")
    if names is None:
        _single(component, label)
        return parts, label
    names, channels = names.split(), parts[0].attribute("channels").split()
    index = _chosen(names, component, label)
    chosen = [exr.ExrPart(part.name, {channels[index]: part.channels[channels[index]]}, part.header) for part in parts]
    return chosen, f"{label} [{names[index]}]"


def _exr_volume(parts: list[exr.ExrPart], label: str, frames: list[int] | None = None,
                component: str | None = None, more: list[list[exr.ExrPart]] | None = None) -> ArrayVolume:
    """The volume of ``parts`` (one file's); ``more``: the parts of the other files of a frame
    sequence whose files each hold a whole volume (4D time steps, atlases), stacked after it."""
    parts, label = _exr_component(parts, component, label)
    recipe = exr.read_recipe(parts[0])
    grid = recipe if recipe is not None and len(recipe.get("shape", ())) >= 2 else {}
    layout = parts[0].attribute("atlasLayout")
    if layout is not None:                          # tiles in one image: no lattice axes
        images = [parts[0].pixels.astype(np.float32)]
        images += [_exr_component(other, component, label)[0][0].pixels.astype(np.float32) for other in more or ()]
        volume = ArrayVolume(images[0] if len(images) == 1 else np.stack(images), label)
        volume.atlas = json.loads(layout)
    elif more is not None:                          # a 4D grid: a file per time step
        steps = [_stack(parts)] + [_stack(_exr_component(other, component, label)[0]) for other in more]
        volume = ArrayVolume(np.stack(steps), label, grid.get("origin"), grid.get("step"))
    else:
        volume = ArrayVolume(_stack(parts), label, grid.get("origin"), grid.get("step"))
        if _time_step(parts):
            volume.label = f"{label}, time step {parts[0].attribute('timeIndex')}"
    if frames is not None:
        volume.frames = frames
        volume.frame_axis = "w" if more is not None and layout is None else (
            "z" if layout is not None else parts[0].attribute("sliceAxis") or "z")
    volume.remap, volume.remap_range = remap_label(grid.get("noise", {}).get("remap") if grid else None)
    return volume


def _zarr_volume(path: Path, component: str | None = None) -> ArrayVolume:
    """A Zarr store written by this package (a bare array, or a group holding the data array and
    coordinate arrays) or by anything else: the array with the most samples."""
    try:
        import zarr
    except ImportError:
        raise ValueError(f"{path}: reading Zarr stores needs pip install 'pyperlin-cl[scale]'") from None
    try:
        found = zarr.open(str(path), mode="r")
    except Exception as error:       # zarr raises several kinds for a folder that is no store
        raise ValueError(f"{path} is not a readable Zarr store: {error}") from None
    if hasattr(found, "shape"):
        array, grid = found, dict(found.attrs).get("pyperlin_cl", {})
    else:
        arrays = [a for _, a in found.arrays()] if hasattr(found, "arrays") else []
        if not arrays:
            raise ValueError(f"{path}: the Zarr group holds no array")
        array = max(arrays, key=lambda a: int(np.prod(a.shape)))
        grid = dict(array.attrs).get("pyperlin_cl") or dict(found.attrs).get("pyperlin_cl", {})
    if isinstance(grid, str):
        grid = json.loads(grid)
    if array.dtype.kind != "f":
        raise ValueError(f"{path}: expected floating-point values, got {array.dtype}")
    names = dict(array.attrs).get("components")
    label = path.name + _missing_chunks_note(array)
    if names:
        index = _chosen(names, component, path.name)
        array, label = _ComponentArray(array, index), f"{path.name} [{names[index]}]{_missing_chunks_note(array)}"
    else:
        _single(component, path.name)
    volume = ArrayVolume(array, label, grid.get("origin"), grid.get("step"))
    volume.remap, volume.remap_range = remap_label(grid.get("noise", {}).get("remap"))
    return volume


def _missing_chunks_note(array) -> str:
    """`` (incomplete: N of M chunks missing, left blank)`` for a store whose write was stopped (a
    missing chunk reads as the fill value, NaN, drawn as a hole), else nothing."""
    total, stored = int(array.nchunks), int(array.nchunks_initialized)
    if stored >= total:
        return ""
    return f" (incomplete: {total - stored} of {total} chunks missing, left blank)"


def open_volume(path: "str | Path", component: str | None = None) -> ArrayVolume:
    """The volume stored at ``path``: ``.npy``, an EXR image or multi-part file, an EXR frame
    pattern, or a Zarr store (a folder). Of a file of several components (derivatives, curl
    noise), the one named ``component`` (default: the value, else the first)."""
    text = str(path)
    pattern = FramePattern.parse(text)
    if pattern is not None:
        frames = pattern.existing_frames()
        if not frames:
            raise FileNotFoundError(f"no frames match {pattern}")
        gaps = sorted(set(range(frames[0], frames[-1] + 1)) - set(frames))
        if gaps:
            raise ValueError(f"{pattern} is missing frames {describe_frames(gaps)}")
        label = f"{pattern} [{frames[0]}-{frames[-1]}]"
        first = exr.read_parts(pattern.path(frames[0]))
        if _time_step(first) or first[0].attribute("atlasLayout") is not None:     # a whole volume a file
            more = [exr.read_parts(pattern.path(frame)) for frame in frames[1:]]
            return _exr_volume(first, label, frames, component, more)
        parts = [first[0]] + [exr.read_parts(pattern.path(frame))[0] for frame in frames[1:]]
        return _exr_volume(parts, label, frames, component)
    file = Path(text)
    if file.is_dir() and (file.suffix == ".zarr" or (file / "zarr.json").is_file() or (file / ".zarray").is_file()):
        return _zarr_volume(file, component)
    if not file.exists():
        raise FileNotFoundError(f"{file} does not exist")
    if file.suffix == ".npy" and file.is_file():
        try:
            values = np.load(file, mmap_mode="r")
        except ValueError as error:
            raise ValueError(f"{file} is not a readable .npy file: {error}") from None
        if values.dtype.kind != "f":
            raise ValueError(f"{file}: expected floating-point values, got {values.dtype}")
        record = read_record(final_record_path(file))
        grid = record.grid if record is not None else {}
        names = grid.get("noise", {}).get("components")
        label = file.name
        if names and values.ndim >= 2 and values.shape[0] == len(names):
            index = _chosen(names, component, file.name)
            values, label = values[index], f"{file.name} [{names[index]}]"
        else:
            _single(component, file.name)
        volume = ArrayVolume(values, label, grid.get("origin"), grid.get("step"))
        volume.remap, volume.remap_range = remap_label(grid.get("noise", {}).get("remap"))
        return volume
    if file.suffix.lower() == ".exr" and file.is_file():
        return _exr_volume(exr.read_parts(file), file.name, component=component)
    raise ValueError(f"{file}: can read .npy, .exr, EXR frame patterns (name.####.exr) and Zarr stores (name.zarr)")
