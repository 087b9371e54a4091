"""The figures of Perlin's two 2002 changes, regenerated and measured: ``pyperlin-cl figures``.

Four comparison images, as in the seed document's figures 1.1 to 1.4 -- each change is
shown alone, the other part of the variant held fixed:

* 1.1 / 1.2: fade (1.1) cubic vs (1.2) quintic, both with the 16 edge gradients; a bump-lit
  height field (where the creases of the cubic fade show in the shading) beside a map of
  the second derivative (the Laplacian of the slice), which jumps at every cell face for
  the cubic fade.
* 1.3 / 1.4: the random unit-gradient table of noise.c vs the 16 edge gradients, both with
  the quintic fade; a high-contrast slice (colours saturate at 3 standard deviations,
  contours at 2.5) where clumps of high values show.

plus the second derivative along a line crossing cell faces, value histograms of both
gradient sets, the gradient claim measured on several tables (``gradient-claim.png``,
:mod:`.gradient_claim_noise`), and ``figures.md`` with the measured numbers
(:mod:`pyperlin_cl.study.artefacts`, :mod:`.gradient_claim_report`).
The output depends only on the options and the device's arithmetic: same inputs, same bytes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..version import __version__
from ..io.atomic import atomic_path, check_writable
from ..noise import Noise
from ..variants import Variant
from . import fade_jump
from .artefacts import (LINE_Y, LINE_Z, JumpMeasurement, ValueStatistics, line_values, measurement_dtype,
                        second_derivative, second_derivative_jumps, value_statistics)
from .gradient_claim_figure import gradient_claim_figure
from .gradient_claim_noise import measure_gradient_claim
from .gradient_claim_report import gradient_claim_markdown
from .preview import save_png

#: The variants compared: each change alone. Fade figures 1.1 / 1.2: CUBIC_EDGES vs
#: QUINTIC_EDGES; gradient figures 1.3 / 1.4: QUINTIC_RANDOM vs QUINTIC_EDGES.
CUBIC_EDGES = Variant("cubic", "edges")
QUINTIC_EDGES = Variant("quintic", "edges")
QUINTIC_RANDOM = Variant("quintic", "random")

#: Cells across the fade images and the gradient images.
FADE_CELLS = 4
GRADIENT_CELLS = 12
#: The slices are the plane z = SLICE_Z, off the lattice.
SLICE_Z = 0.43

FILES = {
    "fade_cubic": "figure-1.1-cubic-fade.png",
    "fade_quintic": "figure-1.2-quintic-fade.png",
    "gradients_random": "figure-1.3-random-gradients.png",
    "gradients_edges": "figure-1.4-edge-gradients.png",
    "second_derivative": "second-derivative.png",
    "histograms": "value-histograms.png",
    "gradient_claim": "gradient-claim.png",
    "markdown": "figures.md",
}


def slice_values(noise: Noise, cells: int, size: int) -> tuple[np.ndarray, float]:
    """A size x size slice z = SLICE_Z of 3D noise over ``cells`` cells, and its step (cells per pixel)."""
    step = cells / size
    return noise.grid((1, size, size), origin=(0.0, 0.0, SLICE_Z), step=step)[0].astype(np.float64), step


def bump_shading(height: np.ndarray, step: float, strength: float = 0.8) -> np.ndarray:
    """Blinn-Phong shading in [0, 1] of the height field ``strength * height`` lit from the upper left."""
    dy, dx = np.gradient(strength * height, step)
    normal = np.stack([-dx, -dy, np.ones_like(dx)])
    normal /= np.linalg.norm(normal, axis=0)
    light = np.array([-0.45, -0.55, 0.7])
    light /= np.linalg.norm(light)
    halfway = light + np.array([0.0, 0.0, 1.0])
    halfway /= np.linalg.norm(halfway)
    diffuse = np.clip(np.tensordot(light, normal, axes=1), 0.0, None)
    specular = np.clip(np.tensordot(halfway, normal, axes=1), 0.0, None) ** 40
    return np.clip(0.15 + 0.6 * diffuse + 0.4 * specular, 0.0, 1.0)


def laplacian(values: np.ndarray, step: float) -> np.ndarray:
    """Five-point Laplacian of a 2D array (interior samples)."""
    centre = values[1:-1, 1:-1]
    return (values[:-2, 1:-1] + values[2:, 1:-1] + values[1:-1, :-2] + values[1:-1, 2:] - 4 * centre) / step**2


def _fade_figure(noise: Noise, label: str, size: int) -> Figure:
    values, step = slice_values(noise, FADE_CELLS, size)
    curvature = laplacian(values, step)
    limit = float(np.percentile(np.abs(curvature), 99))
    figure = Figure(figsize=(8.4, 4.4), layout="constrained")
    left, right = figure.subplots(1, 2)
    extent = (0, FADE_CELLS, FADE_CELLS, 0)
    left.imshow(bump_shading(values, step), cmap="gray", vmin=0, vmax=1, extent=extent, interpolation="nearest")
    left.set_title("bump-lit height field", fontsize=9)
    image = right.imshow(curvature, cmap="RdBu_r", vmin=-limit, vmax=limit, extent=extent, interpolation="nearest")
    right.set_title("second derivative (Laplacian)", fontsize=9)
    figure.colorbar(image, ax=right, shrink=0.8)
    for ax in (left, right):
        ax.set_xlabel("x (cells)", fontsize=8)
        ax.set_ylabel("y (cells)", fontsize=8)
        ax.tick_params(labelsize=7)
    figure.suptitle(f"{label}: {noise.variant.name} noise, slice z = {SLICE_Z}", fontsize=10)
    return figure


def _gradient_figure(noise: Noise, label: str, stats: ValueStatistics, size: int) -> Figure:
    values, _ = slice_values(noise, GRADIENT_CELLS, size)
    scaled = values / stats.std
    figure = Figure(figsize=(5.4, 4.6), layout="constrained")
    ax = figure.subplots()
    extent = (0, GRADIENT_CELLS, GRADIENT_CELLS, 0)
    image = ax.imshow(scaled, cmap="RdBu_r", vmin=-3, vmax=3, extent=extent, interpolation="nearest")
    grid_y, grid_x = (np.arange(size) + 0.5) * GRADIENT_CELLS / size, (np.arange(size) + 0.5) * GRADIENT_CELLS / size
    ax.contour(grid_x, grid_y, scaled, levels=[-2.5, 2.5], colors="black", linewidths=0.6)
    figure.colorbar(image, ax=ax, shrink=0.85, label="value / standard deviation")
    ax.set_xlabel("x (cells)", fontsize=8)
    ax.set_ylabel("y (cells)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.set_title(f"{label}: {noise.variant.name}, slice z = {SLICE_Z}\ncontours at +-2.5 sd "
                 f"(sd = {stats.std:.3f})", fontsize=9)
    return figure


def _second_derivative_figure(noises: list[Noise], jumps: list[JumpMeasurement]) -> Figure:
    figure = Figure(figsize=(8, 5), layout="constrained")
    axes = figure.subplots(len(noises), 1, sharex=True, squeeze=False)[:, 0]
    cells = 4
    for ax, noise, jump in zip(axes, noises, jumps):
        x, values, step = line_values(noise, cells, 1)
        d2 = second_derivative(values[0], step)
        ax.plot(x[1:-1], d2, linewidth=0.9, color="tab:blue")
        for face in range(1, cells):
            ax.axvline(face, color="gray", linewidth=0.6, linestyle="--")
        ax.set_ylabel("d2 noise / dx2", fontsize=8)
        ax.set_title(f"{noise.variant.name} ({noise.variant.fade} fade): median jump at faces "
                     f"{jump.median_jump:.3g}, {jump.ratio:.1f}x the change inside cells", fontsize=9)
        ax.tick_params(labelsize=7)
    axes[-1].set_xlabel(f"x (cells) along y = {LINE_Y}, z = {LINE_Z}; dashed: cell faces", fontsize=8)
    return figure


def _histogram_figure(stats: list[ValueStatistics]) -> Figure:
    figure = Figure(figsize=(9, 3.8), layout="constrained")
    raw, standard = figure.subplots(1, 2)
    for entry, colour in zip(stats, ("tab:orange", "tab:blue")):
        centres = 0.5 * (entry.edges[:-1] + entry.edges[1:])
        width = entry.edges[1] - entry.edges[0]
        density = entry.histogram / (entry.samples * width)
        raw.plot(centres, density, drawstyle="steps-mid", color=colour, label=entry.variant)
        for extreme in (entry.minimum, entry.maximum):
            raw.axvline(extreme, color=colour, linewidth=0.7, linestyle=":")
        standard.semilogy(centres / entry.std, density * entry.std, drawstyle="steps-mid", color=colour,
                          label=f"{entry.variant} (max |v| = {entry.extreme_over_std:.2f} sd)")
    raw.set_xlabel("noise value (dotted: extremes)", fontsize=8)
    raw.set_ylabel("density", fontsize=8)
    standard.set_xlabel("value / standard deviation", fontsize=8)
    standard.set_ylabel("density (log)", fontsize=8)
    for ax in (raw, standard):
        ax.legend(fontsize=7)
        ax.tick_params(labelsize=7)
    figure.suptitle(f"3D values, {stats[0].samples} samples each: random vs edge gradients (quintic fade)",
                    fontsize=10)
    return figure


@dataclass(frozen=True)
class Measurements:
    """Everything figures.md reports."""

    dtype: str
    device: str
    jumps: list[JumpMeasurement]
    jumps_half_step: list[JumpMeasurement]
    stats: list[ValueStatistics]


def _markdown(m: Measurements, size: int, tables: int) -> str:
    lines = [
        "# Perlin's 2002 changes, regenerated and measured",
        "",
        f"Written by `pyperlin-cl figures --size {size} --tables {tables}` (pyperlin-cl {__version__}, {m.dtype} arithmetic; "
        "the same command writes the same files). Each change is shown alone: the fade comparison uses "
        "the 16 edge gradients for both, the gradient comparison the quintic fade for both.",
        "",
        "## Fade (1.1) 3t^2 - 2t^3 vs (1.2) 6t^5 - 15t^4 + 10t^3",
        "",
        "| (1.1) cubic fade | (1.2) quintic fade |",
        "|---|---|",
        f"| ![cubic fade]({FILES['fade_cubic']}) | ![quintic fade]({FILES['fade_quintic']}) |",
        "",
        f"![second derivative along a line]({FILES['second_derivative']})",
        "",
        "Second derivative d2/dx2 along 8 lines parallel to x (y, z off the lattice) crossing the faces "
        "x = 1..15, by central differences with h = 1/256 cell whose stencils stay on one side of each "
        "face. *Jump* is the change of the difference across a face; *inside cells* is the same change "
        "between stencils that do not touch a face (2h f''' for a smooth second derivative). Halving h "
        "leaves a true jump unchanged and halves a finite-difference change.",
        "",
        "| variant | faces | median jump | max jump | median change inside cells | jump / inside | "
        "median jump at h/2 | RMS of d2/dx2 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for jump, half in zip(m.jumps, m.jumps_half_step):
        lines.append(f"| {jump.variant} | {jump.faces} | {jump.median_jump:.4g} | {jump.max_jump:.4g} | "
                     f"{jump.median_interior:.4g} | {jump.ratio:.3g} | {half.median_jump:.4g} | "
                     f"{jump.rms_second_derivative:.4g} |")
    lines += [
        "",
        "## Random gradient table (noise.c) vs the 16 edge gradients",
        "",
        "| (1.3) random gradients | (1.4) edge gradients |",
        "|---|---|",
        f"| ![random gradients]({FILES['gradients_random']}) | ![edge gradients]({FILES['gradients_edges']}) |",
        "",
        f"![value histograms]({FILES['histograms']})",
        "",
        f"Values of 3D noise on a {round(m.stats[0].samples ** (1 / 3))}^3 grid with spacing 0.3671875 cells "
        "(incommensurate with the lattice).",
        "",
        "| variant | samples | min | max | standard deviation | max abs / sd | fraction beyond 3 sd | "
        "excess kurtosis |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in m.stats:
        lines.append(f"| {s.variant} | {s.samples} | {s.minimum:.4f} | {s.maximum:.4f} | {s.std:.4f} | "
                     f"{s.extreme_over_std:.3f} | {s.beyond_3_std:.2e} | {s.excess_kurtosis:.3f} |")
    random_stats, edge_stats = m.stats
    lines += [
        "",
        "Value histograms (bins of width "
        f"{random_stats.edges[1] - random_stats.edges[0]:.4g} over [{random_stats.edges[0]:g}, "
        f"{random_stats.edges[-1]:g}]; counts):",
        "",
        "| bin centre | " + " | ".join(s.variant for s in m.stats) + " |",
        "|---|" + "---|" * len(m.stats),
    ]
    centres = 0.5 * (random_stats.edges[:-1] + random_stats.edges[1:])
    for i, centre in enumerate(centres):
        counts = [int(s.histogram[i]) for s in m.stats]
        if any(counts):
            lines.append(f"| {centre:+.4f} | " + " | ".join(map(str, counts)) + " |")
    lines.append("")
    return "\n".join(lines)


def measure(device=None) -> tuple[Measurements, dict[str, Noise]]:
    """The numbers of figures.md, and the noises the images are drawn from."""
    probe = Noise(QUINTIC_EDGES, device=device)
    dtype = measurement_dtype(probe.device)
    fade_noises = [Noise(v, dtype=dtype, device=device) for v in (CUBIC_EDGES, QUINTIC_EDGES)]
    jumps = [second_derivative_jumps(n) for n in fade_noises]
    jumps_half = [second_derivative_jumps(n, samples_per_cell=512) for n in fade_noises]
    gradient_noises = [Noise(v, dtype=dtype, device=device) for v in (QUINTIC_RANDOM, QUINTIC_EDGES)]
    stats = [value_statistics(n) for n in gradient_noises]
    noises = {"fade_cubic": fade_noises[0], "fade_quintic": fade_noises[1],
              "gradients_random": gradient_noises[0], "gradients_edges": gradient_noises[1]}
    return Measurements(dtype, probe.device.name.strip(), jumps, jumps_half, stats), noises


#: Tables the gradient claim is measured on by default (Perlin's and seeds 1..15).
CLAIM_TABLES = 16


def write_figures(folder: "str | Path", size: int = 384, device=None, force: bool = False,
                  tables: int = CLAIM_TABLES) -> list[Path]:
    """Write the images and figures.md into ``folder``; returns the paths written.

    ``tables``: how many gradient tables the gradient claim is measured on (the error bars
    shrink as 1/sqrt(tables); each takes a few seconds on a CPU device).
    """
    if isinstance(tables, bool) or not isinstance(tables, int):
        raise TypeError(f"tables must be an int (gradient tables measured), got {type(tables).__name__}")
    if tables < 1:
        raise ValueError(f"tables must be at least 1 (gradient tables measured), got {tables}")
    folder = Path(folder)
    paths = {key: folder / name for key, name in FILES.items()}
    for path in paths.values():
        check_writable(path, force, "force")
    m, noises = measure(device)
    claim = measure_gradient_claim(tables, device=device)
    save_png(_fade_figure(noises["fade_cubic"], "(1.1) cubic fade", size), paths["fade_cubic"])
    save_png(_fade_figure(noises["fade_quintic"], "(1.2) quintic fade", size), paths["fade_quintic"])
    save_png(_gradient_figure(noises["gradients_random"], "(1.3) random gradients", m.stats[0], size),
             paths["gradients_random"])
    save_png(_gradient_figure(noises["gradients_edges"], "(1.4) edge gradients", m.stats[1], size),
             paths["gradients_edges"])
    save_png(_second_derivative_figure([noises["fade_cubic"], noises["fade_quintic"]], m.jumps),
             paths["second_derivative"])
    save_png(_histogram_figure(m.stats), paths["histograms"])
    save_png(gradient_claim_figure(claim), paths["gradient_claim"])
    text = _markdown(m, size, tables) + "\n" + gradient_claim_markdown(claim, FILES["gradient_claim"])
    with atomic_path(paths["markdown"]) as temporary:
        # the exact one-sided second derivatives at faces beside the estimates (fade_jump.py)
        exact = fade_jump.markdown([noises["fade_cubic"], noises["fade_quintic"]])
        temporary.write_text(_markdown(m, size, tables) + exact + "\n" + gradient_claim_markdown(claim, FILES["gradient_claim"]),
                             encoding="utf-8")
    return list(paths.values())
