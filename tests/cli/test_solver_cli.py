"""The command line for solvers: --curl --staggered writes a field whose discrete divergence is
zero to rounding, --potential its vector potential, --domain physical coordinates; misuse is
refused naming the option."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.cli import EXIT_USAGE, main
from pyperlin_cl.io import npy_records

GRID = ["--shape", "16", "16", "16", "--step", "1/8", "--period", "2", "--octaves", "2", "--seed", "4", "--quiet"]


def test_staggered_curl_is_discretely_divergence_free_and_periodic(tmp_path):
    path = tmp_path / "v.npy"
    assert main(["generate", *GRID, "--curl", "--staggered", "--domain", "0..2pi", "--output", str(path)]) == 0
    v = np.load(path).astype(np.float64)
    record = json.loads(npy_records.final_record_path(path).read_text())
    assert record["noise"]["curl"]["output"]["layout"] == "staggered"
    assert record["domain"]["bounds"] == [[0.0, 2 * math.pi]] * 3
    impl = record["noise"]["curl"]["potentials"][0]["impl"]
    curl = pn.CurlNoise(seed=4, octaves=2, period=2, impl=impl)
    np.testing.assert_array_equal(np.load(path), curl.staggered_grid((16, 16, 16), step=1 / 8))
    # the divergence of every cell, across the periodic wrap too (the stencil written out)
    div = sum((np.roll(v[c], -1, axis=2 - c) - v[c]) * 8 for c in range(3))
    assert np.abs(div).max() <= 8 * np.finfo(np.float32).eps * np.abs(v).max() * 8


def test_potential_on_the_edges_gives_the_staggered_velocity(tmp_path):
    psi_path, v_path = tmp_path / "psi.npy", tmp_path / "v.npy"
    assert main(["generate", *GRID, "--curl", "--potential", "--staggered", "--output", str(psi_path)]) == 0
    assert main(["generate", *GRID, "--curl", "--staggered", "--output", str(v_path)]) == 0
    px, py, pz = np.load(psi_path).astype(np.float64)
    d = lambda a, axis: (np.roll(a, -1, axis=axis) - a) * 8     # forward difference over the periodic grid
    expected = np.stack([d(pz, 1) - d(py, 0), d(px, 0) - d(pz, 2), d(py, 2) - d(px, 1)])
    np.testing.assert_allclose(np.load(v_path), expected, rtol=0, atol=4 * np.finfo(np.float32).eps * 8)


@pytest.mark.parametrize("options, message", [
    (["--staggered"], "--staggered applies to --curl"),
    (["--potential"], "--potential applies to --curl"),
    (["--domain", "1..0"], "--domain (value 1) must have finite lo < hi"),
    (["--domain", "0..1", "0..1"], "--domain must give one"),
    (["--domain", "0..x"], "expected an interval LO..HI such as 0..2pi"),
    (["--domain", "0..1", "--atlas", "4x4"], "--domain does not apply"),
])
def test_bad_solver_options_name_the_option(tmp_path, capsys, options, message):
    output = "a.exr" if "--atlas" in options else "a.npy"
    try:
        status = main(["generate", *GRID, *options, "--output", str(tmp_path / output)])
    except SystemExit as stop:                         # argparse's own errors (a bad --domain text)
        status = stop.code
    assert status == EXIT_USAGE
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_the_domain_accepts_multiples_of_pi():
    from pyperlin_cl.cli.argument_types import domain_interval

    assert domain_interval("0..2pi") == (0.0, 2 * math.pi)
    assert domain_interval("-pi..pi/2") == (-math.pi, math.pi / 2)
    assert domain_interval("1/2..3*pi/4") == (0.5, 3 * math.pi / 4)
    assert domain_interval("0..π") == (0.0, math.pi)


def test_intervals_starting_below_zero_follow_an_equals_sign(tmp_path):
    path = tmp_path / "d.npy"
    assert main(["generate", *GRID, "--curl", "--staggered", "--domain=-pi..pi,-pi..pi,-1..1", "--output",
                 str(path)]) == 0
    record = json.loads(npy_records.final_record_path(path).read_text())
    assert record["domain"]["bounds"] == [[-math.pi, math.pi], [-math.pi, math.pi], [-1.0, 1.0]]
