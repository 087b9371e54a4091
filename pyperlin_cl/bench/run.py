"""One benchmark run: the selected cases, limits, overheads, first builds, side by side and peers."""

from __future__ import annotations

import sys
from dataclasses import asdict

import numpy as np

from ..engine import engine_for
from .cases import CASE_PRESETS, CELLS_PER_AXIS, select_cases
from .measuring import (machine_info, measure_case, measure_first_build, measure_limits, measure_overhead,
                        measure_side_by_side, profiling_queue)
from .peers import measure_peers
from .points import POINT_OCTAVES, measure_points
from .report import compare


def run_benchmark(args) -> dict:
    """Measure everything the options ``args`` select; the report as a JSON-ready dict."""
    queue = profiling_queue(args.device)
    info = machine_info(queue)
    cases = [c for c in select_cases(args) if CASE_PRESETS[args.preset](c)]
    if not cases:
        raise ValueError("no benchmark case matches these options")
    print(f"# pyperlin-cl bench: {len(cases)} cases on {info['device']} ({info['platform_version']}), "
          f"CPU {info['cpu_model']}, {info['cpu_threads']} threads", file=sys.stderr, flush=True)
    for number, case in enumerate(cases, 1):
        measure_case(case, queue, args.repeat)
        print(f"[{number}/{len(cases)}] {case.label}: {case.results['kernel']['median']:.1f} Ms/s kernel, "
              f"{case.results['e2e_reused']['median']:.1f} end-to-end", file=sys.stderr, flush=True)

    limits = {}
    for dtype in sorted({c.dtype for c in cases}):
        samples = max(int(np.prod(c.shape)) for c in cases if c.dtype == dtype)
        limits[dtype] = measure_limits(queue, dtype, samples, args.repeat)

    overhead = measure_overhead(queue, args.repeat)
    octave_counts = sorted({c.octaves for c in cases})
    first_build = measure_first_build(args.device, octave_counts)
    shape_3d = next((c.shape for c in cases if c.dim == 3), None)
    side_by_side = {} if shape_3d is None else measure_side_by_side(queue, shape_3d, octave_counts, args.repeat)
    peers = {} if args.no_peers else measure_peers(cases, args.repeat, args.fastnoise2)
    point_octaves = [o for o in octave_counts if o in POINT_OCTAVES] or [min(octave_counts)]
    points = [] if args.no_points else measure_points(queue, args.dims, point_octaves, args.points, args.repeat,
                                                      args.fastnoise2, peers=not args.no_peers)
    compare(cases, limits, peers)
    return {"machine": info, "cells_per_axis": CELLS_PER_AXIS, "repeats": args.repeat, "limits": limits,
            "overhead_32cubed": overhead, "first_build": first_build, "side_by_side_3d": side_by_side,
            "side_by_side_impl": engine_for("auto", queue.device).name,
            "peers": peers, "points": points, "cases": [asdict(c) | {"label": c.label} for c in cases]}
