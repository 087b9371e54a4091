"""Cases measured together: every case of a group (same dimension, octaves, implementation,
period and fractal: the variants and dtypes of one grid) in the same interleaved rounds.

A case's figures and its ratios to the other cases of its group then come from the same
rounds, so a busy spell of a shared machine falls on all of them alike and the table and the
verdicts cannot disagree. Rounds repeat until every case's median time and every ratio has an
interval narrower than the precision, or the group's time budget runs out
(:func:`~.verdicts.interleaved_until`). Each case keeps its per-round seconds in the report,
so that a later run can compare against it with intervals (:mod:`.compare`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array

from .. import clear_program_cache
from ..noise import Noise
from .cases import PERIOD_CELLS, Case, counted_ops, grid_spacing
from .measuring import Timing, cpu_time_rate, is_cpu_device, kernel_timers, wall, yardstick_timers
from .verdicts import (Rounds, interleaved_until, median_converged, median_interval, paired_ratio,
                       ratios_converged)

#: Why a verdict reads CPU time on a CPU device (printed with the verdicts and in the docs).
CPU_TIME_REASON = ("on a CPU device shared with other jobs, a kernel's wall time grows with their load, while "
                   "the CPU time it takes grows much less (it is the work done, wherever it was scheduled)")


@dataclass(frozen=True)
class RoundSettings:
    """How many rounds: at least ``min_rounds``, then until intervals are narrower than
    ``precision`` (high / low - 1) or ``budget_s`` seconds of rounds have passed."""

    min_rounds: int
    precision: float
    budget_s: float


def group_key(case: Case) -> tuple:
    return (case.dim, case.octaves, case.impl, case.periodic, case.fractal)


def verdict_timer(results: dict) -> str:
    """The timer a case's verdicts use: ``"cpu"`` where measured (CPU devices), else ``"kernel"``."""
    return "cpu" if results.get("rounds", {}).get("cpu") else "kernel"


def reference_of(case: Case, group: list[Case]) -> list[Case]:
    """The cases ``case`` is compared with in its group: improved at its dtype (variant against
    variant), and its variant in float32 when it is float64 (dtype against dtype)."""
    others = []
    for variant, dtype in (("improved", case.dtype), (case.variant, "float32")):
        match = next((c for c in group if c.variant == variant and c.dtype == dtype), None)
        if match is not None and match is not case and match not in others:
            others.append(match)
    return others


def _build(case: Case, queue: cl.CommandQueue) -> tuple[Noise, dict]:
    kwargs = dict(octaves=case.octaves, dtype=case.dtype, impl=case.impl, device=queue, fractal=case.fractal,
                  period=PERIOD_CELLS if case.periodic else None)
    clear_program_cache()
    build_cold = wall(lambda: Noise(case.variant, **kwargs))
    start = time.perf_counter()
    noise = Noise(case.variant, **kwargs)
    build_cached = time.perf_counter() - start
    origin, step = grid_spacing(case.shape)
    first_grid = wall(lambda: noise.grid((8,) * case.dim, origin=origin, step=step))
    return noise, {"build_cold_s": build_cold, "build_cached_s": build_cached, "first_small_grid_s": first_grid}


def group_timers(cases: list[Case], noises: list[Noise], cpu: bool) -> dict[str, Callable[[], float]]:
    """Every case's timers, named ``"<label>|kernel"``, ``|cpu``, ``|reused``, ``|fresh``; one
    device array and one host array per dtype, shared by the group's cases."""
    runs: dict[str, Callable[[], float]] = {}
    device_out: dict[str, object] = {}
    host_out: dict[str, np.ndarray] = {}
    for case, noise in zip(cases, noises):
        shape = case.shape
        origin, step = grid_spacing(shape)
        nbytes = int(np.prod(shape)) * noise.dtype.itemsize
        if case.dtype not in device_out:
            device_out[case.dtype] = (cl_array.empty(noise.queue, shape, noise.dtype)
                                      if nbytes <= noise.device.max_mem_alloc_size else np.empty(shape, noise.dtype))
            host_out[case.dtype] = np.empty(shape, noise.dtype)
        timers = kernel_timers(noise, shape, origin, step, cpu=cpu, out=device_out[case.dtype])
        out = host_out[case.dtype]
        runs[f"{case.label}|kernel"] = timers["kernel"]
        if "cpu" in timers:
            runs[f"{case.label}|cpu"] = timers["cpu"]
        runs[f"{case.label}|reused"] = (lambda n=noise, o=out, s=shape, a=origin, b=step:
                                        wall(lambda: n.grid(s, origin=a, step=b, out=o)))
        runs[f"{case.label}|fresh"] = (lambda n=noise, s=shape, a=origin, b=step:
                                       wall(lambda: n.grid(s, origin=a, step=b)))
    return runs


