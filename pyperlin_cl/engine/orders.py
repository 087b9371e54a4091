"""An engine at another derivative order: the same tables, queue and event hooks, another program.

``Engine.at_order(k)`` (:mod:`.base`) returns a copy of the engine whose program is built with
``-D DERIVATIVES=k`` and the engine's macros for that order (:meth:`Engine.macros_for`; lazily, on
first use of that order; memoized per context and options like every program) and whose
``weights`` hold the octaves' derivative factors. Subclass state is copied as it is, so an
implementation's launch code runs unchanged at every order (reading ``derivatives`` where its
launch depends on it, as the runs engine's work-group size does): only its kernels have to
write the components.
"""

from __future__ import annotations

import copy
import threading
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from .points import PointSets
from .program import get_program

if TYPE_CHECKING:
    from .base import Engine, NoiseSpec

#: The derivative orders there are: 0 the value, 1 and the gradient, 2 and the Hessian.
DERIVATIVE_ORDERS = (0, 1, 2)


def fractal_weights(spec: "NoiseSpec", derivatives: int) -> np.ndarray:
    """The kernels' ``weights`` for derivative order ``derivatives``, in float64: per octave
    w_o = gain^o / sum(gain^k), then (order >= 1) w_o lacunarity^o, then (order 2) w_o lacunarity^(2o);
    then, for the ridged sum, its offset and ridge gain (RIDGE_OFFSET_INDEX and RIDGE_GAIN_INDEX
    of kernels/common.cl: after every per-octave entry) and, with derivatives, the frequencies
    lacunarity^(k o) for k = 1 to the order (RIDGE_FREQUENCY_INDEX: its chain rule needs them
    apart from the weights)."""
    gains = np.array([spec.gain**o for o in range(spec.octaves)], dtype=np.float64)
    weights = gains / gains.sum()
    frequencies = np.array([spec.lacunarity**o for o in range(spec.octaves)], dtype=np.float64)
    ridge = []
    if spec.ridge is not None:
        ridge = [np.array(spec.ridge, dtype=np.float64)] + [frequencies**k for k in range(1, derivatives + 1)]
    return np.concatenate([weights * frequencies**k for k in range(derivatives + 1)] + ridge)


class EventHooks:
    """The open :meth:`Engine.record_events` lists, shared by an engine and its derivative orders."""

    def __init__(self) -> None:
        # replaced (never changed) under the lock, so launches read it without locking
        self.recorders: tuple[list, ...] = ()
        self.lock = threading.Lock()


def at_derivative_order(engine: "Engine", derivatives: int) -> "Engine":
    """A copy of ``engine`` (at order 0) computing ``derivatives`` per sample (see the module docstring)."""
    ordered = copy.copy(engine)
    ordered.derivatives = derivatives
    options = replace(engine.options, derivatives=derivatives, macros=engine.macros_for(derivatives))
    ordered.program = get_program(engine.context, options,
                                  engine.kernels("grid1_split" in engine.program.kernels))
    ordered.options = options
    ordered._program4 = None  # the 4D program of this order, built on its first 4D call
    ordered.weights = engine.upload(fractal_weights(engine.spec, derivatives).astype(engine.dtype))
    ordered.point_sets = PointSets(ordered)
    return ordered
