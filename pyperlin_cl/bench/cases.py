"""The benchmark's case matrix: grids, spacing, the case presets and each case's counted operations."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from ..engine import GRID_IMPLS
from ..engine.runs_tables import RUN_CHUNK, coherent_octaves
from ..variants import ALL_VARIANTS, Variant

#: Samples per axis of each dimension's grid (the issue's cases: 256^3, 4096^2, 2^24; 4D as many as 3D).
FULL_SHAPES = {4: (16, 16, 256, 256), 3: (256, 256, 256), 2: (4096, 4096), 1: (2**24,)}
#: Lattice cells spanned by each axis of every benchmark grid.
CELLS_PER_AXIS = 32
PERIOD_CELLS = 32
OCTAVE_CHOICES = (1, 4, 8)

# Counted operations (FMA-unit slots: an add, multiply or fused multiply-add is one) of the
# grid kernels, per sample and octave. Table loads are not counted, so the roofline is
# optimistic for sparse octaves, where gathers dominate.
DIRECT_OPS = {1: 12, 2: 30, 3: 56, 4: 104}  # fades, corner dots, lerps, accumulate (4D: 16 corners, 15 lerps)
RUNS_SAMPLE_OPS = 9                          # fade (5), two linear parts and the blend (3), accumulate
RUNS_PLANE_OPS = {1: 1, 2: 8, 3: 24, 4: 48}  # per lattice plane of a row: gradient conversions and products (6 a corner)
RUNS_CELL_OPS = 2                            # per cell, from its two planes: two differences
SPLIT_OPS_1D = 10                            # 1D grids: the float64 split of a sample (grid1_split)
RIDGED_OPS = 5                               # ridged: offset - |n|, its square, the weight, its clamp, the product
#: Fractal sums the benchmark can time (``--fractals``); ridged cases time Musgrave's ridged multifractal.
BENCH_FRACTALS = ("fbm", "ridged")


@dataclass
class Case:
    """One measured combination; ``results`` is filled by the measuring and report steps."""

    dim: int
    octaves: int
    variant: str
    dtype: str
    periodic: bool
    impl: str
    shape: tuple[int, ...] = ()
    fractal: str = "fbm"
    results: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        period = " periodic" if self.periodic else ""
        fractal = "" if self.fractal == "fbm" else f" {self.fractal}"
        return f"{self.dim}D {self.variant} {self.dtype} {self.octaves}oct{fractal}{period} {self.impl}"


def grid_spacing(shape: tuple[int, ...]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """origin and step (x, y, z order) spanning CELLS_PER_AXIS cells on every axis.

    The step 32/(n-1) is not a power of two, so no octave lands on lattice points only.
    """
    sizes_xyz = tuple(reversed(shape))
    return tuple(0.0 for _ in sizes_xyz), tuple(CELLS_PER_AXIS / (n - 1) for n in sizes_xyz)


def counted_ops(case: Case, step_x: float) -> float:
    """Counted FMA-unit operations per sample of ``case`` (see the constants above)."""
    ridged = RIDGED_OPS * case.octaves if case.fractal == "ridged" else 0
    return ridged + _noise_ops(case, step_x)


def _noise_ops(case: Case, step_x: float) -> float:
    plane = RUNS_PLANE_OPS[case.dim]
    if case.dim == 1:  # grid1_split: the float64 split and each sample's cell from its two planes
        per_sample = DIRECT_OPS[1] if case.impl == "direct" else RUNS_SAMPLE_OPS + 2 * plane + RUNS_CELL_OPS
        return (SPLIT_OPS_1D + per_sample) * case.octaves
    if case.impl == "direct":
        return DIRECT_OPS[case.dim] * case.octaves
    mask = coherent_octaves(step_x, 2.0, case.octaves)
    row_chunk = min(case.shape[-1], RUN_CHUNK)
    ops = 0.0
    for octave in range(case.octaves):
        if (mask >> octave) & 1:  # per segment: the cell's two planes
            cells_per_sample = abs(step_x) * 2.0**octave
            ops += RUNS_SAMPLE_OPS + (2 * plane + RUNS_CELL_OPS) * min(1.0, cells_per_sample)
        else:  # the row's table of 256 planes, then each sample's cell from it
            ops += RUNS_SAMPLE_OPS + plane * 256 / row_chunk + RUNS_CELL_OPS
    return ops


def select_cases(args) -> list[Case]:
    """Every combination of the options ``--dims`` ... ``--impls`` and ``--fractals`` (before a
    preset filters them)."""
    cases = []
    variants = [Variant.parse(v).name for v in args.variants] if args.variants else [v.name for v in ALL_VARIANTS]
    for dim in args.dims:
        shape = tuple(int(n) for n in {4: args.shape_4d, 3: args.shape_3d, 2: args.shape_2d, 1: args.shape_1d}[dim])
        for octaves in args.octaves:
            for variant in variants:
                for dtype in args.dtypes:
                    for periodic in args.periodic:
                        for impl in args.impls:
                            for fractal in args.fractals:
                                cases.append(Case(dim, octaves, variant, dtype, periodic == "yes", impl, shape,
                                                  fractal))
    return cases


#: The options ``--quick`` sets (where the user left them at their defaults).
QUICK_OPTIONS = dict(dims=[3], octaves=[1, 4], variants=["improved", "original"], dtypes=["float32", "float64"],
                     periodic=["no"], impls=list(GRID_IMPLS), shape_3d=[128, 128, 128], repeat=3)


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
