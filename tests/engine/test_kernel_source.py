"""The kernel program's source: its entry file's includes are found, from any folder, and an
edit in an included file reaches the next build (no compiler cache hides it); each kernel is
defined once, includes stand at the top of their files, and the entry file lists every file."""

from __future__ import annotations

import re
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


KERNEL_DEFINITION = re.compile(r"__kernel\s+void\s+(\w+)\s*\(")
#: A line of code: not blank, not a comment's, not a preprocessor directive.
CODE_LINE = re.compile(r"^\s*(?!#|/\*|\*|//)\S")


def kernel_files() -> list:
    return sorted(program.kernel_source_dir().glob("*.cl"))


def test_each_kernel_is_defined_once():
    names = [name for path in kernel_files() for name in KERNEL_DEFINITION.findall(path.read_text())]
    assert "grid3_runs" in names and "grid4_runs" in names and "grid3" in names
    assert sorted(n for n in set(names) if names.count(n) > 1) == []


@pytest.mark.parametrize("path", kernel_files(), ids=lambda path: path.name)
def test_includes_stand_before_any_code(path):
    lines = path.read_text().splitlines()
    includes = [i for i, line in enumerate(lines) if line.lstrip().startswith("#include")]
    code = [i for i, line in enumerate(lines) if CODE_LINE.match(line)]
    assert not includes or not code or max(includes) < min(code), path.name


def test_entry_file_lists_every_kernel_file():
    header = (program.kernel_source_dir() / program.KERNEL_FILE).read_text().split("*/")[0]
    listed = set(re.findall(r"^ \*   (\w+\.cl)\s", header, re.MULTILINE))
    assert listed == {path.name for path in kernel_files()} - {program.KERNEL_FILE}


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
