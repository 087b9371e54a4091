"""The benchmark's wording, A/B table, side-by-side line and figures, on a report made here
(no device needed: the figures in it are invented, the rules about them are not)."""

from __future__ import annotations

import json

import pytest

from pyperlin_cl.bench.compare import ab_markdown, load_report
from pyperlin_cl.bench.plots import octave_plot_path, octave_series, plot, plot_octaves
from pyperlin_cl.bench.report import COLUMNS, markdown, peer_comparable
from pyperlin_cl.bench.wording import rate_comparison, relative_speed


@pytest.mark.parametrize("ratio, words", [
    (1.25, "1.25× slower"), (0.95, "1.05× faster"), (0.5, "2.00× faster"), (1.0, "the same speed"),
    (1.004, "the same speed"), (2.0, "2.00× slower"),
])
def test_relative_speed_never_reads_backwards(ratio, words):
    assert relative_speed(ratio) == words


def test_rate_comparison():
    assert rate_comparison(392.0, 250.0) == "1.57× faster"
    assert rate_comparison(250.0, 392.0) == "1.57× slower"
    with pytest.raises(ValueError):
        rate_comparison(0.0, 1.0)


def _rates(median: float) -> dict:
    return {"median": median, "min": 0.9 * median, "max": 1.1 * median, "median_s": 1 / median}


def _case(variant, octaves, impl, kernel, periodic=False, dtype="float32", shape=(64, 64, 64)) -> dict:
    label = f"3D {variant} {dtype} {octaves}oct{' periodic' if periodic else ''} {impl}"
    return {"dim": 3, "octaves": octaves, "variant": variant, "dtype": dtype, "periodic": periodic, "impl": impl,
            "shape": list(shape), "label": label,
            "results": {"kernel": _rates(kernel), "e2e_reused": _rates(0.9 * kernel), "e2e_fresh": _rates(0.5 * kernel),
                        "kernel_cpu_time": {"median": kernel, "threads": 2}, "build_cold_s": 0.1,
                        "build_cached_s": 0.001, "roofline_ms": 2 * kernel, "binding_limit": "compute",
                        "fraction_of_limit": 0.5, "vs_peers": {}}}


def _report(scale: float = 1.0, side_rate: float = 392.0) -> dict:
    cases = [_case("improved", o, impl, scale * rate / o) for o in (1, 4, 8)
             for impl, rate in (("direct", 200.0), ("runs", 1000.0))]
    cases += [_case("improved", 4, "runs", 240.0, periodic=True), _case("original", 4, "runs", 180.0)]
    side = {"4": {"improved float32": _rates(side_rate) | {"slower_than_improved_float32": 1.0},
                  "original float32": _rates(0.8 * side_rate) | {"slower_than_improved_float32": 1.25},
                  "improved float64": _rates(1.05 * side_rate) | {"slower_than_improved_float32": 0.95}}}
    return {"machine": {"device": "a CPU", "platform_version": "PoCL", "cpu_model": "Xeon", "cpu_threads": 2,
                        "compute_units": 2},
            "repeats": 3, "cells_per_axis": 32, "limits": {"float32": {"store_kernel_gs": 3.0, "numpy_fill_warm_gs": 5,
                                                                       "numpy_fill_fresh_gs": 4, "fma_rate_g": 30}},
            "overhead_32cubed": {}, "first_build": {}, "side_by_side_3d": side, "side_by_side_impl": "runs",
            "peers": {"3D 1oct": {"pyfastnoiselite": _rates(50.0)}, "3D 4oct": {"pyfastnoiselite": _rates(10.0)},
                      "3D 8oct": {"pyfastnoiselite": _rates(6.0)}},
            "points": [], "cases": cases}


def test_side_by_side_gives_ratios_and_says_why_its_rate_differs():
    """The issue's run: the table said 250 Ms/s where the side-by-side line said 392 for the
    same case. The line now gives ratios, worded the right way round, and the two figures
    with the reason they differ."""
    text = markdown(_report(side_rate=392.0))
    line = next(line for line in text.splitlines() if line.startswith("Side by side"))
    assert "original float32 1.25× slower" in line and "improved float64 1.05× faster" in line
    assert "0.95× slower" not in text
    assert "4 oct 392 here, 250 in the table" in line and "measured minutes apart" in line
    agreeing = markdown(_report(side_rate=255.0))
    assert "in the table" not in agreeing                      # within 10%: nothing to explain
    assert COLUMNS in text and "**by CPU time**" in COLUMNS


def test_peers_only_on_the_rows_they_implement():
    report = _report()
    periodic = next(c for c in report["cases"] if c["periodic"])
    original = next(c for c in report["cases"] if c["variant"] == "original")
    assert not peer_comparable(periodic) and not peer_comparable(original)
    assert all(peer_comparable(c) for c in report["cases"] if c["variant"] == "improved" and not c["periodic"])


def test_octave_series_and_figures(tmp_path):
    report = _report()
    title, ours, peers = octave_series(report)
    assert title == "3D improved float32, 64×64×64 samples"
    assert ours["runs"] == [(1, 1000.0), (4, 250.0), (8, 125.0)]
    assert ours["direct"] == [(1, 200.0), (4, 50.0), (8, 25.0)]
    assert peers == {"pyfastnoiselite": [(1, 50.0), (4, 10.0), (8, 6.0)]}
    plot(report, tmp_path / "b.png")
    assert octave_plot_path(tmp_path / "b.png") == tmp_path / "b-octaves.png"
    assert plot_octaves(report, tmp_path / "b-octaves.png")
    for name in ("b.png", "b-octaves.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    one_octave = dict(report, cases=[c for c in report["cases"] if c["octaves"] == 1])
    assert not plot_octaves(one_octave, tmp_path / "none.png") and not (tmp_path / "none.png").exists()


def test_compare_table(tmp_path):
    old = _report(scale=1.0)
    new = _report(scale=1.1)
    new["cases"] = new["cases"][:-1] + [_case("cubic+edges", 1, "runs", 900.0)]
    (tmp_path / "old.json").write_text(json.dumps(old))
    text = ab_markdown(new, load_report(tmp_path / "old.json"), "old.json")
    row = next(line for line in text.splitlines() if line.startswith("| 3D improved float32 1oct runs |"))
    assert "| 1000 | 1100 | 1.10 | 1.10× faster |" in row
    assert "Only in this run: 3D cubic+edges float32 1oct runs." in text
    assert "Only in old.json: 3D original float32 4oct runs." in text
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(ValueError, match="--compare .*bad.json: not a bench JSON report"):
        load_report(tmp_path / "bad.json")
