"""The gradient claim of the seed document, measured on the tables: where the directions lie.

noise.c draws each gradient component uniformly in [-1, 1) and normalises the vector
without rejecting the points outside the unit ball, so a direction u is drawn with
probability proportional to the cube's volume along u. With v uniform in the cube
[-1, 1]^d (density 2^-d) and R(u) = 1 / max|u_i| the distance from the centre to the
cube's surface along u, the density of u on the unit sphere (per unit solid angle, or per
radian in 2D) is

    p(u) = 2^-d * integral_0^R(u) r^(d-1) dr = R(u)^d / (d 2^d) = 1 / (d 2^d max|u_i|^d)

(:func:`cube_recipe_density`): in 3D 1/24 along the axes, 3^1.5/24 along the diagonals,
i.e. 0.52x and 2.72x the uniform 1/(4 pi); in 2D 0.79x and 1.57x the uniform 1/(2 pi).

This module measures a 256-entry table against that and against a uniform set:

* :func:`direction_counts`: how many directions lie in cones of half-angle ``CONE_DEGREES``
  around the axes, the cube's edge midpoints and its diagonals, with the binomial
  expectation and spread of a uniform set and the recipe's analytic expectation;
* :func:`alignment_fractions`: how often the gradients of lattice neighbours (corners one
  cell apart along an axis, over the whole 256^d period of the hash) lie within a given
  angle of each other, against two independent uniform directions.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..tables import EDGE_GRADIENTS, TABLE_SIZE, SplitMix64

#: Half-angle of the cones around the axis, edge and diagonal directions. The closest two
#: classes (an edge midpoint and a diagonal) are 35.26 degrees apart, so cones up to 17.6
#: degrees are disjoint and every direction is counted at most once.
CONE_DEGREES = 15.0
#: Angles within which neighbouring gradients count as aligned.
ALIGNMENT_DEGREES = (15.0, 30.0)

Density = Callable[[np.ndarray], np.ndarray]


def _unit(vectors) -> np.ndarray:
    array = np.asarray(vectors, dtype=np.float64)
    return array / np.linalg.norm(array, axis=-1, keepdims=True)


def class_directions(dim: int) -> dict[str, np.ndarray]:
    """The unit directions of each class: axes, cube-edge midpoints (3D only) and diagonals."""
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    axes = np.concatenate([np.eye(dim), -np.eye(dim)])
    diagonals = np.array(list(itertools.product((-1.0, 1.0), repeat=dim)))
    classes = {"axes": axes}
    if dim == 3:
        classes["edges"] = np.array(sorted({v for v in itertools.product((-1.0, 0.0, 1.0), repeat=3)
                                            if sum(c != 0 for c in v) == 2}))
    classes["diagonals"] = diagonals
    return {name: _unit(v) for name, v in classes.items()}


def cap_fraction(degrees: float, dim: int) -> float:
    """The fraction of the sphere (3D) or circle (2D) within ``degrees`` of a direction.

    Also the probability that two independent uniform directions are within that angle.
    """
    alpha = math.radians(degrees)
    return (1.0 - math.cos(alpha)) / 2.0 if dim == 3 else alpha / math.pi


def uniform_density(directions: np.ndarray) -> np.ndarray:
    """The uniform density on the unit sphere (1/(4 pi)) or circle (1/(2 pi))."""
    dim = np.shape(directions)[-1]
    return np.full(np.shape(directions)[:-1], 1.0 / (4.0 * math.pi) if dim == 3 else 1.0 / (2.0 * math.pi))


def cube_recipe_density(directions: np.ndarray) -> np.ndarray:
    """The density of noise.c's directions (cube draw, normalised): 1 / (d 2^d max|u_i|^d).

    Per unit solid angle in 3D, per radian in 2D; ``directions`` are unit vectors (..., d).
    """
    directions = np.asarray(directions, dtype=np.float64)
    dim = directions.shape[-1]
    return 1.0 / (dim * 2.0**dim * np.max(np.abs(directions), axis=-1) ** dim)


def _cap_quadrature(centre: np.ndarray, degrees: float, points: int) -> tuple[np.ndarray, np.ndarray]:
    """Midpoint-rule nodes and weights over the cap (arc in 2D) of ``degrees`` around ``centre``."""
    alpha = math.radians(degrees)
    if centre.size == 2:
        angles = (np.arange(2 * points) + 0.5) / (2 * points) * 2 * alpha - alpha
        rotation = np.array([[np.cos(angles), -np.sin(angles)], [np.sin(angles), np.cos(angles)]])
        return np.einsum("ijn,j->ni", rotation, centre), np.full(angles.size, 2 * alpha / angles.size)
    theta = (np.arange(points) + 0.5) / points * alpha
    phi = (np.arange(2 * points) + 0.5) / (2 * points) * 2 * math.pi
    helper = np.array([1.0, 0.0, 0.0]) if abs(centre[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = _unit(np.cross(centre, helper))
    e2 = np.cross(centre, e1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    nodes = (np.cos(t)[..., None] * centre + np.sin(t)[..., None] * (np.cos(p)[..., None] * e1
                                                                    + np.sin(p)[..., None] * e2))
    weights = np.sin(t) * (alpha / points) * (2 * math.pi / (2 * points))
    return nodes.reshape(-1, 3), weights.ravel()


def class_probability(density: Density, centres: np.ndarray, degrees: float = CONE_DEGREES,
                      points: int = 96) -> float:
    """The probability a direction drawn from ``density`` falls in the cones around ``centres``."""
    total = 0.0
    for centre in centres:
        nodes, weights = _cap_quadrature(np.asarray(centre, dtype=np.float64), degrees, points)
        total += float(np.sum(density(nodes) * weights))
    return total


@functools.lru_cache(maxsize=None)
def recipe_class_probability(dim: int, name: str, degrees: float = CONE_DEGREES) -> float:
    """:func:`class_probability` of :func:`cube_recipe_density` for a class of :func:`class_directions`."""
    return class_probability(cube_recipe_density, class_directions(dim)[name], degrees)


def sphere_integral(density: Density, dim: int, points: int = 360) -> float:
    """The integral of ``density`` over the whole unit sphere (3D) or circle (2D), midpoint rule."""
    if dim == 2:
        angles = (np.arange(points) + 0.5) / points * 2 * math.pi
        return float(np.sum(density(np.stack([np.cos(angles), np.sin(angles)], axis=-1))) * 2 * math.pi / points)
    theta = (np.arange(points) + 0.5) / points * math.pi
    phi = (np.arange(2 * points) + 0.5) / (2 * points) * 2 * math.pi
    t, p = np.meshgrid(theta, phi, indexing="ij")
    nodes = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    return float(np.sum(density(nodes) * np.sin(t)) * (math.pi / points) * (math.pi / points))


@dataclass(frozen=True)
class ClassCount:
    """Directions of a table inside the cones of one class, against uniform and the cube recipe."""

    name: str
    observed: int
    uniform_expected: float
    uniform_spread: float
    recipe_expected: float

    @property
    def relative_density(self) -> float:
        """Observed over the uniform expectation: the density in the cones relative to uniform."""
        return self.observed / self.uniform_expected

    @property
    def z(self) -> float:
        """(observed - uniform expectation) / the binomial spread of a uniform set."""
        return (self.observed - self.uniform_expected) / self.uniform_spread


@dataclass(frozen=True)
class DirectionCounts:
    """Counts of a table's directions within ``degrees`` of the axes, edges and diagonals."""

    dim: int
    size: int
    degrees: float
    classes: dict[str, ClassCount]

    def departs_from_uniform(self, threshold: float = 3.0) -> bool:
        """True when some class's count is more than ``threshold`` binomial spreads off uniform."""
        return any(abs(c.z) > threshold for c in self.classes.values())


