"""``pyperlin-cl bench``: throughput of every grid kernel, beside peer libraries and machine limits.

One run measures, on the chosen device:

* per case (dimension, octaves, variant, dtype, periodic or not, kernel implementation):
  kernel-only time from OpenCL event profiling, end-to-end ``grid(out=...)`` into a reused
  array, end-to-end ``grid()`` into a fresh one, and the program build time (cold, after
  :func:`~pyperlin_cl.clear_program_cache`, and cached); a warm-up, then the median,
  min and max of ``--repeat`` runs, in Msamples/s;
* the first grid of a machine's first run, in a child process with empty compiler caches,
  beside the floor the compiler sets: a one-line kernel's first build and launch there;
* side by side on the 3D grid: improved float32, original float32 and improved float64,
  calls alternating, for ratios that a shared machine's busy spells do not skew;
* peers on the same grid spacing (each optional: the ``bench`` extra installs them):
  ``noise`` (``pnoise*`` in a Python loop, on a subgrid), ``pyfastnoiselite``
  (``gen_from_coords``, on a slab), ``vnoise`` (vectorised numpy, on a subgrid);
* limits: a store-only kernel, numpy ``fill`` into warm and fresh memory, and a compute
  roofline from the counted operations of each case and the measured FMA rate.

Output: a markdown table on stdout, a JSON file and a PNG plot.

Modules: :mod:`.cases` (the case matrix), :mod:`.presets` (default grids, which cases run),
:mod:`.measuring` (timing loops, kernel events, CPU time, limits, the first-build probe),
:mod:`.peers`, :mod:`.report` (comparisons, markdown, JSON, plot), :mod:`.run` (one run),
:mod:`.options` (the options, light enough for ``pyperlin-cl --help``) and :mod:`.cli` (the
command). The names below are imported on first use (:mod:`pyperlin_cl.lazy`).
"""

from ..lazy import package_names

_NAMES = {
    "add_parser": ".options:add_parser",
    "command_bench": ".cli:command_bench",
    "main": ".cli:main",
    "run_benchmark": ".run:run_benchmark",
}

__all__ = ["add_parser", "command_bench", "main", "run_benchmark"]

__getattr__, __dir__ = package_names(globals(), _NAMES)
del package_names
