"""``pyperlin-cl bench``: throughput of every grid kernel, beside peer libraries and machine limits.

One run measures, on the chosen device, only what the options select:

* per case (dimension, octaves, variant, dtype, periodic or not, kernel implementation,
  fractal): kernel-only time from OpenCL event profiling, its CPU time (CPU devices),
  end-to-end ``grid(out=...)`` into a reused array and ``grid()`` into a fresh one, and the
  program build time (cold and cached). The cases of one grid (its variants and dtypes) are
  measured together in interleaved rounds, until every interval is narrower than
  ``--precision`` or ``--budget`` runs out; every ratio comes with its 95% interval and is
  worded from it (:mod:`.verdicts`), by CPU time on CPU devices;
* first, the seed's comparison: original against improved (and each 2002 change undone
  alone), speed beside the project's quality measures (:mod:`.quality`);
* peers in rounds with our improved float32 case (each optional): ``noise``,
  ``pyfastnoiselite``, ``vnoise`` on a part of the grid, FastNoise2 (``--fastnoise2``) on
  3D and 4D grids at 1 and 2 threads;
* the first grid of a machine's first run (a child process with empty compiler caches),
  limits (a store-only kernel, numpy fill, a compute roofline), point sets (``Noise.at``);
* ``--compare OLD.json``: this run against a saved one with intervals, and
  ``--fail-slower 5%``: exit status 1 on a case slower beyond its interval.

Output: markdown tables on stdout, a JSON file (with every round's seconds) and PNG plots.

Modules: :mod:`.cases` (the case matrix), :mod:`.presets` (default grids, which cases run),
:mod:`.verdicts` (the statistics), :mod:`.grouped` (cases in interleaved rounds),
:mod:`.measuring` (timers, CPU time, limits, the yardstick, the first-build probe),
:mod:`.peers` and :mod:`.against_peers`, :mod:`.quality`, :mod:`.points`, :mod:`.report`
(markdown, JSON), :mod:`.compare` (the A/B), :mod:`.plots`, :mod:`.run` (one run),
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
