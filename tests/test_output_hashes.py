"""Every output keeps its bits: the digests of a matrix of outputs against those recorded.

See ``tests/output_matrix.py`` for the cases and how the record was made (PoCL's CPU
device, the commit before the engine split). Bits are a property of one device's compiler
and arithmetic, so the comparison runs where the record was made: on PoCL's CPU device, and on
any CPU device the run is pinned to (``PYPERLIN_TEST_DEVICE``: tests/cpu_runtimes.py), where
the same operations must give the same bits (Intel's CPU runtime does).
A default run checks the matrix's cases of a few of its programs: the first five parts of a
case's name (variant, dtype, fractal set, implementation, period) choose the program its kernels
come from, and the run takes programs that hold every pair of values of those five
(:func:`conftest.pairwise_cover`), each with all of its cases (seeds, dimensions, kinds);
``PYPERLIN_TESTS=full`` checks all of it. The field matrix (gradients, Hessians, 4D, curl:
``output_matrix.field_cases``, ``tests/data/field_hashes.json``) is checked the same way.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import pyperlin_cl as pn
from conftest import TEST_DEVICE, full_profile, pairwise_cover
from output_matrix import cases, digest, field_cases

RECORD = json.loads((Path(__file__).parent / "data" / "output_hashes.json").read_text())
RECORDED_PLATFORM = RECORD["device"].split(" / ")[0]
FIELD_RECORD = json.loads((Path(__file__).parent / "data" / "field_hashes.json").read_text())


def test_record_covers_every_case_and_tells_cases_apart():
    names = [name for name, _ in cases()]
    assert sorted(names) == sorted(RECORD["hashes"])
    # cases that differ in their parameters differ in every digest (one implementation;
    # the two agree bitwise in many cases, and tiles and regions repeat the grid by design)
    distinct = [digest for name, digest in RECORD["hashes"].items()
                if "/direct/" in name and name.rsplit("/", 1)[1] in ("grid", "points", "far1d")]
    assert len(set(distinct)) == len(distinct) > 500


def program_of(name: str) -> tuple[str, ...]:
    """The parts of a case's name that choose its program: variant, dtype, fractal set, implementation, period."""
    return tuple(name.split("/")[:5])


def test_every_output_keeps_its_bits(queue):
    info = pn.describe(queue.device)
    if (info.platform != RECORDED_PLATFORM and not TEST_DEVICE) or info.kind != "cpu":
        pytest.skip(f"digests were recorded on {RECORD['device']}; this run uses {info.platform} / {info.name}")
    names = [name for name, _ in cases()]
    programs = sorted({program_of(name) for name in names})
    kept = set(programs if full_profile() else pairwise_cover(programs))
    checked = {name for name in names if program_of(name) in kept}
    assert len(checked) > 10 * len(kept) and {name.split("/")[-1] for name in checked} == \
        {name.split("/")[-1] for name in names}
    # each case computed as cases() yields it: the matrix builds its noise objects as it goes
    changed = [name for name, compute in cases() if name in checked and digest(compute()) != RECORD["hashes"][name]]
    assert not changed, f"{len(changed)} of {len(checked)} outputs checked changed bits, e.g. {changed[:8]}"


def test_field_record_covers_every_case_and_tells_cases_apart():
    names = [name for name, _ in field_cases()]
    assert sorted(names) == sorted(FIELD_RECORD["hashes"])
    assert {name.split("/")[6] for name in names} == {"d0", "d1", "d2", "curl", "curl-unfused"}
    assert {name.split("/")[5] for name in names} == {"1d", "2d", "3d", "4d"}
    # grids and points of one case differ, and so do the orders and the fused and unfused curls
    assert len(set(FIELD_RECORD["hashes"].values())) == len(names)


def test_every_field_keeps_its_bits(queue):
    """Gradients, Hessians, 4D values and curl (fused and from potentials) of the field matrix,
    against the digests recorded before the kernel sources were merged."""
    info = pn.describe(queue.device)
    if (FIELD_RECORD["device"].split(" / ")[0] != info.platform and not TEST_DEVICE) or info.kind != "cpu":
        pytest.skip(f"digests were recorded on {FIELD_RECORD['device']}; this run uses {info.platform} / {info.name}")
    names = [name for name, _ in field_cases()]
    groups = sorted({program_of(name) for name in names})
    # a default run: groups that hold every value of the five parts between them (a group builds
    # about eight programs); the full profile: every group
    kept = set(groups if full_profile() else pairwise_cover(groups, pairs_of_values=False))
    changed = [name for name, compute in field_cases()
               if program_of(name) in kept and digest(compute()) != FIELD_RECORD["hashes"][name]]
    checked = sum(program_of(name) in kept for name in names)
    assert not changed, f"{len(changed)} of {checked} fields checked changed bits, e.g. {changed[:8]}"
