"""``bench --compare OLD.json [--fail-slower 5%]``: this run against a saved one, case by case.

Cases are matched by their label (dimension, variant, dtype, octaves, period, implementation).
Each run's per-round seconds are in its report, so every case gets a time ratio (this run
over the saved one: above 1, this run is slower) with a 95% interval
(:func:`~.verdicts.unpaired_ratio`: the two runs were not interleaved), read by CPU time
where both runs have it (CPU devices: the steadier timer on a shared machine), else by
kernel event time. Only the cases that moved (interval without 1) are listed; with 95%
intervals about one unchanged case in twenty moves by chance, which the table says.
``--fail-slower 5%`` makes the command exit non-zero when a case is slower beyond its interval
by more than 5% (its interval's low end above 1.05), as pytest-benchmark's
``--benchmark-compare-fail`` and asv's ``--factor`` do.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from .grouped import CPU_TIME_REASON
from .verdicts import CONFIDENCE, Verdict, unpaired_ratio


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


def parse_threshold(text: str) -> float:
    """``--fail-slower``: ``"5%"`` or ``"0.05"`` as 0.05; ValueError naming the option otherwise."""
    value = text.strip()
    try:
        number = float(value[:-1]) / 100 if value.endswith("%") else float(value)
    except ValueError:
        raise ValueError(f"--fail-slower must be a percentage such as 5% (or a fraction such as 0.05), "
                         f"got {text!r}") from None
    if not 0 <= number < 10:
        raise ValueError(f"--fail-slower must be between 0% and 1000%, got {text!r}")
    return number


@dataclass(frozen=True)
class CaseChange:
    """One matched case: its verdict (this run over the saved one) and the timer it read."""

    label: str
    verdict: Verdict
    timer: str
    shapes_differ: bool


def _timer(case: dict, before: dict) -> str | None:
    rounds, saved = case["results"].get("rounds", {}), before["results"].get("rounds", {})
    for timer in ("cpu", "kernel"):
        if rounds.get(timer) and saved.get(timer):
            return timer
    return None


def case_changes(current: dict, old: dict) -> tuple[list[CaseChange], list[str], list[str], list[str]]:
    """The matched cases' changes, and the labels only in this run, only in the saved one, and
    matched but without per-round timings in the saved report (an older format)."""
    saved = {case["label"]: case for case in old["cases"]}
    changes, no_rounds = [], []
    for case in current["cases"]:
        before = saved.get(case["label"])
        if before is None:
            continue
        timer = _timer(case, before)
        if timer is None:
            no_rounds.append(case["label"])
            continue
        verdict = unpaired_ratio(case["results"]["rounds"][timer], before["results"]["rounds"][timer])
        changes.append(CaseChange(case["label"], verdict, timer, list(case["shape"]) != list(before["shape"])))
    labels = {case["label"] for case in current["cases"]}
    only_new = [case["label"] for case in current["cases"] if case["label"] not in saved]
    only_old = [label for label in saved if label not in labels]
    return changes, only_new, only_old, no_rounds


def yardstick_change(current: dict, old: dict) -> Verdict | None:
    """How the machine's yardstick (a fixed kernel timed in every round, :func:`~.measuring.yardstick_timers`)
    changed between the runs, by the timer the cases' verdicts read; None where a run lacks it."""
    for timer in ("cpu", "kernel"):
        def pooled(report: dict) -> list[float]:
            return [s for case in report["cases"]
                    for s in case["results"].get("rounds", {}).get(f"yardstick_{timer}", [])]
        new, saved = pooled(current), pooled(old)
        if new and saved:
            return unpaired_ratio(new, saved)
    return None


def slower_cases(changes: list[CaseChange], threshold: float) -> list[CaseChange]:
    """The cases slower than 1 + ``threshold`` beyond their interval."""
    return [c for c in changes if c.verdict.slower_beyond(threshold)]


def ab_markdown(current: dict, old: dict, old_name: str, fail_slower: float | None = None) -> str:
    """The A/B section of ``current`` (this run) against ``old`` (the report from ``old_name``):
    the cases that moved, the count of those that did not, and what ``--fail-slower`` found."""
    changes, only_new, only_old, no_rounds = case_changes(current, old)
    lines = ["", f"## This run against {old_name}", ""]
    machine, old_machine = current["machine"], old.get("machine", {})
    if (machine.get("device"), machine.get("cpu_model")) != (old_machine.get("device"), old_machine.get("cpu_model")):
        lines += [f"The saved run was on {old_machine.get('device', '?')} (CPU {old_machine.get('cpu_model', '?')}), "
                  f"this one on {machine['device']} (CPU {machine['cpu_model']}): the ratios compare machines "
                  "as well as code.", ""]
    timers = sorted({c.timer for c in changes})
    lines.append(f"Time ratio of each case, this run over {old_name} (above 1: this run is slower), with its "
                 f"{100 * CONFIDENCE:.0f}% interval from both runs' rounds, read by "
                 + (" and ".join({'cpu': 'CPU time', 'kernel': 'kernel event time'}[t] for t in timers) or "-")
                 + (f": {CPU_TIME_REASON}" if "cpu" in timers else "") + ".")
    moved = [c for c in changes if not c.verdict.holds_one]
    if moved:
        lines += ["", "| case | by | this run against the saved one | rounds |", "|---|---|---|---|"]
        for c in moved:
            note = " (shapes differ)" if c.shapes_differ else ""
            lines.append(f"| {c.label}{note} | {c.timer} | {c.verdict.words()} | {c.verdict.rounds} |")
    expected = (1 - CONFIDENCE) * len(changes)
    summary = f"{len(changes) - len(moved)} of {len(changes)} cases: no difference."
    if moved:
        summary += (f" {len(moved)} moved; with {100 * CONFIDENCE:.0f}% intervals about {expected:.1f} of "
                    f"{len(changes)} unchanged cases would move by chance alone")
        summary += ("." if len(moved) <= max(1.0, 2 * expected) else
                    ", so more moved than chance explains: code, or the machine's state between the runs (its "
                    "other jobs, its clock), which each run's own rounds cannot see. Changes of a few percent "
                    "between runs minutes apart on a shared machine are common: --fail-slower fails only beyond "
                    "its threshold.")
    lines += ["", summary]
    yardstick = yardstick_change(current, old)
    if yardstick is not None:
        lines.append(f"The machine's yardstick (a fixed FMA kernel no code change touches, timed in every round): "
                     f"this run {yardstick.words()} against the saved one.")
    if fail_slower is not None:
        slower = slower_cases(changes, fail_slower)
        lines.append(f"--fail-slower {100 * fail_slower:g}%: " + (
            "no case is slower beyond its interval." if not slower else
            f"{len(slower)} case{'s' if len(slower) > 1 else ''} slower beyond "
            f"{100 * fail_slower:g}%: " + ", ".join(c.label for c in slower) + "."))
    if not changes and not no_rounds:
        lines.append("No case in common.")
    if no_rounds:
        lines += ["", f"Without per-round timings in {old_name} (a report of an older version; no interval "
                  f"possible): {', '.join(no_rounds)}."]
    if only_new:
        lines += ["", f"Only in this run: {', '.join(only_new)}."]
    if only_old:
        lines += ["", f"Only in {old_name}: {', '.join(only_old)}."]
    return "\n".join(lines)
