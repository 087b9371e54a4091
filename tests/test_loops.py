"""Seamless loops: frame N computed directly equals frame 0 bit for bit (3D with z as time and
4D, fBm and turbulence, both implementations); what cannot loop exactly is refused."""

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.variants import ALL_VARIANTS
from reference_values import reference_grid


@pytest.mark.parametrize("variant", ALL_VARIANTS[:2], ids=lambda v: v.name)
@pytest.mark.parametrize("impl", ["direct", "runs"])
@pytest.mark.parametrize("fractal", ["fbm", "turbulence"])
@pytest.mark.parametrize("dim", [3, 4])
def test_frame_n_equals_frame_0(queue, variant, impl, fractal, dim):
    frames, time_step, time_origin = 24, 1 / 12, 0.3125
    period = pn.loop_period(frames, time_step, time_origin, octaves=3, lacunarity=2.0)
    assert period == 2
    noise = pn.Noise(variant, impl=impl, octaves=3, fractal=fractal, period=(None,) * (dim - 1) + (period,),
                     device=queue)
    shape = (frames + 1,) + (2, 3, 19)[-(dim - 1):]
    origin = (0.15, -2.3, 0.4)[:dim - 1] + (time_origin,)
    step = (0.3, 0.45, 0.35)[:dim - 1] + (time_step,)
    animation = noise.grid(shape, origin, step)
    assert np.array_equal(animation[frames], animation[0])
    assert not np.array_equal(animation[1], animation[0])
    # frame N alone, computed directly with its own origin
    alone = noise.grid((1,) + shape[1:], origin[:-1] + (time_origin + frames * time_step,), step)
    assert np.array_equal(alone[0], animation[0])


def test_axes_without_a_period_follow_the_reference(queue):
    noise = pn.Noise("original", dtype="float64", octaves=2, period=(None, 3, None, 2), device=queue)
    shape, origin, step = (2, 2, 3, 9), (0.2, 0.4, -0.6, 0.5), (0.7, 0.45, 0.3, 0.25)
    assert np.abs(noise.grid(shape, origin, step) - reference_grid(noise, shape, origin, step)).max() <= 1e-12
    shifted = noise.grid(shape, (0.2 + 3.0, 0.4, -0.6, 0.5), step)     # x is not periodic
    assert not np.array_equal(shifted, noise.grid(shape, origin, step))


@pytest.mark.parametrize("kwargs, match", [
    (dict(frames=24, step=0.1), "frames \\* step a whole number"),
    (dict(frames=10, step=0.1, octaves=2, lacunarity=2.5), "integer lacunarity"),
    (dict(frames=10, step=0.3, origin=0.7), "does not land exactly on frame 0"),
    (dict(frames=0, step=0.25), "loop must be a positive integer"),
])
def test_what_cannot_loop_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pn.loop_period(**kwargs)
