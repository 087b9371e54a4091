"""The gradient-claim measurements on cases with known answers, and the figures command's --tables."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyperlin_cl import reference
from pyperlin_cl.cli import main
from pyperlin_cl.study.figures import write_figures
from pyperlin_cl.study.gradient_claim import (CONE_DEGREES, alignment_fractions, cap_fraction, class_directions,
                                              class_probability, corner_table_indices, cube_recipe_density,
                                              direction_counts, edge_table, neighbour_pair_counts,
                                              noise_c_recipe_directions, recipe_alignment, sphere_integral,
                                              uniform_density, uniform_sphere_table)
from pyperlin_cl.study.gradient_claim_noise import (extremes, local_extremum_heights, measure_table,
                                                    paired_ratio, spectrum_anisotropy)
from pyperlin_cl.tables import Tables

DIMS = (2, 3)


def _rotate_towards(centres: np.ndarray, degrees: float, count: int, seed: int) -> np.ndarray:
    """``count`` directions, each within ``degrees`` of one of ``centres`` (cycled), at random offsets."""
    rng = np.random.default_rng(seed)
    base = centres[np.arange(count) % len(centres)]
    offsets = rng.normal(size=base.shape)
    offsets -= np.sum(offsets * base, axis=1, keepdims=True) * base        # tangent to the sphere
    offsets /= np.linalg.norm(offsets, axis=1, keepdims=True)
    angles = np.radians(rng.uniform(0, degrees, size=(count, 1)))
    return np.cos(angles) * base + np.sin(angles) * offsets


# --- geometry and the analytic density ----------------------------------------------------------

@pytest.mark.parametrize("dim", DIMS)
def test_cap_fraction_known_values(dim):
    assert cap_fraction(90.0, dim) == pytest.approx(0.5)
    assert cap_fraction(180.0, dim) == pytest.approx(1.0)
    assert cap_fraction(60.0, dim) == pytest.approx(0.25 if dim == 3 else 1 / 3)


@pytest.mark.parametrize("dim", DIMS)
def test_class_cones_are_disjoint_and_sum_to_the_cap_fraction(dim):
    classes = class_directions(dim)
    assert {name: len(c) for name, c in classes.items()} == (
        {"axes": 6, "edges": 12, "diagonals": 8} if dim == 3 else {"axes": 4, "diagonals": 4})
    every = np.concatenate(list(classes.values()))
    cosines = every @ every.T - 2 * np.eye(len(every))
    assert np.degrees(np.arccos(cosines.max())) > 2 * CONE_DEGREES
    for centres in classes.values():
        assert class_probability(uniform_density, centres) == pytest.approx(len(centres) * cap_fraction(CONE_DEGREES, dim),
                                                                            rel=1e-4)


@pytest.mark.parametrize("dim", DIMS)
def test_analytic_density_integrates_to_one(dim):
    assert sphere_integral(uniform_density, dim) == pytest.approx(1.0, abs=1e-5)
    assert sphere_integral(cube_recipe_density, dim) == pytest.approx(1.0, abs=1e-3)


def test_analytic_density_at_the_axes_and_diagonals():
    # 3D: the cube's volume along u is R^3 / 3 per steradian, R = 1 (axis) or sqrt(3) (diagonal), over volume 8.
    assert cube_recipe_density(np.array([0.0, 0.0, 1.0])) == pytest.approx(1 / 24)
    assert cube_recipe_density(np.full(3, 1 / math.sqrt(3))) == pytest.approx(3 ** 1.5 / 24)
    # 2D: R^2 / 2 per radian over area 4.
    assert cube_recipe_density(np.array([1.0, 0.0])) == pytest.approx(1 / 8)
    assert cube_recipe_density(np.full(2, 1 / math.sqrt(2))) == pytest.approx(2 / 8)


@pytest.mark.parametrize("dim", DIMS)
def test_analytic_density_matches_a_monte_carlo_draw_of_the_recipe(dim):
    draws = noise_c_recipe_directions(200_000, dim, seed=11)
    limit = math.cos(math.radians(CONE_DEGREES))
    for name, centres in class_directions(dim).items():
        p = np.mean(np.max(draws @ centres.T, axis=1) >= limit)
        error = math.sqrt(p * (1 - p) / len(draws))
        assert abs(p - class_probability(cube_recipe_density, centres)) < 4 * error, name
    # And over a finer partition: the density of |u_z| (3D) or of the angle (2D) in 10 bins.
    if dim == 3:
        edges = np.linspace(0, 1, 11)
        observed = np.histogram(np.abs(draws[:, 2]), edges)[0] / len(draws)
        n = 400
        theta = (np.arange(n) + 0.5) * math.pi / n
        phi = (np.arange(2 * n) + 0.5) * math.pi / n
        t, f = np.meshgrid(theta, phi, indexing="ij")
        nodes = np.stack([np.sin(t) * np.cos(f), np.sin(t) * np.sin(f), np.cos(t)], axis=-1)
        mass = cube_recipe_density(nodes) * np.sin(t) * (math.pi / n) ** 2
        expected = np.array([mass[(np.abs(nodes[..., 2]) >= a) & (np.abs(nodes[..., 2]) < b)].sum()
                             for a, b in zip(edges[:-1], edges[1:])])
    else:
        edges = np.linspace(-math.pi, math.pi, 11)
        observed = np.histogram(np.arctan2(draws[:, 1], draws[:, 0]), edges)[0] / len(draws)
        angles = np.linspace(-math.pi, math.pi, 20001)
        mids = 0.5 * (angles[1:] + angles[:-1])
        mass = cube_recipe_density(np.stack([np.cos(mids), np.sin(mids)], axis=-1)) * np.diff(angles)
        expected = np.array([mass[(mids >= a) & (mids < b)].sum() for a, b in zip(edges[:-1], edges[1:])])
    np.testing.assert_allclose(observed, expected, atol=4 * math.sqrt(0.25 / len(draws)))


# --- direction counts ------------------------------------------------------------------------------

@pytest.mark.parametrize("dim", DIMS)
def test_uniform_tables_give_the_uniform_expectation(dim):
    counts = [direction_counts(uniform_sphere_table(seed, dim)) for seed in range(20)]
    assert not any(c.departs_from_uniform(threshold=4.0) for c in counts)
    for name in counts[0].classes:
        z = np.array([c.classes[name].z for c in counts])
        assert abs(z.mean()) < 3 / math.sqrt(len(z)), name           # z ~ N(0, 1) for each table
    large = direction_counts(uniform_sphere_table(99, dim, size=5000))
    for count in large.classes.values():
        assert abs(count.z) < 4 and count.relative_density == pytest.approx(1.0, abs=0.15)


@pytest.mark.parametrize("dim", DIMS)
def test_a_set_concentrated_on_diagonals_is_flagged(dim):
    diagonals = class_directions(dim)["diagonals"]
    near = direction_counts(_rotate_towards(diagonals, 10.0, 256, seed=3))
    assert near.departs_from_uniform()
    assert near.classes["diagonals"].observed == 256 and near.classes["axes"].observed == 0
    assert near.classes["diagonals"].relative_density == pytest.approx(1 / (len(diagonals) * cap_fraction(CONE_DEGREES, dim)))
    assert near.classes["diagonals"].z > 10


def test_the_recipe_is_flagged_and_matches_its_analytic_expectation():
    draws = noise_c_recipe_directions(25_600, 3, seed=5)
    counts = direction_counts(draws)
    assert counts.departs_from_uniform()
    for count in counts.classes.values():
        spread = math.sqrt(count.recipe_expected)
        assert abs(count.observed - count.recipe_expected) < 4 * spread, count.name
    assert counts.classes["diagonals"].z > 10 and counts.classes["axes"].z < -10


def test_edge_gradients_lie_at_the_edge_midpoints():
    counts = direction_counts(edge_table(3))
    assert {name: c.observed for name, c in counts.classes.items()} == {"axes": 0, "edges": 16, "diagonals": 0}


@pytest.mark.parametrize("dim", DIMS)
def test_uniform_sphere_table_is_unit_deterministic_and_seeded(dim):
    table = uniform_sphere_table(7, dim)
    assert table.shape == (256, dim)
    np.testing.assert_allclose(np.linalg.norm(table, axis=1), 1.0, rtol=1e-12)
    np.testing.assert_array_equal(table, uniform_sphere_table(7, dim))
    assert not np.array_equal(table, uniform_sphere_table(8, dim))


# --- neighbour alignment ---------------------------------------------------------------------------

@pytest.mark.parametrize("scheme", ("noise.c", "improved"))
@pytest.mark.parametrize("dim", DIMS)
def test_corner_indices_follow_the_reference_hash(dim, scheme):
    tables = Tables.from_seed(42)
    indices = corner_table_indices(tables.perm, dim, scheme)
    assert indices.shape == (256,) * dim
    table = np.array(tables.gradient_table(dim)) if scheme == "noise.c" else edge_table(dim)
    rng = np.random.default_rng(0)
    for corner in rng.integers(0, 256, size=(64, dim)).tolist():
        expected = (reference.random_gradient(tables, corner) if scheme == "noise.c"
                    else reference.edge_gradient(tables, corner))
        assert tuple(table[indices[tuple(corner)]]) == pytest.approx(expected, abs=0)


def test_neighbour_pair_counts_on_a_hand_built_lattice():
    indices = np.array([[0, 0, 0, 0], [1, 1, 1, 1]] * 2, dtype=np.uint8)   # indices[x, y] = x % 2
    counts = neighbour_pair_counts(indices, 2)
    # Along x (axis 0): 0 -> 1 and 1 -> 0, 8 each; along y: 0 -> 0 and 1 -> 1, 8 each.
    np.testing.assert_array_equal(counts, [[8, 8], [8, 8]])
    assert neighbour_pair_counts(corner_table_indices(Tables.noise_c().perm, 2, "noise.c"), 256).sum() == 2 * 256**2


def test_alignment_fractions_known_angles():
    table = np.array([[1.0, 0.0], [math.cos(math.radians(10)), math.sin(math.radians(10))], [0.0, 1.0]])
    pairs = np.zeros((3, 3), dtype=np.int64)
    pairs[0, 1] = pairs[0, 2] = 5
    assert alignment_fractions(table, pairs, (15.0, 30.0, 95.0)) == {15.0: 0.5, 30.0: 0.5, 95.0: 1.0}


@pytest.mark.parametrize("dim", DIMS)
def test_independent_uniform_pairs_align_as_the_cap_fraction(dim):
    table = uniform_sphere_table(3, dim, size=2000)
    pairs = np.ones((2000, 2000), dtype=np.int64) - np.eye(2000, dtype=np.int64)
    for degrees, fraction in alignment_fractions(table, pairs).items():
        assert fraction == pytest.approx(cap_fraction(degrees, dim), rel=0.05)


def test_recipe_alignment_for_small_angles_is_the_cap_times_the_mean_density():
    # For a small cap, P(angle < t) ~ cap area * integral of p^2: an independent estimate.
    squared = sphere_integral(lambda u: cube_recipe_density(u) ** 2, 3)
    degrees = 5.0
    expected = squared * 2 * math.pi * (1 - math.cos(math.radians(degrees)))
    p, error = recipe_alignment((degrees,), 3, count=400_000, seed=2)[degrees]
    assert abs(p - expected) < 4 * error + 0.01 * expected
    assert expected > 1.05 * cap_fraction(degrees, 3)                # the recipe does align more often


# --- the noise statistics -------------------------------------------------------------------------

def test_local_extremum_heights_find_planted_peaks():
    values = np.zeros((9, 9))
    values[2, 3], values[6, 6], values[4, 7] = 0.7, -0.4, 0.2
    values[7, 1] = 0.9
    values[7, 2] = 0.9                                 # a plateau is not a strict maximum
    assert sorted(local_extremum_heights(values)) == pytest.approx([0.2, 0.4, 0.7])


def test_extremes_of_gaussian_values():
    values = np.random.default_rng(1).normal(scale=2.0, size=(1000, 1000))
    found = extremes(values)
    assert found.sd == pytest.approx(2.0, rel=0.01)
    assert found.beyond_threshold == pytest.approx(0.0026998, rel=0.1)    # P(|Z| > 3); 5 binomial sigmas
    assert found.p999_sd == pytest.approx(3.2905, rel=0.03)               # the 99.95th normal quantile
    assert found.excess_kurtosis == pytest.approx(0.0, abs=0.05)
    assert found.tail[0] == 1.0


@pytest.mark.parametrize("direction, expect_axes", [((1, 0, 0), True), ((1, 1, 1), False)])
def test_spectrum_anisotropy_of_plane_waves(direction, expect_axes):
    side, step = 64, 0.25
    coordinates = np.meshgrid(*[np.arange(side) * step] * 3, indexing="ij")
    k = np.array(direction) * 0.5 / np.linalg.norm(direction) if expect_axes else np.array(direction) * 0.5
    rng = np.random.default_rng(0)
    waves = np.cos(2 * math.pi * sum(c * kc for c, kc in zip(coordinates, k)))
    values = waves + 1e-3 * rng.normal(size=waves.shape)
    ratio = spectrum_anisotropy(values, step)
    assert (ratio > 100) if expect_axes else (ratio < 0.01)


def test_spectrum_anisotropy_of_white_noise_is_one():
    values = np.random.default_rng(2).normal(size=(64, 64, 64))
    assert spectrum_anisotropy(values, 0.25) == pytest.approx(1.0, abs=0.1)


def test_paired_ratio_known_values():
    estimate = paired_ratio([2.0, 4.0], [1.0, 2.0])
    assert estimate.mean == pytest.approx(2.0)
    assert estimate.error == pytest.approx(math.sqrt(0.5) / math.sqrt(2) / 1.5)


def test_measure_table_on_perlins_2d_table(queue):
    measurement = measure_table(Tables.noise_c(), 0, 2, device=queue)
    assert measurement.label == "noise.c"
    assert measurement.recipe_directions.classes["diagonals"].observed == direction_counts(
        np.array(Tables.noise_c().g2)).classes["diagonals"].observed
    assert measurement.extremes["recipe"].sd == pytest.approx(measurement.extremes["uniform"].sd, rel=0.1)
    assert not measurement.uniform_directions.departs_from_uniform(threshold=4.0)


# --- the figures command (its written numbers are checked in test_figures.py, on its folder) ------

@pytest.mark.parametrize("tables, error, message", [(0, ValueError, "at least 1"), (-3, ValueError, "at least 1"),
                                                    (2.5, TypeError, "an int"), (True, TypeError, "an int")])
def test_write_figures_names_a_bad_tables_count(tmp_path, tables, error, message):
    with pytest.raises(error, match=f"tables must be {message}"):
        write_figures(tmp_path, size=32, tables=tables)
    assert not list(tmp_path.iterdir())


def test_figures_refuses_a_single_table(tmp_path, capsys):
    assert main(["figures", "--output", str(tmp_path / "out"), "--tables", "1"]) == 2
    assert "--tables must be at least 2" in capsys.readouterr().err
