"""The benchmark's presets: the default grids, octaves, fractal sums and point counts, and which
cases ``--preset`` and ``--quick`` run.

Apart from :mod:`.cases` (the case matrix and each case's counted operations, which read the
engine's tables), so that the ``bench`` options are built without loading OpenCL.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

from ..parameters import GRID_IMPLS

if TYPE_CHECKING:
    from .cases import Case

#: Samples per axis of each dimension's grid (the issue's cases: 256^3, 4096^2, 2^24; 4D as many as 3D).
FULL_SHAPES = {4: (16, 16, 256, 256), 3: (256, 256, 256), 2: (4096, 4096), 1: (2**24,)}
#: Default relative width of an interval (high / low - 1) below which rounds stop (``--precision``).
DEFAULT_PRECISION = 0.05
#: Octave counts of the fBm cases.
OCTAVE_CHOICES = (1, 4, 8)
#: Fractal sums the benchmark can time (``--fractals``); ridged cases time Musgrave's ridged multifractal.
BENCH_FRACTALS = ("fbm", "ridged")
#: Points per point-set case (--quick: 2^20).
FULL_POINTS = 2**24
QUICK_POINTS = 2**20

#: The options ``--quick`` sets (where the user left them at their defaults).
QUICK_OPTIONS = dict(dims=[3], octaves=[1, 4], variants=["improved", "original"], dtypes=["float32", "float64"],
                     periodic=["no"], impls=list(GRID_IMPLS), shape_3d=[128, 128, 128], repeat=6, budget=3.0)


def quick_filter(case: Case) -> bool:
    """--quick: improved float32 everywhere, the others at 1 octave with the runs kernels; ridged
    for improved float32 at 4 octaves."""
    if case.fractal == "ridged":
        return case.variant == "improved" and case.dtype == "float32" and case.octaves == 4
    if case.variant == "improved" and case.dtype == "float32":
        return True
    return case.octaves == 1 and case.impl == "runs" and (case.variant == "improved" or case.dtype == "float32")


def standard_filter(case: Case) -> bool:
    """The default set: every 3D variant and dtype (not periodic); periodic, 2D and 1D cases
    for improved float32 (1D at 1 octave: its end-to-end time is the host's lattice split);
    ridged for improved float32 in 3D and 2D over several octaves, not periodic, beside the same
    fBm cases."""
    if case.fractal == "ridged":
        return (case.variant == "improved" and case.dtype == "float32" and case.dim > 1 and case.octaves > 1
                and not case.periodic)
    if case.dim == 3 and not case.periodic:
        return True
    if case.variant != "improved" or case.dtype != "float32":
        return False
    if case.dim == 1:
        return case.octaves == 1 and not case.periodic
    return case.dim == 3 or not case.periodic


#: ``--preset``: which of the selected cases run (not the variant presets of :mod:`pyperlin_cl.variants`).
CASE_PRESETS: dict[str, Callable[[Case], bool]] = {
    "quick": quick_filter, "standard": standard_filter, "full": lambda case: True,
}
