"""Every kernel, variant, dimension, dtype and derivative order under Oclgrind's memory, race and initialisation checks.

Each case runs in a child process (``oclgrind_worker.py``) with Oclgrind's checks switched on
through its environment variables -- the memory checker is always on; ``OCLGRIND_DATA_RACES``
is the command line's ``--data-races`` and ``OCLGRIND_UNINITIALIZED`` its ``--uninitialized``.
Oclgrind prints each fault it finds on stderr and carries on, so a case passes only when the
child exits cleanly with an empty stderr, every kernel of the built program was launched, and
the values equal the reference. The canary tests show that each check, as set up here, does
report a kernel with that fault.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pyperlin_cl as pn
from pyperlin_cl import reference
from pyperlin_cl.accuracy import derivative_tolerances, noise_tolerance, ridged_tolerance
from pyperlin_cl.engine.device import all_devices, default_device, is_simulator, resolve_queue
from reference_values import reference_grid, reference_points

pytestmark = pytest.mark.oclgrind

WORKER = Path(__file__).parents[1] / "oclgrind_worker.py"
CHECKS = {"OCLGRIND_DATA_RACES": "1", "OCLGRIND_UNINITIALIZED": "1"}

#: Build-option sets: one octave, and a periodic turbulence sum (other OCTAVES/TURBULENCE code).
FRACTALS = {
    "single": dict(octaves=1),
    "turbulence3-periodic": dict(octaves=3, lacunarity=2.0, gain=0.6, fractal="turbulence",
                                 period=(4, 3, 5), seed=11),
}
#: The ridged sum (RIDGED=1: the runs kernels' private array of previous signals), for one variant of each
#: gradient set (the runs kernels' two chunk-array layouts).
RIDGED = dict(octaves=3, lacunarity=2.0, gain=0.6, fractal="ridged", offset=0.9, ridge_gain=1.7, period=(4, 3, 5))
RIDGED_VARIANTS = ["improved", "original"]

#: The derivative kernels (-D DERIVATIVES=1|2) under a periodic fbm sum (ridged ones: FOUR_D, RIDGED_FIELDS), for one variant of each gradient set.
FIELDS = dict(octaves=3, lacunarity=2.0, gain=0.6, period=(4, 3, 5), seed=11)
FIELD_VARIANTS = ["improved", "original"]

#: The ridged sum's derivatives in 1D-3D (the chain of signals; the runs grids' private array of them).
RIDGED_FIELDS = dict(RIDGED, seed=11)

#: The 4D program (-D WITH_4D=1): a periodic turbulence sum in values, a ridged one in derivatives.
FOUR_D = {
    "turbulence3-periodic": (dict(octaves=3, lacunarity=2.0, gain=0.6, fractal="turbulence", period=(4, 3, 5, 2),
                                  seed=11), 0),
    "ridged2-derivatives": (dict(octaves=2, lacunarity=2.0, gain=0.6, fractal="ridged", offset=0.9, ridge_gain=1.7,
                                 period=(4, 3, 5, 2)), 1),
}

#: Further Noise options each case runs under (e.g. a choice of kernel implementation): one entry each.
NOISE_OPTIONS = {"default": {}, "direct": {"impl": "direct"}}

#: The second 1D grid lies beyond 2**51, where 1D grids are split on the host (per-sample
#: tables and the grid1 kernels) rather than in the kernel (grid1_split).
GRIDS = [((11,), -3.3, 0.37), ((9,), 3.0e15 + 0.5, 1.5), ((5, 6), (1.2, -7.5), (0.41, 0.29)),
         ((3, 4, 5), (0.3, -2.2, 9.1), (0.45, 0.31, 0.52))]


def workloads(dtype: str, octaves: int, derivatives: int = 0) -> list[dict]:
    """Small grids whole, in tiles that do not divide them, in 1-sample tiles, on device; point sets;
    every one at derivative order ``derivatives``."""
    work = value_workloads(dtype, octaves, components=10 if derivatives == 2 else 4 if derivatives else 1)
    return [dict(item, derivatives=derivatives) for item in work]


def value_workloads(dtype: str, octaves: int, components: int) -> list[dict]:
    """:func:`workloads` at one derivative order, whose output has at most ``components`` per sample."""
    itemsize = np.dtype(dtype).itemsize
    output = itemsize * components
    work = []
    for shape, origin, step in GRIDS:
        host_split = len(shape) == 1 and abs(origin) >= 2.0**50
        per_sample = output + (octaves * (8 + itemsize) if host_split else 0)
        for tile_samples in (None, 4, 1):
            work.append(dict(kind="grid", shape=shape, origin=origin, step=step,
                             max_tile_bytes=None if tile_samples is None else tile_samples * per_sample))
    work.append(dict(kind="grid", shape=(2, 3, 4), origin=(0.5, 1.5, -0.25), step=0.7, on_device=True))
    rng = np.random.default_rng(5)
    for dim in (1, 2, 3):
        points = rng.uniform(-40, 40, size=(13, dim)).tolist()
        per_point = output + octaves * dim * (4 + itemsize)
        for chunk in (None, 5):
            work.append(dict(kind="points", points=points, input="float64",
                             max_tile_bytes=None if chunk is None else chunk * per_point))
        # float32 input (its own split kernels), and the host split (the points kernel)
        work.append(dict(kind="points", points=points, input="float32"))
        work.append(dict(kind="points", points=points, input="host"))
        # rows read through strides
        for input_dtype in ("float64", "float32"):
            work.append(dict(kind="points", points=points, input=input_dtype, layout="row step"))
    return work


def workloads_4d(dtype: str, octaves: int, derivatives: int) -> list[dict]:
    """A 4D grid whole, in tiles that do not divide it, in 1-sample tiles, on device; point sets."""
    output = np.dtype(dtype).itemsize * (1 + 4 * (derivatives > 0) + 10 * (derivatives == 2))
    work = [dict(kind="grid", shape=(2, 3, 2, 5), origin=(0.3, -2.2, 9.1, 0.6), step=(0.45, 0.31, 0.52, 0.7),
                 max_tile_bytes=None if tiles is None else tiles * output) for tiles in (None, 4, 1)]
    work.append(dict(kind="grid", shape=(2, 2, 3, 4), origin=(0.5, 1.5, -0.25, 2.0), step=0.7, on_device=True))
    points = np.random.default_rng(6).uniform(-40, 40, size=(13, 4)).tolist()
    for input_dtype in ("float64", "float32", "host"):
        work.append(dict(kind="points", points=points, input=input_dtype))
    work.append(dict(kind="points", points=points, input="float64",
                     max_tile_bytes=5 * (output + octaves * 4 * (4 + np.dtype(dtype).itemsize))))
    return [dict(item, dim=4, derivatives=derivatives) for item in work]


def run_worker(args: list[str], tmp_path: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, **CHECKS)
    env.pop("PYOPENCL_CTX", None)
    return subprocess.run([sys.executable, str(WORKER), *args], capture_output=True, text=True,
                          env=env, cwd=tmp_path, timeout=600)


def oclgrind_reports(stderr: str) -> str:
    """Everything the child wrote on stderr: Oclgrind's reports (Python warnings are silenced there)."""
    return stderr.strip()


