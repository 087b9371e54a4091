"""The figures command and the artefact measurements behind figures.md."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import reference
from pyperlin_cl.study.artefacts import (LINE_SAMPLES_PER_CELL, LINE_Y, LINE_Y_STEP, LINE_Z, face_changes,
                                         second_derivative_jumps, value_statistics)
from pyperlin_cl.cli import main
from pyperlin_cl.study.figures import FILES
from pyperlin_cl.study.gradient_claim import direction_counts
from pyperlin_cl.tables import Tables
from pyperlin_cl.variants import Variant

GRADIENT_SETS = ("random", "edges")


def _fade_derivatives(kind: str, t: float) -> tuple[float, float]:
    """(s'(t), s''(t)) of the fade curves of reference.fade_cubic / fade_quintic, differentiated by hand."""
    if kind == "cubic":
        return 6 * t - 6 * t * t, 6 - 12 * t
    return 30 * t**4 - 60 * t**3 + 30 * t**2, 120 * t**3 - 180 * t**2 + 60 * t


def _analytic_face_jump(variant: Variant, tables, face: int, y: float, z: float) -> float:
    """d2/dx2 just right of the face x = face minus just left of it, from the reference's building blocks.

    Along a line parallel to x the noise is lerp(s(t), V0(t), V1(t)) where V0, V1 (the
    y/z-blended contributions of the corners at the cell's two x ends) are linear in t, so
    f'' = s''(t) (V1 - V0) + 2 s'(t) (V1' - V0').
    """
    (cy, ty), (cz, tz) = reference.split(y), reference.split(z)
    wy, wz = reference.fade(ty, variant.fade), reference.fade(tz, variant.fade)

    def ends(cell: int, t: float) -> tuple[float, float, float, float]:
        value, slope = [0.0, 0.0], [0.0, 0.0]
        for ox in (0, 1):
            for oy in (0, 1):
                for oz in (0, 1):
                    weight = (wy if oy else 1 - wy) * (wz if oz else 1 - wz)
                    corner = [reference.wrap(cell + ox, None), reference.wrap(cy + oy, None),
                              reference.wrap(cz + oz, None)]
                    g = reference.corner_gradient(variant, tables, corner)
                    value[ox] += weight * reference.dot(g, [t - ox, ty - oy, tz - oz])
                    slope[ox] += weight * g[0]
        return value[0], value[1], slope[0], slope[1]

    def f2(cell: int, t: float) -> float:
        v0, v1, d0, d1 = ends(cell, t)
        s1, s2 = _fade_derivatives(variant.fade, t)
        return s2 * (v1 - v0) + 2 * s1 * (d1 - d0)

    return f2(face, 0.0) - f2(face - 1, 1.0)


@pytest.mark.parametrize("gradients", GRADIENT_SETS)
@pytest.mark.parametrize("fade", ("cubic", "quintic"))
def test_measured_jumps_match_the_reference_derivative(fade, gradients):
    variant = Variant(fade, gradients)
    noise = pn.Noise(variant, dtype="float64")
    cells, lines = 6, 3
    jumps, interior, _ = face_changes(noise, cells=cells, lines=lines)
    expected = np.array([[_analytic_face_jump(variant, noise.tables, face, LINE_Y + k * LINE_Y_STEP, LINE_Z)
                          for face in range(1, cells)] for k in range(lines)])
    if fade == "quintic":
        assert np.all(expected == 0.0)
    # The one-sided differences are O(h) off the limits: about the change inside cells.
    assert np.max(np.abs(jumps - expected)) <= 1.5 * np.max(np.abs(interior))


@pytest.mark.parametrize("gradients", GRADIENT_SETS)
def test_cubic_jump_is_large_and_quintic_at_finite_difference_level(gradients):
    cubic = second_derivative_jumps(pn.Noise(Variant("cubic", gradients), dtype="float64"))
    quintic = second_derivative_jumps(pn.Noise(Variant("quintic", gradients), dtype="float64"))
    assert cubic.ratio > 20
    assert quintic.ratio < 3
    # Halving h: a true jump stays, a finite-difference change halves.
    cubic_fine = second_derivative_jumps(pn.Noise(Variant("cubic", gradients), dtype="float64"),
                                         samples_per_cell=2 * LINE_SAMPLES_PER_CELL)
    quintic_fine = second_derivative_jumps(pn.Noise(Variant("quintic", gradients), dtype="float64"),
                                           samples_per_cell=2 * LINE_SAMPLES_PER_CELL)
    assert cubic_fine.median_jump / cubic.median_jump == pytest.approx(1.0, abs=0.05)
    assert quintic_fine.median_jump / quintic.median_jump == pytest.approx(0.5, abs=0.05)


@pytest.mark.parametrize("variant", pn.ALL_VARIANTS, ids=lambda v: v.name)
def test_value_statistics_agree_with_a_direct_computation(variant):
    noise = pn.Noise(variant)
    stats = value_statistics(noise, size=24)
    values = noise.grid((24, 24, 24), origin=(0.1, 0.2, 0.3), step=0.3671875).astype(np.float64)
    assert stats.samples == values.size
    assert stats.minimum == values.min() and stats.maximum == values.max()
    assert stats.std == pytest.approx(values.std(), rel=1e-12)
    assert stats.histogram.sum() == values.size  # every value inside [-1, 1]
    assert max(-stats.minimum, stats.maximum) <= reference.bound(variant, noise.tables, 3)


@pytest.fixture(scope="module")
def figure_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("figures")
    assert main(["figures", "--output", str(folder), "--size", "64", "--tables", "2", "--quiet"]) == 0
    return folder


def test_figures_writes_images_and_markdown(figure_folder):
    for name in FILES.values():
        path = figure_folder / name
        assert path.is_file() and path.stat().st_size > 0
        if name.endswith(".png"):
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (figure_folder / FILES["markdown"]).read_text()
    for name in FILES.values():
        if name.endswith(".png"):
            assert f"]({name})" in text
    assert not list(figure_folder.glob(".*.partial"))


def test_figures_markdown_reports_the_measured_numbers(figure_folder):
    text = (figure_folder / FILES["markdown"]).read_text()
    cubic = second_derivative_jumps(pn.Noise(Variant("cubic", "edges"), dtype="float64"))
    quintic = second_derivative_jumps(pn.Noise(Variant("quintic", "edges"), dtype="float64"))
    assert f"| cubic+edges | {cubic.faces} | {cubic.median_jump:.4g} | {cubic.max_jump:.4g} |" in text
    assert f"| improved | {quintic.faces} | {quintic.median_jump:.4g} | {quintic.max_jump:.4g} |" in text
    for variant in (Variant("quintic", "random"), Variant("quintic", "edges")):
        stats = value_statistics(pn.Noise(variant, dtype="float64"))
        assert f"| {variant.name} | {stats.samples} | {stats.minimum:.4f} | {stats.maximum:.4f} |" in text


def test_figures_markdown_reports_the_gradient_claim(figure_folder):
    assert (figure_folder / FILES["gradient_claim"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (figure_folder / FILES["markdown"]).read_text()
    assert "## The gradient claim, measured" in text and "--tables 2" in text
    perlin = direction_counts(np.array(Tables.noise_c().g3)).classes["diagonals"]
    assert f"| 3 | diagonals | {perlin.uniform_expected:.1f} ± {perlin.uniform_spread:.1f} |" in text
    assert f"| {perlin.observed} ({perlin.z:+.1f}) |" in text


def test_figures_are_deterministic(figure_folder, tmp_path):
    assert main(["figures", "--output", str(tmp_path), "--size", "64", "--tables", "2", "--quiet"]) == 0
    for name in FILES.values():
        assert (tmp_path / name).read_bytes() == (figure_folder / name).read_bytes(), name


def test_figures_refuses_to_overwrite_without_force(figure_folder, capsys):
    assert main(["figures", "--output", str(figure_folder), "--size", "64", "--tables", "2"]) == 2
    error = capsys.readouterr().err
    assert "exists (use --force" in error and error.count("\n") == 1
