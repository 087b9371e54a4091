"""What a Zarr store of noise holds, and where: a group that xarray, napari and OME-Zarr readers open.

A store written by :func:`~.zarr.to_zarr` is a Zarr v3 group::

    vol.zarr/zarr.json      group: OME-NGFF 0.5 "ome" metadata (2D and 3D grids), consolidated metadata
    vol.zarr/noise/         the samples, C order, dimension names ("z",) "y", "x"; attribute "pyperlin_cl"
    vol.zarr/x, y, z        coordinate arrays: the coordinate of every sample along each axis
    vol.zarr/component      of a field of several components: their names (vx, vy, vz; value, dx, ...)

The data array is named by its field (:data:`FIELD_ARRAYS`): ``noise`` (the value), ``gradient``
(derivatives=1: value and gradient), ``hessian`` (derivatives=2), ``velocity`` (curl noise, at
the grid points or staggered) or ``potential`` (a curl field's vector potential); its leading
``component`` axis has the coordinate ``component``, so ``ds.velocity.sel(component="vx")``
works. ``xarray.open_zarr`` (its default: consolidated metadata, which every write refreshes
after each change of the attributes) gives a Dataset whose variable has the coordinates x, y, z:
the lattice coordinates ``origin + i * step`` in float64, the sum the kernels form, or, with a
``domain``, the domain's coordinates (:mod:`.domain`). OME-Zarr readers (``ome-zarr``,
napari's plugin) find one scale level with the grid's spacing as its scale and its origin as
its translation. Stores written before this layout (one bare array at the root) are still read
by :func:`open_noise_array`; they cannot be resumed. Stores of earlier versions whose field
array is named ``noise`` are read and resumed under that name.

:class:`StoreTarget` is where a write goes: a local folder (locked, cleaned of temporary
files) or any zarr store object (``zarr.storage.LocalStore``, ``FsspecStore``, ``MemoryStore``).
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

try:
    import zarr
    import zarr.storage
    from zarr.abc.store import Store
    from zarr.core.buffer import default_buffer_prototype
    from zarr.core.sync import sync
except ImportError as error:  # pragma: no cover - exercised only without the extra
    raise ImportError(f"pyperlin_cl.io.zarr needs dask and zarr ({error}): "
                      "pip install 'pyperlin-cl[scale]'") from error

if TYPE_CHECKING:
    from .chunk_source import GridSpec
    from .domain import Domain

__all__ = ["StoreTarget", "open_noise_array", "noise_array_of", "data_array_name", "create_layout",
           "write_coordinates", "consolidate", "coordinates", "ome_metadata", "DATA_ARRAY", "FIELD_ARRAYS",
           "AXIS_NAMES", "COMPONENT_AXIS", "OME_VERSION", "COORDINATE_UNITS"]

#: The name of the value's array in the store's group (the variable xarray shows).
DATA_ARRAY = "noise"
#: Every name a field's array takes (:attr:`pyperlin_cl.field.Field.variable`), the value's first.
FIELD_ARRAYS = ("noise", "gradient", "hessian", "velocity", "potential")
#: Dimension names of a 3D grid's axes, C order; a 2D grid has the last two, a 1D grid "x".
AXIS_NAMES = ("w", "z", "y", "x")
#: The dimension name of the leading axis of a store of several components (derivatives, curl noise).
COMPONENT_AXIS = "component"
#: The OME-NGFF version the group metadata follows (the one for Zarr v3).
OME_VERSION = "0.5"
#: What the coordinates count: lattice cells (the noise has one gradient per integer point).
COORDINATE_UNITS = "lattice cells"
#: Coordinates are written this many values at a time (bounded memory for long axes).
_COORDINATE_BLOCK = 2**22


@dataclass(frozen=True)
class StoreTarget:
    """Where a write goes: ``store`` is what zarr opens (a path text or a zarr store object);
    ``folder`` is the local folder (None for stores that are not local folders)."""

    store: Any
    folder: Path | None
    label: str

    @classmethod
    def of(cls, store) -> "StoreTarget":
        """The target of ``store``: a path (str or os.PathLike) or a zarr store object."""
        if isinstance(store, (str, os.PathLike)):
            folder = Path(store).absolute()
            return cls(str(folder), folder, str(folder))
        if isinstance(store, zarr.storage.LocalStore):
            folder = Path(store.root).absolute()
            return cls(store, folder, str(folder))
        if isinstance(store, Store):
            return cls(store, None, f"{type(store).__name__} {store}")
        raise TypeError(f"store must be a path to a folder (.zarr) or a zarr store object "
                        f"(zarr.storage.LocalStore, FsspecStore, MemoryStore ...), got {type(store).__name__}")

    def _zarr_store(self) -> "Store":
        return self.store if isinstance(self.store, Store) else zarr.storage.LocalStore(self.store)

    def exists(self, key: str) -> bool:
        """Whether the store holds ``key`` (a chunk key or a metadata document)."""
        if self.folder is not None:
            return (self.folder / key).is_file()
        return bool(sync(self._zarr_store().exists(key)))

    def is_empty(self) -> bool:
        """Nothing there yet (a missing or empty folder, an empty store)."""
        if self.folder is not None:
            return not self.folder.exists() or (self.folder.is_dir() and not any(self.folder.iterdir()))
        return bool(sync(self._zarr_store().is_empty("")))

    def node_type(self, key: str = "") -> str | None:
        """"group" or "array" for the Zarr node at ``key`` (the root by default), None when there is none."""
        name = f"{key}/zarr.json" if key else "zarr.json"
        try:
            if self.folder is not None:
                text = (self.folder / name).read_text()
            else:
                found = sync(self._zarr_store().get(name, prototype=default_buffer_prototype()))
                if found is None:
                    return None
                text = found.to_bytes().decode()
            return json.loads(text).get("node_type")
        except (OSError, ValueError, AttributeError):
            return None

    def stored_bytes(self) -> int:
        """Bytes the store takes now."""
        if self.folder is not None:
            return sum(p.stat().st_size for p in self.folder.rglob("*") if p.is_file())
        return int(sync(self._zarr_store().getsize_prefix("")))


def noise_array_of(node: "zarr.Group | zarr.Array") -> "zarr.Array":
    """The samples' array of an opened store: its field's array (:data:`FIELD_ARRAYS`), or the store
    itself when it is a bare array (the layout of earlier versions)."""
    if isinstance(node, zarr.Array):
        return node
    if isinstance(node, zarr.Group):
        for name in FIELD_ARRAYS:
            found = node.get(name)
            if isinstance(found, zarr.Array):
                return found
        raise ValueError(f"the Zarr group {node.store_path} has none of the arrays {', '.join(FIELD_ARRAYS)}: not a "
                         "pyperlin-cl store")
    raise TypeError(f"expected a zarr group or array, got {type(node).__name__}")


def data_array_name(target: StoreTarget) -> str | None:
    """The name of the field's array in the group at ``target`` (None where there is none)."""
    for name in FIELD_ARRAYS:
        if target.node_type(name) == "array":
            return name
    return None


