"""The benchmark's tables, A/B comparison and figures, on a report made here (no device needed:
the timings in it are synthetic, drawn with known ratios and noise; the rules about them are not)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from pyperlin_cl.bench.compare import ab_markdown, case_changes, load_report, parse_threshold, slower_cases
from pyperlin_cl.bench.peers import missing_peers
from pyperlin_cl.bench.plots import octave_plot_path, octave_series, plot, plot_octaves
from pyperlin_cl.bench.report import COLUMNS, markdown, peer_comparable
from pyperlin_cl.bench.verdicts import paired_ratio, unpaired_ratio

SAMPLES = 64**3


def _rates(seconds) -> dict:
    median = float(np.median(seconds))
    return {"median": SAMPLES / median / 1e6, "min": SAMPLES / max(seconds) / 1e6,
            "max": SAMPLES / min(seconds) / 1e6, "median_s": median}


def _case(rng, variant, octaves, impl, rate, periodic=False, dtype="float32", fractal="fbm", rounds=12,
          load=None) -> dict:
    """A case whose kernel runs at ``rate`` Ms/s, its rounds drawn with 2% noise under ``load``
    (which stretches the wall times; the CPU times, 1% noise, much less)."""
    label = (f"3D {variant} {dtype} {octaves}oct{'' if fractal == 'fbm' else ' ' + fractal}"
             f"{' periodic' if periodic else ''} {impl}")
    load = np.ones(rounds) if load is None else load
    base = SAMPLES / (rate * 1e6)
    kernel = base * load * rng.lognormal(0, 0.02, rounds)
    cpu = 2 * base * load**0.1 * rng.lognormal(0, 0.01, rounds)
    yardstick = 0.01 * load * rng.lognormal(0, 0.02, rounds)    # the fixed kernel, in the same rounds
    r = {"kernel": _rates(kernel), "e2e_reused": _rates(1.2 * kernel), "e2e_fresh": _rates(2 * kernel),
         "kernel_cpu_time": {"median": rate, "threads": 2}, "build_cold_s": 0.1, "build_cached_s": 0.001,
         "roofline_ms": 2 * rate, "binding_limit": "compute", "fraction_of_limit": 0.5, "vs_peers": {},
         "rounds": {"kernel": kernel.tolist(), "cpu": cpu.tolist(), "reused": (1.2 * kernel).tolist(),
                    "fresh": (2 * kernel).tolist(), "yardstick_kernel": yardstick.tolist(),
                    "yardstick_cpu": (2 * yardstick / load**0.9).tolist()}}
    return {"dim": 3, "octaves": octaves, "variant": variant, "dtype": dtype, "periodic": periodic, "impl": impl,
            "fractal": fractal, "shape": [64, 64, 64], "label": label, "results": r}


def _versus(cases: list[dict]) -> None:
    """The verdicts a run adds: each case against improved at its dtype, measured in its rounds."""
    for case in cases:
        case["results"]["versus"] = {}
        for other in cases:
            same_group = (other["octaves"], other["impl"], other["periodic"], other["fractal"]) == (
                case["octaves"], case["impl"], case["periodic"], case["fractal"])
            if same_group and other is not case and other["variant"] == "improved" and other["dtype"] == case["dtype"]:
                case["results"]["versus"][f"improved {case['dtype']}"] = {
                    t: paired_ratio(case["results"]["rounds"][t], other["results"]["rounds"][t]).as_dict()
                    for t in ("kernel", "cpu")} | {"verdict_timer": "cpu"}


def _report(seed: int = 0, scale: float = 1.0, machine: float = 1.0) -> dict:
    """A run's report: ``scale`` the speed of the code, ``machine`` the slowness of the machine
    that day (its other jobs), over which each round's load varies by up to 20%."""
    rng = np.random.default_rng(seed)
    cases = []
    for octaves in (1, 4, 8):
        load = machine * rng.uniform(1.0, 1.2, 12)              # the same for every case of a round
        for impl, rate in (("direct", 200.0), ("runs", 1000.0)):
            cases.append(_case(rng, "improved", octaves, impl, scale * rate / octaves, load=load))
            cases.append(_case(rng, "original", octaves, impl, scale * rate / octaves / 1.25, load=load))
    cases.append(_case(rng, "improved", 4, "runs", scale * 240.0, fractal="ridged", load=load))
    cases.append(_case(rng, "improved", 4, "runs", scale * 240.0, periodic=True, load=load))
    _versus(cases)
    peer = {"samples": 4096, "median": 50.0, "min": 40.0, "max": 55.0, "rounds": 9,
            "ours": "3D improved float32 1oct runs",
            "ours_kernel": {"ratio": 0.05, "low": 0.04, "high": 0.06, "words": "20.00× faster (16.67–25.00)"},
            "ours_e2e": {"ratio": 0.2, "low": 0.18, "high": 0.22, "words": "5.00× faster (4.55–5.56)"},
            "budget_ran_out": False}
    return {"machine": {"device": "a CPU", "platform_version": "PoCL", "cpu_model": "Xeon", "cpu_threads": 2,
                        "compute_units": 2, "device_is_cpu": True},
            "repeats": 6, "cells_per_axis": 32, "rounds": {"min_rounds": 6, "precision": 0.05, "budget_s": 30},
            "groups": [{"cases": ["3D improved float32 1oct direct"], "rounds": 40, "seconds": 30.0,
                        "budget_ran_out": True}],
            "limits": {"float32": {"store_kernel_gs": 3.0, "numpy_fill_warm_gs": 5, "numpy_fill_fresh_gs": 4,
                                   "fma_rate_g": 30}},
            "overhead_32cubed": {}, "first_build": {},
            "quality": {"improved": {"fade": "quintic", "gradients": "edges", "dtype": "float64",
                                     "jump_over_inside": 1.4, "neighbours_within_15deg": 0.08, "beyond_3_sd": 2e-4,
                                     "max_over_sd": 3.6},
                        "original": {"fade": "cubic", "gradients": "random", "dtype": "float64",
                                     "jump_over_inside": 58.0, "neighbours_within_15deg": 0.018,
                                     "beyond_3_sd": 4e-4, "max_over_sd": 3.7}},
            "peers": {"3D 1oct": {"FastNoise2 2 threads": peer}},
            "missing_peers": {"vnoise": "vnoise: not installed (pip install vnoise, or all peers: pip install "
                                        "'pyperlin-cl[bench]')"},
            "points": [], "cases": cases}


