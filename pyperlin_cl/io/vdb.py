"""OpenVDB ``.vdb`` volumes for Houdini and Blender, written through the ``xuvdb`` package.

A 3D grid becomes one dense float grid (``Tree_float_5_4_3``; float64 noise
``Tree_double_5_4_3``) named ``channel`` (default ``density``, the name Houdini's and Blender's
volume shaders read), every voxel active. VDB index ``(i, j, k)`` is ``(x, y, z)``: voxel
``(i, j, k)`` holds sample ``[k, j, i]`` of :meth:`Noise.grid`, bit for bit. The transform is
OpenVDB's scale-and-translate map: voxel size = ``step`` per axis, voxel ``(0, 0, 0)`` at
``origin`` (world units = lattice cells). A grid whose values are remapped onto a range with
``lo >= 0`` is classed a fog volume (a density); any other grid is of class "unknown".

The grid's metadata hold the recipe, as EXR headers do: ``pyperlin:parameters`` (the JSON of
noise parameters, shape, origin and step), ``pyperlin:version``, and the remap's attributes
(``pyperlin:remapMap``, ``remapSource``, ``remapScale``, ``remapOffset``, ``remapInverse``).

``xuvdb`` (``pip install 'pyperlin-cl[vdb]'``) writes the published OpenVDB stream format
(file version 224, active-mask compression) without an OpenVDB installation; the tests read the
files back with ``tinyvdb``, an independent reader. The volume is held in memory while it is
written (as the stream format needs), and the file appears under its name only complete.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
from pathlib import Path

import numpy as np

from .. import __version__, checks
from . import locks, space
from .atomic import atomic_path, check_writable, remove_partial_files
from .exr_headers import recipe, remap_attributes
from .summary import ValueRange, Written, human_bytes

__all__ = ["check", "write", "DEFAULT_GRID_NAME"]

#: The grid name volume shaders look for by default.
DEFAULT_GRID_NAME = "density"


def _xuvdb():
    """The xuvdb module, imported quietly (its kernel runtime prints a banner on import)."""
    os.environ.setdefault("QD_ENABLE_PYBUF", "0")        # keep sys.stdout as it is
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            import xuvdb
    except ImportError:
        raise ImportError(".vdb output needs the 'vdb' extra: pip install 'pyperlin-cl[vdb]'") from None
    return xuvdb


def check(path: "str | os.PathLike", shape, dtype="float32", *, channel: str | None = None, step=None,
          overwrite: bool = False) -> str:
    """The grid name :func:`write` uses, every argument checked before any noise is computed."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file name, got {type(path).__name__}")
    if not str(path).lower().endswith(".vdb"):
        raise ValueError(f"path must name a .vdb file, got {str(path)!r}")
    shape = checks.shape(shape)
    if len(shape) != 3:
        raise ValueError(f"a .vdb file holds 3D grids (nz, ny, nx), got the {len(shape)}D shape {shape}: write 4D "
                         "grids as .npy, .zarr or EXR (a file per time step)")
    checks.dtype(dtype)
    if step is not None and any(s <= 0 for s in checks.per_axis("step", step, 3)):
        raise ValueError(f"step must be positive on every axis for .vdb (its voxel size), got {step!r}")
    name = DEFAULT_GRID_NAME if channel is None else str(channel)
    if not name or "\x1e" in name:
        raise ValueError(f"channel must be a grid name (no U+001E), got {channel!r}")
    check_writable(Path(path), checks.boolean("overwrite", overwrite))
    need = 3 * int(np.prod(shape)) * np.dtype(dtype).itemsize      # the grid, its transpose, the stream
    available = space.available_memory()
    if available is not None and need > available:
        raise MemoryError(f"a .vdb of {shape} is held in memory while it is written (about {human_bytes(need)}), "
                          f"more than the {human_bytes(available)} available: write .zarr or .npy instead")
    _xuvdb()
    return name


def write(path: "str | os.PathLike", noise, shape, origin=0.0, step=checks.DEFAULT_STEP, *, channel: str | None = None,
          overwrite: bool = False, progress: bool = True) -> Written:
    """Write the 3D ``noise.grid(shape, origin, step)`` to the OpenVDB file ``path`` (see the module
    docstring for the layout, transform and metadata); ``channel``: the grid's name."""
    check(path, shape, noise.dtype, channel=channel, step=step, overwrite=overwrite)
    shape, origin, step = noise.check_grid(shape, origin, step)
    noise = noise.fitted(shape, origin, step)
    output = Path(path)
    xuvdb = _xuvdb()
    from xuvdb.tree import VdbGrid

    with locks.hold(output):
        name = check(path, shape, noise.dtype, channel=channel, step=step, overwrite=overwrite)
        remove_partial_files(output)
        values = noise.grid(shape, origin, step)
        found = ValueRange()
        found.update(values)
        parameters = noise.parameters()
        metadata = {"pyperlin:version": __version__,
                    "pyperlin:parameters": json.dumps(recipe(parameters, shape, origin, step), sort_keys=True)}
        if parameters.get("remap") is not None:
            metadata.update({"pyperlin:" + key: (value if isinstance(value, (str, float)) else str(value))
                             for key, value in remap_attributes(parameters, 3).items()})
        fog = noise.remap is not None and noise.remap.lo >= 0
        grid = VdbGrid.from_dense(np.ascontiguousarray(values.transpose(2, 1, 0)), voxel_size=tuple(step),
                                  origin_world=tuple(origin), background=0.0, name=name,
                                  grid_class="fog volume" if fog else "unknown",
                                  active=np.ones(tuple(reversed(shape)), dtype=bool))
        grid.metadata.update(metadata)
        with atomic_path(output) as temporary:
            xuvdb.write_vdb(str(temporary) + ".vdb", [grid])
            os.replace(str(temporary) + ".vdb", temporary)
    nz, ny, nx = shape
    return Written(f"{output} (OpenVDB grid {name!r}, {nx}x{ny}x{nz} voxels {noise.dtype.name}, "
                   f"{noise.variant.name})", output.stat().st_size, int(np.prod(shape)), found)
