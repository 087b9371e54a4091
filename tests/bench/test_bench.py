"""The benchmark harness runs end to end on a tiny case set and reports what it promises."""

import json
from pathlib import Path

import numpy as np
import pytest

from pyperlin_cl import bench
from pyperlin_cl.bench.points import FastNoise2
from pyperlin_cl.noise import Noise
from pyperlin_cl.cli import main as cli_main


@pytest.fixture
def noises_built(monkeypatch):
    """Every (variant, dtype) a Noise is built with in this process while the test runs."""
    seen = set()
    original = Noise.__init__

    def spy(self, *args, **kwargs):
        original(self, *args, **kwargs)
        seen.add((self.variant.name, self.dtype.name))
    monkeypatch.setattr(Noise, "__init__", spy)
    return seen


def test_bench_tiny_run(tmp_path, capsys, noises_built):
    """A small run of every pass; ``--variants improved --dtypes float32`` holds in all of them."""
    report_path = tmp_path / "bench.json"
    status = bench.main(["--dims", "3", "2", "--shape-3d", "8", "8", "12", "--shape-2d", "16", "20",
                         "--octaves", "1", "3", "--variants", "improved", "--dtypes", "float32",
                         "--periodic", "no", "--repeat", "6", "--budget", "0.2", "--no-peers", "--points", "4096",
                         "--json", str(report_path), "--plot", str(tmp_path / "bench.png")])
    assert status == 0
    assert noises_built == {("improved", "float32")}          # no original, no float64, in any pass
    assert (tmp_path / "bench.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = json.loads(report_path.read_text())
    assert {"device", "platform_version", "cpu_model", "cpu_threads"} <= set(report["machine"])
    assert [c["impl"] for c in report["cases"]].count("runs") == 6
    assert len(report["cases"]) == 12       # fBm, and ridged at 3 octaves (the standard preset)
    ridged = [c for c in report["cases"] if c["fractal"] == "ridged"]
    assert sorted((c["dim"], c["octaves"], c["impl"]) for c in ridged) == [
        (2, 3, "direct"), (2, 3, "runs"), (3, 3, "direct"), (3, 3, "runs")]
    assert all(c["label"].endswith(f"3oct ridged {c['impl']}") for c in ridged)
    cpu_device = report["machine"]["device_is_cpu"]
    for case in report["cases"]:
        r = case["results"]
        for key in ("kernel", "e2e_reused", "e2e_fresh"):
            assert 0 < r[key]["min"] <= r[key]["median"] <= r[key]["max"]
        low, high = r["kernel"]["interval"]
        assert r["kernel"]["min"] <= low <= r["kernel"]["median"] <= high <= r["kernel"]["max"]
        rounds = len(r["rounds"]["kernel"])                   # per-round seconds, stored for --compare
        assert rounds >= 6 and all(len(r["rounds"][t]) == rounds for t in r["rounds"])
        assert ("cpu" in r["rounds"]) == cpu_device
        assert r["build_cold_s"] > 0 and r["build_cached_s"] >= 0
        assert r["binding_limit"] in ("compute", "store") and r["fraction_of_limit"] > 0
        assert r["versus"] == {}                              # one variant and dtype: nothing to compare with
        if cpu_device:  # a CPU device's threads run in this process
            assert r["kernel_cpu_time"]["median"] > 0
        else:
            assert r["kernel_cpu_time"] is None
    # one variant and one dtype: each group holds one case
    assert sum(len(g["cases"]) for g in report["groups"]) == 12 and len(report["groups"]) == 12
    for group in report["groups"]:
        assert group["rounds"] >= 6 and (group["budget_ran_out"] or group["seconds"] <= 0.2 + 5)
    assert report["quality"] == {} and report["overhead_case"] == "improved float32"
    for impl, overhead in report["overhead_32cubed"].items():
        assert overhead["first_grid_s"] > 0 and 0 < overhead["per_call_min_s"] <= overhead["per_call_s"]
    first = report["first_build"]
    assert set(first) == {"1", "3", "one_line_kernel"}
    for octaves in ("1", "3"):
        assert all(first[octaves][key] > 0 for key in ("import_s", "construct_s", "first_grid_s"))
    assert first["one_line_kernel"]["build_s"] > 0 and first["one_line_kernel"]["first_launch_s"] > 0
    limits = report["limits"]
    assert set(limits) == {"float32"} and limits["float32"]["store_kernel_gs"] > 0
    assert limits["float32"]["fma_rate_g"] > 0
    points = report["points"]
    assert [(r["dim"], r["octaves"], r["input"]) for r in points] == [
        (3, 1, "float32"), (3, 1, "float64"), (2, 1, "float32"), (2, 1, "float64")]
    for r in points:
        assert r["points"] == 4096
        for key in ("at", "at_kernel", "direct_grid_kernel"):
            assert 0 < r[key]["min"] <= r[key]["median"] <= r[key]["max"]
        assert r["fastnoise2_points"] is None and r["pyfastnoiselite"] is None  # --no-peers, no --fastnoise2
        assert set(r["versus"]) == {"grid"} and r["rounds"] >= 6          # at() kernel against the grid kernel
        assert r["versus"]["grid"]["low"] <= r["versus"]["grid"]["ratio"] <= r["versus"]["grid"]["high"]
    table = capsys.readouterr().out
    assert "## Point sets" in table and table.count("1oct float32 in") == 2
    assert table.count("| 3D improved float32") == 6 and table.count("| 2D improved float32") == 6
    assert "the compiler's floor, a one-line kernel: build" in table
    assert "Original against improved" not in table and "original" not in table.split("## Grid cases")[1]
    assert "Verdicts between our cases read CPU time" in table or not cpu_device
    assert "not installed" not in table                       # --no-peers: no peer asked for


@pytest.mark.parametrize("argv, message", [
    (["--repeat", "0"], "--repeat"),
    (["--octaves", "0"], "--octaves"),
    (["--shape-1d", "1"], "--shape-1d"),
    (["--points", "0"], "--points"),
    (["--fastnoise2", "/nonexistent/libFastNoise.so"], "--fastnoise2"),
    (["--compare", "/nonexistent/old.json"], "--compare /nonexistent/old.json: not a readable bench JSON report"),
    (["--precision", "0"], "--precision"),
    (["--budget", "-1"], "--budget"),
    (["--fail-slower", "5%"], "--fail-slower needs --compare"),
])
def test_bench_bad_options(argv, message, capsys):
    assert cli_main(["bench", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


FASTNOISE2 = Path("/work/shared/peers/fastnoise2/libFastNoise.so")


@pytest.mark.skipif(not FASTNOISE2.is_file(), reason="no FastNoise2 build here (an optional peer)")
def test_fastnoise2_peer(queue):
    peer = FastNoise2(str(FASTNOISE2))
    points = np.random.default_rng(0).uniform(-100, 100, size=(4096, 3))
    for columns in (points, points[:, :2]):
        call = peer.points_call(columns)
        call()
        assert np.abs(call.arrays[1]).max() > 0.1
    assert peer.points_call(points[:, :1]) is None
    fbm = FastNoise2(str(FASTNOISE2), octaves=4, threads=2)
    assert fbm.node != fbm.perlin
    call = fbm.grid_call((16, 16, 16))
    call()
    assert np.abs(call.out).max() > 0.1


@pytest.mark.skipif(not FASTNOISE2.is_file(), reason="no FastNoise2 build here (an optional peer)")
def test_fastnoise2_4d_grids_split_over_threads_fill_the_whole_grid(queue):
    shape = (4, 6, 8, 16)
    one = FastNoise2(str(FASTNOISE2), threads=1).grid_call(shape)
    three = FastNoise2(str(FASTNOISE2), threads=3).grid_call(shape)
    one(), three()
    assert np.array_equal(one.out, three.out) and np.abs(one.out).max() > 0.1
    with pytest.raises(ValueError, match="3D or 4D"):
        FastNoise2(str(FASTNOISE2)).grid_call((8, 8))


@pytest.mark.skipif(not FASTNOISE2.is_file(), reason="no FastNoise2 build here (an optional peer)")
def test_bench_fastnoise2_in_the_grid_table(tmp_path, capsys):
    """``--fastnoise2`` with ``--no-points``: FastNoise2 at 1 and 2 threads on our 3D and 4D
    grids, rows of the grid table with their verdicts."""
    report_path = tmp_path / "bench.json"
    status = bench.main(["--dims", "4", "3", "--shape-4d", "3", "4", "8", "16", "--shape-3d", "8", "8", "12",
                         "--octaves", "1", "--variants", "improved", "--dtypes", "float32", "--periodic", "no",
                         "--fractals", "fbm", "--repeat", "6", "--budget", "0.5", "--no-peers", "--no-points",
                         "--no-first-run", "--fastnoise2", str(FASTNOISE2), "--json", str(report_path),
                         "--plot", ""])
    assert status == 0
    report = json.loads(report_path.read_text())
    assert sorted((c["dim"], c["impl"]) for c in report["cases"]) == [(3, "direct"), (3, "runs"), (4, "direct"),
                                                                        (4, "runs")]
    for key, shape in (("4D 1oct", (3, 4, 8, 16)), ("3D 1oct", (8, 8, 12))):
        assert sorted(report["peers"][key]) == ["FastNoise2 1 thread", "FastNoise2 2 threads"]  # --no-peers
        for peer in report["peers"][key].values():
            assert peer["samples"] == int(np.prod(shape)) and peer["median"] > 0 and peer["rounds"] >= 6
            assert peer["ours_kernel"]["low"] <= peer["ours_kernel"]["ratio"] <= peer["ours_kernel"]["high"]
    table = capsys.readouterr().out.split("## Grid cases")[1]
    for key in ("3D 1oct", "4D 1oct"):
        for threads in ("1 thread", "2 threads"):
            row = next(line for line in table.splitlines() if line.startswith(f"| {key} FastNoise2 {threads} (peer)"))
            assert ": kernel " in row and ("×" in row or "no difference" in row)


#: A small run for --compare (the builds of the tiny run above: improved float32, runs, 1 and 3 octaves).
COMPARE_RUN = ["--dims", "3", "--shape-3d", "64", "64", "64", "--octaves", "1", "--variants", "improved",
               "--dtypes", "float32", "--periodic", "no", "--impls", "runs", "--fractals", "fbm", "--repeat", "6",
               "--budget", "0.5", "--no-peers", "--no-points", "--no-first-run", "--plot", ""]


def test_compare_fails_on_a_slowdown_and_not_on_the_same_code(tmp_path, capsys, monkeypatch):
    """Both JSON files built here: the same code against itself exits 0; the same case label
    measured with three octaves' work (a deliberate slowdown, about 2.5x) exits 1. The
    threshold is 10%, not 5%: runs minutes apart on a shared 2-core machine have differed by
    up to 10% beyond their intervals, even with the yardstick taken out (docs/benchmarks.md)."""
    base = tmp_path / "base.json"
    assert bench.main([*COMPARE_RUN, "--json", str(base)]) == 0
    capsys.readouterr()
    same = bench.main([*COMPARE_RUN, "--json", str(tmp_path / "same.json"), "--compare", str(base),
                       "--fail-slower", "10%"])
    out = capsys.readouterr().out
    assert same == 0 and "--fail-slower 10%: no case is slower beyond its interval." in out
    assert "1 of 1 cases: no difference" in out or "would move by chance alone" in out
    assert "The machine's yardstick" in out

    from pyperlin_cl.bench import grouped
    build = grouped.Noise
    monkeypatch.setattr(grouped, "Noise", lambda variant, **kwargs: build(variant, **(kwargs | {"octaves": 3})))
    slow = bench.main([*COMPARE_RUN, "--json", str(tmp_path / "slow.json"), "--compare", str(base),
                       "--fail-slower", "10%"])
    out = capsys.readouterr().out
    assert slow == 1 and "1 case slower beyond 10%: 3D improved float32 1oct runs." in out
    section = out.split("## This run against")[1]
    row = next(line for line in section.splitlines() if line.startswith("| 3D improved float32 1oct runs |"))
    assert "× slower (" in row


def test_bench_seed_comparison_from_one_group(tmp_path, capsys):
    """Two variants of one grid: measured in the same rounds, original's verdict against improved
    in the first table, and the quality measures of both beside it."""
    report_path = tmp_path / "bench.json"
    status = bench.main(["--dims", "3", "--shape-3d", "16", "16", "16", "--octaves", "1", "--variants", "improved",
                         "original", "--dtypes", "float32", "--periodic", "no", "--impls", "runs", "--fractals", "fbm",
                         "--repeat", "6", "--budget", "0.5", "--no-peers", "--no-points", "--no-first-run",
                         "--json", str(report_path), "--plot", ""])
    assert status == 0
    report = json.loads(report_path.read_text())
    assert len(report["groups"]) == 1 and report["groups"][0]["cases"] == ["3D improved float32 1oct runs",
                                                                          "3D original float32 1oct runs"]
    improved, original = report["cases"]
    assert len(improved["results"]["rounds"]["kernel"]) == len(original["results"]["rounds"]["kernel"])
    versus = original["results"]["versus"]["improved float32"]
    assert versus["kernel"]["low"] <= versus["kernel"]["ratio"] <= versus["kernel"]["high"]
    assert versus["verdict_timer"] == ("cpu" if report["machine"]["device_is_cpu"] else "kernel")
    quality = report["quality"]
    assert quality["original"]["jump_over_inside"] > 10 > quality["improved"]["jump_over_inside"]  # cubic fade
    out = capsys.readouterr().out
    seed = out.split("## Original against improved")[1].split("## Grid cases")[0]
    row = next(line for line in seed.splitlines() if line.startswith("| float32 1oct runs |"))
    assert row.endswith(f"| {versus[versus['verdict_timer']]['words']} |")
    assert "| original (1985) | cubic | random |" in seed
