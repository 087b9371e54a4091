"""Benchmark pyperlin-cl's grid kernels beside peer libraries and the machine's limits.

The same as ``pyperlin-cl bench``; see :mod:`pyperlin_cl.bench` for what is measured.

    python benchmarks/bench_kernels.py --quick          # 1.5-2.5 min on a shared 2-vCPU machine (docs/benchmarks.md)
    python benchmarks/bench_kernels.py --json docs/benchmarks.json --plot docs/benchmarks.png
"""

import sys

from pyperlin_cl.bench import main

if __name__ == "__main__":
    sys.exit(main())