@pytest.mark.parametrize("options", list(NOISE_OPTIONS))
@pytest.mark.parametrize("fractal", list(FRACTALS))
@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("variant", pn.ALL_VARIANTS, ids=lambda v: v.name)
def test_kernels_clean_under_oclgrind(queue, variant, dtype, fractal, options, tmp_path):
    check_under_oclgrind(queue, dict(variant=variant.name, dtype=dtype, **FRACTALS[fractal],
                                     **NOISE_OPTIONS[options]), tmp_path)


@pytest.mark.parametrize("options", list(NOISE_OPTIONS))
@pytest.mark.parametrize("dtype", ["float32", "float64"])
@pytest.mark.parametrize("variant", RIDGED_VARIANTS)
def test_ridged_kernels_clean_under_oclgrind(queue, variant, dtype, options, tmp_path):
    check_under_oclgrind(queue, dict(variant=variant, dtype=dtype, **RIDGED, **NOISE_OPTIONS[options]), tmp_path)


@pytest.mark.parametrize("options", list(NOISE_OPTIONS))
@pytest.mark.parametrize("derivatives, dtype", [(1, "float32"), (2, "float64")])  # each order once, each dtype once
@pytest.mark.parametrize("variant", FIELD_VARIANTS)
def test_derivative_kernels_clean_under_oclgrind(queue, variant, dtype, options, derivatives, tmp_path):
    check_under_oclgrind(queue, dict(variant=variant, dtype=dtype, **FIELDS, **NOISE_OPTIONS[options]), tmp_path,
                         derivatives)


@pytest.mark.parametrize("options", list(NOISE_OPTIONS))
def test_ridged_derivative_kernels_clean_under_oclgrind(queue, options, tmp_path):
    check_under_oclgrind(queue, dict(variant="improved", dtype="float64", **RIDGED_FIELDS, **NOISE_OPTIONS[options]),
                         tmp_path, 1)


@pytest.mark.parametrize("options", list(NOISE_OPTIONS))
@pytest.mark.parametrize("case, dtype", [("turbulence3-periodic", "float32"), ("ridged2-derivatives", "float64")])
@pytest.mark.parametrize("variant", FIELD_VARIANTS)
def test_4d_kernels_clean_under_oclgrind(queue, variant, case, dtype, options, tmp_path):
    params, derivatives = FOUR_D[case]
    check_under_oclgrind(queue, dict(variant=variant, dtype=dtype, **params, **NOISE_OPTIONS[options]), tmp_path,
                         derivatives, workloads_4d(dtype, params["octaves"], derivatives))


