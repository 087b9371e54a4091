"""The gradient claim's figure and its section of figures.md, from :class:`~.gradient_claim_noise.GradientClaim`.

Four panels: the density of the tables' directions in cones around the axes, edges and
diagonals (relative to uniform, with a uniform set's +-2 sigma band and the analytic
expectation); where Perlin's noise.c table lies on the sphere over the analytic density;
how often lattice neighbours' gradients nearly align; and the tail of the noise's values.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from ..tables import Tables
from .gradient_claim import ALIGNMENT_DEGREES, CONE_DEGREES, cap_fraction, class_directions, cube_recipe_density
from .gradient_claim_noise import TAIL_SD, THRESHOLD_SD, GradientClaim, paired_ratio

COLOURS = {"recipe": "tab:red", "uniform": "tab:blue", "edges": "tab:green"}
LABELS = {"recipe": "noise.c recipe (cube, normalised)", "uniform": "uniform on the sphere (rejection)",
          "edges": "16 edge gradients"}


def _density_panel(ax, claim: GradientClaim) -> None:
    groups = [(dim, name) for dim in (3, 2) for name in class_directions(dim)]
    for x, (dim, name) in enumerate(groups):
        first = claim.measurements[dim][0].recipe_directions.classes[name]
        band = 2 * first.uniform_spread / first.uniform_expected
        ax.fill_between([x - 0.42, x + 0.42], 1 - band, 1 + band, color="0.85", linewidth=0,
                        label="uniform set of 256: ±2σ" if x == 0 else None)
        for offset, which in ((-0.18, "recipe"), (0.18, "uniform")):
            values = [getattr(m, f"{which}_directions").classes[name].relative_density for m in claim.measurements[dim]]
            ax.bar(x + offset, np.mean(values), width=0.32, color=COLOURS[which], alpha=0.55,
                   label=f"{LABELS[which]}: mean of tables" if x == 0 else None)
            ax.plot(np.full(len(values), x + offset), values, "o", color=COLOURS[which], markersize=2.5)
        ax.plot(x - 0.18, first.recipe_expected / first.uniform_expected, "D", color="black", markersize=5,
                label="analytic density of the recipe" if x == 0 else None)
    ax.axhline(1.0, color="black", linewidth=0.6)
    ax.set_xticks(range(len(groups)), [f"{dim}D {name}" for dim, name in groups], fontsize=8)
    ax.set_ylabel(f"directions within {CONE_DEGREES:g}° / uniform expectation", fontsize=8)
    ax.set_title("where the table's directions lie", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")


def _sphere_panel(figure: Figure, ax, claim: GradientClaim) -> None:
    longitude = np.linspace(-math.pi, math.pi, 361)
    latitude = np.linspace(-math.pi / 2, math.pi / 2, 181)
    lon, lat = np.meshgrid(longitude, latitude)
    directions = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], axis=-1)
    relative = cube_recipe_density(directions) * 4 * math.pi
    image = ax.pcolormesh(np.degrees(lon), np.degrees(lat), relative, cmap="magma", shading="auto",
                          vmin=0.5, vmax=2.75)
    figure.colorbar(image, ax=ax, shrink=0.85, label="analytic density / uniform")
    perlin = claim.measurements[3][0]
    table = np.array(Tables.noise_c().g3)   # measurements[d][0] is this table (claim_tables)
    table /= np.linalg.norm(table, axis=1, keepdims=True)
    ax.plot(np.degrees(np.arctan2(table[:, 1], table[:, 0])), np.degrees(np.arcsin(np.clip(table[:, 2], -1, 1))),
            "o", markersize=2.5, markerfacecolor="white", markeredgecolor="black", markeredgewidth=0.4)
    for label, centres, marker in (("axes", "axes", "s"), ("diagonals", "diagonals", "^")):
        c = class_directions(3)[centres]
        ax.plot(np.degrees(np.arctan2(c[:, 1], c[:, 0])), np.degrees(np.arcsin(c[:, 2])), marker, markersize=6,
                markerfacecolor="none", markeredgecolor="cyan", label=label)
    ax.set_xlabel("longitude (degrees)", fontsize=8)
    ax.set_ylabel("latitude (degrees)", fontsize=8)
    counts = perlin.recipe_directions.classes
    ax.set_title(f"Perlin's noise.c 3D table (dots): {counts['diagonals'].observed} near diagonals, "
                 f"{counts['axes'].observed} near axes\n(uniform: {counts['diagonals'].uniform_expected:.0f} "
                 f"± {counts['diagonals'].uniform_spread:.0f} and {counts['axes'].uniform_expected:.0f} "
                 f"± {counts['axes'].uniform_spread:.0f})", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_xlim(-180, 180)
    ax.set_ylim(-90, 90)


def _alignment_panel(ax, claim: GradientClaim) -> None:
    groups = [(dim, degrees) for dim in (3, 2) for degrees in ALIGNMENT_DEGREES]
    for x, (dim, degrees) in enumerate(groups):
        expected = cap_fraction(degrees, dim)
        for offset, which in ((-0.26, "recipe"), (0.0, "uniform"), (0.26, "edges")):
            values = np.array([m.alignment[which][degrees] for m in claim.measurements[dim]]) / expected
            ax.bar(x + offset, values.mean(), width=0.24, color=COLOURS[which], alpha=0.55,
                   label=LABELS[which] if x == 0 else None)
            ax.plot(np.full(values.size, x + offset), values, "o", color=COLOURS[which], markersize=2.5)
        p, _ = claim.recipe_alignment[dim][degrees]
        ax.plot(x - 0.26, p / expected, "D", color="black", markersize=5,
                label="recipe, independent pairs (Monte-Carlo)" if x == 0 else None)
    ax.axhline(1.0, color="black", linewidth=0.6)
    ax.set_xticks(range(len(groups)), [f"{dim}D within {d:g}°" for dim, d in groups], fontsize=8)
    ax.set_ylabel("aligned neighbour pairs / uniform expectation", fontsize=8)
    ax.set_title("how often neighbouring corners' gradients nearly align", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")


def _tail_panel(ax, claim: GradientClaim) -> None:
    shown = TAIL_SD <= 3.6
    for dim, style in ((3, "-"), (2, "--")):
        ms = claim.measurements[dim]
        for which in ("recipe", "edges"):
            ratios = [paired_ratio((m.extremes[which].tail[i] for m in ms), (m.extremes["uniform"].tail[i] for m in ms))
                      for i in np.flatnonzero(shown)]
            mean = np.array([r.mean for r in ratios])
            error = np.nan_to_num(np.array([r.error for r in ratios]))
            ax.plot(TAIL_SD[shown], mean, style, color=COLOURS[which], label=f"{dim}D: {LABELS[which]}")
            ax.fill_between(TAIL_SD[shown], mean - 2 * error, mean + 2 * error, color=COLOURS[which], alpha=0.15,
                            linewidth=0)
    ax.axhline(1.0, color=COLOURS["uniform"], linewidth=1.0, label="uniform table (reference)")
    ax.axvline(THRESHOLD_SD, color="0.5", linewidth=0.6, linestyle=":")
    ax.set_yscale("log")
    ax.set_ylim(0.3, 30)
    ax.set_xlabel("threshold t (standard deviations of each noise)", fontsize=8)
    ax.set_ylabel("P(|n| > t sd) / same for the uniform table", fontsize=8)
    s3 = claim.summaries[3]
    ax.set_title(f"the noise's tail (bands: ±2 standard errors over tables)\n3D: beyond {THRESHOLD_SD:g} sd "
                 f"×{s3['ratio beyond_threshold'].format(2)}, 99.9th percentile ×{s3['ratio p999'].format(3)}, "
                 f"sd ×{s3['ratio sd'].format(3)}", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")


def gradient_claim_figure(claim: GradientClaim) -> Figure:
    """The four-panel figure of the gradient claim."""
    figure = Figure(figsize=(13, 9.5), layout="constrained")
    (a, b), (c, d) = figure.subplots(2, 2)
    _density_panel(a, claim)
    _sphere_panel(figure, b, claim)
    _alignment_panel(c, claim)
    _tail_panel(d, claim)
    for ax in (a, b, c, d):
        ax.tick_params(labelsize=7)
    s3 = claim.summaries[3]
    figure.suptitle(f"noise.c's gradient recipe, {len(claim.measurements[3])} tables (3D): within {CONE_DEGREES:g}° of "
                    f"the diagonals ×{s3['recipe diagonals density'].format(3)} the uniform density, of the axes "
                    f"×{s3['recipe axes density'].format(3)}\nneighbouring gradients within {ALIGNMENT_DEGREES[0]:g}° "
                    f"×{s3['ratio aligned 15'].format(2)} as often as with a uniform table of the same permutation\n"
                    f"the noise: sd ×{s3['ratio sd'].format(3)}, 99.9th percentile of |n| ×{s3['ratio p999'].format(3)}, "
                    f"samples beyond {THRESHOLD_SD:g} sd ×{s3['ratio beyond_threshold'].format(2)} "
                    "(± standard errors over tables)", fontsize=10.5)
    return figure
