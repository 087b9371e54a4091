"""Building the noise kernels: one program per (context, build options), kernels fetched once.

``get_program(context, options)`` returns a cached :class:`NoiseProgram`; the cache is keyed
weakly by context (a dropped context drops its programs) and ``clear_program_cache()``
empties it. Kernel scalar argument dtypes are set once, when the program is built.
"""

from __future__ import annotations

import re
import threading
import weakref
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import pyopencl as cl

from .runs import RUN_CHUNK, RUN_GROUP, launch_sizes
from .variants import Variant

#: The program's entry file; it includes the other ``.cl`` files of the kernel folder.
KERNEL_FILE = "noise.cl"

#: Grid kernel implementations: one work-item per sample, or one per run of samples along x
#: that hashes each lattice cell once (see kernels/direct.cl and kernels/runs.cl).
GRID_IMPLS = ("direct", "runs")


def kernel_source_dir() -> Path:
    """Where the ``.cl`` files are: inside the installed package, or the source tree's ``kernels/``."""
    packaged = Path(str(resources.files("pyperlin_cl"))) / "kernels"
    if (packaged / KERNEL_FILE).is_file():
        return packaged
    source_tree = Path(__file__).resolve().parent.parent / "kernels"
    if (source_tree / KERNEL_FILE).is_file():
        return source_tree
    raise FileNotFoundError(f"{KERNEL_FILE} not found in {packaged} or {source_tree}: broken installation")


_INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]+"([^"]+)"[ \t]*$', re.MULTILINE)


def kernel_source(entry: str) -> tuple[str, list[str]]:
    """The source of kernel file ``entry`` and the build options that let it ``#include`` the
    others: ``-I`` with the kernel folder (pyopencl's binary cache reads it to hash the
    included files too). PoCL cannot take a path with whitespace in ``-I``, quoted or not;
    for such a folder the includes are written into the source instead (the same text the
    preprocessor would read; the include guards drop repeats)."""
    directory = kernel_source_dir()
    text = (directory / entry).read_text()
    if not any(c.isspace() for c in str(directory)):
        return text, ["-I", str(directory)]

    def inline(match: re.Match) -> str:
        return _INCLUDE.sub(inline, (directory / match.group(1)).read_text())

    return _INCLUDE.sub(inline, text), []


@dataclass(frozen=True)
class BuildOptions:
    """Everything that changes the compiled kernels; one program is built per distinct value."""

    variant: Variant
    double: bool
    octaves: int
    turbulence: bool
    impl: str = "direct"
    #: the device does float64: the program also has grid1_split (1D grids split in the kernel)
    fp64: bool = False
    #: runs kernels: work-items per group with their chunk arrays in local memory (0: private)
    local_group: int = 0

    def __post_init__(self) -> None:
        if self.impl not in GRID_IMPLS:
            raise ValueError(f"impl must be one of {GRID_IMPLS}, got {self.impl!r}")

    def defines(self) -> list[str]:
        """The ``-D`` options for the OpenCL compiler."""
        return [
            f"-DREAL_DOUBLE={int(self.double)}",
            f"-DFADE_QUINTIC={int(self.variant.fade == 'quintic')}",
            f"-DGRADIENTS_EDGES={int(self.variant.gradients == 'edges')}",
            f"-DOCTAVES={self.octaves}",
            f"-DTURBULENCE={int(self.turbulence)}",
            f"-DGRID_RUNS={int(self.impl == 'runs')}",
            f"-DRUN_CHUNK={RUN_CHUNK}",
            f"-DHAS_FP64={int(self.fp64)}",
            f"-DRUN_LOCAL_GROUP={self.local_group}",
        ]


class NoiseProgram:
    """A built program and its kernels, with scalar argument dtypes set.

    pyopencl kernels hold their arguments between set and enqueue, so launches go through
    :meth:`launch`, which serialises them per program (safe from many threads).
    """

    _SCALARS = {
        "direct": {
            "grid1": [None, np.int32] + [None] * 5,
            "grid2": [None, np.int32, np.int32] + [None] * 7,
            "grid3": [None, np.int32, np.int32, np.int32] + [None] * 9,
        },
        "runs": {
            "grid1_runs": [None, np.int32, np.int32, np.uint64, np.uint64] + [None] * 8,
            "grid2_runs": [None, np.int32, np.int32, np.int32, np.uint64, np.uint64] + [None] * 10,
            "grid3_runs": [None, np.int32, np.int32, np.int32, np.int32, np.uint64, np.uint64] + [None] * 13,
        },
        "common": {"points": [None, np.int64, np.int32] + [None] * 6},
        "fp64": {"grid1_split": [None, np.int64, np.int64, np.float64, np.float64] + [None] * 6},
    }

    def __init__(self, context: cl.Context, options: BuildOptions) -> None:
        source, include = kernel_source(KERNEL_FILE)
        build_options = options.defines() + include
        try:
            program = cl.Program(context, source).build(options=build_options)
        except cl.RuntimeError as error:
            raise RuntimeError(f"building {KERNEL_FILE} with {build_options} failed: {error}") from error
        self.options = options
        #: Every kernel the built program defines (tests check that each one is exercised).
        self.kernel_names = tuple(n for n in program.get_info(cl.program_info.KERNEL_NAMES).split(";") if n)
        # Only the kernels are kept: pyopencl's Program holds its Context, and a cached value
        # holding its own weak key would keep every context (and its programs) alive forever.
        self.kernels: dict[str, cl.Kernel] = {}
        scalars = {**self._SCALARS[options.impl], **self._SCALARS["common"],
                   **(self._SCALARS["fp64"] if options.fp64 else {})}
        for name, dtypes in scalars.items():
            kernel = getattr(program, name)
            kernel.set_scalar_arg_dtypes(dtypes)
            self.kernels[name] = kernel
        self._lock = threading.Lock()

    def grid_kernel_name(self, dim: int) -> str:
        """The name of this program's grid kernel for ``dim`` dimensions."""
        return f"grid{dim}" if self.options.impl == "direct" else f"grid{dim}_runs"

    def launch(self, queue: cl.CommandQueue, name: str, work_size, *args) -> cl.Event:
        """Enqueue kernel ``name`` over ``work_size`` work-items.

        The runs kernels get small work-groups and a global size rounded up to whole groups
        (:func:`pyperlin_cl.runs.launch_sizes`; they skip the excess); the others leave the
        local size to the runtime.
        """
        if name.endswith("_runs"):
            global_size, local_size = launch_sizes(tuple(work_size), self.options.local_group or RUN_GROUP)
        else:
            global_size, local_size = work_size, None
        with self._lock:
            return self.kernels[name](queue, global_size, local_size, *args)


_cache: "weakref.WeakKeyDictionary[cl.Context, dict[BuildOptions, NoiseProgram]]" = weakref.WeakKeyDictionary()
_cache_lock = threading.Lock()


def get_program(context: cl.Context, options: BuildOptions) -> NoiseProgram:
    """The program for (context, options), built on first use and reused after."""
    with _cache_lock:
        per_context = _cache.setdefault(context, {})
        program = per_context.get(options)
        if program is None:
            program = per_context[options] = NoiseProgram(context, options)
        return program


def clear_program_cache() -> None:
    """Forget every built program (the next use rebuilds; pyopencl's binary cache may still help)."""
    with _cache_lock:
        _cache.clear()


def cached_program_count() -> int:
    """How many programs the cache holds now (for tests and diagnostics)."""
    with _cache_lock:
        return sum(len(v) for v in _cache.values())
