"""The 4D part of the pure-Python oracle: the lattice hash and the gradients of 4D noise.

:mod:`pyperlin_cl.reference` blends the 16 corners of a 4D cell as it blends the 8 of a 3D one
(x pairs first, then y, z and w); this module gives each corner's value ``g . (p - corner)``.

* **Hash** (Perlin's ImprovedNoise4D, his 4D extension of the 2002 reference): corner
  (X, Y, Z, W) gets ``P[P[P[P[X]+Y]+Z]+W]``, every index modulo 256.
* **edges**: 32 gradients, the edges of the 4D hypercube (one zero component, +-1 in the
  other three), chosen by ``h = hash & 31``: ``h >> 3`` picks the zero component and the low
  three bits the signs, as :data:`pyperlin_cl.tables.EDGE_GRADIENTS_4D` lists them. The value is
  Perlin's ``grad``: ``(+-a + +-b) + +-c`` with (a, b, c) = (x, y, z), (w, x, y), (z, w, x) or
  (y, z, w) for ``h >> 3`` = 0..3, bit 2 the sign of a, bit 1 of b, bit 0 of c (a set bit: +).

  Perlin's posted ``grad`` starts from (a, b, c) = (y, z, w) and its switch has no case 0, so
  group 0 repeats group 3 and no gradient has a zero w (and 8 directions come twice). Ports
  copied that slip. This package implements the 32 edges as intended; ``posted=True`` of
  :func:`edge_value` evaluates the posted form, to compare with such ports.
  With Perlin's permutation, the corrected function is 0.35757996761599986 at
  (3.14, 42, 7, 0.5).
* **random**: noise.c's scheme extended by one level: ``G4[P[P[P[X]+Y]+Z]+W]`` from a table of
  256 unit 4-vectors (:func:`pyperlin_cl.tables.draw_4d`), dotted in x, y, z, w order.
"""

from __future__ import annotations

from typing import Sequence

from .tables import EDGE_GRADIENTS_4D, TABLE_SIZE, Tables


def partial_hash_4d(perm: Sequence[int], corner: Sequence[int]) -> int:
    """``P[P[P[X]+Y]+Z]+W`` modulo 256: the index the random set reads G4 at."""
    x, y, z, w = corner
    return (perm[(perm[(perm[x] + y) % TABLE_SIZE] + z) % TABLE_SIZE] + w) % TABLE_SIZE


def hash_corner_4d(perm: Sequence[int], corner: Sequence[int]) -> int:
    """``P[P[P[P[X]+Y]+Z]+W]``: the hash whose low five bits pick the edge gradient."""
    return perm[partial_hash_4d(perm, corner)]


def edge_value(h: int, x: float, y: float, z: float, w: float, posted: bool = False) -> float:
    """ImprovedNoise4D's ``grad(h, x, y, z, w)``: the dot product with edge ``h & 31``.

    ``posted=False`` (the default): the 32 hypercube edges as intended. ``posted=True``: the
    form Perlin posted, whose group 0 repeats group 3 (no zero w).
    """
    h &= 31
    group = h >> 3
    if group == 0 and posted:
        group = 3
    a, b, c = ((x, y, z), (w, x, y), (z, w, x), (y, z, w))[group]
    return ((a if h & 4 else -a) + (b if h & 2 else -b)) + (c if h & 1 else -c)


def corner_value_4d(gradients: str, tables: Tables, corner: Sequence[int], offset: Sequence[float]) -> float:
    """The value ``g . offset`` of (wrapped) corner ``corner`` for gradient set ``gradients``."""
    if gradients == "edges":
        return edge_value(hash_corner_4d(tables.perm, corner), *offset)
    g = tables.g4[partial_hash_4d(tables.perm, corner)]
    return ((g[0] * offset[0] + g[1] * offset[1]) + g[2] * offset[2]) + g[3] * offset[3]


def corner_gradient_4d(gradients: str, tables: Tables, corner: Sequence[int]) -> tuple[float, ...]:
    """The gradient g of (wrapped) corner ``corner``, the derivative of :func:`corner_value_4d`:
    edge ``hash & 31`` (the 32 edges as intended) or the random table's ``G4`` entry."""
    if gradients == "edges":
        return tuple(float(c) for c in EDGE_GRADIENTS_4D[hash_corner_4d(tables.perm, corner) & 31])
    return tuple(tables.g4[partial_hash_4d(tables.perm, corner)])
