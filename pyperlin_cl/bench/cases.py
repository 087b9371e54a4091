"""The benchmark's case matrix: the cases, their spacing and counted operations (the default
grids and the presets: :mod:`.presets`, re-exported here)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..engine.runs_tables import RUN_CHUNK, coherent_octaves
from ..variants import ALL_VARIANTS, Variant
from .presets import (BENCH_FRACTALS, CASE_PRESETS, FULL_SHAPES, OCTAVE_CHOICES, QUICK_OPTIONS, quick_filter,
                      standard_filter)

#: Lattice cells spanned by each axis of every benchmark grid.
CELLS_PER_AXIS = 32
PERIOD_CELLS = 32

# Counted operations (FMA-unit slots: an add, multiply or fused multiply-add is one) of the
# grid kernels, per sample and octave. Table loads are not counted, so the roofline is
# optimistic for sparse octaves, where gathers dominate.
DIRECT_OPS = {1: 12, 2: 30, 3: 56, 4: 104}  # fades, corner dots, lerps, accumulate (4D: 16 corners, 15 lerps)
RUNS_SAMPLE_OPS = 9                          # fade (5), two linear parts and the blend (3), accumulate
RUNS_PLANE_OPS = {1: 1, 2: 8, 3: 24, 4: 48}  # per lattice plane of a row: gradient conversions and products (6 a corner)
RUNS_CELL_OPS = 2                            # per cell, from its two planes: two differences
SPLIT_OPS_1D = 10                            # 1D grids: the float64 split of a sample (grid1_split)
RIDGED_OPS = 5                               # ridged: offset - |n|, its square, the weight, its clamp, the product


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