def open_noise_array(store, mode: str = "r") -> "zarr.Array":
    """The samples' array of the store at ``store`` (a path or a zarr store object), in either layout:
    the group of this version (its field's array) or the bare array of earlier versions. The
    metadata is read from each node, not the consolidated copy."""
    target = StoreTarget.of(store)
    kind = target.node_type()
    if kind is None:
        raise FileNotFoundError(f"{target.label} is not a Zarr store (no zarr.json)")
    if kind == "array":
        return zarr.open_array(store=target.store, mode=mode)
    return noise_array_of(zarr.open_group(store=target.store, mode=mode, use_consolidated=False))


def consolidate(target: StoreTarget) -> None:
    """Write the group's consolidated metadata (zarr-python's, inline in the root ``zarr.json``), so that
    ``xarray.open_zarr`` opens the store at once and without a warning. Called after each change of
    the attributes, so the copy says what the nodes say. zarr-python warns that consolidated metadata
    is not yet in the Zarr v3 specification; the store stays readable without it (each node keeps its
    own metadata), so that warning is not passed on."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Consolidated metadata is currently not part")
        zarr.consolidate_metadata(target.store)


def coordinates(grid: "GridSpec", axis: int, start: int = 0, stop: int | None = None,
                domain: "Domain | None" = None) -> np.ndarray:
    """The coordinates of samples ``start:stop`` along C-order ``axis``: ``origin + i * step`` in float64,
    the sum the kernels form for sample ``i`` (lattice units), or the ``domain``'s."""
    if domain is not None:
        return domain.coordinates(grid.shape, axis, start, stop)
    dim = len(grid.shape)
    stop = grid.shape[axis] if stop is None else stop
    xyz = dim - 1 - axis
    return grid.origin[xyz] + np.arange(start, stop, dtype=np.float64) * grid.step[xyz]


