"""The gradient claim's section of figures.md: every number behind the figure, with its error."""

from __future__ import annotations

import math

from .gradient_claim import ALIGNMENT_DEGREES, CONE_DEGREES, cap_fraction
from .gradient_claim_noise import (EXTREME_SHAPE, EXTREME_STEP, MONTE_CARLO_DRAWS, SETS, SPECTRUM_BAND,
                                   SPECTRUM_GRID, THRESHOLD_SD, UNIFORM_SEED, Estimate, GradientClaim)

#: The noise quantities reported, with their descriptions.
QUANTITIES = (
    ("sd", "standard deviation"),
    ("maximum", "max abs"),
    ("p999", "99.9th percentile of abs"),
    ("p999_sd", "99.9th percentile of abs / sd"),
    ("beyond_threshold", f"fraction beyond {THRESHOLD_SD:g} sd"),
    ("peak_mean", "mean height of local extrema / sd"),
    ("peak_p99", "99th percentile of local-extremum heights / sd"),
    ("excess_kurtosis", "excess kurtosis"),
    ("anisotropy", "spectrum: power near axes / near diagonals"),
)


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def sigmas_from_one(estimate: Estimate) -> float:
    """How many standard errors a ratio lies from 1 (nan without an error)."""
    if math.isnan(estimate.error) or estimate.error == 0:
        return float("nan")
    return abs(estimate.mean - 1.0) / estimate.error


def _sigma_text(estimate: Estimate) -> str:
    sigmas = sigmas_from_one(estimate)
    return "n/a" if math.isnan(sigmas) else f"{sigmas:.1f}"


def _directions(claim: GradientClaim) -> list[str]:
    lines = [
        "### Where the directions lie",
        "",
        "A direction drawn uniformly in the cube [-1, 1]^d and normalised has, per unit solid angle "
        "(per radian in 2D), the density p(u) = 1 / (d 2^d max|u_i|^d): the cube's volume along u. "
        "In 3D that is 0.52× the uniform density along the axes and 2.72× along the diagonals; in 2D "
        f"0.79× and 1.57×. Counted in cones of {CONE_DEGREES:g}° around the 6 (2D: 4) axes, the 12 cube-edge "
        "midpoints and the 8 (2D: 4) diagonals; a uniform set of 256 puts Binomial(256, p) directions in a "
        "class (expected ± spread below). *z* is (count - uniform expectation) / spread.",
        "",
        _row(["dim", "class", "uniform set: expected ± spread", "recipe (analytic)", "noise.c table (z)",
              "recipe tables: mean (mean z)", "uniform tables: mean (mean z)", "recipe density / uniform"]),
        "|---|---|---|---|---|---|---|---|",
    ]
    for dim in (3, 2):
        ms, s = claim.measurements[dim], claim.summaries[dim]
        for name, first in ms[0].recipe_directions.classes.items():
            recipe_counts = Estimate.of(m.recipe_directions.classes[name].observed for m in ms)
            uniform_counts = Estimate.of(m.uniform_directions.classes[name].observed for m in ms)
            lines.append(_row([
                dim, name, f"{first.uniform_expected:.1f} ± {first.uniform_spread:.1f}", f"{first.recipe_expected:.1f}",
                f"{first.observed} ({first.z:+.1f})", f"{recipe_counts.format()} ({s[f'recipe {name} z'].mean:+.1f})",
                f"{uniform_counts.format()} ({s[f'uniform {name} z'].mean:+.1f})",
                s[f"recipe {name} density"].format()]))
    lines += [
        "",
        f"The analytic density checked: it integrates to {claim.density_integral[3]:.5f} over the sphere and "
        f"{claim.density_integral[2]:.5f} over the circle (midpoint rule), and the probability of a cone class "
        f"matches {MONTE_CARLO_DRAWS:,} directions drawn exactly as noise.c draws them (components (k - 256) / 256):",
        "",
        _row(["dim", "class", "analytic", "Monte-Carlo", "difference / MC error"]),
        "|---|---|---|---|---|",
    ]
    for dim in (3, 2):
        for name, (analytic, mc, error) in claim.class_check[dim].items():
            lines.append(_row([dim, name, f"{analytic:.5f}", f"{mc:.5f} ± {error:.5f}",
                               f"{(mc - analytic) / error:+.2f}"]))
    return lines