def direction_counts(table, degrees: float = CONE_DEGREES) -> DirectionCounts:
    """Count the directions of ``table`` (n, d) in the cones of each class (see :func:`class_directions`).

    A uniform set of n puts Binomial(n, p) directions in a class of k disjoint cones, p = k *
    :func:`cap_fraction`; the recipe expectation is n times the cones' integral of
    :func:`cube_recipe_density`.
    """
    directions = _unit(table)
    size, dim = directions.shape
    counts = {}
    for name, centres in class_directions(dim).items():
        nearest = np.max(directions @ centres.T, axis=1)
        observed = int(np.sum(nearest >= math.cos(math.radians(degrees))))
        p = len(centres) * cap_fraction(degrees, dim)
        recipe = size * recipe_class_probability(dim, name, degrees)
        counts[name] = ClassCount(name, observed, size * p, math.sqrt(size * p * (1 - p)), recipe)
    return DirectionCounts(dim, size, degrees, counts)


def noise_c_recipe_directions(count: int, dim: int, seed: int = 0) -> np.ndarray:
    """``count`` unit vectors drawn as noise.c draws them: components (k - 256) / 256, k in 0..511.

    A Monte-Carlo sample of the recipe (numpy's PCG64 seeded with ``seed``); zero vectors dropped.
    """
    rng = np.random.Generator(np.random.PCG64(seed))
    vectors = (rng.integers(0, 2 * TABLE_SIZE, size=(count, dim)) - TABLE_SIZE) / TABLE_SIZE
    vectors = vectors[np.any(vectors != 0, axis=1)]
    return _unit(vectors)