def _converged(cases: list[Case], names: set[str], precision: float) -> Callable[[dict], bool]:
    """Every case's median by its verdict timer, and every ratio of the group, narrower than ``precision``."""
    def timer(case: Case) -> str:
        return f"{case.label}|cpu" if f"{case.label}|cpu" in names else f"{case.label}|kernel"

    medians = median_converged([timer(c) for c in cases], precision)
    ratios = ratios_converged([(timer(c), timer(o)) for c in cases for o in reference_of(c, cases)], precision)
    return lambda seconds: medians(seconds) and ratios(seconds)


def measure_group(cases: list[Case], queue: cl.CommandQueue, settings: RoundSettings,
                  yardstick: dict[str, Callable[[], float]] | None = None) -> Rounds:
    """Fill each case's ``results`` (build times, rates, per-round seconds, comparisons in its
    group) from one set of interleaved rounds, the machine's ``yardstick`` timers among them
    (:func:`~.measuring.yardstick_timers`, made here when not given)."""
    built = [_build(case, queue) for case in cases]
    noises = [noise for noise, _ in built]
    runs = group_timers(cases, noises, cpu=is_cpu_device(queue))
    for timer, run in (yardstick or yardstick_timers(queue)).items():
        runs[f"yardstick|{timer}"] = run
    rounds = interleaved_until(runs, _converged(cases, set(runs), settings.precision), settings.min_rounds,
                               settings.budget_s)
    for case, (_, builds) in zip(cases, built):
        samples = int(np.prod(case.shape))
        seconds = {timer: rounds.seconds[f"{case.label}|{timer}"] for timer in ("kernel", "cpu", "reused", "fresh")
                   if f"{case.label}|{timer}" in rounds.seconds}
        seconds |= {f"yardstick_{timer}": rounds.seconds[f"yardstick|{timer}"] for timer in ("kernel", "cpu")
                    if f"yardstick|{timer}" in rounds.seconds}
        kernel = Timing(seconds["kernel"], samples).rates()
        _, low, high, coverage = median_interval(seconds["kernel"])
        kernel |= {"interval": [samples / high / 1e6, samples / low / 1e6], "coverage": coverage}
        case.results = {
            **builds, "kernel": kernel, "e2e_reused": Timing(seconds["reused"], samples).rates(),
            "e2e_fresh": Timing(seconds["fresh"], samples).rates(),
            "kernel_cpu_time": cpu_time_rate(samples, seconds["cpu"], queue) if "cpu" in seconds else None,
            "ops_per_sample": counted_ops(case, grid_spacing(case.shape)[1][0]),
            "rounds": seconds, "budget_ran_out": rounds.budget_ran_out, "rounds_s": rounds.elapsed_s,
        }
    for case in cases:
        timer = verdict_timer(case.results)
        case.results["versus"] = {}
        for other in reference_of(case, cases):
            verdicts = {name: paired_ratio(case.results["rounds"][name], other.results["rounds"][name]).as_dict()
                        for name in ("kernel", "cpu") if name in case.results["rounds"]}
            case.results["versus"][f"{other.variant} {other.dtype}"] = {**verdicts, "verdict_timer": timer}
    return rounds


def measure_cases(cases: list[Case], queue: cl.CommandQueue, settings: RoundSettings,
                  progress: Callable[[str], None] = lambda line: None) -> list[dict]:
    """Every group of ``cases`` (in the order given), and a summary per group: its cases,
    rounds, seconds and whether its budget ran out before the precision was reached."""
    groups: dict[tuple, list[Case]] = {}
    for case in cases:                                   # in the order of each group's first case
        groups.setdefault(group_key(case), []).append(case)
    summaries = []
    yardstick = yardstick_timers(queue)
    for members in groups.values():
        rounds = measure_group(members, queue, settings, yardstick)
        summaries.append({"cases": [c.label for c in members], "rounds": rounds.count,
                          "seconds": rounds.elapsed_s, "budget_ran_out": rounds.budget_ran_out})
        for case in members:
            progress(f"{case.label}: {case.results['kernel']['median']:.1f} Ms/s kernel, "
                     f"{case.results['e2e_reused']['median']:.1f} end-to-end, {rounds.count} rounds"
                     + (" (budget ran out)" if rounds.budget_ran_out else ""))
    return summaries
