"""Building the noise kernels: one program per (context, build options, kernels), kernels fetched once.

The program is ``kernels/noise.cl`` built with ``-I <kernel dir>`` (it includes the other
files; :func:`program_source`) and the ``-D`` options of :class:`BuildOptions`. ``get_program(context, options,
signatures)`` returns a cached :class:`NoiseProgram`; the cache is keyed weakly by context (a
dropped context drops its programs), keeps a program while it is in use and a few after, and
``clear_program_cache()`` empties it. Each kernel's
arguments are declared once (:mod:`pyperlin_cl.engine.signature`): its scalar dtypes are set
from that declaration when the program is built, and launches pass arguments by name.
"""

from __future__ import annotations

import collections
import re
import threading
import weakref
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Sequence

import pyopencl as cl

from ..variants import Variant
from .device import is_simulator
from .pocl_cpu import ensure_buildable
from .signature import KernelSignature

#: The entry file of the program; it #includes the others from the same folder.
KERNEL_FILE = "noise.cl"


def kernel_source_dir() -> Path:
    """Where the ``.cl`` files are: inside the installed package, or the source tree's ``kernels/``."""
    packaged = Path(str(resources.files("pyperlin_cl"))) / "kernels"
    if (packaged / KERNEL_FILE).is_file():
        return packaged
    source_tree = Path(__file__).resolve().parents[2] / "kernels"
    if (source_tree / KERNEL_FILE).is_file():
        return source_tree
    raise FileNotFoundError(f"{KERNEL_FILE} not found in {packaged} or {source_tree}: broken installation")


@dataclass(frozen=True)
class BuildOptions:
    """Everything that changes the compiled kernels; one program is built per distinct value."""

    variant: Variant
    double: bool
    octaves: int
    turbulence: bool
    #: the device does float64: the program also has grid1_split (1D grids split in the kernel)
    fp64: bool = False
    #: the engine's own ``-D`` macros as (name, value) pairs; ``GRID_RUNS`` selects its grid kernels
    macros: tuple[tuple[str, int], ...] = ()
    #: what each sample holds: 0 the value, 1 and its gradient, 2 and its Hessian (``-D DERIVATIVES``)
    derivatives: int = 0
    #: Musgrave's ridged multifractal (its offset and ridge gain follow the weights in ``weights``)
    ridged: bool = False
    #: points per work-item of the point kernels (``-D POINTS_BLOCK``: kernels/points_split.cl),
    #: whose launches are sized by it (:func:`points_block`; engine/points.py)
    points_block: int = 1

    def defines(self) -> list[str]:
        """The ``-D`` options for the OpenCL compiler."""
        return [
            f"-DREAL_DOUBLE={int(self.double)}",
            f"-DFADE_QUINTIC={int(self.variant.fade == 'quintic')}",
            f"-DGRADIENTS_EDGES={int(self.variant.gradients == 'edges')}",
            f"-DOCTAVES={self.octaves}",
            f"-DTURBULENCE={int(self.turbulence)}",
            f"-DRIDGED={int(self.ridged)}",
            f"-DHAS_FP64={int(self.fp64)}",
            f"-DDERIVATIVES={int(self.derivatives)}",
            f"-DPOINTS_BLOCK={int(self.points_block)}",
        ] + [f"-D{name}={int(value)}" for name, value in self.macros]


#: Points per work-item of the point kernels on CPU devices (:func:`points_block`).
CPU_POINTS_BLOCK = 32


def points_block(device: cl.Device) -> int:
    """Points per work-item of the point kernels on ``device``: on CPUs a block, whose loop the
    compiler vectorises; elsewhere one, so that neighbouring work-items read neighbouring points.
    Simulators (Oclgrind) take one too: they cannot run the vector intrinsics of the block loops."""
    return CPU_POINTS_BLOCK if device.type & cl.device_type.CPU and not is_simulator(device) else 1


#: A quoted ``#include`` on a line of its own (the kernel files include each other this way).
_INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"([^"]+)"[ \t]*$', re.MULTILINE)


def program_source(folder: Path, entry: str = KERNEL_FILE) -> tuple[str, list[str]]:
    """The text of kernel file ``entry`` and the build options that let the compiler find what
    it includes (pyopencl's binary cache follows ``-I`` to hash the included files too).

    ``-I folder`` where the path holds no white space. OpenCL compilers take the options as
    one string split at spaces, quotes not understood (PoCL's among them), so for a folder
    such as ``My Kernels`` the quoted includes are inlined here instead: the compiler sees
    the same text after preprocessing.
    """
    text = (folder / entry).read_text()
    if not any(c.isspace() for c in str(folder)):
        return text, ["-I", str(folder)]
    return inline_includes(text, folder), []


