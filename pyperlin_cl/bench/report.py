"""The benchmark's report: each case against the limits and peers, as markdown and JSON (the
figures are :mod:`.plots`')."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .cases import Case
from .peers import PEER_COLUMNS
from .points import points_markdown
from .wording import relative_speed

#: What each column of the table means, printed below it.
COLUMNS = """\
Columns: **kernel Ms/s**: million samples per second from the OpenCL event times of the grid's
kernels alone (median [min–max] of the runs); **by CPU time**: the same kernels' samples over
the process CPU time they took, spread over the device's threads (CPU devices: what the
kernel reaches with the cores to itself, little moved by other jobs); **end-to-end reused**:
wall time of `grid(out=...)` into an array made once; **fresh**: `grid()` into a new array
(its page faults included); **build cold / cached s**: a new `Noise`'s construction after the
program cache is cleared, and with the program cached; **limit (fraction)**: the lower of the
store-only kernel's rate and the compute roofline (counted operations at the measured FMA
rate), and the kernel's fraction of it; **× peer (kernel/e2e)**: our kernel-only and
end-to-end rates over the peer's, on the rows a peer implements (improved variant, not
periodic)."""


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
        if peer_comparable(case):
            for name, peer in peers.get(f"{case.dim}D {case.octaves}oct", {}).items():
                case.results["vs_peers"][name] = {
                    "kernel": case.results["kernel"]["median"] / peer["median"],
                    "e2e_reused": case.results["e2e_reused"]["median"] / peer["median"]}


def peer_comparable(case) -> bool:
    """Whether the peers implement ``case`` (a :class:`Case` or its JSON dict): the improved
    variant (their gradient and fade choices), without a period (they have none), fBm (the sum
    they are timed with)."""
    get = (lambda key: case[key]) if isinstance(case, dict) else (lambda key: getattr(case, key))
    fractal = case.get("fractal", "fbm") if isinstance(case, dict) else case.fractal
    return get("variant") == "improved" and not get("periodic") and fractal == "fbm"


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
        lines.append(_side_by_side_line(report))
    if report["peers"]:
        lines.append("")
        lines.append("Peers (Ms/s): " + "; ".join(
            f"{key}: " + ", ".join(f"{n} {r['median']:.1f}" for n, r in ps.items())
            for key, ps in report["peers"].items()))
    return lines


def markdown(report: dict) -> str:
    """The report as markdown: machine line, limits, peers, then one row per case."""
    lines = _summary_lines(report)
    peer_names = [n for n in PEER_COLUMNS if any(n in ps for ps in report["peers"].values())]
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
    lines += ["", COLUMNS]
    if report.get("points"):
        lines.append(points_markdown(report["points"]))
    return "\n".join(lines)


#: Within this fraction, the side-by-side pass and the table agree on improved float32.
AGREEMENT = 0.10


def _side_by_side_line(report: dict) -> str:
    """Ratios of the side-by-side pass (its rates are the table's business: one figure per case),
    and where that pass measured improved float32 far from the table's figure for the same
    case, the two figures and why they differ."""
    impl = report.get("side_by_side_impl")
    cases = {(c["dim"], c["variant"], c["dtype"], c["octaves"], c["periodic"], c["impl"]): c for c in report["cases"]}
    ratios, apart = [], []
    for octaves, rates in report["side_by_side_3d"].items():
        words = [f"{label} {relative_speed(r['slower_than_improved_float32'])}" for label, r in rates.items()
                 if label != "improved float32"]
        ratios.append(f"{octaves} oct: " + ", ".join(words))
        table = cases.get((3, "improved", "float32", int(octaves), False, impl))
        own = rates["improved float32"]["median"]
        if table is not None and abs(own / table["results"]["kernel"]["median"] - 1) > AGREEMENT:
            apart.append(f"{octaves} oct {own:.0f} here, {table['results']['kernel']['median']:.0f} in the table")
    line = (f"Side by side (3D, {impl or 'default'} implementation, kernel-only, the three kernels' calls "
            "alternating round by round, so that a busy spell falls on all alike), against improved float32: "
            + "; ".join(ratios) + ".")
    if apart:
        line += (" This pass's own rates for improved float32 (" + "; ".join(apart) + ") differ from the "
                 "table's: the same kernel and the same event timer, measured minutes apart, while the "
                 "machine's speed changed (other jobs on its cores; see the 'by CPU time' column). The "
                 "ratios above come from one pass; the table's rates are this run's figures per case.")
    return line
