"""Fields: value vs value + gradient vs value + gradient + Hessian vs curl noise vs a user's
six-sided central differences through ``grid``, 3D float32, measured side by side.

For each implementation (where it computes derivatives) and octave count, the five ways are
timed in interleaved rounds (a busy spell of a shared machine falls on all alike), kernel-only
(OpenCL profiling events, through ``Noise.record_events()``, into device arrays) and end-to-end
(``grid`` into a reused host array, central differences including the numpy arithmetic). It
prints Msamples/s, the ratios the targets name (curl noise: its one fused launch, kernel-only
into a reused device array), the store-only limit for the gradient's four
components, and the largest error of the central differences against the analytic gradient.

    python benchmarks/bench_fields.py                      # 96^3, 1 and 4 octaves
    python benchmarks/bench_fields.py --size 128 --repeats 7 --device gpu
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import sys

import numpy as np
import pyopencl as cl
import pyopencl.array as cl_array

import pyperlin_cl as pn
from pyperlin_cl.bench.measuring import interleaved, measure_limits, profiling_queue, wall
from pyperlin_cl.engine import GRID_IMPLS

#: the step of the user's central differences, in lattice units
FD_STEP = 1e-2


def kernel_seconds(noises, call) -> float:
    """Seconds of the kernels ``call()`` launches on ``noises`` (profiling events)."""
    with contextlib.ExitStack() as stack:
        lists = [stack.enter_context(n.record_events()) for n in noises]
        call()
    events = [e for events in lists for e in events]
    cl.wait_for_events(events)
    return sum((e.profile.end - e.profile.start) * 1e-9 for e in events)


def central_differences(noise: pn.Noise, shape, origin, step, h: float = FD_STEP, outs=None):
    """What a user writes without derivatives: six shifted grids, (n(p + h e) - n(p - h e)) / 2h
    (``outs``: six arrays to fill, reused from call to call; then only the grids are computed)."""
    gradient = []
    for axis in range(3):
        shift = np.zeros(3)
        shift[axis] = h
        plus, minus = (noise.grid(shape, tuple(np.add(origin, sign * shift)), step,
                                  out=None if outs is None else outs[2 * axis + (sign < 0)]) for sign in (1, -1))
        if outs is None:
            gradient.append((plus - minus) / np.float32(2 * h))
    return gradient


def measure(queue, impl: str, octaves: int, shape, repeats: int) -> dict | None:
    origin, step = (0.173, -2.31, 5.07), (0.0713, 0.0689, 0.0741)
    noise = pn.Noise("improved", octaves=octaves, impl=impl, device=queue)
    try:
        noise.grid((2, 2, 2), derivatives=1)
    except NotImplementedError:
        return None
    curl = pn.CurlNoise("improved", seed=1, octaves=octaves, impl=impl, device=queue)
    device = {k: cl_array.empty(queue, (c, *shape), np.float32) for k, c in ((0, 1), (1, 4), (2, 10))}
    curl_device = cl_array.empty(queue, (3, *shape), np.float32)
    fd_outs = [cl_array.empty(queue, shape, np.float32) for _ in range(6)]
    host = {k: np.empty((c, *shape), np.float32) for k, c in ((0, 1), (1, 4), (2, 10))}
    curl_host = np.empty((3, *shape), np.float32)

    def grid_kernel(k):
        out = device[k][0] if k == 0 else device[k]
        return lambda: kernel_seconds([noise], lambda: noise.grid(shape, origin, step, out=out, derivatives=k))

    def grid_e2e(k):
        out = host[k][0] if k == 0 else host[k]
        return lambda: wall(lambda: noise.grid(shape, origin, step, out=out, derivatives=k))

    runs = {
        "value": (grid_kernel(0), grid_e2e(0)),
        "value+gradient": (grid_kernel(1), grid_e2e(1)),
        "value+gradient+Hessian": (grid_kernel(2), grid_e2e(2)),
        # kernel-only curl: its kernels (one fused launch) into a reused device array
        "curl": (lambda: kernel_seconds(curl.potentials, lambda: curl.grid(shape, origin, step, out=curl_device)),
                 lambda: wall(lambda: curl.grid(shape, origin, step, out=curl_host))),
        "central differences": (lambda: kernel_seconds([noise], lambda: central_differences(noise, shape, origin, step,
                                                                                           outs=fd_outs)),
                                lambda: wall(lambda: central_differences(noise, shape, origin, step))),
    }
    kernel = interleaved({name: pair[0] for name, pair in runs.items()}, repeats)
    e2e = interleaved({name: pair[1] for name, pair in runs.items()}, repeats)
    # accuracy: against the float64 analytic gradient where the device has float64
    exact = None
    if pn.describe(queue.device).fp64:
        exact = pn.Noise("improved", octaves=octaves, impl="direct", dtype="float64", device=queue).grid(
            shape, origin, step, derivatives=1)[1:]
    analytic = noise.grid(shape, origin, step, derivatives=1)[1:]
    fd = np.stack(central_differences(noise, shape, origin, step))
    reference = exact if exact is not None else analytic
    return {"kernel": {k: statistics.median(v) for k, v in kernel.items()},
            "e2e": {k: statistics.median(v) for k, v in e2e.items()},
            "fd_error": float(np.abs(fd - reference).max()),
            "analytic_error": float(np.abs(analytic - reference).max()) if exact is not None else None,
            "gradient_scale": float(np.abs(reference).max())}


def report(impl: str, octaves: int, shape, result: dict, store_gs: float) -> None:
    samples = int(np.prod(shape))
    print(f"\n{impl}, {octaves} octave(s), {'x'.join(map(str, shape))} float32 ({samples / 1e6:.2f} M samples)")
    print(f"  {'':24s} {'kernel Ms/s':>12s} {'x value':>8s} {'e2e Ms/s':>10s} {'x value':>8s}")
    base_k, base_e = result["kernel"]["value"], result["e2e"]["value"]
    for name in result["kernel"]:
        k, e = result["kernel"][name], result["e2e"][name]
        print(f"  {name:24s} {samples / k / 1e6:12.1f} {k / base_k:8.2f} {samples / e / 1e6:10.1f} {e / base_e:8.2f}")
    kern, e2e = result["kernel"], result["e2e"]
    print(f"  targets: value+gradient time / value = {kern['value+gradient'] / base_k:.2f} kernel, "
          f"{e2e['value+gradient'] / base_e:.2f} e2e (target <= 2); curl rate / value rate = "
          f"{base_k / kern['curl']:.2f} kernel, {base_e / e2e['curl']:.2f} e2e (target >= 0.25); central "
          f"differences / analytic gradient = {kern['central differences'] / kern['value+gradient']:.2f} kernel, "
          f"{e2e['central differences'] / e2e['value+gradient']:.2f} e2e (target >= 3)")
    limit = store_gs * 1e3 / 4
    print(f"  store limit for 4 float32 components: {limit:.0f} Ms/s; value+gradient kernel reaches "
          f"{samples / kern['value+gradient'] / 1e6 / limit:.0%} of it")
    analytic = result["analytic_error"]
    print(f"  max |central differences (h = {FD_STEP}) - exact gradient| = {result['fd_error']:.3g}"
          + (f"; analytic float32 gradient: {analytic:.3g}" if analytic is not None else "")
          + f" (gradient scale {result['gradient_scale']:.3g})")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=96, help="grid side (default 96)")
    parser.add_argument("--octaves", type=int, nargs="+", default=[1, 4])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--impl", nargs="+", default=list(GRID_IMPLS), choices=GRID_IMPLS,
                        help="implementations to measure (default: all)")
    parser.add_argument("--device", default=None, help="as Noise(device=...), e.g. 'gpu' or 'pocl'")
    args = parser.parse_args(argv)
    queue = profiling_queue(args.device)
    shape = (args.size,) * 3
    print(f"device: {queue.device.name.strip()} ({queue.device.platform.name.strip()}); "
          f"CPU default impl: {pn.Noise(device=queue).impl}")
    store_gs = measure_limits(queue, "float32", int(np.prod(shape)) * 4, args.repeats)["store_kernel_gs"]
    print(f"store-only kernel: {store_gs:.2f} G float32/s")
    for octaves in args.octaves:
        for impl in args.impl:
            result = measure(queue, impl, octaves, shape, args.repeats)
            if result is None:
                print(f"\n{impl}, {octaves} octave(s): no derivatives in this implementation's kernels yet")
                continue
            report(impl, octaves, shape, result, store_gs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
