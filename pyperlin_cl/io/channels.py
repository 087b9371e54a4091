"""How a field's component names become a file's channels and arrays.

A :class:`~pyperlin_cl.field.Field` names its components (``value``, ``dx``, ``dxy``, ``vz``,
``psix``: :meth:`Noise.components`); the writers store them as OpenEXR layer channels
(:func:`exr_channels`) or, the vector components, as the vectors they make up
(:func:`vector_component`: VTK's arrays, :mod:`.vti_fields`).
"""

from __future__ import annotations

from .formats import VECTOR_CHANNELS  # re-exported here

__all__ = ["exr_channels", "vector_component", "VECTOR_CHANNELS"]

_LAYER_OF = {"d": "gradient", "v": "velocity", "psi": "potential"}


def vector_component(name: str) -> tuple[str, str] | None:
    """The vector and axis of a vector component's name: ``dx`` -> ("gradient", "X"), ``vy`` ->
    ("velocity", "Y"), ``psiz`` -> ("potential", "Z"); None for anything else (value, dxx)."""
    prefix, axis = name[:-1], name[-1:]
    if prefix in _LAYER_OF and axis in "xyzw" and axis:
        return _LAYER_OF[prefix], axis.upper()
    return None


def exr_channels(names, vector_channels: str = "layers") -> tuple[str, ...]:
    """OpenEXR channel names for components ``names``: ``value``; ``gradient.X/Y/Z`` (4D: and
    ``gradient.W``); ``hessian.XX/YY/ZZ/XY/XZ/YZ`` (4D: and ``WW``, ``XW``, ``YW``, ``ZW``);
    ``velocity.X/Y/Z`` (vx, vy, vz); ``potential.X/Y/Z`` (psix, psiy, psiz). ``vector_channels="rgb"``
    puts a 3-component vector (the gradient, velocity or potential) into ``R``, ``G``, ``B`` instead
    (a 4D gradient has no fourth colour)."""
    if vector_channels not in VECTOR_CHANNELS:
        raise ValueError(f"vector_channels must be one of {', '.join(VECTOR_CHANNELS)}, got {vector_channels!r}")
    channels = []
    for name in names:
        if name == "value":
            channels.append("value")
        elif vector_component(name) is not None:                  # dx, vy, psiz: one vector component
            layer, letter = vector_component(name)
            axis = "XYZW".index(letter)
            if vector_channels == "rgb" and axis == 3:
                raise ValueError("vector_channels='rgb' puts a gradient's x, y, z into R, G, B; a 4D gradient has a "
                                 "fourth component (dw): use vector_channels='layers' (gradient.X/Y/Z/W)")
            channels.append("RGB"[axis] if vector_channels == "rgb" else f"{layer}.{letter}")
        elif len(name) == 3 and name[0] == "d":                   # dxx, dxy: a Hessian entry
            channels.append(f"hessian.{name[1:].upper()}")
        else:
            raise ValueError(f"no EXR channel for the component {name!r}")
    return tuple(channels)
