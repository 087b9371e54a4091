"""A matrix of outputs whose SHA-256 digests pin every bit the kernels produce.

The digests in ``tests/data/output_hashes.json`` were recorded on PoCL's CPU device at the
commit before the engine was split by implementation (0a196ad); ``test_output_hashes.py``
recomputes them, so a restructuring that changes any output bit fails. Record anew (only
when a change of bits is intended and explained) with::

    python tests/output_matrix.py --write tests/data/output_hashes.json

Cases: every variant x dtype x fractal set x implementation x period x seed x 1D/2D/3D,
grids at odd shapes, origins and steps (tiled too), grid regions, and point sets.

A second matrix, :func:`field_cases` (``tests/data/field_hashes.json``, ``--fields``), pins the
fields: gradients and Hessians (1D-4D, grids and points), 4D values, and curl (2D-4D, fused
and from potentials that differ in more than their tables), over the fBm, turbulence and
ridged sums; recorded on PoCL's CPU device at 6f66412, before the kernel sources were merged.
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import sys
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

import pyperlin_cl as pn

VARIANTS = {
    "improved": "improved",
    "original": "original",
    "quintic+random": pn.Variant(fade="quintic", gradients="random"),
    "cubic+edges": pn.Variant(fade="cubic", gradients="edges"),
}
DTYPES = ("float32", "float64")
FRACTAL_SETS = {
    "1": dict(octaves=1),
    "fbm3": dict(octaves=3, lacunarity=2.0, gain=0.5),
    "turb4-odd": dict(octaves=4, fractal="turbulence", lacunarity=2.17, gain=0.6),
}
IMPLS = ("direct", "runs")
PERIODS = {"none": None, "p573": (5, 7, 3)}
SEEDS = {"perlin": None, "seed7": 7}
#: shape (C order), origin and step (x, y, z order) per dimension: odd sizes, negative and
#: fractional origins, one small step (many samples a cell) and one above a cell.
GRIDS = {
    1: ((37,), (-3.3,), (1 / 7,)),
    2: ((13, 29), (1e3 + 0.1, -2.5), (0.3, 2.5)),
    3: ((5, 11, 67), (-7.25, 3.1, 1e5 + 0.6), (1 / 7, 0.3, 1.3)),
}


def digest(values: np.ndarray) -> str:
    """SHA-256 of the values' bytes in C order (little-endian, as numpy stores them here)."""
    return hashlib.sha256(np.ascontiguousarray(values).tobytes()).hexdigest()


def points(dim: int, count: int = 301) -> np.ndarray:
    rng = np.random.default_rng(1000 + dim)
    pts = rng.uniform(-300.0, 300.0, size=(count, dim))
    pts[:10] = np.round(pts[:10])          # lattice points
    pts[10:20] *= 1e4                      # far from the origin
    return pts


