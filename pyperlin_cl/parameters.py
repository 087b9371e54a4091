"""Fixed values of the noise's parameters that the command's parser offers too.

The octave limit, the sample types, the fractal sums, the grid kernel implementations and
the default step, in a module that imports nothing, so that building the ``pyperlin-cl``
parser (``--help``) loads neither numpy nor OpenCL. :mod:`.checks` and :mod:`.noise`
re-export them; the tests check :data:`GRID_IMPLS` against the engines.
"""

from __future__ import annotations

MAX_OCTAVES = 64
#: Sample types, by their numpy names (:data:`pyperlin_cl.checks.DTYPES` holds the dtypes).
DTYPE_NAMES = ("float32", "float64")
#: Fractal sums: of values (fBm), of absolute values (turbulence), Musgrave's ridged multifractal.
FRACTALS = ("fbm", "turbulence", "ridged")
#: Grid kernel implementations: one work-item per sample, or one per run of samples along x
#: that hashes each lattice cell once (the names of :data:`pyperlin_cl.engine.ENGINES`).
GRID_IMPLS = ("direct", "runs")
#: Remap maps (:mod:`pyperlin_cl.remap`): the variant's bound, the grid's own range, mean ± k sd.
REMAP_MAPS = ("bound", "fit", "sd")
#: The sample spacing (lattice cells) of every grid whose ``step`` is not given: 32 samples a
#: cell, so that the noise shows its structure. A step of one cell would sample lattice points
#: only, where Perlin noise is zero.
DEFAULT_STEP = 1 / 32
