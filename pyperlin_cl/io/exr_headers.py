"""The recipe EXR headers carry: what regenerates a slice, and a checksum of its pixels.

Every header records, under the ``pyperlin:`` prefix, the noise parameters (variant, fade,
gradients, tables, seed, octaves, lacunarity, gain, fractal, period, and ``remap`` "lo hi" for
remapped values; offset and ridgeGain for the ridged sum), the grid (shape,
origin, step), the slice (axis, index, world coordinate, the world position of pixel
(0, 0)), the package version, and ``pyperlin:parameters``, a JSON text holding the exact
values (EXR float attributes are 32-bit) that :func:`noise_from_header` rebuilds the Noise
from. ``pyperlin:dtype`` is the stored pixel type (``float16`` for half-float files) and
``pyperlin:sourceDtype`` the type the noise was computed in. A grid given a domain
(:mod:`.domain`) adds ``pyperlin:domainOrigin``, ``domainSpacing``, ``domainBounds`` and the
slice's ``sliceDomainCoordinate``, and the domain to the recipe. Where the compression gives back the pixels written (:data:`~.exr_files.LOSSY` tells
which do not), ``pyperlin:pixelsCrc32`` holds the CRC-32 of the pixels, so that damage is
told from a frame that only looks complete.
"""

from __future__ import annotations

import json
import zlib
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

from .. import __version__
from ..noise import Noise
from .exr_files import LOSSY, PREFIX, ExrPart, SliceFormat
from .slices import slice_coordinate, slice_origin

if TYPE_CHECKING:
    from .domain import Domain

__all__ = ["recipe", "slice_attributes", "domain_attributes", "read_recipe", "noise_from_header", "pixels_checksum", "with_checksum",
           "with_pixel_attributes"]


def _exr_text(value) -> str:
    return "none" if value is None else " ".join(map(str, value)) if isinstance(value, (list, tuple)) else str(value)


def recipe(parameters: Mapping, shape: Sequence[int], origin: Sequence[float], step: Sequence[float],
           domain: "Domain | None" = None) -> dict:
    """The JSON-ready description of a grid: noise parameters plus shape, origin and step (x, y, z),
    and the ``domain`` (:meth:`.domain.Domain.record`) where one is given."""
    found = {"noise": dict(parameters), "shape": list(shape), "origin": list(origin), "step": list(step),
             "version": __version__}
    if domain is not None:
        found["domain"] = domain.record(shape, step)
    return found


def domain_attributes(domain: "Domain | None", shape: Sequence[int], axis: str, index: int) -> dict:
    """The header attributes of a domain (none without one): ``domainOrigin`` and ``domainSpacing``
    (x, y[, z]), ``domainBounds`` (JSON) and the slice's ``sliceDomainCoordinate``."""
    if domain is None:
        return {}
    origin, spacing = domain.spacing(shape)
    attributes = {"domainOrigin": _vector(origin), "domainSpacing": _vector(spacing),
                  "domainBounds": json.dumps([list(b) for b in domain.bounds])}
    xyz = "xyzw".index(axis)
    if xyz < len(origin):
        attributes["sliceDomainCoordinate"] = float(origin[xyz] + index * spacing[xyz])
    return {PREFIX + key: value for key, value in attributes.items()}


def _vector(values):
    values = [float(v) for v in values]
    return np.array(values, dtype=np.float64) if len(values) in (2, 3) else values[0]


def slice_attributes(parameters: Mapping, shape: Sequence[int], origin: Sequence[float],
                     step: Sequence[float], axis: str, index: int, frame: int | None,
                     domain: "Domain | None" = None) -> dict:
    """The ``pyperlin:`` header attributes of slice ``index`` along ``axis`` (and of the ``domain``)."""
    vector = _vector

    attributes = {
        "version": __version__,
        "variant": parameters["variant"], "fade": parameters["fade"], "gradients": parameters["gradients_set"],
        "tables": parameters["tables"], "seed": _exr_text(parameters["seed"]),
        "octaves": int(parameters["octaves"]), "lacunarity": float(parameters["lacunarity"]),
        "gain": float(parameters["gain"]), "fractal": parameters["fractal"],
        "period": _exr_text(parameters["period"]), "dtype": parameters["dtype"],
        "shape": _exr_text(list(shape)), "origin": vector(origin), "step": vector(step),
        "sliceAxis": axis, "sliceIndex": int(index),
        "sliceCoordinate": float(slice_coordinate(origin, step, axis, index)),
        "sliceOrigin": vector(slice_origin(origin, step, axis, index)),
        "parameters": json.dumps(recipe(parameters, shape, origin, step, domain), sort_keys=True),
    }
    if "offset" in parameters:      # the ridged multifractal's constants
        attributes["offset"], attributes["ridgeGain"] = float(parameters["offset"]), float(parameters["ridge_gain"])
    if parameters.get("remap") is not None:
        attributes.update(remap_attributes(parameters, len(shape)))
    if frame is not None:
        attributes["frame"] = int(frame)
    return {**{PREFIX + key: value for key, value in attributes.items()}, **domain_attributes(domain, shape, axis, index)}