def test_the_seed_comparison_comes_first_with_verdicts_and_quality():
    text = markdown(_report())
    seed, grid = text.index("## Original against improved"), text.index("## Grid cases")
    assert seed < grid
    section = text[seed:grid]
    row = next(line for line in section.splitlines() if line.startswith("| float32 4oct runs |"))
    low, high = (float(x) for x in re.search(r"slower \((\d\.\d+)–(\d\.\d+)\)", row).groups())
    assert low <= 1.25 <= high                                  # original 1.25x slower, from the rounds
    assert "| original (1985) | cubic | random | 58 |" in section and "| improved (2002) | quintic | edges |" in section
    assert COLUMNS in text


def test_verdicts_in_the_grid_table_and_the_peer_rows():
    report = _report()
    text = markdown(report)
    grid = text.split("## Grid cases")[1]
    row = next(line for line in grid.splitlines() if line.startswith("| 3D original float32 8oct direct |"))
    assert "vs improved float32: 1.2" in row and "× slower (" in row
    lines = grid.splitlines()
    peer_row = next(i for i, line in enumerate(lines) if line.startswith("| 3D 1oct FastNoise2 2 threads (peer)"))
    assert "kernel 20.00× faster (16.67–25.00)" in lines[peer_row]
    assert lines[peer_row - 1].startswith("| 3D original float32 1oct runs")  # after the last 3D 1oct case
    assert "vnoise: not installed (pip install vnoise" in text
    assert "the budget ran out first for 3D improved float32 1oct direct (40 rounds)" in text
    assert "Verdicts between our cases read CPU time" in text


def test_missing_peers_say_how_to_get_them(monkeypatch):
    import importlib.util
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    lines = missing_peers(None)
    assert lines["noise"] == "noise: not installed (pip install noise, or all peers: pip install 'pyperlin-cl[bench]')"
    assert "--fastnoise2" in lines["FastNoise2"] and "docs/benchmarks.md" in lines["FastNoise2"]
    assert "FastNoise2" not in missing_peers("/some/libFastNoise.so")


def test_a_peer_that_does_not_import_says_why(monkeypatch):
    """vnoise 0.1 imports pkg_resources, which environments without setuptools lack."""
    import importlib
    real = importlib.import_module

    def broken(name, *args):
        if name == "vnoise":
            raise ModuleNotFoundError("No module named 'pkg_resources'")
        return real(name, *args)
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: object())
    monkeypatch.setattr(importlib, "import_module", broken)
    line = missing_peers("/some/libFastNoise.so")["vnoise"]
    assert line == "vnoise: installed but does not import (No module named 'pkg_resources'): install what it names"


def test_peers_only_on_the_rows_they_implement():
    report = _report()
    periodic = next(c for c in report["cases"] if c["periodic"])
    original = next(c for c in report["cases"] if c["variant"] == "original")
    ridged = next(c for c in report["cases"] if c["fractal"] == "ridged")
    assert not peer_comparable(periodic) and not peer_comparable(original) and not peer_comparable(ridged)
    assert all(peer_comparable(c) for c in report["cases"] if c["variant"] == "improved" and not c["periodic"]
               and c["fractal"] == "fbm")