def uniform_sphere_table(seed: int, dim: int, size: int = TABLE_SIZE) -> np.ndarray:
    """``size`` directions uniform on the sphere, by rejection: stable across machines and versions.

    Components are doubles ``(draw >> 11) * 2^-52 - 1`` from :class:`SplitMix64` (``seed``),
    ``dim`` draws per candidate; a candidate is kept when 0 < |v|^2 <= 1 and normalised.
    """
    rnd = SplitMix64(seed)
    rows = []
    while len(rows) < size:
        vector = [(rnd() >> 11) * 2.0**-52 - 1.0 for _ in range(dim)]
        length2 = sum(c * c for c in vector)
        if 0.0 < length2 <= 1.0:
            rows.append([c / math.sqrt(length2) for c in vector])
    return np.array(rows)


def edge_table(dim: int) -> np.ndarray:
    """The 16 edge gradients as the kernels use them in ``dim`` dimensions (the first ``dim`` components)."""
    return np.array(EDGE_GRADIENTS, dtype=np.float64)[:, :dim]


def corner_table_indices(perm: Sequence[int], dim: int, scheme: str) -> np.ndarray:
    """The table index of every lattice corner of one period, shape (256,) * dim indexed [x, y(, z)].

    ``scheme`` ``"noise.c"``: G2[P[P[x]+y]] / G3[P[P[x]+y]+z] (the ``random`` set);
    ``"improved"``: P[P[P[x]+y]+z] & 15 into the 16 edge gradients (the ``edges`` set).
    """
    if scheme not in ("noise.c", "improved"):
        raise ValueError(f"scheme must be 'noise.c' or 'improved', got {scheme!r}")
    p = np.asarray(perm, dtype=np.uint8)
    x = np.arange(TABLE_SIZE, dtype=np.uint8)
    xy = p[p[x][:, None] + x[None, :]]                 # P[P[x] + y]; uint8 sums wrap modulo 256
    if dim == 2:
        return xy if scheme == "noise.c" else p[xy] & 15
    xyz = xy[:, :, None] + x[None, None, :]            # P[P[x] + y] + z
    return xyz if scheme == "noise.c" else p[xyz] & 15


def neighbour_pair_counts(indices: np.ndarray, table_size: int) -> np.ndarray:
    """How often each (table index, table index) pair sits on lattice neighbours: a (size, size) matrix.

    Neighbours are corners one cell apart along any axis, over the periodic lattice of ``indices``.
    """
    counts = np.zeros(table_size * table_size, dtype=np.int64)
    first = indices.astype(np.int32) * table_size
    for axis in range(indices.ndim):
        counts += np.bincount((first + np.roll(indices, -1, axis=axis)).ravel(), minlength=table_size**2)
    return counts.reshape(table_size, table_size)


def alignment_fractions(table, pair_counts: np.ndarray, degrees: Sequence[float] = ALIGNMENT_DEGREES
                        ) -> dict[float, float]:
    """The fraction of neighbour pairs whose gradients lie within each angle of ``degrees``."""
    directions = _unit(table)
    cosines = directions @ directions.T
    total = pair_counts.sum()
    # A tolerance so that identical gradients (cosine 1 up to rounding) always count.
    return {d: float(pair_counts[cosines >= math.cos(math.radians(d)) - 1e-12].sum() / total) for d in degrees}


def recipe_alignment(degrees: Sequence[float], dim: int, count: int = 1_000_000, seed: int = 1
                     ) -> dict[float, tuple[float, float]]:
    """Probability that two independent draws of the recipe are within each angle, with its MC error."""
    directions = noise_c_recipe_directions(2 * count, dim, seed)
    half = len(directions) // 2
    cosines = np.sum(directions[:half] * directions[half:2 * half], axis=1)
    result = {}
    for d in degrees:
        p = float(np.mean(cosines >= math.cos(math.radians(d))))
        result[d] = (p, math.sqrt(p * (1 - p) / half))
    return result