def _alignment(claim: GradientClaim) -> list[str]:
    lines = [
        "",
        "### How often neighbouring gradients nearly align",
        "",
        "Every pair of corners one cell apart along an axis, over the whole 256^d period of the hash "
        "(noise.c: G[P[P[x]+y]+z]; edges: P[P[P[x]+y]+z] & 15): the fraction whose gradients are within the "
        "angle. Two independent uniform directions are within θ with probability (1 - cos θ)/2 "
        "(2D: θ/π); the recipe's own value for independent pairs is a Monte-Carlo estimate.",
        "",
        _row(["dim", "within", "uniform (independent)", "recipe (independent, MC)", "noise.c table",
              "recipe tables", "uniform tables", "recipe / uniform (σ from 1)", "16 edge gradients"]),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for dim in (3, 2):
        ms, s = claim.measurements[dim], claim.summaries[dim]
        for degrees in ALIGNMENT_DEGREES:
            p, error = claim.recipe_alignment[dim][degrees]
            ratio = s[f"ratio aligned {degrees:g}"]
            lines.append(_row([
                dim, f"{degrees:g}°", f"{cap_fraction(degrees, dim):.4f}", f"{p:.4f} ± {error:.4f}",
                f"{ms[0].alignment['recipe'][degrees]:.4f}", s[f"recipe aligned {degrees:g}"].format(),
                s[f"uniform aligned {degrees:g}"].format(), f"{ratio.format()} ({_sigma_text(ratio)})",
                s[f"edges aligned {degrees:g}"].format()]))
    return lines


def _noise(claim: GradientClaim) -> list[str]:
    lines = [
        "",
        "### What it does to the noise",
        "",
        "Quintic fade, one octave; the same permutation for the three gradient sets. Extremes over "
        f"{' x '.join(map(str, EXTREME_SHAPE[3]))} (3D) and {' x '.join(map(str, EXTREME_SHAPE[2]))} (2D) samples "
        f"at spacing {EXTREME_STEP} cells; local extrema are the strict maxima of n and of -n against all "
        "3^d - 1 neighbours. The spectrum is that of one period of periodic noise "
        + ", ".join(f"{dim}D: {side}^{dim} samples, step {step} cells, period {period}"
                    for dim, (side, step, period) in SPECTRUM_GRID.items())
        + f"; the anisotropy is the mean power of modes within {CONE_DEGREES:g}° of an axis over that of modes "
        f"within {CONE_DEGREES:g}° of a diagonal, for {SPECTRUM_BAND[0]} ≤ |k| ≤ {SPECTRUM_BAND[1]} cycles per cell. "
        "The ratio column is recipe / uniform with its standard error from the paired differences, and "
        "how many standard errors it lies from 1.",
        "",
        _row(["dim", "quantity", *SETS, "recipe / uniform", "σ from 1"]),
        "|---|---|---|---|---|---|---|",
    ]
    for dim in (3, 2):
        s = claim.summaries[dim]
        for key, description in QUANTITIES:
            ratio = s[f"ratio {key}"]
            lines.append(_row([dim, description, *(s[f"{name} {key}"].format() for name in SETS), ratio.format(),
                               _sigma_text(ratio)]))
    return lines


def _findings(claim: GradientClaim) -> list[str]:
    s3, s2 = claim.summaries[3], claim.summaries[2]
    a3, a2 = ([claim.recipe_alignment[dim][d][0] / cap_fraction(d, dim) for d in ALIGNMENT_DEGREES] for dim in (3, 2))
    p999 = s3["ratio p999"]
    perlin = claim.measurements[3][0].recipe_directions.classes
    diagonal, axes = (perlin[name].recipe_expected / perlin[name].uniform_expected for name in ("diagonals", "axes"))

    def verdict(estimate: Estimate) -> str:
        sigmas = sigmas_from_one(estimate)
        if math.isnan(sigmas):
            return "(one table: no error bar)"
        words = "beyond the sampling error" if sigmas > 3 else "marginal" if sigmas > 2 else "within the sampling error"
        return f"({sigmas:.1f} σ from 1: {words})"

    return [
        "",
        "### What the numbers say",
        "",
        f"- The directions' density: within {CONE_DEGREES:g}° of the diagonals the recipe's tables hold "
        f"{s3['recipe diagonals density'].format()}× the uniform density (3D; 2D "
        f"{s2['recipe diagonals density'].format()}×), near the axes {s3['recipe axes density'].format()}× "
        f"(2D {s2['recipe axes density'].format()}×); the analytic density predicts {diagonal:.2f}× and {axes:.2f}× (3D).",
        f"- Neighbouring gradients: for independent pairs the recipe is within "
        f"{ALIGNMENT_DEGREES[0]:g}° ×{a3[0]:.3f} as often as uniform directions and within {ALIGNMENT_DEGREES[1]:g}° "
        f"×{a3[1]:.3f} (3D; 2D ×{a2[0]:.3f} and ×{a2[1]:.3f}; Monte-Carlo, errors below 0.01); over the lattice "
        f"neighbours of the tables, recipe / uniform table is ×{s3['ratio aligned 15'].format()} "
        f"{verdict(s3['ratio aligned 15'])} and ×{s3['ratio aligned 30'].format()} {verdict(s3['ratio aligned 30'])}; "
        f"the 16 edge gradients give identical neighbours in {s3['edges aligned 15'].format()} of 3D pairs.",
        f"- The noise's spread: sd ×{s3['ratio sd'].format()} {verdict(s3['ratio sd'])} in 3D, "
        f"×{s2['ratio sd'].format()} in 2D (E[g gᵀ] is I/d for both tables, so no change is expected); the "
        f"spectrum's anisotropy ×{s3['ratio anisotropy'].format()} {verdict(s3['ratio anisotropy'])} in 3D, "
        f"×{s2['ratio anisotropy'].format()} {verdict(s2['ratio anisotropy'])} in 2D.",
        f"- The extremes: the 99.9th percentile of |n| ×{s3['ratio p999'].format()} "
        f"{verdict(s3['ratio p999'])} in 3D (2D ×{s2['ratio p999'].format()} {verdict(s2['ratio p999'])}); "
        f"samples beyond {THRESHOLD_SD:g} sd ×{s3['ratio beyond_threshold'].format()} "
        f"{verdict(s3['ratio beyond_threshold'])} in 3D (2D ×{s2['ratio beyond_threshold'].format()} "
        f"{verdict(s2['ratio beyond_threshold'])}); the 99th percentile of local-extremum heights "
        f"×{s3['ratio peak_p99'].format()} (3D). A gradient along a diagonal points from its corner straight at the "
        "cell's centre, so the recipe's excess of diagonal directions lifts the far tail; the value the noise "
        f"reaches (99.9th percentile) moves by {100 * (p999.mean - 1):+.1f} ± {100 * p999.error:.1f} %.",
        f"- The 16 edge gradients, relative to their own spread: beyond {THRESHOLD_SD:g} sd "
        f"×{s3['edges ratio beyond_threshold'].format()} the uniform table's in 3D and "
        f"×{s2['edges ratio beyond_threshold'].format()} in 2D (in 2D the set's first two components mix lengths "
        "1 and √2).",
    ]


def _per_table(claim: GradientClaim) -> list[str]:
    lines = [
        "",
        "### Per table",
        "",
        f"The uniform table of table i is drawn from SplitMix64({UNIFORM_SEED:#x} + i).",
        "",
        _row(["table", "dim", "near diagonals", "near axes", f"aligned {ALIGNMENT_DEGREES[0]:g}° recipe / uniform",
              f"beyond {THRESHOLD_SD:g} sd recipe / uniform / edges", "99.9th pct recipe / uniform",
              "anisotropy recipe / uniform"]),
        "|---|---|---|---|---|---|---|---|",
    ]
    for dim in (3, 2):
        for m in claim.measurements[dim]:
            classes = m.recipe_directions.classes
            e = m.extremes
            lines.append(_row([
                m.label, dim, classes["diagonals"].observed, classes["axes"].observed,
                f"{m.alignment['recipe'][ALIGNMENT_DEGREES[0]]:.4f} / {m.alignment['uniform'][ALIGNMENT_DEGREES[0]]:.4f}",
                " / ".join(f"{e[name].beyond_threshold:.2e}" for name in SETS),
                f"{e['recipe'].p999:.4f} / {e['uniform'].p999:.4f}",
                f"{m.anisotropy['recipe']:.3f} / {m.anisotropy['uniform']:.3f}"]))
    return lines


def gradient_claim_markdown(claim: GradientClaim, figure_name: str) -> str:
    """The figures.md section of the gradient claim, referring to the figure file ``figure_name``."""
    count = len(claim.measurements[3])
    lines = [
        "## The gradient claim, measured",
        "",
        "The document: with noise.c's unit gradients \"nearby gradients merge, and the noise takes anomalously "
        "high values there\". noise.c draws each component uniformly in [-1, 1) and normalises without "
        "rejecting the points outside the unit ball, so its directions crowd toward the cube's diagonals.",
        "",
        f"![the gradient claim]({figure_name})",
        "",
        f"Measured on {count} tables: Perlin's noise.c table (glibc random(), unseeded) and "
        f"`Tables.from_seed(1 .. {count - 1})`, each against a uniform-sphere table with the same permutation "
        "(rejection-sampled) and the 16 edge gradients; "
        f"{claim.dtype} arithmetic. ± is the standard error of the mean over tables (their spread / √{count}).",
        "",
        *_directions(claim), *_alignment(claim), *_noise(claim), *_findings(claim), *_per_table(claim), "",
    ]
    return "\n".join(lines)
