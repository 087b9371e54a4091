"""Benchmark pyperlin-cl's grid kernels beside peer libraries and the machine's limits.

The same as ``pyperlin-cl bench``; see :mod:`pyperlin_cl.bench` for what is measured.

    python benchmarks/bench_kernels.py --quick          # about 30 s (docs/benchmarks.md)
    python benchmarks/bench_kernels.py --json docs/benchmarks.json --plot docs/benchmarks.png
"""

import sys

from pyperlin_cl.bench import main

if __name__ == "__main__":
    sys.exit(main())
