"""One benchmark run: the selected cases in groups of interleaved rounds, the seed's quality
measures, limits, overheads, first builds, the peers and the point sets. Every pass measures
only what the options select (variants, dtypes, implementations, dimensions)."""

from __future__ import annotations

import sys
from dataclasses import asdict

import numpy as np

from ..engine import engine_for
from .against_peers import measure_against_peers, peer_comparable
from .cases import CASE_PRESETS, CELLS_PER_AXIS, select_cases
from .grouped import RoundSettings, measure_cases
from .measuring import machine_info, measure_first_build, measure_limits, measure_overhead, profiling_queue
from .peers import missing_peers
from .points import POINT_OCTAVES, measure_points
from .quality import variant_quality
from .report import compare, seed_markdown


def _progress(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def run_benchmark(args) -> dict:
    """Measure everything the options ``args`` select; the report as a JSON-ready dict."""
    queue = profiling_queue(args.device)
    info = machine_info(queue)
    cases = [c for c in select_cases(args) if CASE_PRESETS[args.preset](c)]
    if not cases:
        raise ValueError("no benchmark case matches these options")
    settings = RoundSettings(args.repeat, args.precision, args.budget)
    _progress(f"# pyperlin-cl bench: {len(cases)} cases on {info['device']} ({info['platform_version']}), "
              f"CPU {info['cpu_model']}, {info['cpu_threads']} threads")
    groups = measure_cases(cases, queue, settings, _progress)
    skipped = []

    case_dicts = [asdict(c) | {"label": c.label} for c in cases]
    seed_variants = sorted({c.variant for c in cases if c.dim == 3 and not c.periodic and c.fractal == "fbm"})
    quality = {}
    if seed_markdown({"cases": case_dicts}):           # the seed's table stands: measure what each variant buys
        quality = variant_quality(seed_variants, queue)

    limits = {}
    for dtype in sorted({c.dtype for c in cases}):
        samples = max(int(np.prod(c.shape)) for c in cases if c.dtype == dtype)
        limits[dtype] = measure_limits(queue, dtype, samples, args.repeat)

    first = cases[0]
    overhead = measure_overhead(queue, args.repeat, first.variant, first.dtype, sorted({c.impl for c in cases}))
    octave_counts = sorted({c.octaves for c in cases})
    first_build = {} if args.no_first_run else measure_first_build(args.device, octave_counts, first.variant,
                                                                     first.dtype)
    peers = {}
    if not any(peer_comparable(c) for c in cases):
        skipped.append("Peers: not measured (they implement the improved variant without a period, fBm; none "
                       "of the selected cases is one).")
    elif not args.no_peers or args.fastnoise2:
        peers = measure_against_peers(cases, queue, settings, args.fastnoise2, python_peers=not args.no_peers,
                                      progress=_progress)
    points = []
    if not args.no_points:
        if "improved" in {c.variant for c in cases} and "float32" in {c.dtype for c in cases}:
            point_octaves = [o for o in octave_counts if o in POINT_OCTAVES] or [min(octave_counts)]
            points = measure_points(queue, args.dims, point_octaves, args.points, settings, args.fastnoise2,
                                    peers=not args.no_peers)
        else:
            skipped.append("Point sets: not measured (they time improved float32, which is not selected).")
    compare(cases, limits, peers)
    return {"machine": info, "cells_per_axis": CELLS_PER_AXIS, "repeats": args.repeat,
            "rounds": {"min_rounds": settings.min_rounds, "precision": settings.precision,
                       "budget_s": settings.budget_s},
            "groups": groups, "limits": limits, "overhead_32cubed": overhead,
            "overhead_case": f"{first.variant} {first.dtype}", "first_build": first_build,
            "default_impl": engine_for("auto", queue.device).name, "quality": quality,
            "peers": peers, "missing_peers": {} if args.no_peers else missing_peers(args.fastnoise2),
            "skipped": skipped, "points": points, "cases": [asdict(c) | {"label": c.label} for c in cases]}
