"""The engine side of derivatives: one program per derivative order, built lazily and memoized,
the same kernels and arguments at every order, the weights the kernels read, and the events."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.engine import program
from pyperlin_cl.engine.orders import fractal_weights


def test_derivative_programs_are_built_on_first_use_and_shared(queue):
    program.clear_program_cache()
    noise = pn.Noise("original", octaves=2, impl="direct", device=queue)
    assert program.cached_program_count() == 1  # the value program only
    noise.grid((3, 4), derivatives=1)
    assert program.cached_program_count() == 2
    noise.at(np.zeros((5, 3)), derivatives=1)
    other = pn.Noise("original", octaves=2, impl="direct", device=queue)
    other.grid((3, 4), derivatives=1)
    assert program.cached_program_count() == 2  # the same context and options: the same program
    noise.grid((3, 4), derivatives=2)
    assert program.cached_program_count() == 3
    first, second = noise.engine.at_order(1), noise.engine.at_order(2)
    assert noise.engine.at_order(1) is first and second.at_order(1) is first and first.at_order(0) is noise.engine
    assert "-DDERIVATIVES=2" in second.program.options.defines()
    assert "-DDERIVATIVES=0" in noise.program.options.defines()
    # no new kernels nor arguments: the outputs simply hold more components
    assert second.program.kernel_names == noise.program.kernel_names
    assert {k: s.names for k, s in second.program.signatures.items()} == \
        {k: s.names for k, s in noise.program.signatures.items()}


def test_the_weights_hold_the_octaves_derivative_factors():
    spec = pn.Noise("improved", octaves=3, lacunarity=2.5, gain=0.4, impl="direct").engine.spec
    total = 1 + 0.4 + 0.16
    w = [1 / total, 0.4 / total, 0.16 / total]
    expected = w + [w[o] * 2.5**o for o in range(3)] + [w[o] * 6.25**o for o in range(3)]
    np.testing.assert_allclose(fractal_weights(spec, 2), expected, rtol=1e-15)
    assert len(fractal_weights(spec, 1)) == 6 and len(fractal_weights(spec, 0)) == 3
    # the ridged sum: its offset and ridge gain after them (RIDGE_OFFSET_INDEX), then the bare
    # frequencies its chain rule reads (RIDGE_FREQUENCY_INDEX): 2.5^o, and 6.25^o at order 2
    ridged = pn.Noise("improved", octaves=3, lacunarity=2.5, gain=0.4, fractal="ridged", offset=0.8, ridge_gain=1.5,
                      impl="direct").engine.spec
    np.testing.assert_allclose(fractal_weights(ridged, 2), expected + [0.8, 1.5, 1, 2.5, 6.25, 1, 6.25, 39.0625],
                               rtol=1e-15)
    np.testing.assert_allclose(fractal_weights(ridged, 1), expected[:6] + [0.8, 1.5, 1, 2.5, 6.25], rtol=1e-15)
    np.testing.assert_allclose(fractal_weights(ridged, 0), w + [0.8, 1.5], rtol=1e-15)


def test_record_events_sees_the_derivative_kernels(queue):
    noise = pn.Noise(impl="direct", device=queue)
    with noise.record_events() as events:
        noise.grid((4, 5, 6), derivatives=2)
        noise.at(np.zeros((7, 2)), derivatives=1)
    assert len(events) == 2  # the grid's launch, and the points'


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_empty_grids_and_point_sets_have_the_component_axis(queue, dim):
    noise = pn.Noise(impl="direct", device=queue)
    assert noise.grid((0,) * dim, derivatives=2).shape == (len(noise.components(2, dim)),) + (0,) * dim
    assert noise.at(np.zeros((0, dim)), derivatives=1).shape == (1 + dim, 0)
