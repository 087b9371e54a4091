"""Names resolved on first use: a package's public names (PEP 562), and functions by dotted path.

Importing :mod:`pyperlin_cl` or building the ``pyperlin-cl`` parser should load only what
the caller uses: numpy and OpenCL for the noise, matplotlib for a plot, OpenEXR for an EXR
file. A package lists each public name with the module defining it (:func:`package_names`),
and the parser registers each command as the dotted path of the function that carries it
out (:class:`LazyFunction`), imported when the command runs.
"""

from __future__ import annotations

import importlib
from typing import Any, Callable, Mapping

__all__ = ["LazyFunction", "package_names"]


def _load(target: str, package: str | None = None) -> Any:
    """``"module:name"`` (the module relative to ``package`` when it starts with a dot), or a
    module alone: ``"module"``."""
    module_name, _, name = target.partition(":")
    module = importlib.import_module(module_name, package)
    return getattr(module, name) if name else module


def package_names(namespace: dict, names: Mapping[str, str]
                  ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of the package whose ``globals()`` is ``namespace``.

    ``names`` maps each public name to ``".module:name"`` (or ``".module"`` for a submodule),
    imported on first access and then kept in the package's namespace, so that attribute
    access, ``from package import name`` and ``dir(package)`` work as with eager imports.
    Other submodules are found as attributes too, as they were once the package imported them.
    """
    package = namespace["__name__"]

    def __getattr__(name: str) -> Any:
        if name in names:
            value = _load(names[name], package)
        elif name.startswith("_") or not name.isidentifier():
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        else:
            try:
                value = importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as error:
                if error.name != f"{package}.{name}":
                    raise                   # the submodule exists, but something it imports does not
                raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(names))

    return __getattr__, __dir__


class LazyFunction:
    """The function at ``"package.module:name"``, imported on its first call."""

    def __init__(self, path: str) -> None:
        self.path = path
        self._function: Callable | None = None

    def resolve(self) -> Callable:
        """The function itself (importing its module)."""
        if self._function is None:
            self._function = _load(self.path)
        return self._function

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self.resolve()(*args, **kwargs)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.path!r})"
