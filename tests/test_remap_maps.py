"""The remap's three maps: the bound (ridged included), the grid's own range (fit) and mean ± k sd,
each landing in [lo, hi], recorded where the writers put the recipe, and undone by its inverse."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import reference
from pyperlin_cl.io import exr, npy
from pyperlin_cl.io.summary import ValueRange
from pyperlin_cl.remap import (STATISTICS_POINTS, STATISTICS_SEED, Remap, clamped_count, remap_tolerance, statistics,
                               unmap)

from cli_process import run

SHAPE = (6, 24, 40)
STEP = 1 / 16


def test_ridged_remap_maps_the_ridged_bounds(queue):
    """Ridged sums lie in reference.ridged_bounds, not [-B, B]: offset 3 reached 4.17 under (0, 1)."""
    for offset in (1.0, 3.0, -0.5):
        signed = pn.Noise(octaves=4, fractal="ridged", offset=offset, device=queue)
        mapped = pn.Noise(octaves=4, fractal="ridged", offset=offset, device=queue, remap=(0, 1))
        v = signed.grid(SHAPE, step=STEP).astype(np.float64)
        r = mapped.grid(SHAPE, step=STEP)
        bound = reference.bound(signed.variant, signed.tables, 3)
        a, b = reference.ridged_bounds(bound, offset, 4, 0.5)
        assert 0.0 <= float(r.min()) and float(r.max()) <= 1.0, offset
        np.testing.assert_allclose(r, (v - a) / (b - a), atol=4 * np.finfo(np.float32).eps)
        assert np.max(np.abs(unmap(r, mapped, 3) - v)) <= remap_tolerance(mapped, 3) + 1e-6 * (b - a)


def test_fit_spans_the_grid_exactly_and_is_shared_by_its_tiles(queue):
    signed = pn.Noise(octaves=3, device=queue).grid(SHAPE, step=STEP).astype(np.float64)
    fit = pn.Noise(octaves=3, device=queue, remap=Remap.fit(0, 1), max_tile_bytes=4096)   # many tiles
    whole = fit.grid(SHAPE, step=STEP)
    eps = float(np.finfo(np.float32).eps)
    assert float(whole.min()) <= eps and float(whole.max()) >= 1 - eps        # the grid's own range
    assert 0.0 <= float(whole.min()) and float(whole.max()) <= 1.0
    fitted = fit.fitted(SHAPE, step=STEP)                                     # the first pass, in tiles
    assert fitted.remap.source == (signed.min(), signed.max())
    np.testing.assert_allclose(whole, (signed - signed.min()) / (signed.max() - signed.min()), atol=2 * eps)
    half = (slice(0, 3), slice(0, 24), slice(0, 40))
    np.testing.assert_array_equal(fitted.grid_region(SHAPE, half, step=STEP), whole[half])
    np.testing.assert_array_equal(fit.grid(SHAPE, step=STEP, on_device=True).get(), whole)
    assert np.max(np.abs(unmap(whole, fitted, 3) - signed)) <= remap_tolerance(fitted, 3)
    rebuilt = pn.Noise.from_parameters(fitted.parameters(), device=queue)
    assert rebuilt.remap == fitted.remap
    with pytest.raises(ValueError, match="fitted"):               # a part alone cannot know the whole's range
        fit.grid_region(SHAPE, half, step=STEP)
    with pytest.raises(ValueError, match="span no interval"):     # lattice points: all zero
        pn.Noise(device=queue, remap=Remap.fit(0, 1)).grid((2, 2, 2), step=1.0)


def test_fit_writers_use_one_map_for_every_file(queue, tmp_path):
    fit = pn.Noise(octaves=3, device=queue, remap=Remap.fit(-1, 1))
    expected = fit.grid(SHAPE, step=STEP)
    npy.write(tmp_path / "v.npy", fit, SHAPE, step=STEP, progress=False)
    np.testing.assert_array_equal(np.load(tmp_path / "v.npy"), expected)
    recorded = json.loads((tmp_path / "v.npy.json").read_text())["noise"]["remap"]
    assert recorded["map"] == "fit" and recorded["range"] == [-1.0, 1.0]
    exr.write_slices(tmp_path / "s.####.exr", fit, SHAPE, step=STEP, progress=False)
    frames = [exr.read_parts(tmp_path / f"s.{k + 1:04d}.exr")[0] for k in range(SHAPE[0])]
    assert {part.attribute("remapSource") for part in frames} == {" ".join(map(repr, recorded["source"]))}
    stack = np.stack([part.pixels for part in frames])
    np.testing.assert_array_equal(stack, expected)          # no frame fitted to its own range
    scale, offset = float(frames[0].attribute("remapScale")), float(frames[0].attribute("remapOffset"))
    signed = pn.Noise(octaves=3, device=queue).grid(SHAPE, step=STEP).astype(np.float64)
    assert np.max(np.abs((stack - offset) / scale - signed)) <= 2 * np.finfo(np.float32).eps / scale


def test_sd_statistics_are_the_references(queue):
    """The statistics the sd map uses, measured by the kernel, are those of the reference noise."""
    noise = pn.Noise(octaves=3, device=queue)
    mean, sd = statistics(noise, 3)
    points = np.random.Generator(np.random.PCG64(STATISTICS_SEED)).uniform(0, 256, (STATISTICS_POINTS, 3))
    sample = points[:1500]
    ref = np.array([reference.fractal(p, noise.variant, noise.tables, octaves=3) for p in sample])
    np.testing.assert_allclose(noise.at(sample), ref, atol=1e-5)       # the kernel is the reference
    # the reference's own mean and sd over these points, against the full measurement
    assert abs(ref.mean() - mean) < 4 * sd / math.sqrt(len(ref))
    assert abs(ref.std() / sd - 1) < 4 / math.sqrt(2 * len(ref))
    assert 0.1 < sd < 0.3                                                # far inside the bound 1.22


def test_sd_map_clamps_beyond_k_sd_and_counts_them(queue):
    noise = pn.Noise(octaves=3, device=queue)
    mean, sd = statistics(noise, 3)
    k = 1.5
    mapped = pn.Noise(octaves=3, device=queue, remap=Remap.stddev(0, 1, k=k)).fitted(SHAPE, step=STEP)
    assert mapped.remap.source == (mean - k * sd, mean + k * sd)
    v = noise.grid(SHAPE, step=STEP).astype(np.float64)
    r = mapped.grid(SHAPE, step=STEP)
    assert 0.0 <= float(r.min()) and float(r.max()) <= 1.0
    beyond = (v < mean - k * sd) | (v > mean + k * sd)
    assert beyond.any() and (~beyond).any()
    assert np.all((r[beyond] == 0) | (r[beyond] == 1))
    inside = ~beyond
    assert np.max(np.abs(unmap(r, mapped, 3)[inside] - v[inside])) <= remap_tolerance(mapped, 3)
    found = ValueRange()
    for part in np.array_split(r, 3):
        found.update(part)
    ties = np.count_nonzero(inside & ((r == 0) | (r == 1)))        # unclamped values rounded onto an end
    assert found.clamped(mapped.remap) == np.count_nonzero(beyond) + ties == clamped_count(mapped, r)
    with pytest.raises(ValueError, match="remap-k"):
        Remap.stddev(0, 1, k=0)


def test_cli_remap_by_and_its_report(tmp_path):
    base = ("generate", "--shape", *SHAPE, "--step", "1/16", "--octaves", 3, "--remap", "0..1")
    done = run(*base, "--remap-by", "sd", "--remap-k", "1.5", "--output", tmp_path / "sd.npy")
    assert "remap sd±1.5 0..1 from [" in done.stdout and "samples clamped" in done.stdout
    count = int(done.stdout.split("samples clamped")[0].rsplit(" ", 2)[-2])
    r = np.load(tmp_path / "sd.npy")
    assert count == np.count_nonzero((r == 0) | (r == 1)) > 0
    run(*base, "--remap-by", "fit", "--quiet", "--output", tmp_path / "f.####.exr")
    stack = np.stack([exr.read_parts(tmp_path / f"f.{k + 1:04d}.exr")[0].pixels for k in range(SHAPE[0])])
    assert stack.min() == 0.0 and stack.max() == 1.0
    for argv, message in ((("--remap-by", "fit"), "give --remap LO..HI too"),
                          (("--remap", "0..1", "--remap-k", "2"), "give --remap-by sd with it")):
        bad = run("generate", "--shape", 4, *argv, "--output", tmp_path / "b.npy", check_status=2)
        assert message in bad.stderr
