"""``Engine.derived``: the one way an engine is made from another (another derivative order,
the curl engines' own tables), what the two share and what each has of its own."""

from __future__ import annotations

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.engine.runs import RunsEngine
from pyperlin_cl.regions import Region


@pytest.fixture
def noise(queue):
    # the build options of tests/engine/test_derivative_kernels.py: no program of its own
    return pn.Noise("original", octaves=2, impl="direct", device=queue)


def test_a_derived_engine_shares_the_queue_spec_tables_and_event_hooks(noise):
    base = noise.engine
    first = base.at_order(1)
    assert (first.spec, first.queue, first.max_tile_bytes) == (base.spec, base.queue, base.max_tile_bytes)
    assert first.tables_for(2) is base.tables_for(2)                 # uploaded once for both
    assert first.program is not base.program and first.options.derivatives == 1
    with base.record_events() as events:
        noise.grid((3, 4), derivatives=1)
    assert events, "the order-0 engine's record_events sees its derived engine's launches"


def test_own_tables_are_uploaded_apart_and_the_rest_is_built_alike(noise):
    base = noise.engine
    alone = base.derived(1, own_tables=True)
    assert alone is not base.at_order(1)                             # derived() makes a new engine
    assert alone.tables_for(2) is not base.tables_for(2)
    assert alone.program is base.at_order(1).program                 # the same options: the same program
    assert alone.at_order(0) is base and alone.at_order(2) is base.at_order(2)
    region, origin, step = Region((0, 0), (3, 4)), (0.1, 0.2), (0.3, 0.4)
    assert np.array_equal(alone.grid_on_host(region, origin, step), base.at_order(1).grid_on_host(region, origin, step))


def test_a_derived_engine_is_of_the_engine_class_or_a_subclass(noise):
    with pytest.raises(TypeError, match="engine_class must be a subclass of DirectEngine, got RunsEngine"):
        noise.engine.derived(1, RunsEngine)
