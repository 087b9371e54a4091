"""1D grids split into cells and fractions in the kernel (``grid1_split``, on devices with
float64) against the host's per-sample tables: the very same bits, for every variant, dtype,
implementation, fractal setting and period, and across the 2**51 limit where the host takes
over tile by tile. The reference comparison of 1D grids is in test_kernels.py and test_impl.py.
"""

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.engine import GRID_IMPLS

SETTINGS = {
    "single": dict(octaves=1),
    "fbm4": dict(octaves=4, lacunarity=2.0, gain=0.5),
    "turbulence3-periodic": dict(octaves=3, lacunarity=1.7, gain=0.6, fractal="turbulence", period=5),
    "fbm3-period-300": dict(octaves=3, period=300),
}
GRIDS = [((1000,), -37.3, 0.173), ((513,), 1e9 + 0.5, 0.61), ((300,), -2.0**40, -1.25)]


def host_tables_grid(noise, shape, origin, step, monkeypatch):
    with monkeypatch.context() as patch:
        patch.setattr(type(noise.engine), "splits_in_kernel", lambda self, *args: False)
        return noise.grid(shape, origin=origin, step=step)


@pytest.mark.parametrize("grid", GRIDS, ids=["near", "far", "negative-step"])
@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("impl", GRID_IMPLS)
@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("variant", pn.ALL_VARIANTS, ids=lambda v: v.name)
def test_kernel_split_equals_host_tables(queue, monkeypatch, variant, dtype, impl, setting, grid):
    noise = pn.Noise(variant, dtype=dtype, impl=impl, seed=5, device=queue, **SETTINGS[setting])
    shape, origin, step = grid
    # devices without float64 have no grid1_split: there both sides come from host tables
    assert noise.engine.splits_in_kernel(origin, step, 0, shape[0]) == pn.describe(queue.device).fp64
    split = noise.grid(shape, origin=origin, step=step)
    tables = host_tables_grid(noise, shape, origin, step, monkeypatch)
    assert np.array_equal(split.view(f"u{split.itemsize}"), tables.view(f"u{tables.itemsize}"))


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_grid_across_the_split_limit(queue, monkeypatch, impl):
    """Tiles below 2**51 are split in the kernel, those beyond on the host: one seamless grid."""
    origin, step, shape = 2.0**50 - 2.0, 0.25, (16,)  # octave 1 (frequency 2) crosses 2**51 at sample 8
    noise = pn.Noise("improved", octaves=2, impl=impl, device=queue, max_tile_bytes=4 * 4)
    assert noise.engine.splits_in_kernel(origin, step, 0, 8) == pn.describe(queue.device).fp64
    assert not noise.engine.splits_in_kernel(origin, step, 8, 4)
    mixed = noise.grid(shape, origin=origin, step=step)
    tables = host_tables_grid(noise, shape, origin, step, monkeypatch)
    assert np.array_equal(mixed.view(np.uint32), tables.view(np.uint32))
    assert np.any(mixed != 0)
