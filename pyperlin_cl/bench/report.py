"""The benchmark's report: each case against the limits and peers, as markdown and JSON (the
figures are :mod:`.plots'`, the A/B table :mod:`.compare`'s)."""

from __future__ import annotations

import json
from pathlib import Path

from .against_peers import peer_comparable  # re-exported here, where it was
from .cases import Case
from .grouped import CPU_TIME_REASON
from .peers import PEER_COLUMNS
from .points import points_markdown
from .quality import CROWDING_DEGREES, UNIFORM_CROWDING

#: What each column of the table means, printed below it.
COLUMNS = """\
Columns: **kernel Ms/s**: million samples per second from the OpenCL event times of the grid's
kernels alone (median of the rounds, with the 95% interval of that median); **by CPU time**:
the same kernels' samples over the process CPU time they took, spread over the device's
threads (CPU devices: what the kernel reaches with the cores to itself, little moved by other
jobs); **end-to-end reused**: wall time of `grid(out=...)` into an array made once; **fresh**:
`grid()` into a new array (its page faults included); **build cold / cached s**: a new
`Noise`'s construction after the program cache is cleared, and with the program cached;
**limit (fraction)**: the lower of the store-only kernel's rate and the compute roofline
(counted operations at the measured FMA rate), and the kernel's fraction of it; **rounds**:
interleaved rounds of the case's group; **verdict**: for our cases, the time ratio to improved
at the same dtype and to float32 of the same variant, measured in the same rounds; for a peer's
row, our kernel-only and end-to-end times per sample against the peer's, in rounds of their
own. Peer rows give the peer's end-to-end rate (on the samples in the shape column)."""


def compare(cases: list[Case], limits: dict, peers: dict) -> None:
    """Add to each case's results its binding limit (store or compute roofline), its fraction
    of it, and (improved variant, the one the peers implement) its verdicts against each peer."""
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
                case.results["vs_peers"][name] = {"kernel": case.results["kernel"]["median"] / peer["median"],
                                                  "e2e_reused": case.results["e2e_reused"]["median"] / peer["median"]}


def write_json(report: dict, path: Path) -> None:
    path.write_text(json.dumps(report, indent=1))


def _summary_lines(report: dict) -> list[str]:
    """The lines above the tables: machine, limits, overheads, first run, how rounds stopped."""
    m = report["machine"]
    settings = report.get("rounds", {})
    lines = [f"Device: {m['device']} ({m['platform_version']}); CPU: {m['cpu_model']}, {m['cpu_threads']} threads, "
             f"{m['compute_units']} compute units; grids span {report['cells_per_axis']} cells per axis.", ""]
    if settings:
        lines.append(f"Rounds: at least {settings['min_rounds']} after a warm-up, then until every interval is "
                     f"narrower than {100 * settings['precision']:g}% or {settings['budget_s']:g} s per group have "
                     "passed. " + _budget_sentence(report))
        lines.append(_verdict_sentence(report))
        lines.append("")
    for dtype, lim in report["limits"].items():
        lines.append(f"Limits ({dtype}): store-only kernel {lim['store_kernel_gs']:.2f} Gs/s, numpy fill "
                     f"{lim['numpy_fill_warm_gs']:.2f} Gs/s warm / {lim['numpy_fill_fresh_gs']:.2f} fresh, "
                     f"FMA rate {lim['fma_rate_g']:.1f} G/s")
    if report.get("overhead_32cubed"):
        lines.append("")
        lines.append(f"32³ grid, {report.get('overhead_case', 'improved float32')}: " + "; ".join(
            f"{impl}: new Noise's first grid {o['first_grid_s']:.3f} s, later calls {1e3 * o['per_call_s']:.2f} ms "
            f"(min {1e3 * o['per_call_min_s']:.2f})" for impl, o in report["overhead_32cubed"].items()))
    first = dict(report.get("first_build") or {})
    floor = first.pop("one_line_kernel", None)
    if first:
        lines.append(f"First run on a machine (a process with empty compiler caches; "
                     f"{report.get('overhead_case', 'improved float32')}, default implementation, 32³): " + "; ".join(
                         f"{octaves} oct: import {b['import_s']:.2f} s, Noise {b['construct_s']:.2f} s, "
                         f"first grid {b['first_grid_s']:.2f} s" for octaves, b in first.items())
                     + ("" if floor is None else
                        f"; the compiler's floor, a one-line kernel: build {floor['build_s']:.2f} s, "
                        f"first launch {floor['first_launch_s']:.2f} s"))
    for line in report.get("missing_peers", {}).values():
        lines.append(line)
    for line in report.get("skipped", []):
        lines.append(line)
    return lines