def test_octave_series_draw_each_fractal_on_its_own_line(tmp_path):
    """The issue's plot: ridged cases drawn on the fBm lines made them drop at 4 octaves."""
    report = _report()
    title, ours, peers = octave_series(report)
    assert title == "3D improved float32, 64×64×64 samples"
    assert [o for o, _ in ours["runs"]] == [1, 4, 8] and [o for o, _ in ours["direct"]] == [1, 4, 8]
    assert [o for o, _ in ours["runs ridged"]] == [4]
    assert all(a > b for (_, a), (_, b) in zip(ours["runs"], ours["runs"][1:]))  # fBm falls with octaves only
    assert peers == {"FastNoise2 2 threads": [(1, 50.0)]}
    plot(report, tmp_path / "b.png")
    assert octave_plot_path(tmp_path / "b.png") == tmp_path / "b-octaves.png"
    assert plot_octaves(report, tmp_path / "b-octaves.png")
    for name in ("b.png", "b-octaves.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    one_octave = dict(report, cases=[c for c in report["cases"] if c["octaves"] == 1])
    assert not plot_octaves(one_octave, tmp_path / "none.png") and not (tmp_path / "none.png").exists()


def test_compare_same_code_says_no_difference(tmp_path):
    """Two runs of the same code, the second on a machine 1.5x slower that day: the yardstick
    timed in the same rounds takes the machine's change out, and no case moves."""
    old, new = _report(seed=1), _report(seed=2, machine=1.5)
    (tmp_path / "old.json").write_text(json.dumps(old))
    changes, only_new, only_old, no_rounds = case_changes(new, load_report(tmp_path / "old.json"))
    assert len(changes) == len(new["cases"]) and not (only_new or only_old or no_rounds)
    raw = unpaired_ratio(new["cases"][0]["results"]["rounds"]["kernel"], old["cases"][0]["results"]["rounds"]["kernel"])
    assert raw.low > 1.3                                          # without the yardstick: "slower"
    assert sum(c.moved for c in changes) <= 2                     # 14 cases at 95%: about 0.7 by chance
    assert slower_cases(changes, 0.05) == []
    text = ab_markdown(new, old, "old.json", fail_slower=0.05)
    assert "cases: no difference" in text and "--fail-slower 5%: no case is slower beyond its interval." in text
    assert "yardstick" in text and "by kernel event time 1.5" in text
    assert text.count("| 3D ") == sum(c.moved for c in changes)  # only the cases that moved


def test_compare_finds_a_slowdown(tmp_path):
    old, new = _report(seed=1), _report(seed=2, scale=1 / 1.3, machine=1.5)  # the code 1.3x slower
    new["cases"] = new["cases"][:-1]
    new["cases"][0]["label"] = "3D cubic+edges float32 1oct direct"
    changes, only_new, only_old, _ = case_changes(new, old)
    assert all(set(c.verdicts) == {"cpu", "kernel"} and c.moved for c in changes)
    assert all(1.1 < v.low <= 1.3 <= v.high < 1.6 for c in changes for v in c.verdicts.values())
    assert len(slower_cases(changes, 0.05)) == len(changes) and slower_cases(changes, 0.5) == []
    text = ab_markdown(new, old, "old.json", fail_slower=0.05)
    row = next(line for line in text.splitlines() if line.startswith("| 3D improved float32 1oct runs |"))
    assert row.count("× slower (") == 2                           # by CPU time and by kernel event time
    assert f"{len(changes)} cases slower beyond 5%" in text
    assert "Only in this run: 3D cubic+edges float32 1oct direct." in text
    assert "Only in old.json: 3D improved float32 1oct direct, 3D improved float32 4oct periodic runs." in text


def test_a_slowdown_seen_by_one_timer_only_is_not_a_regression():
    old, new = _report(seed=1), _report(seed=2)
    for case in new["cases"]:                                     # CPU time 1.4x, event time unchanged
        case["results"]["rounds"]["cpu"] = [1.4 * t for t in case["results"]["rounds"]["cpu"]]
    changes, *_ = case_changes(new, old)
    assert all(c.moved_by_one and not c.moved for c in changes) and slower_cases(changes, 0.05) == []
    assert "no difference (14 moved by one timer only)" in ab_markdown(new, old, "old.json", 0.05)


def test_compare_of_an_old_report_without_rounds(tmp_path):
    old = _report(seed=1)
    for case in old["cases"]:
        del case["results"]["rounds"]
    text = ab_markdown(_report(seed=2), old, "old.json")
    assert "Without per-round timings in old.json" in text


@pytest.mark.parametrize("text, value", [("5%", 0.05), ("0.05", 0.05), (" 12.5% ", 0.125)])
def test_fail_slower_threshold(text, value):
    assert parse_threshold(text) == pytest.approx(value)


@pytest.mark.parametrize("text", ["five", "-5%", "%"])
def test_fail_slower_threshold_refused(text):
    with pytest.raises(ValueError, match="--fail-slower"):
        parse_threshold(text)


def test_load_report_refuses_what_is_not_one(tmp_path):
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(ValueError, match="--compare .*bad.json: not a bench JSON report"):
        load_report(tmp_path / "bad.json")
