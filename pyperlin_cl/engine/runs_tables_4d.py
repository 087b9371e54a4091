"""The ``runs`` engine's 4D gradient table: gradients folded per partial hash (kernels/runs4_planes.cl).

The 4D runs kernels read one entry per lattice corner, indexed by the partial hash
``P[P[P[X]+Y]+Z]+W`` (0..511, the doubled range), the last lookup folded in:

* ``edges``: the code ``gx | gy << 2 | gz << 4 | gw << 6`` (2-bit two's complement fields) of
  edge ``P[idx] & 31`` of :data:`pyperlin_cl.tables.EDGE_GRADIENTS_4D`, with the next entry's
  code in bits 8..15 (int32);
* ``random``: ``G4[idx]``, the table's own values in ``dtype``.
"""

from __future__ import annotations

import numpy as np

from ..tables import EDGE_GRADIENTS_4D


def edge_codes_4d(perm: np.ndarray) -> np.ndarray:
    """The 8-bit code of the 4D edge gradient at every partial hash 0..511 (int32)."""
    p = np.asarray(perm, dtype=np.int64)
    vectors = np.asarray(EDGE_GRADIENTS_4D, dtype=np.int64)[p[np.arange(2 * 256)] & 31] & 3
    return (vectors[:, 0] | (vectors[:, 1] << 2) | (vectors[:, 2] << 4) | (vectors[:, 3] << 6)).astype(np.int32)


def folded_gradients_4d(perm: np.ndarray, gradients: str, table: np.ndarray, dtype) -> np.ndarray:
    """The 4D runs kernels' ``grad``: for ``edges`` the codes paired as ``code[i] | code[i + 1] << 8``
    (the w0 and w1 corners of paired rows in one load), the doubled table (512 x 4) for ``random``."""
    if gradients == "edges":
        codes = edge_codes_4d(perm)
        return (codes | (np.roll(codes, -1) << 8)).astype(np.int32)
    return np.asarray(table, dtype=np.float64).reshape(2 * 256, 4).astype(dtype).ravel()
