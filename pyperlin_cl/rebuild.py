"""The noise or curl field behind a written file, rebuilt from the recipe the file carries.

Every writer records a recipe (:func:`pyperlin_cl.io.exr_headers.recipe`): the parameters of what
was computed, with the grid's shape, origin and step. For a plain or differentiated noise they
are :meth:`Noise.parameters` (plus ``derivatives`` and ``components``); for curl noise, every
potential's parameters under ``curl``. :func:`field_from_recipe` turns either back into objects
that compute the same bits again; :func:`field_from_exr` reads the recipe of an EXR part first.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from .curl import CurlNoise
from .curl_outputs import CurlOutput
from .engine.device import DeviceLike, resolve_queue
from .io.exr_files import PREFIX, ExrPart
from .io.exr_headers import read_recipe
from .noise import Noise

__all__ = ["RebuiltField", "field_from_recipe", "field_from_exr"]


@dataclass(frozen=True)
class RebuiltField:
    """What produced a file: ``source`` (a Noise or a CurlNoise), its ``derivatives`` order (0 for
    values; curl noise is a first-order field), and the grid's ``shape``/``origin``/``step``."""
    source: Noise | CurlNoise | CurlOutput
    derivatives: int
    shape: tuple[int, ...]
    origin: tuple[float, ...]
    step: tuple[float, ...]

    def grid(self):
        """The whole grid again, as it was written (component axis first for fields)."""
        if isinstance(self.source, (CurlNoise, CurlOutput)):
            return self.source.grid(self.shape, self.origin, self.step)
        return self.source.grid(self.shape, self.origin, self.step, derivatives=self.derivatives)


def field_from_recipe(recipe: Mapping, device: DeviceLike = None) -> RebuiltField:
    """The field of a recipe as the writers record it (``{"noise": ..., "shape": ..., ...}``)."""
    if not isinstance(recipe, Mapping) or "noise" not in recipe:
        raise ValueError("recipe must be a mapping with a 'noise' entry, as the writers record it")
    params = recipe["noise"]
    origin = tuple(float(o) for o in recipe["origin"])
    shape = tuple(int(n) for n in recipe["shape"])[-len(origin):]  # an .npy record counts the components too
    grid = (shape, origin, tuple(float(s) for s in recipe["step"]))
    if "curl" in params:
        queue = resolve_queue(device)  # CurlNoise wants its potentials on one queue
        potentials = [Noise.from_parameters(p, device=queue) for p in params["curl"]["potentials"]]
        curl = CurlNoise(potentials=potentials)
        output = params["curl"].get("output")
        if output is not None:              # a staggered velocity or the potential: CurlNoise.staggered / potential
            source = curl.staggered() if output["quantity"] == "velocity" else curl.potential(output["layout"])
            return RebuiltField(source, 1 if output["quantity"] == "velocity" else 0, *grid)
        return RebuiltField(curl, 1, *grid)
    return RebuiltField(Noise.from_parameters(params, device=device), int(params.get("derivatives", 0)), *grid)


def field_from_exr(part: ExrPart, device: DeviceLike = None) -> RebuiltField:
    """The field of an EXR part written by this package (values, derivatives or curl noise)."""
    found = read_recipe(part)
    if found is None:
        raise ValueError(f"EXR part {part.name!r} has no {PREFIX}parameters attribute")
    return field_from_recipe(found, device)
