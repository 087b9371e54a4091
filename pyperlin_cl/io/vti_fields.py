"""A field's components as VTK point data arrays, named so that ParaView filters find them.

The value is the array ``value`` (the active scalars); the gradient (``gradient``) or the
curl field's velocity (``velocity``) is one 3-component array (the active vectors), so
ParaView's Glyph and Stream Tracer filters use it as it is: a 2D field's vectors get z = 0
(VTK vectors have three components), a 1D gradient is the scalar array ``dx``. The Hessian's
entries are scalar arrays named by component (``dxx``, ``dyy``, ``dzz``, ``dxy``, ``dxz``,
``dyz``). The field data ``pyperlin_components`` lists the component names in order and
``pyperlin_units`` says they are per lattice unit.
"""

from __future__ import annotations

import json

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkStringArray

from ..field import Field
from .channels import vector_component

__all__ = ["add_component_arrays", "COMPONENTS_FIELD", "UNITS_FIELD", "LAYOUT_FIELD", "VECTOR_ARRAYS"]

#: Field data string arrays: the component names (one text, space-separated), and their units.
COMPONENTS_FIELD = "pyperlin_components"
UNITS_FIELD = "pyperlin_units"
#: Field data string array: a curl output's layout (JSON: quantity, layout, positions), when it has one.
LAYOUT_FIELD = "pyperlin_layout"
#: The vector arrays' names (dx, vx, psix: :func:`~.channels.vector_component`).
VECTOR_ARRAYS = ("gradient", "velocity", "potential")


def _text_array(name: str, text: str) -> vtkStringArray:
    array = vtkStringArray()
    array.SetName(name)
    array.InsertNextValue(text)
    return array


def add_component_arrays(image, field: Field, values: np.ndarray) -> str:
    """Add the components of ``values`` ((C,) + grid shape, C order) to ``image``'s point data;
    returns the array names, comma-separated, for the summary."""
    data = image.GetPointData()
    names = list(field.names)
    vector = [i for i, name in enumerate(names) if vector_component(name) is not None]
    added = []
    if "value" in names:
        array = numpy_to_vtk(values[names.index("value")].reshape(-1), deep=True)
        array.SetName("value")
        data.AddArray(array)
        data.SetActiveScalars("value")
        added.append("value")
    if len(vector) >= 2:
        count = values[0].size
        interleaved = np.zeros((count, 3), dtype=values.dtype)
        for column, index in enumerate(vector):
            interleaved[:, column] = values[index].reshape(-1)
        array = numpy_to_vtk(interleaved, deep=True)
        name = vector_component(names[vector[0]])[0]
        array.SetName(name)
        data.AddArray(array)
        data.SetActiveVectors(name)
        added.append(f"{name} (3 components)")
        vector_set = set(vector)
    else:
        vector_set = set()
    for index, name in enumerate(names):
        if name == "value" or index in vector_set:
            continue
        array = numpy_to_vtk(values[index].reshape(-1), deep=True)
        array.SetName(name)
        data.AddArray(array)
        added.append(name)
    image.GetFieldData().AddArray(_text_array(COMPONENTS_FIELD, " ".join(names)))
    image.GetFieldData().AddArray(_text_array(UNITS_FIELD, field.parameters()["units"]))
    if field.layout is not None:
        image.GetFieldData().AddArray(_text_array(LAYOUT_FIELD, json.dumps(field.layout, sort_keys=True)))
    return ", ".join(added)
