"""What an engine at another derivative order needs: its weights and the event hooks it shares.

``Engine.at_order(k)`` (:mod:`.base`) returns an engine derived from the order-0 one
(``Engine.derived``) whose program is built with ``-D DERIVATIVES=k`` and the engine's macros
for that order (:meth:`Engine.macros_for`; lazily, on first use of that order; memoized per
context and options like every program) and whose ``weights`` hold the octaves' derivative
factors (:func:`fractal_weights`). The class's state is shared as it is, so an implementation's
launch code runs unchanged at every order (reading ``derivatives`` where its launch depends on
it, as the runs engine's work-group size does): only its kernels have to write the components.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .base import NoiseSpec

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