def _budget_sentence(report: dict) -> str:
    groups = report.get("groups", [])
    short = [g for g in groups if g["budget_ran_out"]]
    peers_short = sorted(k for k, ps in report["peers"].items() if any(p.get("budget_ran_out") for p in ps.values()))
    if not short and not peers_short:
        return f"Every group reached the precision ({len(groups)} groups)."
    parts = [f"{len(groups) - len(short)} of {len(groups)} groups reached the precision"]
    if short:
        parts.append("the budget ran out first for " + "; ".join(
            f"{', '.join(g['cases'][:2])}{' …' if len(g['cases']) > 2 else ''} ({g['rounds']} rounds)"
            for g in short))
    if peers_short:
        parts.append("and for the peers of " + ", ".join(peers_short))
    return "; ".join(parts) + " (their intervals are wider than asked: raise --budget or relax --precision)."


def _verdict_sentence(report: dict) -> str:
    if report["machine"].get("device_is_cpu"):
        return (f"Verdicts between our cases read CPU time, the steadier of the two: {CPU_TIME_REASON}; "
                "wall (event) times are in the JSON beside them. Verdicts against peers read wall time in "
                "rounds of their own (their thread counts differ from ours).")
    return "Verdicts read kernel event times (no CPU time on this device), in interleaved rounds."


def _rate(r: dict) -> str:
    interval = r.get("interval")
    return (f"{r['median']:.0f} ({interval[0]:.0f}–{interval[1]:.0f})" if interval
            else f"{r['median']:.0f} [{r['min']:.0f}–{r['max']:.0f}]")


def _versus(results: dict) -> str:
    if not results.get("versus"):
        return "reference" if "versus" in results else ""
    parts = []
    for other, verdicts in results.get("versus", {}).items():
        verdict = verdicts.get(verdicts["verdict_timer"]) or verdicts["kernel"]
        parts.append(f"vs {other}: {verdict['words']}")
    return "; ".join(parts)


def _peer_rows(report: dict, key: str) -> list[str]:
    rows = []
    for name, peer in report["peers"].get(key, {}).items():
        rows.append(f"| {key} {name} (peer) | {peer['samples']} samples | | | {peer['median']:.1f} "
                    f"[{peer['min']:.1f}–{peer['max']:.1f}] | | | | {peer['rounds']} | {peer['ours']}: kernel "
                    f"{peer['ours_kernel']['words']}, end-to-end {peer['ours_e2e']['words']} |")
    return rows


def cases_markdown(report: dict) -> list[str]:
    """The grid table: our cases, and after each (dimension, octaves) its peers' rows."""
    lines = ["", "## Grid cases", "",
             "| case | shape | kernel Ms/s | by CPU time | end-to-end reused | fresh | build cold / cached s | "
             "limit (fraction) | rounds | verdict |", "|" + "---|" * 10]
    cases = report["cases"]
    for index, case in enumerate(cases):
        r = case["results"]
        cpu = r.get("kernel_cpu_time")
        rounds = len(r.get("rounds", {}).get("kernel", [])) or report.get("repeats", "")
        lines.append(
            f"| {case['label']} | {'×'.join(map(str, case['shape']))} | {_rate(r['kernel'])} | "
            f"{'' if cpu is None else format(cpu['median'], '.0f')} | {_rate(r['e2e_reused'])} | "
            f"{r['e2e_fresh']['median']:.0f} | {r['build_cold_s']:.2f} / {r['build_cached_s']:.4f} | "
            f"{r['binding_limit']} ({100 * r['fraction_of_limit']:.0f}%) | {rounds} | {_versus(r)} |")
        key = f"{case['dim']}D {case['octaves']}oct"
        following = cases[index + 1] if index + 1 < len(cases) else None
        if following is None or f"{following['dim']}D {following['octaves']}oct" != key:
            lines += _peer_rows(report, key)
    return lines


