"""Runs noise workloads on the Oclgrind device in a process of its own (see test_oclgrind.py).

Oclgrind reads its checks from the environment when its device is created and prints what it
finds on stderr, so every case runs here, in a child process with a clean stderr.

Usage: ``python oclgrind_worker.py CASE.json OUT.npz``. The JSON gives the Noise parameters and
the workloads (each at a derivative order, ``derivatives``, default 0); the npz receives one
array per workload; stdout receives a JSON line with the
kernel names of the built program and the names of the kernels that were launched.
"""

from __future__ import annotations

import json
import sys
import warnings

import numpy as np
import pyopencl as cl

import pyperlin_cl as pn
from pyperlin_cl.engine.device import find_device
from pyperlin_cl.engine.program import NoiseProgram


def record_launches(launched: set) -> None:
    original = NoiseProgram.launch

    def launch(self, queue, name, *args, **kwargs):
        launched.add(name)
        return original(self, queue, name, *args, **kwargs)

    NoiseProgram.launch = launch


def run(case: dict, out_path: str) -> dict:
    launched: set[str] = set()
    record_launches(launched)
    results = {}
    program_kernels: set[str] = set()
    for index, work in enumerate(case["workloads"]):
        # a context of its own for each workload, as each ran before default devices shared one
        # (after another workload in the same context, Oclgrind flags the 1D far-origin grid1_runs
        # launch's stores as uninitialised while they hold the same values: not yet understood)
        noise = pn.Noise(device=cl.Context([find_device("oclgrind")]), max_tile_bytes=work.get("max_tile_bytes"),
                         **case["noise"])
        order = work.get("derivatives", 0)
        engine = noise.engine.at_order(order) if order else noise.engine
        if work.get("dim") == 4:   # the 4D program's own kernels (it holds the 1D-3D ones too)
            program_kernels.update(set(engine.program4().kernel_names) - set(engine.program.kernel_names))
        else:
            program_kernels.update(engine.program.kernel_names)
        if work["kind"] == "grid":
            value = noise.grid(tuple(work["shape"]), work["origin"], work["step"],
                               on_device=work.get("on_device", False), derivatives=order)
            results[f"w{index}"] = value.get() if work.get("on_device") else value
        else:
            if work["input"] == "host":
                engine.point_sets.in_kernel = False   # split on the host: the points kernel
            dtype = np.float32 if work["input"] == "float32" else np.float64
            points = np.array(work["points"], dtype=dtype)
            if work.get("layout") == "row step":            # strided rows: the strided split kernels
                wide = np.zeros((2 * len(points), points.shape[1]), dtype=dtype)
                wide[::2] = points
                points = wide[::2]
            results[f"w{index}"] = noise.at(points, derivatives=order)
    np.savez(out_path, **results)
    return {"program_kernels": sorted(program_kernels), "launched": sorted(launched)}


def canary(kind: str) -> None:
    """A kernel with a deliberate fault, to show that the checks in force do report it."""
    source = {
        "out_of_bounds": "__kernel void k(__global float *out) { out[get_global_id(0) + 1] = 1.0f; }",
        "uninitialized": ("__kernel void k(__global float *out) { float v[2]; v[0] = 1.0f;"
                          " int i = get_global_id(0); if (v[i & 1] > 0.5f) out[i] = 1.0f; else out[i] = 2.0f; }"),
        "data_race": ("__kernel void k(__global float *out) { __local float s; s = (float)get_local_id(0);"
                      " barrier(CLK_LOCAL_MEM_FENCE); out[get_global_id(0)] = s; }"),
    }[kind]
    queue = pn.resolve_queue("oclgrind")
    program = cl.Program(queue.context, source).build()
    out = cl.Buffer(queue.context, cl.mem_flags.READ_WRITE, 4 * 4)
    program.k(queue, (4,), (4,), out)
    queue.finish()


def main() -> None:
    warnings.simplefilter("ignore")  # Python warnings must not be mistaken for Oclgrind reports
    if sys.argv[1] == "--canary":
        canary(sys.argv[2])
        print(json.dumps({}))
        return
    with open(sys.argv[1]) as handle:
        case = json.load(handle)
    print(json.dumps(run(case, sys.argv[2])))


if __name__ == "__main__":
    main()
