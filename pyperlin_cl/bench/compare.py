"""``bench --compare OLD.json``: this run against a saved one, case by case (an A/B table).

Cases are matched by their label (dimension, variant, dtype, octaves, period, implementation);
where the shapes differ the row says so, and a case that either run lacks is listed below the table. Ratios are this run's
rate over the saved run's: above 1, this run is faster.
"""

from __future__ import annotations

import json
from pathlib import Path

from .wording import rate_comparison


def load_report(path: "str | Path") -> dict:
    """A report written by ``bench --json``; ValueError naming ``--compare`` when it is not one."""
    path = Path(path)
    try:
        report = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise ValueError(f"--compare {path}: not a readable bench JSON report ({error})") from None
    if not isinstance(report, dict) or not isinstance(report.get("cases"), list):
        raise ValueError(f"--compare {path}: not a bench JSON report (no 'cases' list)")
    return report


def _key(case: dict) -> str:
    return case["label"]


def ab_markdown(current: dict, old: dict, old_name: str) -> str:
    """The A/B table of ``current`` (this run) against ``old`` (the report from ``old_name``)."""
    saved = {_key(case): case for case in old["cases"]}
    lines = ["", f"## This run against {old_name}", ""]
    machine, old_machine = current["machine"], old.get("machine", {})
    if (machine.get("device"), machine.get("cpu_model")) != (old_machine.get("device"), old_machine.get("cpu_model")):
        lines += [f"The saved run was on {old_machine.get('device', '?')} (CPU {old_machine.get('cpu_model', '?')}), "
                  f"this one on {machine['device']} (CPU {machine['cpu_model']}): the ratios compare machines "
                  "as well as code.", ""]
    lines += [f"Kernel-only and end-to-end (reused out=) medians, Ms/s; ratio = this run / {old_name} "
              "(above 1: this run is faster). Runs minutes apart on a shared machine differ by its load as "
              "well: for a modified kernel, read the 'by CPU time' ratio where there is one, or run both "
              "twice.", "",
              "| case | kernel: saved | kernel: this run | ratio | verdict | by CPU time: ratio | "
              "end-to-end: saved | this run | ratio |",
              "|---|---|---|---|---|---|---|---|---|"]
    matched = set()
    for case in current["cases"]:
        before = saved.get(_key(case))
        if before is None:
            continue
        matched.add(_key(case))
        r, b = case["results"], before["results"]
        new_k, old_k = r["kernel"]["median"], b["kernel"]["median"]
        new_e, old_e = r["e2e_reused"]["median"], b["e2e_reused"]["median"]
        cpu_new, cpu_old = r.get("kernel_cpu_time"), b.get("kernel_cpu_time")
        cpu = f"{cpu_new['median'] / cpu_old['median']:.2f}" if cpu_new and cpu_old else ""
        shapes = "" if list(case["shape"]) == list(before["shape"]) else (
            f" (shape {'×'.join(map(str, before['shape']))} saved, {'×'.join(map(str, case['shape']))} now)")
        lines.append(f"| {case['label']}{shapes} | {old_k:.0f} | {new_k:.0f} | {new_k / old_k:.2f} | "
                     f"{rate_comparison(new_k, old_k)} | {cpu} | {old_e:.0f} | {new_e:.0f} | {new_e / old_e:.2f} |")
    only_new = [case["label"] for case in current["cases"] if _key(case) not in matched]
    only_old = [case["label"] for key, case in saved.items() if key not in matched]
    if not matched:
        lines.append("| (no case in common) | | | | | | | | |")
    if only_new:
        lines += ["", f"Only in this run: {', '.join(only_new)}."]
    if only_old:
        lines += ["", f"Only in {old_name}: {', '.join(only_old)}."]
    return "\n".join(lines)
