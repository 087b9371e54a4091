"""The package's shape: no import cycles, no module reaching into another's private names,
no module too long to read, and the kernels in includable files by concern.

Read from the source with :mod:`ast`, so lazy imports inside functions count too (imports
under ``if TYPE_CHECKING:`` do not: they never run).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "pyperlin_cl"
KERNELS = Path(__file__).resolve().parent.parent / "kernels"
MAX_LINES = 400


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def runtime_nodes(tree: ast.AST):
    """Every node except those under ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            stack.extend(node.orelse)
            continue
        yield node
        stack.extend(ast.iter_child_nodes(node))


def imports(name: str) -> dict[str, set[str]]:
    """The package modules ``name`` imports, each with the names it takes from it."""
    tree = ast.parse(MODULES[name].read_text())
    here = name if is_package(name) else name.rpartition(".")[0]
    found: dict[str, set[str]] = {}
    for node in runtime_nodes(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in MODULES:
                    found.setdefault(alias.name, set())
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")[: len(here.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target not in MODULES:
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in MODULES:
                    found.setdefault(sub, set())
                else:
                    found.setdefault(target, set()).add(alias.name)
    found.pop(name, None)
    return found


GRAPH = {name: imports(name) for name in MODULES}


def test_no_module_imports_one_that_imports_it_back():
    # a child importing its own parent package is how packages work (the parent runs first)
    edges = {a: {b for b in targets if not a.startswith(b + ".")} for a, targets in GRAPH.items()}
    cycles = []

    def visit(node, path, on_path, done):
        on_path.add(node)
        path.append(node)
        for nxt in sorted(edges[node]):
            if nxt in on_path:
                cycles.append(path[path.index(nxt):] + [nxt])
            elif nxt not in done:
                visit(nxt, path, on_path, done)
        path.pop()
        on_path.discard(node)
        done.add(node)

    done: set[str] = set()
    for start in sorted(edges):
        if start not in done:
            visit(start, [], set(), done)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_no_module_takes_another_modules_private_names():
    taken = [f"{a} takes {b}.{n}" for a, targets in GRAPH.items() for b, names in targets.items()
             for n in names if n.startswith("_") and not n.startswith("__")]
    reached = []
    for name, path in MODULES.items():
        aliases = {}
        for node in runtime_nodes(ast.parse(path.read_text())):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for alias in node.names:
                    aliases[alias.asname or alias.name.split(".")[0]] = alias.name
        for node in runtime_nodes(ast.parse(path.read_text())):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases and node.attr.startswith("_") and not node.attr.startswith("__")
                    and node.value.id not in ("self", "cls")):
                imported = aliases[node.value.id]
                if imported.startswith(("pyperlin_cl", ".")) or any(m.endswith("." + imported) for m in MODULES):
                    reached.append(f"{name} reaches {node.value.id}.{node.attr}")
    assert not taken + reached, "private names used across modules: " + "; ".join(taken + reached)


def private_writes(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, text) of each write of a private attribute of an object other than ``self`` or
    ``cls``: ``other._x = ...``, ``other._x += ...``, ``del other._x``, ``self.part._x = ...``,
    ``setattr(other, "_x", ...)``."""
    def private(attr: str) -> bool:
        return attr.startswith("_") and not attr.startswith("__")

    def own(value: ast.expr) -> bool:
        return isinstance(value, ast.Name) and value.id in ("self", "cls")

    def targets(node: ast.AST):
        if isinstance(node, ast.Assign):
            yield from node.targets
        elif isinstance(node, (ast.AugAssign, ast.AnnAssign)):
            yield node.target
        elif isinstance(node, ast.Delete):
            yield from node.targets
        elif isinstance(node, (ast.For, ast.AsyncFor, ast.comprehension)):
            yield node.target
        elif isinstance(node, (ast.With, ast.AsyncWith)):
            yield from (item.optional_vars for item in node.items if item.optional_vars is not None)
        elif isinstance(node, ast.NamedExpr):
            yield node.target

    found = []
    for node in ast.walk(tree):
        stack = list(targets(node))
        while stack:
            target = stack.pop()
            if isinstance(target, (ast.Tuple, ast.List)):
                stack.extend(target.elts)
            elif isinstance(target, ast.Starred):
                stack.append(target.value)
            elif isinstance(target, ast.Attribute) and private(target.attr) and not own(target.value):
                found.append((target.lineno, ast.unparse(target)))
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in ("setattr", "delattr")
                and len(node.args) >= 2 and isinstance(node.args[1], ast.Constant)
                and isinstance(node.args[1].value, str) and private(node.args[1].value) and not own(node.args[0])):
            found.append((node.lineno, ast.unparse(node)))
    return found


def test_private_write_check_finds_what_it_should():
    flagged = private_writes(ast.parse(
        "other._a = 1\nother._b += 1\nx, other._c = 1, 2\nself.part._d = 3\ndel other._e\n"
        "setattr(other, '_f', 1)\nfor other._g in ():\n    pass\n"))
    assert [text for _, text in sorted(flagged)] == ["other._a", "other._b", "other._c", "self.part._d", "other._e",
                                                     "setattr(other, '_f', 1)", "other._g"]
    assert private_writes(ast.parse("self._a = 1\ncls._b = 2\nother.a = 3\nother.__doc__ = ''\n"
                                    "setattr(self, '_c', 1)\nx = other._d\n")) == []


def test_no_module_writes_another_objects_private_attributes():
    """An object's private state is its own: another object changes it through a method (such
    as ``Engine.derived``), never by writing ``other._x``."""
    written = [f"{MODULES[name].relative_to(PACKAGE.parent)}:{line}: {text}"
               for name in MODULES for line, text in private_writes(ast.parse(MODULES[name].read_text()))]
    assert not written, "private attributes of other objects written: " + "; ".join(written)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_is_short_enough_to_read(name):
    lines = len(MODULES[name].read_text().splitlines())
    assert lines <= MAX_LINES, f"{MODULES[name]} has {lines} lines (at most {MAX_LINES}): split it by concern"


def test_kernels_are_includable_files_by_concern():
    entry = (KERNELS / "noise.cl").read_text()
    included = [line.split('"')[1] for line in entry.splitlines() if line.startswith("#include")]
    assert included, "kernels/noise.cl includes the kernel files"
    for name in included:
        assert (KERNELS / name).is_file(), f"noise.cl includes {name}, which kernels/ lacks"
    # one definition of the shared pieces, in one file
    for piece in ("typedef float real", "typedef double real", "#define INLINE"):
        holders = [p.name for p in KERNELS.glob("*.cl") if piece in p.read_text()]
        assert len(holders) == 1, f"{piece!r} is defined in {holders}"
