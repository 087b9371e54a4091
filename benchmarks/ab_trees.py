"""Interleaved A/B timing of grid cases between two source trees of pyperlin-cl.

Run: ``python benchmarks/ab_trees.py OLD_TREE NEW_TREE [--shape 256] [--rounds 7]``, e.g.
with ``git worktree add /tmp/old HEAD~1`` as OLD_TREE and ``.`` as NEW_TREE. Each tree runs in
a worker process of its own (the tree first on ``PYTHONPATH``); the two take turns case by
case and round by round, so a busy spell of a shared machine falls on both alike. A case is
``noise.grid(shape, out=array)`` into an array allocated once (end-to-end with the output
reused: on the CPU device the kernel is ~0.9 of it), 3D, for both implementations at 1, 4
and 8 octaves. Prints each tree's median Ms/s per case and the ratio new/old.

``--points N`` times ``noise.at(points, out=array)`` instead: N random points in [-100, 100)^d,
float32 and float64 inputs, d = 1, 2, 3, at 1 and 4 octaves, the default implementation.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

WORKER = r"""
import json, sys, time
import numpy as np
import pyperlin_cl as pn
print(json.dumps({"file": pn.__file__}), flush=True)
noises = {}
for line in sys.stdin:
    case = json.loads(line)
    if "points" in case:
        key = ("points", case["octaves"])
        if key not in noises:
            noises[key] = pn.Noise("improved", octaves=case["octaves"]), {}
        noise, inputs = noises[key]
        shape = (case["points"], case["dim"], case["input"])
        if shape not in inputs:
            points = np.random.default_rng(0).uniform(-100, 100, shape[:2]).astype(case["input"])
            inputs[shape] = points, np.empty(case["points"], noise.dtype)
            noise.at(points, out=inputs[shape][1])                    # build, first launch
        points, out = inputs[shape]
        times = []
        for _ in range(case["repeat"]):
            start = time.perf_counter()
            noise.at(points, out=out)
            times.append(time.perf_counter() - start)
        print(json.dumps({"seconds": min(times)}), flush=True)
        continue
    key = (case["variant"], case["dtype"], case["octaves"], case["impl"])
    if key not in noises:
        noise = pn.Noise(case["variant"], octaves=case["octaves"], dtype=case["dtype"], impl=case["impl"])
        out = np.empty(case["shape"], dtype=noise.dtype)
        noise.grid(case["shape"], step=case["step"], out=out)        # build, first launch
        noises[key] = noise, out
    noise, out = noises[key]
    times = []
    for _ in range(case["repeat"]):
        start = time.perf_counter()
        noise.grid(case["shape"], step=case["step"], out=out)
        times.append(time.perf_counter() - start)
    print(json.dumps({"seconds": min(times)}), flush=True)
"""


class Worker:
    """One tree's pyperlin_cl in a process of its own, answering one case a line."""

    def __init__(self, tree: Path) -> None:
        env = dict(os.environ, PYTHONPATH=str(tree.resolve()))
        self.process = subprocess.Popen([sys.executable, "-c", WORKER], stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, text=True, env=env, cwd=tree)
        self.file = json.loads(self.process.stdout.readline())["file"]

    def run(self, case: dict) -> float:
        self.process.stdin.write(json.dumps(case) + "\n")
        self.process.stdin.flush()
        return json.loads(self.process.stdout.readline())["seconds"]

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path, help="source tree A (the commit before)")
    parser.add_argument("new", type=Path, help="source tree B (the change)")
    parser.add_argument("--shape", type=int, default=256, help="samples per axis of the 3D grid (default 256)")
    parser.add_argument("--rounds", type=int, default=7, help="alternating rounds per case (default 7)")
    parser.add_argument("--repeat", type=int, default=2, help="grids per turn, the fastest kept (default 2)")
    parser.add_argument("--variants", default="improved,original", help="comma-separated (default improved,original)")
    parser.add_argument("--dtypes", default="float32", help="comma-separated (default float32)")
    parser.add_argument("--points", type=int, default=0, help="time at() of this many points instead of grids")
    args = parser.parse_args(argv)

    workers = {"old": Worker(args.old), "new": Worker(args.new)}
    for name, worker in workers.items():
        print(f"# {name}: {worker.file}")
    if args.points:
        cases = [dict(points=args.points, dim=d, input=t, octaves=o, repeat=args.repeat)
                 for d, o, t in itertools.product((1, 2, 3), (1, 4), ("float32", "float64"))]
        samples = args.points
        print(f"{'points':9} {'input':8} {'dim':6} {'oct':>3} {'old Ms/s':>9} {'new Ms/s':>9} {'new/old':>8}")
    else:
        shape = (args.shape,) * 3
        cases = [dict(variant=v, dtype=d, octaves=o, impl=i, shape=shape, step=1 / 32, repeat=args.repeat)
                 for v, d, i, o in itertools.product(args.variants.split(","), args.dtypes.split(","),
                                                     ("runs", "direct"), (1, 4, 8))]
        samples = args.shape**3
        print(f"{'variant':9} {'dtype':8} {'impl':6} {'oct':>3} {'old Ms/s':>9} {'new Ms/s':>9} {'new/old':>8}")
    for case in cases:
        rates = {"old": [], "new": []}
        for r in range(args.rounds):
            order = ("old", "new") if r % 2 == 0 else ("new", "old")
            for name in order:
                rates[name].append(samples / workers[name].run(case) / 1e6)
        old, new = statistics.median(rates["old"]), statistics.median(rates["new"])
        labels = ((f"{case['points']}", case["input"], f"{case['dim']}D") if args.points
                  else (case["variant"], case["dtype"], case["impl"]))
        print(f"{labels[0]:9} {labels[1]:8} {labels[2]:6} {case['octaves']:3d} "
              f"{old:9.1f} {new:9.1f} {new / old:8.3f}", flush=True)
    for worker in workers.values():
        worker.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