#: The seed's variants: the two presets and each 2002 change alone.
SEED_VARIANTS = {"improved": "improved (2002)", "original": "original (1985)",
                 "cubic+edges": "cubic fade, edge gradients (improved without the new fade)",
                 "quintic+random": "quintic fade, random gradients (improved without the new gradients)"}


def seed_markdown(report: dict) -> list[str]:
    """The seed's comparison: per 3D group (octaves, implementation) and dtype, improved's rate
    and every other variant's verdict against it, then each variant's quality measures."""
    groups: dict[tuple, dict[str, dict]] = {}
    for case in report["cases"]:
        if case["dim"] == 3 and not case["periodic"] and case.get("fractal", "fbm") == "fbm":
            groups.setdefault((case["octaves"], case["dtype"], case["impl"]), {})[case["variant"]] = case
    variants = [v for v in SEED_VARIANTS if any(v in g for g in groups.values())]
    if len(variants) < 2 or "improved" not in variants:
        return []
    others = [v for v in variants if v != "improved"]
    dtypes = any(m.get("improved", {}).get("results", {}).get("versus", {}).get("improved float32")
                 for (_, dtype, _), m in groups.items() if dtype == "float64")
    shape = next(iter(next(iter(groups.values())).values()))["shape"]
    lines = ["", f"## Original against improved: what each 2002 change costs and buys "
             f"(3D {'×'.join(map(str, shape))}, kernel only)", "",
             "| grid | improved Ms/s | " + " | ".join(f"{v} against improved" for v in others)
             + (" | improved float64 against float32" if dtypes else "") + " |",
             "|" + "---|" * (2 + len(others) + bool(dtypes))]

    def words(case: dict | None, other: str) -> str:
        verdicts = case["results"].get("versus", {}).get(other) if case else None
        return "" if not verdicts else (verdicts.get(verdicts["verdict_timer"]) or verdicts["kernel"])["words"]

    for (octaves, dtype, impl), members in sorted(groups.items()):
        improved = members.get("improved")
        cells = [words(members.get(v), f"improved {dtype}") for v in others]
        if dtypes:
            cells.append(words(improved, "improved float32") if dtype == "float64" else "")
        if improved is None or not any(cells):
            continue                                       # nothing to compare on this grid
        lines.append(f"| {dtype} {octaves}oct {impl} | {_rate(improved['results']['kernel'])} | "
                     + " | ".join(cells) + " |")
    quality = report.get("quality") or {}
    if quality:
        dtype = next(iter(quality.values()))["dtype"]
        lines += ["", f"Quality ({dtype}): **jump at faces**: the second derivative's median jump at cell faces "
                  "over the same change inside cells (1: continuous); **neighbours within "
                  f"{CROWDING_DEGREES:g}°**: lattice neighbours' gradients that close, over the hash's period "
                  f"(two uniform random directions: {UNIFORM_CROWDING:.4f}; the 12 edge directions repeat, "
                  "1/12 of pairs); **tail**: values beyond 3 standard deviations and the largest |n| over the "
                  "standard deviation (96³ samples).", "",
                  "| variant | fade | gradients | jump at faces | neighbours within "
                  f"{CROWDING_DEGREES:g}° | beyond 3 sd | max abs / sd |", "|---|---|---|---|---|---|---|"]
        for name in variants:
            q = quality.get(name)
            if q:
                lines.append(f"| {SEED_VARIANTS[name]} | {q['fade']} | {q['gradients']} | "
                             f"{q['jump_over_inside']:.3g} | "
                             f"{q['neighbours_within_15deg']:.4f} | {q['beyond_3_sd']:.2e} | {q['max_over_sd']:.3f} |")
    return lines


def markdown(report: dict) -> str:
    """The report as markdown: machine and rounds, the seed's comparison, the grid table with
    its peers, then the point sets."""
    lines = _summary_lines(report)
    lines += seed_markdown(report)
    lines += cases_markdown(report)
    lines += ["", COLUMNS]
    if report.get("points"):
        lines.append(points_markdown(report["points"]))
    return "\n".join(lines)


__all__ = ["COLUMNS", "PEER_COLUMNS", "compare", "markdown", "peer_comparable", "write_json"]
