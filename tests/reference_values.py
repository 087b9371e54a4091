"""Reference values shared by the reliability tests.

Expected values always come from :mod:`pyperlin_cl.reference` (the pure-Python spec); how
close kernels must come to them is :mod:`pyperlin_cl.accuracy`.
"""

from __future__ import annotations

import numpy as np

from pyperlin_cl import reference

def fractal_params(noise) -> dict:
    params = dict(octaves=noise.octaves, lacunarity=noise.lacunarity, gain=noise.gain,
                  mode=noise.fractal, period=noise.period)
    if noise.ridge is not None:
        params["offset"], params["ridge_gain"] = noise.ridge
    return params


def reference_grid(noise, shape, origin, step) -> np.ndarray:
    """The reference grid for ``noise.grid(shape, origin, step)`` (origin/step per axis, x y z)."""
    dim = len(shape)
    origin = [origin] * dim if np.isscalar(origin) else list(origin)
    step = [step] * dim if np.isscalar(step) else list(step)
    values = reference.grid(shape, origin, step, noise.variant, noise.tables, **fractal_params(noise))
    return np.array(values, dtype=np.float64).reshape(shape)


def reference_points(noise, points) -> np.ndarray:
    """The reference values for ``noise.at(points)``."""
    params = fractal_params(noise)
    return np.array([reference.fractal([float(c) for c in p], noise.variant, noise.tables, **params)
                     for p in np.asarray(points, dtype=np.float64)], dtype=np.float64)
