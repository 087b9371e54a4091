"""Reference values and tolerances shared by the reliability tests.

Expected values always come from :mod:`pyperlin_cl.reference` (the pure-Python spec).
Tolerances: the kernels compute in the requested dtype from fractions rounded to it, the
reference in float64 from exact fractions. Measured worst cases on PoCL over 2,400 random
points (all variants, 1-3D, 3 octaves): 4.4e-7 in float32 and 6.1e-16 in float64, for
gradients of length <= sqrt(2); the tolerances below leave a margin of about 4x and scale
with the noise bound (user gradient tables may be longer).
"""

from __future__ import annotations

import numpy as np

from pyperlin_cl import reference

TOLERANCE = {"float32": 2e-6, "float64": 2e-15}


def fractal_params(noise) -> dict:
    return dict(octaves=noise.octaves, lacunarity=noise.lacunarity, gain=noise.gain,
                mode=noise.fractal, period=noise.period)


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


def tolerance(noise, dim: int) -> float:
    """Absolute tolerance of ``noise`` against the reference in ``dim`` dimensions."""
    scale = max(1.0, reference.bound(noise.variant, noise.tables, dim))
    return TOLERANCE[noise.dtype.name] * scale
