"""The engines: kernel signatures declared once and checked against the built kernels,
launch arguments by name, event recording, and the public names bench and the writers use."""

from __future__ import annotations

import itertools

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array
import pytest

import pyperlin_cl as pn
from pyperlin_cl.engine import ENGINES, GRID_IMPLS
from pyperlin_cl.engine.device import supports_fp64
from pyperlin_cl.engine.program import NoiseProgram, kernel_source_dir, program_source
from pyperlin_cl.engine.signature import KernelSignature, buffer, scalar

#: The OpenCL C spelling of each scalar dtype a signature may declare.
C_SCALARS = {np.dtype(np.int32): "int", np.dtype(np.int64): "long", np.dtype(np.uint64): "ulong",
             np.dtype(np.float64): "double"}

BUILDS = [dict(variant=variant, dtype=dtype, impl=impl, octaves=octaves, fractal=fractal)
          for variant, dtype, impl, (octaves, fractal) in itertools.product(
              ["improved", "original"], ["float32", "float64"], GRID_IMPLS, [(1, "fbm"), (3, "turbulence")])]


def build_id(build: dict) -> str:
    return "-".join(str(v) for v in build.values())


def noise_for(queue, build: dict) -> pn.Noise:
    if build["dtype"] == "float64" and not supports_fp64(queue.device):
        pytest.skip("no float64 on this device")
    return pn.Noise(device=queue, **build)


@pytest.mark.parametrize("build", BUILDS, ids=build_id)
def test_every_kernel_has_a_signature_of_its_argument_count(queue, build):
    noise = noise_for(queue, build)
    program = noise.program
    assert sorted(program.kernel_names) == sorted(program.signatures) == sorted(program.kernels)
    for name, kernel in program.kernels.items():
        assert kernel.num_args == len(program.signatures[name].args), name
    expected = {f"grid{d}" + ("_runs" if noise.impl == "runs" else "") for d in (1, 2, 3)} | {"points"}
    if supports_fp64(queue.device):
        expected |= {"grid1_split"} | {f"points{d}_split_{t}" for d in (1, 2, 3) for t in ("f32", "f64")}
    assert set(program.kernel_names) == expected


@pytest.mark.parametrize("build", BUILDS, ids=build_id)
def test_signatures_name_and_type_the_arguments_as_the_kernels_declare_them(queue, build):
    """Built again with argument info: every name, every scalar's C type, and buffers exactly
    where the kernel takes __global pointers."""
    noise = noise_for(queue, build)
    source, includes = program_source(kernel_source_dir())
    options = noise.program.options.defines() + includes + ["-cl-kernel-arg-info"]
    program = cl.Program(noise.context, source).build(options=options)
    for name, signature in noise.program.signatures.items():
        kernel = cl.Kernel(program, name)
        try:
            names = [kernel.get_arg_info(i, cl.kernel_arg_info.NAME) for i in range(kernel.num_args)]
        except cl.Error:
            pytest.skip("this device keeps no kernel argument info")
        # PoCL reports an argument named as a builtin (``step``) with a ``_cl_`` prefix
        assert [n.removeprefix("_cl_") for n in names] == list(signature.names), name
        for index, arg in enumerate(signature.args):
            qualifier = kernel.get_arg_info(index, cl.kernel_arg_info.ADDRESS_QUALIFIER)
            type_name = kernel.get_arg_info(index, cl.kernel_arg_info.TYPE_NAME)
            if arg.is_buffer:
                assert qualifier == cl.kernel_arg_address_qualifier.GLOBAL and type_name.endswith("*"), arg
            else:
                assert qualifier == cl.kernel_arg_address_qualifier.PRIVATE, arg
                assert type_name == C_SCALARS[arg.dtype], (name, arg, type_name)


def test_a_signature_that_disagrees_with_its_kernel_fails_the_build(queue):
    noise = pn.Noise(device=queue, impl="direct")
    signatures = dict(noise.program.signatures)
    grid2 = signatures["grid2"]
    signatures["grid2"] = KernelSignature("grid2", grid2.args[:-1])
    with pytest.raises(RuntimeError, match="grid2 takes 10 arguments but its signature declares 9"):
        NoiseProgram(noise.context, noise.program.options, tuple(signatures.values()))
    del signatures["grid2"]
    with pytest.raises(RuntimeError, match=r"kernels without a signature \['grid2'\]"):
        NoiseProgram(noise.context, noise.program.options, tuple(signatures.values()))
    extra = KernelSignature("grid4", (buffer("out"),))
    with pytest.raises(RuntimeError, match=r"signatures without a kernel \['grid4'\]"):
        NoiseProgram(noise.context, noise.program.options, (*noise.program.signatures.values(), extra))


