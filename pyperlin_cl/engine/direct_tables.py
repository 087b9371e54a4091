"""The direct kernels' hash tables (``-D PERM_PAIRS=1``: kernels/common.cl, ``PAIR_TABLE``).

Per dimension, one byte table of the hashes the per-sample evaluation looks up first, so that
a sample's corners need one independent load where the permutation chain takes two or three
dependent ones. It follows the doubled permutation in the ``perm`` buffer (at entry 512):

* 3D: ``[x][y] = P[(P[x] + y) % 256]``, the partial hash before the z lookup (65536 entries);
* 2D: the gradient code of corner (x, y): ``P[P[(P[x] + y) % 256]]`` for the edge set (its
  hash, ``& 15`` selecting the edge), ``P[(P[x] + y) % 256]`` (the G2 index) for random gradients;
* 1D: the gradient code of corner x: ``P[P[P[x]]]`` (edges) or ``P[x]`` (random), 256 entries.

``[x][y]`` lies at ``x * 256 + y``; x and y are table indices (0..255, periods applied). The
doubled permutation reads ``P[P[x] + y]`` at ``P[x] + y <= 510``, which is ``P[(P[x] + y) % 256]``,
so the tables give the kernels the very indices they computed before.
"""

from __future__ import annotations

import numpy as np

from ..tables import TABLE_SIZE

#: Where the hash table starts in the ``perm`` buffer (kernels/common.cl: ``PAIR_TABLE``).
PAIR_TABLE = 2 * TABLE_SIZE


def hash_table(perm, dim: int, gradients: str) -> np.ndarray:
    """The ``dim``-dimensional hash table (uint8) of permutation ``perm`` (its first 256
    entries) for gradient set ``gradients`` (``"edges"`` or ``"random"``)."""
    p = np.asarray(perm, dtype=np.int64)[:TABLE_SIZE]
    if dim == 1:
        codes = p[p[p]] if gradients == "edges" else p
        return codes.astype(np.uint8)
    x, y = np.meshgrid(np.arange(TABLE_SIZE), np.arange(TABLE_SIZE), indexing="ij")
    pair = p[(p[x] + y) % TABLE_SIZE]
    if dim == 2 and gradients == "edges":
        pair = p[pair]
    return pair.astype(np.uint8).ravel()


def perm_with_hash_table(perm: np.ndarray, dim: int, gradients: str) -> np.ndarray:
    """The doubled permutation (uint8[512]) followed by its ``dim``-dimensional hash table."""
    return np.concatenate([np.asarray(perm, dtype=np.uint8), hash_table(perm, dim, gradients)])