def cases() -> Iterator[tuple[str, Callable[[], np.ndarray]]]:
    """(name, compute) for every case of the matrix; ``compute`` returns the output array."""
    for (vname, variant), dtype, (fname, fractal), impl, (pname, period), (sname, seed), dim in itertools.product(
            VARIANTS.items(), DTYPES, FRACTAL_SETS.items(), IMPLS, PERIODS.items(), SEEDS.items(), (1, 2, 3)):
        base = f"{vname}/{dtype}/{fname}/{impl}/{pname}/{sname}/{dim}d"
        shape, origin, step = GRIDS[dim]

        def make(**extra) -> pn.Noise:
            return pn.Noise(variant, seed=seed, period=None if period is None else period[:dim], dtype=dtype,
                            impl=impl, **fractal, **extra)

        yield f"{base}/grid", lambda m=make, s=shape, o=origin, t=step: m().grid(s, origin=o, step=t)
        yield f"{base}/points", lambda m=make, d=dim: m().at(points(d))
        if fname == "fbm3" and sname == "perlin":
            # tiles of a few hundred bytes, and a region computed alone
            yield f"{base}/tiled", lambda m=make, s=shape, o=origin, t=step: m(max_tile_bytes=256).grid(
                s, origin=o, step=t)
            region = tuple(slice(n // 3, n - n // 4) for n in shape)
            yield f"{base}/region", lambda m=make, s=shape, r=region, o=origin, t=step: m().grid_region(
                s, r, origin=o, step=t)
            if dim == 1:
                # the top octave beyond 2**51: the 1D split falls back from the kernel to host tables
                yield f"{base}/far1d", lambda m=make: m().grid((19,), origin=(2.0**50 + 0.25,), step=(0.25,))


#: The field matrix's fractal sets (ridged too: its jets have their own chain rule).
FIELD_FRACTALS = {
    "1": dict(octaves=1),
    "fbm3": dict(octaves=3, lacunarity=2.0, gain=0.5),
    "turb2": dict(octaves=2, fractal="turbulence", lacunarity=2.17, gain=0.6),
    "ridged3": dict(octaves=3, fractal="ridged", lacunarity=2.0, gain=0.5),
}
FIELD_PERIODS = {"none": None, "p5734": (5, 7, 3, 4)}
#: grids of the field matrix: shape (C order), origin, step (x, y, z, w order)
FIELD_GRIDS = {
    1: ((23,), (-3.3,), (1 / 7,)),
    2: ((9, 13), (1e3 + 0.1, -2.5), (0.3, 1.7)),
    3: ((5, 7, 11), (-7.25, 3.1, 1e4 + 0.6), (1 / 7, 0.3, 1.3)),
    4: ((3, 4, 5, 7), (-1.5, 2.25, 0.1, 3.3), (0.37, 1 / 7, 0.6, 1.1)),
}


def field_groups() -> list[tuple[str, str, str, str, str]]:
    """(variant, dtype, implementation, fractal set, period) of the field matrix: groups that hold
    every pair of values of those five (:func:`conftest.pairwise_cover`; each group builds about
    eight programs, so the whole product would take an hour to record)."""
    from conftest import pairwise_cover

    return sorted(pairwise_cover(list(itertools.product(VARIANTS, DTYPES, IMPLS, FIELD_FRACTALS, FIELD_PERIODS))))


def field_cases() -> Iterator[tuple[str, Callable[[], np.ndarray]]]:
    """(name, compute) of the field matrix: per group of :func:`field_groups`, the gradient and
    the Hessian on grids and points of 1D-4D, the 4D value, and curl grids and points of 2D-4D
    (fused, and, for one-octave groups, from potentials that differ in their gain: not fusable)."""
    for vname, dtype, impl, fname, pname in field_groups():
        variant, fractal, period = VARIANTS[vname], FIELD_FRACTALS[fname], FIELD_PERIODS[pname]
        base = f"{vname}/{dtype}/{fname}/{impl}/{pname}"

        def make(dim, m=None, **extra) -> pn.Noise:
            return pn.Noise(variant, seed=7, period=None if period is None else period[:dim], dtype=dtype,
                            impl=impl, **{**fractal, **extra})

        for dim in (1, 2, 3, 4):
            shape, origin, step = FIELD_GRIDS[dim]
            for order in (1, 2):
                yield f"{base}/{dim}d/d{order}/grid", lambda d=dim, k=order, s=shape, o=origin, t=step: \
                    make(d).grid(s, origin=o, step=t, derivatives=k)
                yield f"{base}/{dim}d/d{order}/points", lambda d=dim, k=order: make(d).at(points(d, 101),
                                                                                            derivatives=k)
        shape, origin, step = FIELD_GRIDS[4]
        yield f"{base}/4d/d0/grid", lambda s=shape, o=origin, t=step: make(4).grid(s, origin=o, step=t)
        yield f"{base}/4d/d0/points", lambda: make(4).at(points(4, 101))

        def curl(dim, fused=True) -> pn.CurlNoise:
            p = None if period is None else period[:dim]
            if fused:
                return pn.CurlNoise(variant, seed=3, period=p, dtype=dtype, impl=impl, **fractal)
            return pn.CurlNoise(potentials=tuple(
                pn.Noise(variant, seed=s, period=p, dtype=dtype, impl=impl, **{**fractal, "gain": g})
                for s, g in ((3, 0.5), (4, 0.55), (5, 0.6))))

        kinds = (True, False) if fname == "1" else (True,)
        for dim in (2, 3, 4):
            shape, origin, step = FIELD_GRIDS[dim]
            for fused in kinds:
                kind = "curl" if fused else "curl-unfused"
                yield f"{base}/{dim}d/{kind}/grid", lambda d=dim, f=fused, s=shape, o=origin, t=step: \
                    curl(d, f).grid(s, origin=o, step=t)
                yield f"{base}/{dim}d/{kind}/points", lambda d=dim, f=fused: curl(d, f).at(points(d, 101))


def compute_all(fields: bool = False, part: tuple[int, int] = (0, 1)) -> dict[str, str]:
    """Digests of every case (of part ``k`` of ``n``: the cases of every n-th program from the
    k-th, a program being the first five parts of a case's name)."""
    k, n = part
    programs: dict[tuple[str, ...], int] = {}
    digests = {}
    for name, compute in field_cases() if fields else cases():
        index = programs.setdefault(tuple(name.split("/")[:5]), len(programs))
        if index % n == k:
            digests[name] = digest(compute())
    return digests


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, required=True, help="JSON file to write the digests to")
    parser.add_argument("--fields", action="store_true", help="the field matrix (field_cases) instead")
    parser.add_argument("--part", type=lambda text: tuple(map(int, text.split("/"))), default=(0, 1),
                        metavar="K/N", help="only the cases of every N-th program from the K-th (to record in parallel)")
    args = parser.parse_args(argv)
    device = pn.describe(pn.resolve_queue(None).device)
    record = {"device": f"{device.platform} / {device.name}", "hashes": compute_all(args.fields, args.part)}
    args.write.parent.mkdir(parents=True, exist_ok=True)
    args.write.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    print(f"{len(record['hashes'])} digests written to {args.write}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
