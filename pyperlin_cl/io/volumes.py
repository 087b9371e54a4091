"""Volumes to look at: generated on the fly, or read back from .npy files and EXR slices.

A volume answers ``shape`` (C order, [z,] [y,] x) and ``slice(axis, index)``; generated
volumes compute only the slices asked for, ``.npy`` files are memory-mapped, EXR slice
sequences and multi-part files are stacked back in the layout they were written from
(their ``pyperlin:`` attributes say which axis; images without them are taken as z slices),
and Zarr stores are read a slice at a time (their ``noise`` array, or the bare array of
stores from earlier versions; needs the ``scale`` extra).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from . import exr
from .frames import FramePattern, describe_frames
from .slices import AXES, array_axis, slice_grid


class GeneratedVolume:
    """The grid a Noise would produce, computed slice by slice."""

    def __init__(self, noise, shape: Sequence[int], origin: Sequence[float], step: Sequence[float]) -> None:
        self.noise, self.shape, self.origin, self.step = noise, tuple(shape), tuple(origin), tuple(step)
        octaves = f", {noise.octaves} octaves {noise.fractal}" if noise.octaves > 1 else ""
        self.label = f"{noise.variant.name} noise{octaves}, {'x'.join(map(str, shape))}"

    def slice(self, axis: str, index: int) -> np.ndarray:
        if len(self.shape) < 3:
            return self.noise.grid(self.shape, origin=self.origin, step=self.step)
        return slice_grid(self.noise, self.shape, self.origin, self.step, axis, index)


class ArrayVolume:
    """A numpy array (a memory map of a ``.npy`` file included), or a zarr array, in [z,] [y,] x layout."""

    def __init__(self, values: np.ndarray, label: str) -> None:
        if values.ndim not in (1, 2, 3):
            raise ValueError(f"{label}: expected a 1D, 2D or 3D array, got {values.ndim}D")
        self.values, self.shape, self.label = values, values.shape, label

    def slice(self, axis: str, index: int) -> np.ndarray:
        if self.values.ndim < 3:
            return np.asarray(self.values)
        numpy_axis = array_axis(axis, 3)
        if not 0 <= index < self.shape[numpy_axis]:
            raise ValueError(f"slice {index} is outside 0..{self.shape[numpy_axis] - 1} along {axis}")
        where = [slice(None)] * 3
        where[numpy_axis] = index
        return np.asarray(self.values[tuple(where)])       # reads only this slice of a zarr array


def _stack(parts: list[exr.ExrPart]) -> np.ndarray:
    """The array the slices of ``parts`` were cut from (or the image of a single 2D part)."""
    recipe = exr.read_recipe(parts[0])
    axis = parts[0].attribute("sliceAxis")
    if recipe is None or axis not in AXES:
        images = [part.pixels.astype(np.float32) for part in parts]
        return images[0] if len(images) == 1 else np.stack(images)
    shape = tuple(recipe["shape"])
    dim = len(shape)
    if len(parts) == 1 and dim < 3:
        return parts[0].pixels.astype(np.float32).reshape(shape)
    numpy_axis = array_axis(axis, dim)
    thin = list(shape)
    del thin[numpy_axis]
    images = [part.pixels.astype(np.float32).reshape(thin) for part in parts]
    return np.stack(images, axis=numpy_axis)


def open_volume(path: "str | Path") -> ArrayVolume:
    """The volume stored at ``path``: ``.npy``, an EXR image or multi-part file, or an EXR frame pattern."""
    text = str(path)
    pattern = FramePattern.parse(text)
    if pattern is not None:
        frames = pattern.existing_frames()
        if not frames:
            raise FileNotFoundError(f"no frames match {pattern}")
        gaps = sorted(set(range(frames[0], frames[-1] + 1)) - set(frames))
        if gaps:
            raise ValueError(f"{pattern} is missing frames {describe_frames(gaps)}")
        parts = [exr.read_parts(pattern.path(frame))[0] for frame in frames]
        return ArrayVolume(_stack(parts), f"{pattern} [{frames[0]}-{frames[-1]}]")
    file = Path(text)
    if file.suffix == ".zarr" and file.is_dir():
        from .zarr_layout import open_noise_array      # needs the scale extra
        return ArrayVolume(open_noise_array(file), file.name)
    if not file.is_file():
        raise FileNotFoundError(f"{file} does not exist")
    if file.suffix == ".npy":
        try:
            values = np.load(file, mmap_mode="r")
        except ValueError as error:
            raise ValueError(f"{file} is not a readable .npy file: {error}") from None
        if values.dtype.kind != "f":
            raise ValueError(f"{file}: expected floating-point values, got {values.dtype}")
        return ArrayVolume(values, file.name)
    if file.suffix.lower() == ".exr":
        return ArrayVolume(_stack(exr.read_parts(file)), file.name)
    raise ValueError(f"{file}: can read .npy, .exr and EXR frame patterns (name.####.exr)")
