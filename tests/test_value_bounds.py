"""Values a dtype cannot hold are refused before anything is computed, naming the parameter at fault;
the bounds the refusal rests on hold every value computed."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.value_bounds import HALF_MAX, HALF_OVERFLOW, ValuesOverflow, check_finite, check_fits, value_bounds


@pytest.mark.parametrize("options, message", [
    (dict(fractal="ridged", offset=1e300), r"offset must keep the ridged values.*float32's largest 3\.4e\+38; "
                                           r"offset=1e\+300 makes them reach beyond float64's range"),
    (dict(fractal="ridged", offset=-2e19), r"offset=-2e\+19 .* use \|offset\| at most about 1\.84e\+19"),
    (dict(remap=(0, 1e39)), r"remap must map into float32's range .* \[0, 1e\+39\]"),
    (dict(remap=(-1.7e308, 1.7e308), dtype="float64"), r"remap must map into float64.s range"),
])
def test_values_beyond_the_dtype_are_refused_by_name(options, message):
    """Before: ``Noise(fractal="ridged", offset=1e300).grid`` gave a grid of inf (float32 overflow)."""
    with pytest.raises(ValueError, match=message):
        pn.Noise(**options)


def test_values_at_the_edge_of_the_dtype_are_taken():
    pn.Noise(fractal="ridged", offset=1.8e19)
    pn.Noise(remap=(-3e38, 3e38))


def test_ridged_grid_lies_in_its_bounds():
    """The ridged sum's values lie in the bounds the refusals use (reference.ridged_bounds, Ebert et
    al.'s signal (offset - |n|)**2), for the constants of the test_curl ridged case and a large offset."""
    for offset in (0.9, 3.0):
        noise = pn.Noise(octaves=3, fractal="ridged", offset=offset, ridge_gain=1.6)
        values = noise.grid((3, 6, 7), origin=0.5, step=1 / 8)
        low, high = value_bounds(noise, 3)
        slack = 8 * float(np.finfo(np.float32).eps) * high        # float32 roundings (the margin check_fits keeps)
        assert low - slack <= values.min() and values.max() <= high + slack


def test_half_refuses_a_remap_beyond_65504():
    check_fits(pn.Noise(remap=(0, HALF_MAX)), 2, half=True)
    with pytest.raises(ValueError, match=r"half=True stores 16-bit floats, at most 65504 .* \[0, 100000\] "
                                         r"\(the remap to \[0, 100000\]\)"):
        check_fits(pn.Noise(remap=(0, 100000)), 2, half=True)
    with np.errstate(over="ignore"):
        assert np.isinf(np.float32(HALF_OVERFLOW).astype(np.float16))        # where the cast overflows
    assert np.float32(np.nextafter(np.float32(HALF_OVERFLOW), 0)).astype(np.float16) == HALF_MAX


def test_check_finite_counts_what_overflowed():
    values = np.array([1.0, np.inf, -np.inf, 2.0], dtype=np.float32)
    with pytest.raises(ValuesOverflow, match=r"the gradient: 2 of 4 values of a block exceed the range of float32 "
                                             r"\(they would be stored as inf\); use less"):
        check_finite(values, "the gradient", "use less")
    check_finite(values[[0, 3]], "the gradient", "use less")
