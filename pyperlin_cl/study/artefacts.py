"""Measuring the two artefacts Perlin's 2002 changes remove.

* Fade (1.1) ``3t^2 - 2t^3`` has a second derivative of +-6 at t = 0 and 1, so the noise's
  second derivative jumps at every cell face; fade (1.2) ``6t^5 - 15t^4 + 10t^3`` makes it
  continuous. :func:`second_derivative_jumps` measures the jumps along lines crossing faces
  with central finite differences whose stencils stay on one side of each face.
* The old random unit gradients clump (nearby gradients nearly agree), giving anomalously
  high values; the 16 edge gradients do not. :func:`value_statistics` measures the value
  distribution of a large sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import describe
from ..noise import Noise

#: Samples per cell along the measured lines (faces fall exactly on samples).
LINE_SAMPLES_PER_CELL = 256
#: Where the measured lines sit: y and z of line k are LINE_Y + k * LINE_Y_STEP and LINE_Z.
LINE_Y, LINE_Y_STEP, LINE_Z = 0.3125, 0.6171875, 0.6875


def measurement_dtype(noise_device) -> str:
    """float64 where the device has it (finite differences are then far below the effects)."""
    return "float64" if describe(noise_device).fp64 else "float32"


@dataclass(frozen=True)
class JumpMeasurement:
    """Second-derivative jumps at cell faces, against the same difference inside cells."""

    variant: str
    faces: int
    median_jump: float
    max_jump: float
    median_interior: float
    max_interior: float
    rms_second_derivative: float
    samples_per_cell: int

    @property
    def ratio(self) -> float:
        """Median jump at faces over the median change between the same stencils inside cells."""
        return self.median_jump / self.median_interior


def line_values(noise: Noise, cells: int, lines: int, samples_per_cell: int = LINE_SAMPLES_PER_CELL
                ) -> tuple[np.ndarray, np.ndarray, float]:
    """Noise along ``lines`` lines parallel to x (x from 0 to ``cells``), at y, z off the lattice.

    Returns (x coordinates, values of shape (lines, n), step).
    """
    step = 1.0 / samples_per_cell
    n = cells * samples_per_cell + 1
    values = noise.grid((1, lines, n), origin=(0.0, LINE_Y, LINE_Z), step=(step, LINE_Y_STEP, 1.0))[0]
    return np.arange(n) * step, values.astype(np.float64), step


def second_derivative(values: np.ndarray, step: float) -> np.ndarray:
    """Central second differences (f[i-1] - 2 f[i] + f[i+1]) / h^2 at samples 1..n-2 (last axis)."""
    return (values[..., :-2] - 2.0 * values[..., 1:-1] + values[..., 2:]) / (step * step)


def face_changes(noise: Noise, cells: int = 16, lines: int = 8, samples_per_cell: int = LINE_SAMPLES_PER_CELL
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Signed changes of d2/dx2 across the faces x = 1..cells-1, the same change inside cells, and d2/dx2.

    At a face on sample c, the left value is the difference centred at c - 1 (samples c-2..c)
    and the right one at c + 1 (samples c..c+2): neither stencil crosses the face, so each is
    the one-sided second derivative to O(h). Inside cells the same quantity, D[i+1] - D[i-1],
    is 2h f''' + O(h^2): the level a continuous second derivative shows.
    Returns (jumps of shape (lines, cells - 1), changes inside cells flattened, the differences).
    """
    _, values, step = line_values(noise, cells, lines, samples_per_cell)
    d2 = second_derivative(values, step)            # d2[..., j] is centred on sample j + 1
    change = d2[..., 2:] - d2[..., :-2]              # change[..., j] straddles sample j + 2
    centres = np.arange(change.shape[-1]) + 2
    at_face = centres % samples_per_cell == 0
    near_face = np.abs((centres + samples_per_cell // 2) % samples_per_cell - samples_per_cell // 2) <= 2
    return change[..., at_face], change[..., ~near_face].ravel(), d2


def second_derivative_jumps(noise: Noise, cells: int = 16, lines: int = 8,
                            samples_per_cell: int = LINE_SAMPLES_PER_CELL) -> JumpMeasurement:
    """Sizes of the jumps of d2/dx2 at cell faces along ``lines`` lines (see :func:`face_changes`)."""
    jumps, interior, d2 = face_changes(noise, cells, lines, samples_per_cell)
    jumps, interior = np.abs(jumps).ravel(), np.abs(interior)
    return JumpMeasurement(noise.variant.name, int(jumps.size), float(np.median(jumps)), float(np.max(jumps)),
                           float(np.median(interior)), float(np.max(interior)),
                           float(np.sqrt(np.mean(d2 * d2))), samples_per_cell)


@dataclass(frozen=True)
class ValueStatistics:
    """The value distribution of a noise over a large 3D sample."""

    variant: str
    samples: int
    minimum: float
    maximum: float
    std: float
    excess_kurtosis: float
    beyond_3_std: float
    histogram: np.ndarray
    edges: np.ndarray

    @property
    def extreme_over_std(self) -> float:
        return max(-self.minimum, self.maximum) / self.std


def value_sample(noise: Noise, size: int = 96, step: float = 0.3671875) -> np.ndarray:
    """3D noise on a ``size``^3 grid whose spacing is incommensurate with the lattice, flattened."""
    return noise.grid((size, size, size), origin=(0.1, 0.2, 0.3), step=step).astype(np.float64).ravel()


def value_statistics(noise: Noise, size: int = 96, bins: int = 81, limit: float = 1.0) -> ValueStatistics:
    """Extremes, spread, tails and a histogram over [-limit, limit] of :func:`value_sample`."""
    values = value_sample(noise, size)
    std = float(values.std())
    centred = values - values.mean()
    kurtosis = float(np.mean(centred**4) / np.mean(centred**2) ** 2 - 3.0)
    histogram, edges = np.histogram(values, bins=bins, range=(-limit, limit))
    return ValueStatistics(noise.variant.name, int(values.size), float(values.min()), float(values.max()), std,
                           kurtosis, float(np.mean(np.abs(centred) > 3 * std)), histogram, edges)
