"""Noise grids as VTK ImageData (``.vti``), the uniform grids ParaView and VisIt open, written by VTK itself.

:func:`write` stores ``noise.grid(shape, origin, step)`` as the point data array ``noise`` (or
the name given) of a ``vtkImageData`` with spacing = ``step`` and origin = ``origin`` (x, y, z,
lattice units), so the grid sits where the samples are: point (i, j, k) at ``origin + (i, j, k) *
step``. VTK image data has a positive spacing: along an axis of negative step the samples are
stored last first, with spacing ``|step|`` and the origin at the last sample
(:func:`positive_spacing`), so each still sits where it was computed. 4D grids are refused
(VTK image data has three axes). The file is VTK's XML format (appended raw binary, zlib-compressed, 64-bit headers so
volumes over 4 GiB work), written by ``vtkXMLImageDataWriter`` from the ``vtk`` wheel (the
``vtk`` extra; Kitware's own build of VTK, the library ParaView is made of). The field data
``pyperlin_parameters`` holds the recipe (JSON) that regenerates the grid. The volume is held in
memory while it is written (VTK writes from one array), computed a slab at a time, and the file
appears under its name only complete.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

try:
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkStringArray
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
except ImportError as error:  # pragma: no cover - exercised only without the extra
    raise ImportError(f"pyperlin_cl.io.vti needs VTK ({error}): pip install 'pyperlin-cl[vtk]'") from error

from .. import checks
from ..reference import component_names
from .domain import check_domain
from ..field import field_of, fitted
from .vti_fields import add_component_arrays

if TYPE_CHECKING:
    from ..curl import CurlNoise
    from ..noise import Noise
from ..regions import slabs
from . import locks, space
from .atomic import atomic_path, check_writable, remove_partial_files
from .exr_headers import recipe
from .progress import progress_bar
from .summary import ValueRange, Written, human_bytes

__all__ = ["check", "write", "positive_spacing", "DEFAULT_ARRAY", "RECIPE_FIELD", "DOMAIN_FIELD"]

#: The point data array's name unless one is given.
DEFAULT_ARRAY = "noise"
#: The field data string array holding the recipe (JSON).
RECIPE_FIELD = "pyperlin_parameters"
#: The field data string array holding the domain (JSON), where one is given.
DOMAIN_FIELD = "pyperlin_domain"
#: Samples computed at once while the volume is filled (a slab of z slices).
_SLAB_SAMPLES = 2**24


def _array_name(channel) -> str:
    name = DEFAULT_ARRAY if channel is None else channel
    if not isinstance(name, str) or not name.strip() or "\0" in name:
        raise ValueError(f"channel must be a non-empty name for the VTK point data array, got {name!r}")
    return name


def check(path: "str | os.PathLike", shape, dtype="float32", *, channel: str | None = None,
          overwrite: bool = False, derivatives: int = 0, components: int = 1, domain=None) -> None:
    """The errors :func:`write` raises for these arguments, found before any noise is computed."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file name, got {type(path).__name__}")
    if not str(path).lower().endswith(".vti"):
        raise ValueError(f"path must name a .vti file, got {str(path)!r}")
    shape = checks.shape(shape)
    if len(shape) > 3:
        raise ValueError(f"shape must have 1 to 3 axes for a .vti file (VTK image data is 1D to 3D), got the "
                         f"{len(shape)}D shape {tuple(shape)}: write a 4D grid to .npy, .zarr (dimensions w, z, y, "
                         "x) or an EXR pattern such as name.####.exr (one multi-part file per time step)")
    check_domain(domain, len(shape))
    if 0 in shape:
        raise ValueError(f"shape must have positive sizes for VTK image data, got {shape}")
    _array_name(channel)
    if checks.derivatives(derivatives) and channel is not None:
        raise ValueError(f"channel={channel!r} names the array of one value; a field's arrays are named by its "
                         "components (value, gradient, dxx, ..., velocity)")
    check_writable(Path(path), checks.boolean("overwrite", overwrite))
    count = max(components, len(component_names(len(shape), checks.derivatives(derivatives))))
    # the components, their interleaved vector copy, and the compressed copy
    need = 3 * count * int(np.prod(shape, dtype=object)) * checks.dtype(dtype).itemsize
    available = space.available_memory()
    if available is not None and need > available:
        raise MemoryError(f"a .vti file is written from the whole volume in memory (about {human_bytes(need)}), "
                          f"more than the {human_bytes(available)} available: write a Zarr store or .npy instead")


def _image(values: np.ndarray, origin, step, name: str | None, text: str) -> "vtkImageData":
    """``values`` (C order, [z,] [y,] x) as VTK image data: x varies fastest, as in VTK's point order
    (``name`` None: the image's grid only, no point data array)."""
    dim = values.ndim
    sizes = list(reversed(values.shape)) + [1] * (3 - dim)
    image = vtkImageData()
    image.SetDimensions(*sizes)
    image.SetSpacing(*(list(step) + [1.0] * (3 - dim)))
    image.SetOrigin(*(list(origin) + [0.0] * (3 - dim)))
    if name is not None:
        points = numpy_to_vtk(values.reshape(-1), deep=False)
        points.SetName(name)
        image.GetPointData().AddArray(points)
        image.GetPointData().SetActiveScalars(name)
    field = vtkStringArray()
    field.SetName(RECIPE_FIELD)
    field.InsertNextValue(text)
    image.GetFieldData().AddArray(field)
    return image


