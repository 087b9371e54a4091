"""The benchmark's figures: every case's throughput, and throughput against octave count.

Both are drawn with matplotlib's object API on the Agg canvas, at sizes and fonts meant to be
read as they are written (no zooming): case labels at 9 pt, 110 dpi. Bars are coloured by
implementation; a peer library is marked only on the rows of what it implements
(:func:`~.against_peers.peer_comparable`: the improved variant, not periodic, fBm).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .against_peers import peer_comparable

#: Bar colour of each grid implementation (colour-blind safe pair), and the peers' markers.
IMPL_COLOURS = {"direct": "#0072B2", "runs": "#E69F00"}
PEER_STYLES = {"noise": ("v", "#009E73"), "pyfastnoiselite": ("D", "#CC79A7"), "vnoise": ("s", "#56B4E9"),
               "FastNoise2 1 thread": ("^", "#F0E442"), "FastNoise2 2 threads": ("P", "#000000")}
#: Line style of each fractal sum in the octave figure.
FRACTAL_LINES = {"fbm": "-", "ridged": ":"}
DPI = 110


def _save(figure: Figure, path: Path) -> None:
    FigureCanvasAgg(figure)
    figure.savefig(path, dpi=DPI, metadata={"Software": None})


def _title(report: dict) -> str:
    m = report["machine"]
    return f"pyperlin-cl on {m['device']} ({m['cpu_threads']} CPU threads)"


def plot(report: dict, path: Path) -> None:
    """Kernel-only (bars, coloured by implementation) and end-to-end throughput of every case on a
    log scale, the compute roofline per case, the store-only limit, and peers on their rows."""
    cases = report["cases"]
    y = np.arange(len(cases))
    figure = Figure(figsize=(11, 0.34 * len(cases) + 2.6), layout="constrained")
    ax = figure.add_subplot()
    for impl, colour in IMPL_COLOURS.items():
        rows = [i for i, c in enumerate(cases) if c["impl"] == impl]
        if rows:
            ax.barh(rows, [cases[i]["results"]["kernel"]["median"] for i in rows], color=colour, height=0.7,
                    label=f"kernel only, {impl}")
    ax.scatter([c["results"]["e2e_reused"]["median"] for c in cases], y, color="black", marker="|", s=160,
               linewidths=2, label="end-to-end, into a reused out=", zorder=3)
    ax.scatter([c["results"]["roofline_ms"] for c in cases], y, color="#D55E00", marker="x", s=36,
               label="compute roofline (counted operations)", zorder=3)
    for name, (marker, colour) in PEER_STYLES.items():
        rows, rates = [], []
        for i, c in enumerate(cases):
            peer = report["peers"].get(f"{c['dim']}D {c['octaves']}oct", {}).get(name)
            if peer is not None and peer_comparable(c):
                rows.append(i)
                rates.append(peer["median"])
        if rows:
            ax.scatter(rates, rows, marker=marker, color=colour, edgecolors="black", linewidths=0.5, s=42,
                       label=f"peer: {name}", zorder=4)
    for dtype, lim in report["limits"].items():
        ax.axvline(lim["store_kernel_gs"] * 1e3, color="#444444", linestyle="--" if dtype == "float32" else ":",
                   linewidth=1.2, label=f"store-only kernel, {dtype}")
    ax.set_xscale("log")
    ax.set_yticks(y, [c["label"] for c in cases], fontsize=9)
    ax.set_ylim(len(cases) - 0.5, -0.5)
    ax.set_xlabel("Msamples/s (log scale; longer is faster)", fontsize=10)
    ax.tick_params(axis="x", labelsize=9)
    ax.set_title(_title(report), fontsize=11)
    ax.grid(axis="x", which="both", linewidth=0.4, alpha=0.5)
    figure.legend(*ax.get_legend_handles_labels(), fontsize=9, loc="outside lower center", ncol=3, frameon=False)
    _save(figure, path)


def octave_series(report: dict) -> tuple[str, dict[str, list[tuple[int, float]]], dict[str, list[tuple[int, float]]]]:
    """What :func:`plot_octaves` draws: a title, and per implementation (and fractal sum: each
    on its own line, ``"runs"`` for fBm, ``"runs ridged"``) and per peer the (octaves,
    kernel-only Ms/s) points of the improved float32, non-periodic cases of the highest
    dimension measured."""
    cases = [c for c in report["cases"] if c["variant"] == "improved" and c["dtype"] == "float32"
             and not c["periodic"]]
    if not cases:
        return "", {}, {}
    dim = max(c["dim"] for c in cases)
    cases = sorted((c for c in cases if c["dim"] == dim), key=lambda c: c["octaves"])
    ours: dict[str, list[tuple[int, float]]] = {}
    for c in cases:
        fractal = c.get("fractal", "fbm")
        name = c["impl"] if fractal == "fbm" else f"{c['impl']} {fractal}"
        ours.setdefault(name, []).append((c["octaves"], c["results"]["kernel"]["median"]))
    peers: dict[str, list[tuple[int, float]]] = {}
    for octaves in sorted({c["octaves"] for c in cases}):
        for name, peer in report["peers"].get(f"{dim}D {octaves}oct", {}).items():
            peers.setdefault(name, []).append((octaves, peer["median"]))
    shape = "×".join(map(str, cases[0]["shape"]))
    return f"{dim}D improved float32, {shape} samples", ours, peers


def plot_octaves(report: dict, path: Path) -> bool:
    """A small figure: kernel-only throughput against octave count, one line per implementation,
    peers dashed. Returns False (nothing written) when the run has fewer than two octave counts."""
    title, ours, peers = octave_series(report)
    if not ours or max(len(points) for points in ours.values()) < 2:
        return False
    figure = Figure(figsize=(7.5, 4), layout="constrained")
    ax = figure.add_subplot()
    for name, points in ours.items():
        xs, ys = zip(*points)
        impl, _, fractal = name.partition(" ")
        ax.plot(xs, ys, marker="o", linewidth=2.2, color=IMPL_COLOURS.get(impl),
                linestyle=FRACTAL_LINES.get(fractal or "fbm", "-"),
                label=f"pyperlin-cl {impl}" + (f", {fractal}" if fractal else ", fBm"))
        ax.annotate(f"{ys[-1]:.0f}", (xs[-1], ys[-1]), textcoords="offset points", xytext=(6, 0), fontsize=9,
                    va="center")
    for name, points in peers.items():
        xs, ys = zip(*points)
        marker, colour = PEER_STYLES.get(name, ("o", "grey"))
        ax.plot(xs, ys, marker=marker, linestyle="--", linewidth=1.4, color=colour, label=f"{name} (end to end)")
    octaves = sorted({x for points in ours.values() for x, _ in points})
    ax.set_xticks(octaves)
    ax.set_yscale("log")
    ax.set_xlabel("octaves", fontsize=11)
    ax.set_ylabel("Msamples/s, kernel only (log)", fontsize=11)
    ax.tick_params(labelsize=10)
    ax.grid(which="both", linewidth=0.4, alpha=0.5)
    ax.set_title(f"{title}\n{report['machine']['device']}", fontsize=10)
    ax.legend(fontsize=9, frameon=False, loc="center left", bbox_to_anchor=(1.02, 0.5))
    _save(figure, path)
    return True


def octave_plot_path(plot_path: Path) -> Path:
    """Where the octave figure goes beside the main plot: ``NAME-octaves.png``."""
    return plot_path.with_name(f"{plot_path.stem}-octaves{plot_path.suffix or '.png'}")