def test_arguments_are_ordered_by_name_and_must_be_complete():
    signature = KernelSignature("k", (buffer("out"), scalar("n", np.int64), buffer("weights")))
    assert signature.arguments({"weights": "w", "n": 3, "out": "o"}) == ("o", 3, "w")
    assert KernelSignature("one", (buffer("out"),)).arguments({"out": "o"}) == ("o",)
    assert signature.scalar_dtypes() == [None, np.dtype(np.int64), None]
    with pytest.raises(TypeError, match="no value for argument 'n'"):
        signature.arguments({"out": "o", "weights": "w"})
    with pytest.raises(TypeError, match=r"unknown arguments \['m'\]"):
        signature.arguments({"out": "o", "n": 3, "weights": "w", "m": 1})
    with pytest.raises(ValueError, match="repeat"):
        KernelSignature("k", (buffer("out"), buffer("out")))


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_record_events_collects_every_launch_of_the_block(queue, impl):
    noise = pn.Noise(device=queue, impl=impl, max_tile_bytes=4 * 8 * 16)  # 8 rows a tile
    assert noise.engine.name == impl and isinstance(noise.engine, ENGINES[impl])
    noise.grid((4, 32, 16), step=0.1)  # before the block: not recorded
    with noise.record_events() as outer:
        tiled = noise.grid((4, 32, 16), step=0.1)
        assert len(outer) == 16 and all(isinstance(e, cl.Event) for e in outer)
        with noise.record_events() as inner:
            noise.at(np.zeros((5, 3)))
        launches = 1
        assert len(inner) == launches and outer[-launches:] == inner
    noise.grid((4, 32, 16), step=0.1)
    assert len(outer) == 16 + launches and len(inner) == launches
    assert all(e.command_execution_status == cl.command_execution_status.COMPLETE for e in outer)
    device = cl_array.empty(queue, (4, 32, 16), np.float32)
    with noise.record_events() as events:
        noise.grid((4, 32, 16), step=0.1, out=device)
    assert len(events) == 1  # a device output is one launch, whatever the tile size
    assert device.events == events  # as pyopencl's own operations do: finish() waits for it
    device.finish()
    assert events[0].command_execution_status == cl.command_execution_status.COMPLETE
    assert device.get().tobytes() == tiled.tobytes()


def test_kernel_times_come_from_the_recorded_events(queue):
    """The benchmark's kernel-only timing: events of a profiling queue (resolve_queue makes one)."""
    noise = pn.Noise(device=queue)
    out = cl_array.empty(queue, (8, 8, 64), np.float32)
    with noise.record_events() as events:
        noise.grid(out.shape, step=0.05, out=out)
    cl.wait_for_events(events)
    assert len(events) == 1 and events[0].profile.end > events[0].profile.start


def test_check_grid_normalises_and_refuses_as_grid_does(queue):
    noise = pn.Noise(device=queue, octaves=4)
    assert noise.check_grid([3, 5], 1, (0.5, 2)) == ((3, 5), (1.0, 1.0), (0.5, 2.0))
    assert noise.check_grid((7,)) == ((7,), (0.0,), (pn.DEFAULT_STEP,))
    for shape, origin, step in [((3, -1, 2), 0.0, 1.0), ((2, 2), (1.0, 2.0, 3.0), 1.0),
                                ((4,), 1e308, 1.0), ((4, 4), 0.0, float("nan"))]:
        with pytest.raises((ValueError, TypeError)) as from_grid:
            noise.grid(shape, origin, step)
        with pytest.raises(type(from_grid.value)) as from_check:
            noise.check_grid(shape, origin, step)
        assert str(from_check.value) == str(from_grid.value)


def test_device_spec_is_the_device_string_given(queue):
    name = queue.device.name.strip()
    assert pn.Noise(device=name).device_spec == name
    assert pn.Noise(device=queue).device_spec is None
    assert pn.Noise(device=queue.context).device_spec is None


def test_splits_in_kernel_where_the_device_has_float64(queue):
    noise = pn.Noise(device=queue)
    fp64 = supports_fp64(queue.device)
    assert noise.engine.splits_in_kernel(0.5, 0.25, 0, 100) is fp64
    assert noise.engine.splits_in_kernel(2.0**52, 1.0, 0, 100) is False  # beyond 2**51: host tables
    assert noise.engine.splits_in_kernel(0.5, 0.25, 0, 0) is False
