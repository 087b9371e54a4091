"""What starting ``pyperlin-cl`` and importing ``pyperlin_cl`` load: only what is used.

``--help`` (the parser) loads neither numpy nor OpenCL, a command loads its own module when it
runs, ``devices`` nothing of the writers or the plots, and ``import pyperlin_cl`` (even with
``Noise``) none of the optional libraries. Each check runs a fresh interpreter and looks at
its ``sys.modules``; the times these sets give are measured by benchmarks/bench_startup.py.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import pytest

import pyperlin_cl as pn
from pyperlin_cl.cli.parsing import build_parser
from pyperlin_cl.lazy import LazyFunction

#: Libraries of the writers, the plots and the scale extra: never loaded but by what uses them.
OPTIONAL = {"matplotlib", "dask", "distributed", "zarr", "OpenEXR", "vtk", "xarray"}
#: And those of the noise itself, which the parser does not need either.
COMPUTING = {"numpy", "pyopencl"}

#: Prints the top-level packages of ``sys.modules`` (as JSON, on the last line of stderr).
REPORT = "import json, sys; print(json.dumps(sorted({m.partition('.')[0] for m in sys.modules})), file=sys.stderr)"


def loaded_after(code: str) -> set[str]:
    """The top-level packages a fresh interpreter has loaded after running ``code``."""
    done = subprocess.run([sys.executable, "-c", f"{code}\n{REPORT}"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return set(json.loads(done.stderr.strip().splitlines()[-1]))


def test_building_the_parser_and_every_help_loads_no_library():
    code = """
import argparse
from pyperlin_cl.cli.parsing import build_parser
parser = build_parser()
parser.format_help()
for action in parser._actions:
    if isinstance(action, argparse._SubParsersAction):
        for command in action.choices.values():
            command.format_help()
"""
    assert loaded_after(code) & (OPTIONAL | COMPUTING) == set()


HELP_ARGV = [["--help"], ["--version"]] + [[name, "--help"] for name in
                                           ("generate", "preview", "figures", "devices", "bench")]


@pytest.mark.parametrize("argv", HELP_ARGV, ids=" ".join)
def test_the_command_prints_its_help_loading_no_library(argv):
    code = f"""
from pyperlin_cl.cli import main
try:
    main({argv!r})
except SystemExit as done:
    assert done.code == 0, done.code
"""
    assert loaded_after(code) & (OPTIONAL | COMPUTING) == set()


def test_devices_loads_opencl_but_no_writer_or_plot():
    loaded = loaded_after("from pyperlin_cl.cli import main\nassert main(['devices']) == 0")
    assert "pyopencl" in loaded
    assert loaded & OPTIONAL == set()


@pytest.mark.parametrize("code", ["import pyperlin_cl", "import pyperlin_cl; pyperlin_cl.Noise",
                                  "from pyperlin_cl import Noise, CurlNoise, Variant, Tables, reference"])
def test_import_pyperlin_cl_loads_no_optional_library(code):
    assert loaded_after(code) & OPTIONAL == set()


def test_the_field_and_what_chunk_tasks_carry_load_no_optional_library():
    """Dask and Zarr load with the graphs and stores that use them, not with a field or a grid spec."""
    code = "import pyperlin_cl.field, pyperlin_cl.io.chunk_source, pyperlin_cl.io.channels"
    assert loaded_after(code) & OPTIONAL == set()


def test_import_pyperlin_cl_alone_loads_no_opencl():
    assert loaded_after("import pyperlin_cl; pyperlin_cl.__version__; pyperlin_cl.DEFAULT_STEP") & COMPUTING == set()


def test_every_public_name_resolves_to_its_definition():
    from pyperlin_cl import checks, curl, engine, loops, noise, remap, tables, variants
    from pyperlin_cl.engine import device, program

    expected = {
        "Noise": noise.Noise, "CurlNoise": curl.CurlNoise, "Variant": variants.Variant, "Tables": tables.Tables,
        "Remap": remap.Remap,
        "PRESETS": variants.PRESETS, "ALL_VARIANTS": variants.ALL_VARIANTS, "EDGE_GRADIENTS": tables.EDGE_GRADIENTS,
        "EDGE_GRADIENTS_4D": tables.EDGE_GRADIENTS_4D, "PERLIN_PERMUTATION": tables.PERLIN_PERMUTATION,
        "DEFAULT_STEP": checks.DEFAULT_STEP, "loop_period": loops.loop_period, "reference": pn.reference,
        "default_device": device.default_device, "describe": device.describe, "resolve_queue": device.resolve_queue,
        "clear_program_cache": program.clear_program_cache, "__version__": pn.version.__version__,
    }
    assert sorted(pn.__all__) == sorted(expected)
    assert set(pn.__all__) <= set(dir(pn))
    for name, value in expected.items():
        assert getattr(pn, name) is value, name
    namespace: dict = {}
    exec("from pyperlin_cl import *", namespace)
    assert {name: namespace[name] for name in pn.__all__} == expected
    assert pn.engine is engine                   # submodules are attributes, as once imported
    with pytest.raises(AttributeError):
        pn.no_such_name


def test_every_command_names_a_function_that_exists():
    commands = [action for action in build_parser()._actions if isinstance(action, argparse._SubParsersAction)]
    (choices,) = [action.choices for action in commands]
    for name, command in choices.items():
        run = command.get_default("run")
        assert isinstance(run, LazyFunction), name
        assert callable(run.resolve()) and run.resolve().__name__ == f"command_{name}", (name, run)


def test_the_parsers_copies_of_library_choices_agree_with_the_library():
    from pyperlin_cl import engine, parameters
    from pyperlin_cl.io import exr_files, formats

    assert parameters.GRID_IMPLS == engine.GRID_IMPLS
    assert set(exr_files.COMPRESSIONS) <= set(formats.COMPRESSION_NAMES)