def check_under_oclgrind(queue, noise_args: dict, tmp_path: Path, derivatives: int = 0, work=None) -> None:
    """Run every workload (default: :func:`workloads`) under Oclgrind for a Noise of ``noise_args`` at
    order ``derivatives``: no report, every kernel of that order's program launched, values within the
    reference's tolerance."""
    if work is None:
        work = workloads(noise_args["dtype"], noise_args.get("octaves", 1), derivatives)
    (tmp_path / "case.json").write_text(json.dumps({"noise": noise_args, "workloads": work}))
    child = run_worker(["case.json", "out.npz"], tmp_path)

    assert child.returncode == 0, child.stderr[-4000:]
    assert oclgrind_reports(child.stderr) == "", f"Oclgrind reported:\n{child.stderr[:4000]}"
    coverage = json.loads(child.stdout.strip().splitlines()[-1])
    missing = set(coverage["program_kernels"]) - set(coverage["launched"])
    assert coverage["program_kernels"] and not missing, f"kernels never run under Oclgrind: {sorted(missing)}"

    noise = pn.Noise(**noise_args, device=queue)  # for its tables and parameters only
    results = np.load(tmp_path / "out.npz")
    for index, item in enumerate(work):
        got = results[f"w{index}"]
        if derivatives:
            check_components(noise, item, got, derivatives)
            continue
        if item["kind"] == "grid":
            expected = reference_grid(noise, item["shape"], item["origin"], item["step"])
            dim = len(item["shape"])
        else:
            coordinates = np.array(item["points"], dtype=np.float32 if item["input"] == "float32" else np.float64)
            expected = reference_points(noise, coordinates.astype(np.float64).tolist())
            dim = len(item["points"][0])
        assert got.dtype == noise.dtype and got.shape == expected.shape
        np.testing.assert_allclose(got, expected, rtol=0, atol=case_tolerance(noise, dim), err_msg=str(item))


def sample_points(item: dict) -> np.ndarray:
    """The (N, d) coordinates of a workload's samples, in the order of its output (grids in C order)."""
    if item["kind"] == "points":
        dtype = np.float32 if item["input"] == "float32" else np.float64
        return np.array(item["points"], dtype=dtype).astype(np.float64)
    shape = item["shape"]
    dim = len(shape)
    origin = [item["origin"]] * dim if np.isscalar(item["origin"]) else list(item["origin"])
    step = [item["step"]] * dim if np.isscalar(item["step"]) else list(item["step"])
    axes = [[reference.grid_coordinate(origin[a], step[a], i) for i in range(shape[dim - 1 - a])] for a in range(dim)]
    mesh = np.meshgrid(*reversed(axes), indexing="ij")  # z, y, x
    return np.stack([m.ravel() for m in reversed(mesh)], axis=1)


def check_components(noise, item: dict, got: np.ndarray, derivatives: int) -> None:
    """A derivative workload's components against the reference's jets (the fields' tolerances)."""
    points = sample_points(item)
    dim = points.shape[1]
    ridge = dict(zip(("offset", "ridge_gain"), noise.ridge)) if noise.ridge is not None else {}
    rows = [reference.fractal_derivatives(list(p), noise.variant, noise.tables, noise.octaves, noise.lacunarity,
                                          noise.gain, noise.fractal, noise.period, order=derivatives, **ridge)
            for p in points.tolist()]
    expected = np.array(rows, dtype=np.float64).T
    assert got.dtype == noise.dtype and got.shape[0] == len(expected), str(item)
    got = got.reshape(len(expected), -1).astype(np.float64)
    limits = derivative_tolerances(noise.dtype, expected, dim, reference.bound(noise.variant, noise.tables, dim))
    limits[0] = case_tolerance(noise, dim)
    errors = np.abs(got - expected).max(axis=1)
    assert np.all(errors <= limits), (str(item), errors.tolist(), limits.tolist())


def case_tolerance(noise, dim: int) -> float:
    """The tolerance of ``noise``'s values in ``dim`` dimensions (ridged: carried through its signals)."""
    if noise.ridge is None:
        return noise_tolerance(noise, dim)
    bound = pn.reference.bound(noise.variant, noise.tables, dim)
    return ridged_tolerance(noise.dtype, bound, *noise.ridge, noise.octaves)


@pytest.mark.parametrize("fault", ["out_of_bounds", "uninitialized", "data_race"])
def test_oclgrind_checks_report_a_faulty_kernel(fault, tmp_path):
    child = run_worker(["--canary", fault], tmp_path)
    expected = {"out_of_bounds": "Invalid write", "uninitialized": "Uninitialized value",
                "data_race": "data race"}[fault]
    assert expected in oclgrind_reports(child.stderr), child.stderr[-2000:]


def test_default_device_is_never_the_simulator(monkeypatch):
    monkeypatch.delenv("PYOPENCL_CTX", raising=False)
    assert any(is_simulator(d) for d in all_devices()), "Oclgrind is part of the test extra: it must be installed"
    chosen, _ = default_device()
    assert not is_simulator(chosen)
    assert not is_simulator(pn.Noise().device)
    assert not is_simulator(resolve_queue("cpu").device)
