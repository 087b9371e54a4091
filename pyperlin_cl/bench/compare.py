"""``bench --compare OLD.json [--fail-slower 5%]``: this run against a saved one, case by case.

Cases are matched by their label (dimension, variant, dtype, octaves, period, implementation).
Each run's per-round seconds are in its report, so every case gets a time ratio (this run
over the saved one: above 1, this run is slower) with a 95% interval
(:func:`~.verdicts.unpaired_ratio`: the two runs were not interleaved), by kernel event time
and, on CPU devices, by CPU time. Runs apart also differ by the machine's state (other jobs,
its clock), which neither run's own rounds see: every round also timed a yardstick, a fixed
kernel no change of the noise code touches, and each case's ratio is divided by the
yardstick's (:func:`over_machine`). A case moved when every timer's interval leaves 1 on the
same side; only those are listed, with how many would move by chance. ``--fail-slower 5%``
makes the command exit non-zero when a case is slower beyond its interval by more than 5% (the
interval's low end above 1.05) by every timer, as pytest-benchmark's
``--benchmark-compare-fail`` and asv's ``--factor`` do.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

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


#: The timers a comparison reads, and their names in the output.
TIMER_NAMES = {"cpu": "CPU time", "kernel": "kernel event time"}


@dataclass(frozen=True)
class CaseChange:
    """One matched case: its verdict by each timer both runs have (this run over the saved one)."""

    label: str
    verdicts: dict[str, Verdict]
    shapes_differ: bool

    @property
    def moved(self) -> bool:
        """Whether every timer's interval leaves 1 on the same side: a code change moves both the
        kernel's event time and its CPU time, where the machine's state often moves only one."""
        values = list(self.verdicts.values())
        return all(v.low > 1 for v in values) or all(v.high < 1 for v in values)

    @property
    def moved_by_one(self) -> bool:
        return not self.moved and any(not v.holds_one for v in self.verdicts.values())

    def slower_beyond(self, threshold: float) -> bool:
        """Whether every timer finds the case slower than 1 + ``threshold`` beyond its interval."""
        return all(v.slower_beyond(threshold) for v in self.verdicts.values())


#: Each of the two intervals a machine-adjusted ratio combines is at this level, so that both
#: hold together with at least CONFIDENCE (Bonferroni: 1 - 2 * 0.025).
JOINT_CONFIDENCE = 1 - (1 - CONFIDENCE) / 2


def over_machine(case: Verdict, yardstick: Verdict) -> Verdict:
    """A case's ratio between runs divided by the yardstick's: the change of the code, with the
    change of the machine's speed taken out. Its interval joins the two (each at
    JOINT_CONFIDENCE): low / the yardstick's high to high / its low."""
    return Verdict(case.ratio / yardstick.ratio, case.low / yardstick.high, case.high / yardstick.low,
                   case.rounds, 1 - (1 - case.coverage) - (1 - yardstick.coverage))


def case_changes(current: dict, old: dict) -> tuple[list[CaseChange], list[str], list[str], list[str]]:
    """The matched cases' changes, and the labels only in this run, only in the saved one, and
    matched but without per-round timings in the saved report (an older format)."""
    saved = {case["label"]: case for case in old["cases"]}
    yardstick = yardstick_change(current, old, JOINT_CONFIDENCE)
    changes, no_rounds = [], []
    for case in current["cases"]:
        before = saved.get(case["label"])
        if before is None:
            continue
        rounds, saved_rounds = case["results"].get("rounds", {}), before["results"].get("rounds", {})
        verdicts = {}
        for timer in TIMER_NAMES:
            if rounds.get(timer) and saved_rounds.get(timer):
                if timer in yardstick:
                    verdicts[timer] = over_machine(unpaired_ratio(rounds[timer], saved_rounds[timer],
                                                                  JOINT_CONFIDENCE), yardstick[timer])
                else:
                    verdicts[timer] = unpaired_ratio(rounds[timer], saved_rounds[timer])
        if not verdicts:
            no_rounds.append(case["label"])
            continue
        changes.append(CaseChange(case["label"], verdicts, list(case["shape"]) != list(before["shape"])))
    labels = {case["label"] for case in current["cases"]}
    only_new = [case["label"] for case in current["cases"] if case["label"] not in saved]
    only_old = [label for label in saved if label not in labels]
    return changes, only_new, only_old, no_rounds


