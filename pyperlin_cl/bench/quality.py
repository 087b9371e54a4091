"""What each variant buys, beside what it costs: the project's quality measures of the seed's
two 2002 changes (:mod:`pyperlin_cl.study`), per variant, for the bench's first table.

* fade: the jump of the second derivative at cell faces, as the median jump over the same
  change between stencils inside cells (:func:`~pyperlin_cl.study.artefacts.second_derivative_jumps`;
  far above 1 for the cubic fade, about 1 for the quintic);
* gradients: how often the gradients of lattice neighbours lie within 15 degrees of each other
  over the hash's whole period (:func:`~pyperlin_cl.study.gradient_claim.alignment_fractions`),
  against two independent uniform directions, and the tail of |n|: the fraction of values
  beyond 3 standard deviations and the largest |n| over the standard deviation
  (:func:`~pyperlin_cl.study.artefacts.value_statistics`).
"""

from __future__ import annotations

from ..noise import Noise
from ..study.artefacts import measurement_dtype, second_derivative_jumps, value_statistics
from ..study.gradient_claim import (alignment_fractions, cap_fraction, corner_table_indices, edge_table,
                                    neighbour_pair_counts)
from ..variants import Variant

#: Neighbour gradients within this angle count as crowding.
CROWDING_DEGREES = 15.0


def crowding(noise: Noise) -> float:
    """The fraction of lattice neighbour pairs (3D) whose gradients lie within CROWDING_DEGREES."""
    if noise.variant.gradients == "edges":
        table, scheme = edge_table(3), "improved"
    else:
        table, scheme = noise.tables.gradient_table(3), "noise.c"
    pairs = neighbour_pair_counts(corner_table_indices(noise.tables.perm, 3, scheme), len(table))
    return alignment_fractions(table, pairs, (CROWDING_DEGREES,))[CROWDING_DEGREES]


def variant_quality(variants: list[str], device=None, value_size: int = 96) -> dict[str, dict]:
    """Per variant name: its fade and gradient set and the measures above (float64 where the
    device has it)."""
    result = {}
    dtype = None
    crowded: dict[str, float] = {}  # per gradient set: the same tables for every variant
    for name in variants:
        variant = Variant.parse(name)
        if dtype is None:
            dtype = measurement_dtype(Noise(variant, device=device).device)
        noise = Noise(variant, dtype=dtype, device=device)
        jumps = second_derivative_jumps(noise)
        values = value_statistics(noise, size=value_size)
        if variant.gradients not in crowded:
            crowded[variant.gradients] = crowding(noise)
        result[variant.name] = {
            "fade": variant.fade, "gradients": variant.gradients, "dtype": dtype,
            "jump_over_inside": jumps.ratio, "neighbours_within_15deg": crowded[variant.gradients],
            "beyond_3_sd": values.beyond_3_std, "max_over_sd": values.extreme_over_std,
        }
    return result


#: Two independent uniform directions lie within CROWDING_DEGREES with this probability.
UNIFORM_CROWDING = cap_fraction(CROWDING_DEGREES, 3)
