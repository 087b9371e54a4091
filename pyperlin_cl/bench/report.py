"""The benchmark's report: each case against the limits and peers, as markdown, JSON and a plot."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .cases import Case
from .peers import PEERS
from .points import points_markdown


def compare(cases: list[Case], limits: dict, peers: dict) -> None:
    """Add to each case's results its binding limit (store or compute roofline), its fraction
    of it, and (improved variant, the one the peers implement) its ratio to every peer."""
    for case in cases:
        lim = limits[case.dtype]
        roofline = lim["fma_rate_g"] * 1e3 / case.results["ops_per_sample"]  # Ms/s
        store = lim["store_kernel_gs"] * 1e3
        binding = min(roofline, store)
        case.results["roofline_ms"] = roofline
        case.results["binding_limit"] = "compute" if roofline < store else "store"
        case.results["fraction_of_limit"] = case.results["kernel"]["median"] / binding
        case.results["vs_peers"] = {}
        if case.variant == "improved" and case.fractal == "fbm":   # the peers time fBm
            for name, peer in peers.get(f"{case.dim}D {case.octaves}oct", {}).items():
                case.results["vs_peers"][name] = {
                    "kernel": case.results["kernel"]["median"] / peer["median"],
                    "e2e_reused": case.results["e2e_reused"]["median"] / peer["median"]}


def write_json(report: dict, path: Path) -> None:
    path.write_text(json.dumps(report, indent=1))


def _summary_lines(report: dict) -> list[str]:
    """The lines above the table: machine, limits, overheads, first run, side by side, peers."""
    m = report["machine"]
    lines = [f"Device: {m['device']} ({m['platform_version']}); CPU: {m['cpu_model']}, {m['cpu_threads']} threads, "
             f"{m['compute_units']} compute units; {report['repeats']} runs after a warm-up, median [min–max]; "
             f"grids span {report['cells_per_axis']} cells per axis.", ""]
    for dtype, lim in report["limits"].items():
        lines.append(f"Limits ({dtype}): store-only kernel {lim['store_kernel_gs']:.2f} Gs/s, numpy fill "
                     f"{lim['numpy_fill_warm_gs']:.2f} Gs/s warm / {lim['numpy_fill_fresh_gs']:.2f} fresh, "
                     f"FMA rate {lim['fma_rate_g']:.1f} G/s")
    lines.append("")
    lines.append("32³ grid, improved float32: " + "; ".join(
        f"{impl}: new Noise's first grid {o['first_grid_s']:.3f} s, later calls {1e3 * o['per_call_s']:.2f} ms "
        f"(min {1e3 * o['per_call_min_s']:.2f})" for impl, o in report["overhead_32cubed"].items()))
    first = dict(report["first_build"])
    floor = first.pop("one_line_kernel", None)
    lines.append("First run on a machine (a process with empty compiler caches; improved float32, "
                 "default implementation, 32³): " + "; ".join(
                     f"{octaves} oct: import {b['import_s']:.2f} s, Noise {b['construct_s']:.2f} s, "
                     f"first grid {b['first_grid_s']:.2f} s" for octaves, b in first.items())
                 + ("" if floor is None else
                    f"; the compiler's floor, a one-line kernel: build {floor['build_s']:.2f} s, "
                    f"first launch {floor['first_launch_s']:.2f} s"))
    if report.get("side_by_side_3d"):
        lines.append("Side by side (3D, default implementation, kernel-only, calls alternating; median Ms/s, "
                     "× slower than improved float32): " + "; ".join(
                         f"{octaves} oct: " + ", ".join(
                             f"{label} {r['median']:.0f}" + ("" if label == "improved float32" else
                                                              f" ({r['slower_than_improved_float32']:.2f}×)")
                             for label, r in rates.items())
                         for octaves, rates in report["side_by_side_3d"].items()))
    if report["peers"]:
        lines.append("")
        lines.append("Peers (Ms/s): " + "; ".join(
            f"{key}: " + ", ".join(f"{n} {r['median']:.1f}" for n, r in ps.items())
            for key, ps in report["peers"].items()))
    return lines


def markdown(report: dict) -> str:
    """The report as markdown: machine line, limits, peers, then one row per case."""
    lines = _summary_lines(report)
    peer_names = [n for n in PEERS if any(n in ps for ps in report["peers"].values())]
    lines += ["", "| case | shape | kernel Ms/s | by CPU time | end-to-end reused | fresh | build cold / cached s | "
              "limit (fraction) | " + " | ".join(f"× {n} (kernel/e2e)" for n in peer_names) + " |",
              "|" + "---|" * (8 + len(peer_names))]
    for case in report["cases"]:
        r = case["results"]
        k, e, f = r["kernel"], r["e2e_reused"], r["e2e_fresh"]
        ratios = [f"{r['vs_peers'][n]['kernel']:.0f}× / {r['vs_peers'][n]['e2e_reused']:.0f}×"
                  if n in r["vs_peers"] else "" for n in peer_names]
        cpu = r.get("kernel_cpu_time")
        lines.append(
            f"| {case['label']} | {'×'.join(map(str, case['shape']))} | "
            f"{k['median']:.0f} [{k['min']:.0f}–{k['max']:.0f}] | "
            f"{'' if cpu is None else format(cpu['median'], '.0f')} | "
            f"{e['median']:.0f} [{e['min']:.0f}–{e['max']:.0f}] | {f['median']:.0f} | "
            f"{r['build_cold_s']:.2f} / {r['build_cached_s']:.4f} | {r['binding_limit']} "
            f"({100 * r['fraction_of_limit']:.0f}%) | " + " | ".join(ratios) + " |")
    if report.get("points"):
        lines.append(points_markdown(report["points"]))
    return "\n".join(lines)


def plot(report: dict, path: Path) -> None:
    """Kernel-only and end-to-end throughput per case (log scale), peers and limits marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = report["cases"]
    labels = [c["label"] for c in cases]
    y = np.arange(len(cases))
    fig, ax = plt.subplots(figsize=(10, 0.32 * len(cases) + 2.2))
    ax.barh(y, [c["results"]["kernel"]["median"] for c in cases], color="tab:blue", label="kernel only")
    ax.scatter([c["results"]["e2e_reused"]["median"] for c in cases], y, color="black", marker="|", s=120,
               label="end-to-end, reused out=", zorder=3)
    ax.scatter([c["results"]["roofline_ms"] for c in cases], y, color="tab:red", marker="x", s=30,
               label="compute roofline (counted ops)", zorder=3)
    markers = {"noise": "v", "pyfastnoiselite": "D", "vnoise": "s"}
    for name, marker in markers.items():
        xs, ys = [], []
        for i, c in enumerate(cases):
            peer = report["peers"].get(f"{c['dim']}D {c['octaves']}oct", {}).get(name)
            if peer is not None:
                xs.append(peer["median"])
                ys.append(i)
        if xs:
            ax.scatter(xs, ys, marker=marker, color="tab:orange", s=25, label=f"peer: {name}", zorder=3)
    for dtype, lim in report["limits"].items():
        ax.axvline(lim["store_kernel_gs"] * 1e3, color="tab:green", linestyle="--" if dtype == "float32" else ":",
                   label=f"store-only kernel ({dtype})")
    ax.set_xscale("log")
    ax.set_yticks(y, labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("Msamples/s (log)")
    m = report["machine"]
    ax.set_title(f"pyperlin-cl on {m['device']} ({m['cpu_threads']} threads)", fontsize=9)
    ax.grid(axis="x", which="both", linewidth=0.3, alpha=0.5)
    fig.legend(*ax.get_legend_handles_labels(), fontsize=7, loc="lower center", ncol=4, frameon=False)
    fig.tight_layout(rect=(0, 1.1 / fig.get_figheight(), 1, 1))
    fig.savefig(path, dpi=64)
    plt.close(fig)
