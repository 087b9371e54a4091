"""Values the command line must read as the user wrote them: negative numbers, fractions and ranges
after an option, and the help that says what a 4D grid gives."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.cli import EXIT_USAGE, main
from pyperlin_cl.cli.parsing import build_parser
from pyperlin_cl.curl import VELOCITY_COMPONENTS
from pyperlin_cl.reference import component_names


def _generate(*options: str):
    return build_parser().parse_args(["generate", "--shape", "3", "4", "5", *options, "--output", "a.npy"])


@pytest.mark.parametrize("options, dest, expected", [
    (["--origin", "-5", "-1/2"], "origin", [-5.0, -0.5]),
    (["--origin", "-1/2", "-5", "-.25"], "origin", [-0.5, -5.0, -0.25]),
    (["--step", "-1/32"], "step", [-1 / 32]),
    (["--step", "1/32", "-1e-2"], "step", [1 / 32, -0.01]),
    (["--remap", "-1..1"], "remap", (-1.0, 1.0)),
    (["--remap", "-2.5..-0.5"], "remap", (-2.5, -0.5)),
    (["--origin=-1/2"], "origin", [-0.5]),
])
def test_negative_fractions_and_ranges_are_values(options, dest, expected):
    """argparse alone takes ``-1/2`` and ``-1..1`` for unknown options (only ``-5`` and ``-0.5``
    look like numbers to it): they are values of the option before them."""
    assert getattr(_generate(*options), dest) == expected


def test_an_unknown_option_is_still_refused(capsys):
    with pytest.raises(SystemExit) as stopped:
        _generate("--origin", "-1/2", "-x")
    assert stopped.value.code == EXIT_USAGE
    assert "unrecognized arguments: -x" in capsys.readouterr().err


def test_negative_origin_and_step_end_to_end(tmp_path):
    path = tmp_path / "n.npy"
    assert main(["generate", "--shape", "3", "4", "5", "--origin", "-5", "-1/2", "-3/4", "--step", "-1/32",
                 "--quiet", "--output", str(path)]) == 0
    np.testing.assert_array_equal(np.load(path), pn.Noise().grid((3, 4, 5), (-5, -0.5, -0.75), -1 / 32))


def _help_of(option: str) -> str:
    generate = build_parser()._subparsers._group_actions[0].choices["generate"]
    (action,) = [a for a in generate._actions if option in a.option_strings]
    return action.help


def test_help_of_derivatives_and_curl_covers_4d():
    """4D grids give a w derivative (and w Hessian entries), and a curl field (the 3D velocity over w):
    the help names every component the library gives in 4D."""
    derivatives = _help_of("--derivatives")
    for name in component_names(4, 2):
        assert name in derivatives, name
    curl = _help_of("--curl")
    assert "4D" in curl and "2D or 3D" not in curl
    assert all(name in curl for names in VELOCITY_COMPONENTS.values() for name in names)
