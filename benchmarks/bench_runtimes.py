"""PoCL and Intel's OpenCL CPU runtime side by side: the same calls on the same CPU in one run.

Every OpenCL CPU implementation present (simulators left out; Intel's needs the ``intel-cpu``
extra) gets the same cases, timed in interleaved rounds (each round calls every case on every
device once, so that a busy spell of a shared machine falls on all alike):

- ``grid N oct``: ``Noise("improved", octaves=N).grid(...)`` into a reused host array, 3D float32,
  the default implementation (``impl="auto"``: ``runs`` on CPU devices), 1, 4 and 8 octaves;
- ``path N/cell``: ``grid 1 oct`` at a step of 1/N, N samples a cell along x, as a later octave
  of the 4- and 8-octave grids has them: each path of the runs kernels alone (16, like 32 at
  1 octave: the long-run path; 8 and 4: segments; 2: the row table; kernels/runs_rows.cl);
- ``copied N oct``: ``grid N oct`` through a device buffer and a copy, as every device but
  PoCL's was served before grids were written in place on CPU devices computing in host memory
  (the engine's ``writes_in_place`` turned off), 1 and 4 octaves;
- ``direct 1/4 oct``: the same with ``impl="direct"`` (one work-item per sample);
- ``gradient 1/4 oct``: the value and its gradient (``derivatives=1``, four components);
- ``points 1/4 oct``: ``at()`` on random points in [-100, 100)^3 (float64 in, float32 out).

Each case is timed end to end (wall clock of the call) and kernel-only (its launches' profiling
events). Printed: per case and device the median rate over rounds in Msamples/s (samples of a
grid or points; a gradient sample is its four components), and the median over rounds of each
device's end-to-end ratio to the first device's (PoCL's) in the same round.

    python benchmarks/bench_runtimes.py                      # 192^3 grids, 2^20 points, 5 rounds
    python benchmarks/bench_runtimes.py --size 256 --points 4194304 --rounds 7
    python benchmarks/bench_runtimes.py --size 256 --cases "grid 1" "grid 4" --rounds 3

The machines of this project are 2-vCPU VMs shared with other jobs: figures vary by 25% or more
from run to run, ratios within one run much less.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import pyperlin_cl as pn
from pyperlin_cl.engine.device import all_devices, describe, is_simulator, resolve_queue


def cpu_implementations() -> list:
    """One CPU device per OpenCL platform (simulators left out), PoCL first."""
    chosen, seen = [], set()
    for device in all_devices():
        info = describe(device)
        if info.kind == "cpu" and not is_simulator(device) and info.platform not in seen:
            seen.add(info.platform)
            chosen.append(device)
    return sorted(chosen, key=lambda d: "portable computing language" not in d.platform.name.lower())


def short_name(device) -> str:
    name = device.platform.name.strip()
    return "PoCL" if "portable computing language" in name.lower() else name.replace("(R) OpenCL", "")


def timed(noise: pn.Noise, call) -> tuple[float, float]:
    """(wall seconds, kernel seconds) of one ``call()``."""
    with noise.record_events() as events:
        start = time.perf_counter()
        call()
        noise.queue.finish()
        seconds = time.perf_counter() - start
    return seconds, sum(e.profile.end - e.profile.start for e in events) * 1e-9


def cases(queue, size: int, points: np.ndarray) -> dict[str, tuple[int, pn.Noise, object]]:
    """name -> (samples, noise, call) on ``queue``."""
    shape = (size,) * 3
    made = {}
    grid_out = np.empty(shape, np.float32)
    gradient_out = np.empty((4, *shape), np.float32)
    point_out = np.empty(len(points), np.float32)
    for octaves in (1, 4, 8):
        noise = pn.Noise("improved", octaves=octaves, device=queue)
        made[f"grid {octaves} oct"] = (grid_out.size, noise, lambda n=noise: n.grid(shape, out=grid_out))
    for per_cell in (16, 8, 4, 2):  # one octave at the step of a later octave: the runs paths one by one
        noise = pn.Noise("improved", octaves=1, device=queue)
        made[f"path {per_cell}/cell"] = (grid_out.size, noise,
                                         lambda n=noise, s=1.0 / per_cell: n.grid(shape, step=s, out=grid_out))
    for octaves in (1, 4):
        noise = pn.Noise("improved", octaves=octaves, device=queue)
        noise.engine.writes_in_place = False
        made[f"copied {octaves} oct"] = (grid_out.size, noise, lambda n=noise: n.grid(shape, out=grid_out))
    for octaves in (1, 4):
        noise = pn.Noise("improved", octaves=octaves, impl="direct", device=queue)
        made[f"direct {octaves} oct"] = (grid_out.size, noise, lambda n=noise: n.grid(shape, out=grid_out))
    for octaves in (1, 4):
        noise = pn.Noise("improved", octaves=octaves, device=queue)
        made[f"gradient {octaves} oct"] = (grid_out.size, noise,
                                           lambda n=noise: n.grid(shape, out=gradient_out, derivatives=1))
    for octaves in (1, 4):
        noise = pn.Noise("improved", octaves=octaves, device=queue)
        made[f"points {octaves} oct"] = (len(points), noise, lambda n=noise: n.at(points, out=point_out))
    return made


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=192, help="grid edge (samples; default 192)")
    parser.add_argument("--points", type=int, default=1 << 20, help="random points (default 2^20)")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds (default 5)")
    parser.add_argument("--cases", nargs="+", metavar="PREFIX",
                        help="only the cases whose names start with one of these (e.g. 'grid 4' points)")
    args = parser.parse_args()

    devices = cpu_implementations()
    if len(devices) < 2:
        print("only one OpenCL CPU implementation found; pip install '.[intel-cpu]' adds Intel's CPU runtime")
    points = np.random.default_rng(7).uniform(-100, 100, size=(args.points, 3))
    per_device = {}
    for device in devices:
        info = describe(device)
        print(f"{short_name(device)}: {info.platform} / {info.name}, {info.compute_units} compute units")
        made = cases(resolve_queue(device), args.size, points)
        per_device[short_name(device)] = {name: case for name, case in made.items()
                                          if not args.cases or name.startswith(tuple(args.cases))}
    names = list(next(iter(per_device.values())))
    rates = {(d, c): ([], []) for d in per_device for c in names}
    ratios = {(d, c): [] for d in per_device for c in names}
    for round_index in range(args.rounds + 1):  # the first round warms up (builds, first launches)
        for case in names:
            seconds = {}
            for device, made in per_device.items():
                samples, noise, call = made[case]
                wall_s, kernel_s = timed(noise, call)
                seconds[device] = wall_s
                if round_index:
                    rates[device, case][0].append(samples / wall_s / 1e6)
                    rates[device, case][1].append(samples / kernel_s / 1e6 if kernel_s else float("nan"))
            first = next(iter(seconds))
            if round_index:
                for device in seconds:
                    ratios[device, case].append(seconds[first] / seconds[device])
    first = next(iter(per_device))
    header = f"{'case':<16}" + "".join(f"{d + ' end-to-end':>22}{d + ' kernel':>18}" for d in per_device) + \
        "".join(f"{d + ' / ' + first:>16}" for d in list(per_device)[1:])
    print(f"\n{args.size}^3 float32 grids, {args.points} points; Msamples/s, median of {args.rounds} rounds "
          "(min-max end to end); ratio: end-to-end rate over the first device's, median per round")
    print(header)
    for case in names:
        row = f"{case:<16}"
        for device in per_device:
            wall_rates, kernel_rates = rates[device, case]
            row += f"{statistics.median(wall_rates):>9.0f} ({min(wall_rates):.0f}-{max(wall_rates):.0f})".rjust(22)
            row += f"{statistics.median(kernel_rates):>18.0f}"
        for device in list(per_device)[1:]:
            row += f"{statistics.median(ratios[device, case]):>15.2f}x"
        print(row)


if __name__ == "__main__":
    main()
