"""The kernel program's source: its entry file's includes are found, from any folder, and an
edit in an included file reaches the next build (no compiler cache hides it)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl.engine import GRID_IMPLS
from pyperlin_cl.engine import program


def grid(queue, impl: str) -> np.ndarray:
    program.clear_program_cache()
    return pn.Noise("improved", octaves=2, impl=impl, device=queue).grid((3, 4, 5), step=0.3)


@pytest.fixture
def copy_kernels(tmp_path, monkeypatch):
    """Copy the kernel folder under tmp_path / parent and have the program builder use it."""
    def copy(parent: str):
        folder = tmp_path / parent / "kernels"
        shutil.copytree(program.kernel_source_dir(), folder)
        monkeypatch.setattr(program, "kernel_source_dir", lambda: folder)
        return folder
    yield copy
    program.clear_program_cache()


def test_entry_file_includes_the_others():
    source, options = program.program_source(program.kernel_source_dir())
    assert '#include "common.cl"' in source
    assert options == ["-I", str(program.kernel_source_dir())]


@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_folder_with_a_space_builds_the_same_program(queue, copy_kernels, impl):
    expected = grid(queue, impl)
    copy_kernels("with space")
    source, options = program.program_source(program.kernel_source_dir())
    assert "#include" not in source and options == []
    assert "__kernel void grid3_runs(" in source and "__kernel void grid3(" in source
    np.testing.assert_array_equal(grid(queue, impl), expected)


@pytest.mark.parametrize("parent", ["plain", "with space"])
@pytest.mark.parametrize("impl", GRID_IMPLS)
def test_an_edit_in_an_included_file_reaches_the_next_build(queue, copy_kernels, parent, impl):
    common = copy_kernels(parent) / "common.cl"
    before = grid(queue, impl)
    text = common.read_text()
    quintic = "(t * (real)6 - (real)15)"
    assert quintic in text
    common.write_text(text.replace(quintic, "(t * (real)5 - (real)15)"))
    assert not np.array_equal(grid(queue, impl), before)
    common.write_text(text)
    np.testing.assert_array_equal(grid(queue, impl), before)