def remap_attributes(parameters: Mapping, dim: int) -> dict:
    """The header attributes of the remap (:mod:`pyperlin_cl.remap`) in ``parameters``: ``remap``
    "lo hi" (the range), ``remapMap`` (bound, fit or sd), ``remapSource`` "a b" (the interval of
    noise values sent onto the range, exact decimal text), ``remapScale``, ``remapOffset`` and
    ``remapInverse`` (``v = (r - offset) / scale``, which gives the signed noise back), and for
    sd ``remapK``, ``remapMean``, ``remapSd``."""
    from ..remap import Remap, coefficients, source_interval

    remap = Remap.parse(parameters["remap"])
    if remap.map != "bound" and remap.source is None:       # not resolved for a grid (writers resolve)
        return {"remap": _exr_text(remap.as_list()), "remapMap": remap.map}
    noise = _MapOf(parameters, remap)
    scale, offset = coefficients(noise, dim)
    a, b = source_interval(noise, dim)
    found = {"remap": _exr_text(remap.as_list()), "remapMap": remap.map, "remapSource": f"{a!r} {b!r}",
             "remapScale": repr(scale), "remapOffset": repr(offset), "remapInverse": f"v = (r - {offset!r}) / {scale!r}"}
    if remap.map == "sd":
        found.update(remapK=float(remap.k), remapMean=repr(remap.mean), remapSd=repr(remap.sd))
    return found


class _MapOf:
    """What :func:`pyperlin_cl.remap.coefficients` reads of a noise, from its parameters (no device)."""

    def __init__(self, parameters: Mapping, remap) -> None:
        from ..tables import noise_tables
        from ..variants import Variant

        self.remap = remap
        self.variant = Variant(parameters["fade"], parameters["gradients_set"])
        gradients = None
        if "gradient_tables" in parameters and parameters["gradients_set"] == "random":
            gradients = {int(k): v for k, v in parameters["gradient_tables"].items()}
        self.tables = noise_tables(self.variant, parameters.get("seed"), parameters.get("perm"), gradients)
        self.fractal, self.octaves, self.gain = parameters["fractal"], parameters["octaves"], parameters["gain"]
        self.ridge = (parameters.get("offset"), parameters.get("ridge_gain"))
        self.dtype = np.dtype(parameters["dtype"])


def read_recipe(part: ExrPart) -> dict | None:
    """The ``pyperlin:parameters`` recipe of a part, or None when the file was not written by this package."""
    text = part.attribute("parameters")
    if text is None:
        return None
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        raise ValueError(f"EXR part {part.name!r}: the {PREFIX}parameters attribute is not valid JSON") from None


def pixels_checksum(pixels: np.ndarray) -> str:
    """The ``pyperlin:pixelsCrc32`` text of an image's pixels: CRC-32 of their bytes, 8 hex digits."""
    return f"{zlib.crc32(np.ascontiguousarray(pixels).view(np.uint8)) & 0xFFFFFFFF:08x}"


def noise_from_header(part: ExrPart, device=None) -> Noise:
    """The Noise that produced ``part``, rebuilt from its recipe."""
    found = read_recipe(part)
    if found is None:
        raise ValueError(f"EXR part {part.name!r} has no {PREFIX}parameters attribute")
    if "curl" in found["noise"]:
        raise ValueError(f"EXR part {part.name!r} holds curl noise, which several Noise objects make: "
                         "rebuild it with pyperlin_cl.rebuild.field_from_exr")
    return Noise.from_parameters(found["noise"], device=device)


def with_pixel_attributes(attributes: Mapping, pixels: np.ndarray, fmt: SliceFormat) -> dict:
    """``attributes`` completed with what depends on the stored pixels.

    ``pyperlin:dtype`` becomes the stored pixel type (``float16`` for ``half=True``, else
    ``float32``), ``pyperlin:sourceDtype`` keeps the type the noise was computed in, and
    ``pyperlin:pixelsCrc32`` is added where ``fmt``'s compression gives back the pixels written.
    """
    completed = {**attributes}
    source = completed.get(PREFIX + "dtype")
    completed[PREFIX + "dtype"] = fmt.pixel_dtype.name
    if source is not None:
        completed[PREFIX + "sourceDtype"] = source
    if fmt.compression not in LOSSY[fmt.pixel_dtype.name]:
        completed[PREFIX + "pixelsCrc32"] = pixels_checksum(pixels)
    return completed


#: The name the writers call: :func:`with_pixel_attributes` (the checksum among them).
with_checksum = with_pixel_attributes
