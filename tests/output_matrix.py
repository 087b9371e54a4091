"""A matrix of outputs whose SHA-256 digests pin every bit the kernels produce.

The digests in ``tests/data/output_hashes.json`` were recorded on PoCL's CPU device at the
commit before the engine was split by implementation (0a196ad); ``test_output_hashes.py``
recomputes them, so a restructuring that changes any output bit fails. Record anew (only
when a change of bits is intended and explained) with::

    python tests/output_matrix.py --write tests/data/output_hashes.json

Cases: every variant x dtype x fractal set x implementation x period x seed x 1D/2D/3D,
grids at odd shapes, origins and steps (tiled too), grid regions, and point sets.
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


def compute_all() -> dict[str, str]:
    return {name: digest(compute()) for name, compute in cases()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, required=True, help="JSON file to write the digests to")
    args = parser.parse_args(argv)
    device = pn.describe(pn.resolve_queue(None).device)
    record = {"device": f"{device.platform} / {device.name}", "hashes": compute_all()}
    args.write.parent.mkdir(parents=True, exist_ok=True)
    args.write.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    print(f"{len(record['hashes'])} digests written to {args.write}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