def ome_metadata(grid: "GridSpec", components: int = 0, name: str = DATA_ARRAY,
                 spacing: "tuple[tuple[float, ...], tuple[float, ...]] | None" = None) -> dict | None:
    """The OME-NGFF 0.5 ``ome`` group attribute of a 2D to 4D grid (one scale level: the grid's step
    as scale, its origin as translation; axes of type space, and w, the time axis of 4D noise, of type
    time, which NGFF places first as w is); None for 1D (NGFF needs 2 to 5 axes).
    ``components``: the leading component axis is NGFF's channel axis (``c``, scale 1, translation 0),
    which NGFF places before the space axes, as the array does. ``name``: the data array's;
    ``spacing``: (origin, step) in x, y, z order to give instead of the grid's (a domain's)."""
    dim = len(grid.shape)
    if dim < 2:
        return None
    names = AXIS_NAMES[-dim:]
    origin, step = spacing if spacing is not None else (grid.origin, grid.step)
    scale = [float(step[dim - 1 - a]) for a in range(dim)]
    translation = [float(origin[dim - 1 - a]) for a in range(dim)]
    axes = [{"name": name, "type": "time" if name == "w" else "space"} for name in names]
    if components:
        axes, scale, translation = [{"name": "c", "type": "channel"}, *axes], [1.0, *scale], [0.0, *translation]
    return {"version": OME_VERSION, "multiscales": [{
        "name": name,
        "axes": axes,
        "datasets": [{"path": name, "coordinateTransformations": [
            {"type": "scale", "scale": scale}, {"type": "translation", "translation": translation}]}],
    }]}


def create_layout(target: StoreTarget, grid: "GridSpec", chunks: tuple[int, ...], dtype: np.dtype,
                  codecs: tuple, attributes: dict, overwrite: bool, components: tuple[str, ...] = (),
                  name: str = DATA_ARRAY, domain: "Domain | None" = None, units: str = "per lattice unit"
                  ) -> "zarr.Array":
    """A new group at ``target`` with the (empty) samples' array ``name`` and the coordinate arrays,
    written. ``components``: their names; the array gets a leading ``component`` axis, one component
    a chunk, the attribute ``components`` listing them, and the coordinate array ``component``
    holding them. ``domain``: the coordinate arrays hold its coordinates (else lattice ones)."""
    dim = len(grid.shape)
    ome = ome_metadata(grid, len(components), name, None if domain is None else domain.spacing(grid.shape))
    group = zarr.create_group(store=target.store, overwrite=overwrite, attributes={} if ome is None else {"ome": ome})
    leading = ((len(components),), (1,), (COMPONENT_AXIS,)) if components else ((), (), ())
    described = {"components": list(components), "units": units} if components else {}
    array = group.create_array(name, shape=(*leading[0], *grid.shape), chunks=(*leading[1], *chunks),
                               dtype=dtype, compressors=codecs, fill_value=np.nan,
                               dimension_names=(*leading[2], *AXIS_NAMES[-dim:]),
                               attributes={"pyperlin_cl": attributes, **described})
    unit, what = (COORDINATE_UNITS, "lattice coordinate") if domain is None else ("domain units", "domain coordinate")
    for axis, axis_name in enumerate(AXIS_NAMES[-dim:]):
        group.create_array(axis_name, shape=(grid.shape[axis],),
                           chunks=(min(grid.shape[axis], _COORDINATE_BLOCK),), dtype=np.float64, fill_value=np.nan,
                           dimension_names=(axis_name,),
                           attributes={"units": unit, "long_name": f"{axis_name} ({what})"})
    if components:
        labels = group.create_array(COMPONENT_AXIS, shape=(len(components),), dtype=str,
                                    dimension_names=(COMPONENT_AXIS,), attributes={"long_name": "component"})
        labels[...] = np.array(components)
    write_coordinates(group, grid, domain)
    return array


def write_coordinates(group: "zarr.Group", grid: "GridSpec", domain: "Domain | None" = None) -> None:
    """Store the coordinate arrays' values (again, when resuming: cheap, and repairs a cut-off first write)."""
    dim = len(grid.shape)
    for axis, name in enumerate(AXIS_NAMES[-dim:]):
        coordinate = group[name]
        for start in range(0, grid.shape[axis], _COORDINATE_BLOCK):
            stop = min(grid.shape[axis], start + _COORDINATE_BLOCK)
            coordinate[start:stop] = coordinates(grid, axis, start, stop, domain)