def yardstick_change(current: dict, old: dict, confidence: float = CONFIDENCE) -> dict[str, Verdict]:
    """How the machine's yardstick (a fixed kernel timed in every round,
    :func:`~.measuring.yardstick_timers`) changed between the runs, by each timer both have."""
    def pooled(report: dict, timer: str) -> list[float]:
        return [s for case in report["cases"] for s in case["results"].get("rounds", {}).get(f"yardstick_{timer}", [])]
    result = {}
    for timer in TIMER_NAMES:
        new, saved = pooled(current, timer), pooled(old, timer)
        if new and saved:
            result[timer] = unpaired_ratio(new, saved, confidence)
    return result


def slower_cases(changes: list[CaseChange], threshold: float) -> list[CaseChange]:
    """The cases slower than 1 + ``threshold`` beyond their interval, by every timer."""
    return [c for c in changes if c.slower_beyond(threshold)]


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
    timers = [t for t in TIMER_NAMES if any(t in c.verdicts for c in changes)]
    lines.append(f"Time ratio of each case, this run over {old_name} (above 1: this run is slower), with its "
                 f"{100 * CONFIDENCE:.0f}% interval from both runs' rounds, by "
                 + (" and by ".join(TIMER_NAMES[t] for t in timers) or "-")
                 + (", each divided by the machine's yardstick change (below): the change of the code with the "
                    "machine's speed taken out" if yardstick_change(current, old) else "") + ". "
                 + ("A case moved when both leave 1 on the same side: a change of the code moves both, while "
                    "the machine's state between runs (other jobs on its cores, its clock) often moves one alone "
                    "(CPU time grows when other jobs share the cores' caches and pipelines; event time when "
                    "they take the cores)." if len(timers) > 1 else ""))
    moved = [c for c in changes if c.moved]
    one = [c for c in changes if c.moved_by_one]
    if moved:
        lines += ["", "| case | " + " | ".join(f"by {TIMER_NAMES[t]}" for t in timers) + " | rounds |",
                  "|---|" + "---|" * (len(timers) + 1)]
        for c in moved:
            note = " (shapes differ)" if c.shapes_differ else ""
            cells = [c.verdicts[t].words() if t in c.verdicts else "" for t in timers]
            lines.append(f"| {c.label}{note} | " + " | ".join(cells) + f" | {min(v.rounds for v in c.verdicts.values())} |")
    expected = (1 - CONFIDENCE) * len(changes)
    summary = f"{len(changes) - len(moved)} of {len(changes)} cases: no difference"
    summary += f" ({len(one)} moved by one timer only)." if one else "."
    if moved:
        summary += (f" {len(moved)} moved; with {100 * CONFIDENCE:.0f}% intervals at most about {expected:.1f} of "
                    f"{len(changes)} unchanged cases would move by chance alone")
        summary += ("." if len(moved) <= max(1.0, 2 * expected) else
                    ", so more moved than chance explains: the code, or the machine's state between the runs, "
                    "which each run's own rounds cannot see (see the yardstick below). --fail-slower fails only "
                    "beyond its threshold.")
    lines += ["", summary]
    yardstick = yardstick_change(current, old)
    if yardstick:
        lines.append("The machine's yardstick (a fixed FMA kernel no code change touches, timed in every round), "
                     "this run against the saved one: " + ", ".join(
                         f"by {TIMER_NAMES[t]} {v.words()}" for t, v in yardstick.items()) + ".")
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
