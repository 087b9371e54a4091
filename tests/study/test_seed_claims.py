"""The seed document's claims, measured on the kernels.

1. Fade (1.1) 3t^2 - 2t^3 has second derivative 6 - 12t, non-zero at t = 0 and 1, so noise
   built with it has second-derivative discontinuities on the cell faces; fade (1.2)
   6t^5 - 15t^4 + 10t^3 removes them.
2. Noise is exactly 0 at lattice points (every corner term vanishes there) -- see test_grid.
3. Values stay within the bound of reference.bound -- see test_kernels.
"""

import numpy as np
import pytest

import pyperlin_cl as pn

FACES = np.arange(1, 41)  # x = 1..40: the line crosses 40 cell faces


def second_derivative_jumps(noise: pn.Noise, dim: int, h: float) -> np.ndarray:
    """|f''(face+) - f''(face-)| from one-sided second differences 2h either side of each face."""
    offsets = np.array([-3, -2, -1, 1, 2, 3]) * h
    xs = (FACES[:, None] + offsets[None, :]).ravel()
    points = np.full((xs.size, dim), 0.37)
    points[:, 0] = xs
    f = noise.at(points).reshape(len(FACES), 6)
    left = (f[:, 2] - 2 * f[:, 1] + f[:, 0]) / h**2
    right = (f[:, 5] - 2 * f[:, 4] + f[:, 3]) / h**2
    return np.abs(right - left)


@pytest.mark.parametrize("gradients", ["random", "edges"])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_cubic_fade_creases_and_quintic_fade_is_smooth(queue, fp64, gradients, dim):
    if not fp64:
        pytest.fail("finite differences need float64: select a device with fp64 via PYOPENCL_CTX")
    h = 2.0**-16  # a power of two: face + m h is exact, so only the noise itself is differenced
    cubic = pn.Noise(pn.Variant("cubic", gradients), dtype="float64", device=queue)
    quintic = pn.Noise(pn.Variant("quintic", gradients), dtype="float64", device=queue)
    cubic_jumps = second_derivative_jumps(cubic, dim, h)
    quintic_jumps = second_derivative_jumps(quintic, dim, h)

    # Cubic: a real jump of order 1 (6 (b - a) on each side of the face), whatever h is.
    assert np.median(cubic_jumps) > 1.0
    np.testing.assert_allclose(second_derivative_jumps(cubic, dim, h / 2), cubic_jumps, rtol=0.05, atol=1e-2)
    # Quintic: only the finite-difference error ~4 h |f'''| (f''' does jump), which halves with h.
    assert quintic_jumps.max() < 5e-3
    ratio = np.median(second_derivative_jumps(quintic, dim, h / 2)) / np.median(quintic_jumps)
    assert ratio == pytest.approx(0.5, abs=0.02)