def inline_includes(text: str, folder: Path, depth: int = 0) -> str:
    """``text`` with every quoted ``#include`` replaced by that file of ``folder``, recursively."""
    if depth > 16:
        raise RuntimeError(f"the kernel files in {folder} include each other more than 16 deep")

    def included(match: re.Match) -> str:
        return inline_includes((folder / match.group(1)).read_text(), folder, depth + 1) + "\n"
    return _INCLUDE.sub(included, text)


class NoiseProgram:
    """A built program and its kernels, each with the scalar dtypes of its signature set.

    The kernels the program defines and the signatures given must match one to one, and each
    kernel must take as many arguments as its signature declares; otherwise building fails.
    pyopencl kernels hold their arguments between set and enqueue, so launches go through
    :meth:`launch`, which serialises them per program (safe from many threads).
    """

    def __init__(self, context: cl.Context, options: BuildOptions, signatures: Sequence[KernelSignature]) -> None:
        source, includes = program_source(kernel_source_dir())
        build_options = options.defines() + includes
        for device in context.devices:
            ensure_buildable(device)
        try:
            program = cl.Program(context, source).build(options=build_options)
        except cl.RuntimeError as error:
            raise RuntimeError(f"building {KERNEL_FILE} with {build_options} failed: {error}") from error
        self.options = options
        #: Every kernel the built program defines (tests check that each one is exercised).
        self.kernel_names = tuple(n for n in program.get_info(cl.program_info.KERNEL_NAMES).split(";") if n)
        #: The declaration of every kernel's arguments, by kernel name.
        self.signatures: dict[str, KernelSignature] = {s.name: s for s in signatures}
        undeclared = sorted(set(self.kernel_names) - set(self.signatures))
        absent = sorted(set(self.signatures) - set(self.kernel_names))
        if undeclared or absent:
            raise RuntimeError(f"{KERNEL_FILE} with {options.defines()}: kernels without a signature "
                               f"{undeclared}, signatures without a kernel {absent}")
        # Only the kernels are kept: pyopencl's Program holds its Context, and a cached value
        # holding its own weak key would keep every context (and its programs) alive forever.
        self.kernels: dict[str, cl.Kernel] = {}
        for name, signature in self.signatures.items():
            kernel = cl.Kernel(program, name)
            signature.check(kernel.num_args)
            kernel.set_scalar_arg_dtypes(signature.scalar_dtypes())
            self.kernels[name] = kernel
        self._lock = threading.Lock()

    def launch(self, queue: cl.CommandQueue, name: str, global_size, local_size=None, global_offset=None, /,
               **args) -> cl.Event:
        """Enqueue kernel ``name`` over ``global_size`` work-items from ``global_offset`` (``local_size``:
        None lets the runtime choose), its arguments given by name (:meth:`KernelSignature.arguments`)."""
        ordered = self.signatures[name].arguments(args)
        with self._lock:
            return self.kernels[name](queue, global_size, local_size, *ordered, global_offset=global_offset)


#: Programs a context keeps once no noise object uses them, the most recently used: each holds
#: its compiled kernels (in memory once launched, megabytes each on PoCL), so a process that goes
#: through many build-option sets keeps those in use and these few.
KEPT_PROGRAMS = 24


class _ContextPrograms:
    """One context's programs: every one still in use (held weakly), and the last
    :data:`KEPT_PROGRAMS` used (held)."""

    def __init__(self) -> None:
        self.live: "weakref.WeakValueDictionary[tuple, NoiseProgram]" = weakref.WeakValueDictionary()
        self.recent: "collections.OrderedDict[tuple, NoiseProgram]" = collections.OrderedDict()

    def get(self, key: tuple) -> "NoiseProgram | None":
        program = self.live.get(key)
        if program is not None:
            self.used(key, program)
        return program

    def used(self, key: tuple, program: NoiseProgram) -> None:
        self.live[key] = program
        self.recent[key] = program
        self.recent.move_to_end(key)
        while len(self.recent) > KEPT_PROGRAMS:
            self.recent.popitem(last=False)

    def __len__(self) -> int:
        return len(self.live)


_cache: "weakref.WeakKeyDictionary[cl.Context, _ContextPrograms]" = weakref.WeakKeyDictionary()
_cache_lock = threading.Lock()


def get_program(context: cl.Context, options: BuildOptions,
                signatures: tuple[KernelSignature, ...]) -> NoiseProgram:
    """The program for (context, options) with these kernel signatures, built on first use and
    reused while a noise object uses it or it is among the context's last :data:`KEPT_PROGRAMS`."""
    key = (options, signatures)
    with _cache_lock:
        per_context = _cache.setdefault(context, _ContextPrograms())
        program = per_context.get(key)
        if program is None:
            program = NoiseProgram(context, options, signatures)
            per_context.used(key, program)
        return program


def clear_program_cache() -> None:
    """Forget every built program (the next use rebuilds; pyopencl's binary cache may still help)."""
    with _cache_lock:
        _cache.clear()


def cached_program_count() -> int:
    """How many programs the cache holds now (for tests and diagnostics)."""
    with _cache_lock:
        return sum(len(v) for v in _cache.values())
