"""Seamless loops (:mod:`pyperlin_cl.loop`): frame N of an animation equals frame 0 bit for bit.

2D animations are 3D grids whose z axis is time; fBm and ridged, both implementations and
dtypes, integer lacunarities 2 and 3, frames computed in one grid, alone (``grid_region``)
and as points (``at``).
"""

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.engine import GRID_IMPLS

DTYPES = ["float32", "float64"]


@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("fractal, lacunarity", [("fbm", 2.0), ("ridged", 2.0), ("ridged", 3.0), ("fbm", 3.0)])
def test_frame_n_equals_frame_0(queue, impl, dtype, fractal, lacunarity):
    frames, dt = 12, 0.25                           # a loop of 3 cells along time
    period = pn.animation_period(3, frames, dt, lacunarity)
    assert period == (256, 256, 3)
    noise = pn.Noise(octaves=3, lacunarity=lacunarity, fractal=fractal, period=period, dtype=dtype, impl=impl,
                     device=queue)
    shape, origin, step = (frames + 1, 5, 300), (-3.125, 0.75, 0.625), (0.0625, 0.3, dt)
    assert pn.check_loop(noise, (frames, 5, 300), origin, step) == frames
    clip = noise.grid(shape, origin=origin, step=step)
    assert np.array_equal(clip[frames], clip[0])
    assert not np.array_equal(clip[1], clip[0]) and not np.array_equal(clip[frames - 1], clip[0])
    # frame N on its own: a region of the grid, and the same coordinates as points
    alone = noise.grid_region(shape, (slice(frames, frames + 1), slice(None), slice(None)), origin=origin, step=step)
    assert np.array_equal(alone[0], clip[0])
    x = origin[0] + np.arange(300) * step[0]
    y = origin[1] + np.arange(5) * step[1]
    t = origin[2] + frames * dt
    yy, xx = np.meshgrid(y, x, indexing="ij")
    points = np.stack([xx.ravel(), yy.ravel(), np.full(xx.size, t)], axis=1)
    assert np.array_equal(noise.at(points).reshape(5, 300), clip[0])


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_period_256_gives_the_values_of_no_period(queue, impl):
    """What animation_period gives the space axes: the tables' own repeat, the same bits as no period."""
    plain = pn.Noise(octaves=4, fractal="ridged", impl=impl, device=queue)
    tiled = pn.Noise(octaves=4, fractal="ridged", period=256, impl=impl, device=queue)
    args = dict(shape=(3, 7, 600), origin=(-700.3, 12.1, 5.5), step=(0.07, 1.3, 0.4))
    assert np.array_equal(plain.grid(**args), tiled.grid(**args))
    points = np.random.default_rng(2).uniform(-1000, 1000, size=(3000, 3))
    assert np.array_equal(plain.at(points), tiled.at(points))


def test_animation_period_per_dimension():
    assert pn.animation_period(2, 10, 0.5) == (256, 5)
    assert pn.animation_period(3, 64, 1 / 16, space=8) == (8, 8, 4)
    assert pn.animation_period(3, 64, -1 / 16, space=(8, 4)) == (8, 4, 4)
    assert pn.animation_period(4, 30, 0.2, 3, space=(2, 3, 4)) == (2, 3, 4, 6)    # w is time in 4D
    assert pn.loop_period(10, 0.1) == 1        # 10 * 0.1 is 1.0 in float64
    assert pn.loop_period(7, 1.0, lacunarity=1) == 7


@pytest.mark.parametrize("call, error, message", [
    (lambda: pn.loop_period(0, 0.25), ValueError, "frames must be a positive integer"),
    (lambda: pn.loop_period(2.0, 0.25), TypeError, "frames must be a positive integer"),
    (lambda: pn.loop_period(10, 0.13), ValueError, r"step must make frames \* step a whole number of cells"),
    (lambda: pn.loop_period(10, 0.0), ValueError, r"step must make frames \* step a whole number"),
    (lambda: pn.loop_period(10, float("nan")), ValueError, "step must be finite"),
    (lambda: pn.loop_period(16, 0.25, 2.5), ValueError, "lacunarity must be a whole number"),
    (lambda: pn.loop_period(2, 2.0**31), ValueError, r"frames \* step must be at most"),
    (lambda: pn.animation_period(1, 8, 0.5), ValueError, "dim must be 2 to 4"),
    (lambda: pn.animation_period(3, 8, 0.5, space=(4, 4, 4)), ValueError, r"space must have 2 periods \(x, y\)"),
    (lambda: pn.animation_period(3, 8, 0.5, space=0), ValueError, "space must be a positive integer"),
])
def test_what_cannot_loop_is_refused(call, error, message):
    with pytest.raises(error, match=f"^{message}"):
        call()


def test_check_loop_refusals(queue):
    looping = pn.Noise(octaves=2, period=pn.animation_period(3, 8, 0.5), device=queue)
    with pytest.raises(ValueError, match=r"^period must give the time axis \(z\) a period"):
        pn.check_loop(pn.Noise(octaves=2, device=queue), (8, 4, 4), 0.0, (1.0, 1.0, 0.5))
    with pytest.raises(ValueError, match=r"^period must give the time axis \(z\) a period"):
        pn.check_loop(pn.Noise(octaves=2, period=(4, 4), device=queue), (8, 4, 4), 0.0, (1.0, 1.0, 0.5))
    with pytest.raises(ValueError, match=r"^period must make the time axis \(z\) repeat after 6 frames"):
        pn.check_loop(looping, (6, 4, 4), 0.0, (1.0, 1.0, 0.5))
    with pytest.raises(ValueError, match="^shape must have a time axis"):
        pn.check_loop(looping, (8,), 0.0, 0.5)
    with pytest.raises(ValueError, match="^lacunarity must be a whole number"):
        pn.check_loop(pn.Noise(octaves=2, lacunarity=1.5, period=(256, 256, 4), device=queue), (8, 4, 4), 0.0,
                      (1.0, 1.0, 0.5))
    # one octave needs no whole lacunarity; two loops of 8 frames are a loop of 16
    assert pn.check_loop(pn.Noise(lacunarity=1.5, period=(256, 256, 4), device=queue), (8, 4, 4), 0.0,
                         (1.0, 1.0, 0.5)) == 8
    assert pn.check_loop(looping, (16, 4, 4), 0.0, (1.0, 1.0, 0.5)) == 16


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_an_origin_that_rounds_off_the_loop_is_refused(queue, impl, fp64):
    """0.3 + 10 * 0.1 is 1.3 in float64, whose fraction is not 0.3's: in float64, frame 10 is
    not frame 0, and check_loop says so; in float32 the fractions round to the same value."""
    if not fp64:
        pytest.fail("this device has no fp64; select one with PYOPENCL_CTX")
    shape, origin, step = (11, 3, 4), (0.0, 0.0, 0.3), (0.5, 0.5, 0.1)
    period = pn.animation_period(3, 10, 0.1)
    noise = pn.Noise(octaves=2, period=period, dtype="float64", impl=impl, device=queue)
    with pytest.raises(ValueError, match="^origin must let frame 10 land exactly one loop after frame 0"):
        pn.check_loop(noise, shape, origin, step, frames=10)
    clip = noise.grid(shape, origin=origin, step=step)
    assert not np.array_equal(clip[10], clip[0])
    single = pn.Noise(octaves=2, period=period, impl=impl, device=queue)
    assert pn.check_loop(single, shape, origin, step, frames=10) == 10
    clip = single.grid(shape, origin=origin, step=step)
    assert np.array_equal(clip[10], clip[0])