def write(path: "str | os.PathLike", noise: "Noise | CurlNoise", shape, origin=0.0, step=checks.DEFAULT_STEP, *,
          channel: str | None = None, overwrite: bool = False, progress: bool = True, derivatives: int = 0,
          domain=None) -> Written:
    """Write ``noise.grid(shape, origin, step)`` to a ``.vti`` file (VTK ImageData, spacing = step,
    origin = origin), its point data array named ``channel`` (default ``noise``).

    The values read back equal :meth:`Noise.grid` bit for bit (zlib is lossless; float64 grids
    stay float64). ``derivatives`` 1 or 2, or a CurlNoise for ``noise``: the components as
    named point data arrays (:mod:`.vti_fields`): the gradient or velocity as one 3-component
    vector array (the active vectors, for ParaView's glyphs and stream tracer).
    ``domain``: physical coordinates, a (lo, hi) pair for every axis or one per axis (:mod:`.domain`):
    the image's origin and spacing are the domain's (the recipe keeps the lattice grid, and the field
    data ``pyperlin_domain`` the domain).
    """
    field = field_of(noise, len(checks.shape(shape)), derivatives, domain, grid=(shape, step))
    options = dict(channel=channel, overwrite=overwrite, derivatives=derivatives, components=len(field.names))
    check(path, shape, field.dtype, **options)
    shape, origin, step = field.noise.check_grid(shape, origin, step)
    field = field_of(fitted(noise, shape, origin, step), len(shape), derivatives, domain, grid=(shape, step))
    output, name = Path(path), _array_name(channel)
    with locks.hold(output):
        check(path, shape, field.dtype, **options)   # again, now that no one else writes
        remove_partial_files(output)
        values = np.empty(field.file_shape(shape), dtype=field.dtype)
        # a domain gives the image its own (positive) spacing; else a negative step is stored
        # with a positive spacing, the axis last sample first
        reversed_axes, image_origin, spacing = positive_spacing(shape, origin, step) if field.domain is None \
            else ((), *field.domain.spacing(shape))
        lead = 0 if field.components is None else 1
        filled = np.flip(values, axis=tuple(lead + a for a in reversed_axes)) if reversed_axes else values
        thickness = max(1, _SLAB_SAMPLES // max(1, int(np.prod(shape[1:])) * len(field.names)))
        regions = list(slabs(shape, 0, thickness))
        with progress_bar(len(regions), "slab", not progress, output.name) as bar:
            for region in regions:
                target = filled[region.slices] if field.components is None else filled[(slice(None), *region.slices)]
                target[...] = field.region(shape, region.slices, origin, step)
                bar.update(1)
        text = json.dumps(recipe(field.parameters(), shape, origin, step, field.domain), sort_keys=True)
        if field.components is None:
            image = _image(values, image_origin, spacing, name, text)
        else:
            image = _image(values[0], image_origin, spacing, None, text)
            name = add_component_arrays(image, field, values)
        if field.domain is not None:
            domain_text = vtkStringArray()
            domain_text.SetName(DOMAIN_FIELD)
            domain_text.InsertNextValue(json.dumps(field.domain.record(shape, step), sort_keys=True))
            image.GetFieldData().AddArray(domain_text)
        writer = vtkXMLImageDataWriter()
        writer.SetInputData(image)
        writer.SetDataModeToAppended()
        writer.EncodeAppendedDataOff()
        writer.SetHeaderTypeToUInt64()
        writer.SetCompressorTypeToZLib()
        with atomic_path(output) as temporary:
            writer.SetFileName(str(temporary))
            if writer.Write() != 1:
                raise OSError(f"VTK could not write {output} (error code {writer.GetErrorCode()})")
    found = ValueRange()
    found.update(values)
    dims = "x".join(map(str, shape))
    flipped = "" if not reversed_axes else (
        f", {'/'.join('xyz'[len(shape) - 1 - a] for a in sorted(reversed_axes, reverse=True))} stored last sample "
        "first with a positive spacing, the step being negative")
    return Written(f"{output} (VTK image data {dims} {np.dtype(field.dtype).name}, array{'s' if field.components else ''} "
                   f"{name if field.components else repr(name)}, {field.describe()}{flipped})", output.stat().st_size,
                   int(np.prod(shape)), found)


def positive_spacing(shape, origin, step) -> tuple[tuple[int, ...], tuple[float, ...], tuple[float, ...]]:
    """Where ``step`` (x first) is negative on some axes: those axes (as numpy axes of ``shape``) and
    the image's origin and spacing that place the same samples with a positive spacing.

    VTK image data has positive spacing (ParaView's filters, slicing and its axes assume it), so
    an axis of step ``s < 0`` is stored from its last sample to its first: spacing ``-s``, origin
    ``o + (n - 1) s``, the point at image index ``i`` being sample ``n - 1 - i``, at ``o + (n - 1 - i) s``.
    """
    dim = len(shape)
    image_origin, spacing, reversed_axes = list(origin), list(step), []
    for k, (o, s) in enumerate(zip(origin, step)):
        if s < 0:
            n = shape[dim - 1 - k]
            image_origin[k], spacing[k] = o + (n - 1) * s, -s
            reversed_axes.append(dim - 1 - k)
    return tuple(reversed_axes), tuple(image_origin), tuple(spacing)
