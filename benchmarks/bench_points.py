"""Noise.at() on random points, blocked and one-point-per-work-item kernels side by side in one run, with the direct grid
kernel and the peers.

Points uniform in [-100, 100)^d, improved noise, float32 output, float32 and float64 inputs
(C-ordered (N, d)). Per (dimension, octaves), in interleaved rounds (each round calls every
case once, so a busy spell of a shared machine falls on all of them alike):

- ``at()``: the package's default (on CPUs a block of points per work-item, in a loop the
  compiler vectorises: kernels/points_split.cl), end to end (host points in, host values out,
  into a reused array) and kernel-only (the launch's event);
- ``at() 1 point/item``: the same kernels built with one point per work-item (what GPUs run;
  PoCL's own loop over work-items then decides whether to vectorise), the same two ways;
- ``direct grid``: the ``direct`` grid kernel over a grid of as many samples (kernel-only);
- ``pyfastnoiselite``: ``gen_from_coords`` on 2^20 of the points (one thread), if installed;
- ``FastNoise2``: ``GenPositionArray3D/2D`` on the same float32 points, split over the
  machine's cores (``--fastnoise2 PATH/libFastNoise.so``; one octave or its FBm node).

Printed: each case's median rate in Ms/s (and the range over rounds), and the median over
rounds of each case's ratio to the direct grid kernel of the same round.

    python benchmarks/bench_points.py                       # 2^24 points, 3D, 1 and 4 octaves
    python benchmarks/bench_points.py --points 4194304 --dims 1 2 3 --rounds 5
    python benchmarks/bench_points.py --fastnoise2 ../shared/peers/fastnoise2/libFastNoise.so
    python benchmarks/bench_points.py --particles 1000000 10 --dims --rounds 3   # a particle loop only
    python benchmarks/bench_points.py --curl-particles 1000000 20 --dims --rounds 3   # the README's curl loop
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import pyperlin_cl.engine.base as engine_base
from pyperlin_cl import Noise
from pyperlin_cl.bench.measuring import profiling_queue
from pyperlin_cl.bench.peers import FastNoise2, fastnoiselite_perlin
from pyperlin_cl.bench.points import grid_shape

PYFASTNOISELITE_POINTS = 1 << 20


def kernel_seconds(noise: Noise, call) -> float:
    with noise.record_events() as events:
        call()
    noise.queue.finish()
    return sum(e.profile.end - e.profile.start for e in events) * 1e-9


def wall_seconds(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def at_cases(noise: Noise, points: np.ndarray, out: np.ndarray):
    """(end-to-end, kernel-only) timers of ``noise.at(points, out=out)``."""
    def call():
        noise.at(points, out=out)
    return (lambda: wall_seconds(call)), (lambda: kernel_seconds(noise, call))


def noise_per_point(*args, **kwargs) -> Noise:
    """A ``Noise`` whose point kernels take one point per work-item, whatever the device."""
    saved = engine_base.points_block
    engine_base.points_block = lambda device: 1
    try:
        return Noise(*args, **kwargs)
    finally:
        engine_base.points_block = saved


def grid_case(queue, dim: int, octaves: int, samples: int):
    noise = Noise("improved", octaves=octaves, impl="direct", device=queue)
    shape = grid_shape(dim, samples)
    step = tuple(32.0 / (n - 1) for n in shape)
    out = noise.grid(shape, 0.0, step, on_device=True)
    return int(np.prod(shape)), lambda: kernel_seconds(noise, lambda: noise.grid(shape, 0.0, step, out=out))


def measure(queue, dim: int, octaves: int, count: int, rounds: int, fastnoise2: str | None) -> None:
    rng = np.random.default_rng(0)
    points64 = rng.uniform(-100.0, 100.0, size=(count, dim))
    inputs = {"f32": points64.astype(np.float32), "f64": points64}
    noise = Noise("improved", octaves=octaves, device=queue)
    per_point = noise_per_point("improved", octaves=octaves, device=queue)
    out = np.empty(count, np.float32)
    cases: dict[str, tuple[int, object]] = {}
    grid_samples, grid_run = grid_case(queue, dim, octaves, count)
    cases["direct grid kernel"] = (grid_samples, grid_run)
    for name, points in inputs.items():
        for label, field in (("at()", noise), ("at() 1 point/item", per_point)):
            e2e, kernel = at_cases(field, points, out)
            cases[f"{label} {name}"] = (count, e2e)
            cases[f"{label} {name} kernel"] = (count, kernel)
    generator = fastnoiselite_perlin(octaves) if dim > 1 else None
    if generator is not None:
        coords = np.ascontiguousarray(points64[:PYFASTNOISELITE_POINTS].T.astype(np.float32))
        cases["pyfastnoiselite gen_from_coords (1 thread)"] = (
            coords.shape[1], lambda: wall_seconds(lambda: generator.gen_from_coords(coords)))
    if fastnoise2 and dim > 1:
        peer = FastNoise2(fastnoise2, octaves)
        call = peer.points_call(inputs["f32"])
        cases[f"FastNoise2 points ({peer.threads} threads)"] = (count, lambda: wall_seconds(call))
    for _, run in cases.values():  # warm-up: builds, first launches, page faults
        run()
    rates: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(rounds):
        for name, (samples, run) in cases.items():
            rates[name].append(samples / run() / 1e6)
    grid = rates["direct grid kernel"]
    print(f"\n{dim}D, {octaves} octave(s), {count} points, impl {noise.impl}, {rounds} interleaved rounds "
          f"({queue.device.name.strip()})")
    print(f"{'case':46s} {'median Ms/s':>12s} {'range':>15s} {'/ direct grid':>14s}")
    for name, values in rates.items():
        ratio = statistics.median(v / g for v, g in zip(values, grid))
        print(f"{name:46s} {statistics.median(values):12.1f} {min(values):7.1f}-{max(values):<7.1f} {ratio:13.2f}x")


def measure_particles(queue, count: int, steps: int, rounds: int) -> None:
    """The README's particle loop (3 fields of 3 octaves, positions (3, N) float32 on the device,
    read as the (N, 3) transposed view), ``steps`` steps a round, blocked and one point per work-item in turn."""
    import pyopencl.array as cl_array

    fields = {"blocks": [Noise("improved", seed=s, octaves=3, device=queue) for s in (1, 2, 3)],
              "1 point/item": [noise_per_point("improved", seed=s, octaves=3, device=queue) for s in (1, 2, 3)]}
    start = np.random.default_rng(0).uniform(-5, 5, (3, count)).astype(np.float32)

    def run(kind: str) -> float:
        positions = cl_array.to_device(queue, start)
        velocity = cl_array.empty_like(positions)
        queue.finish()
        began = time.perf_counter()
        for _ in range(steps):
            for axis, field in enumerate(fields[kind]):
                field.at(positions.T, out=velocity[axis])
            velocity *= np.float32(0.05)
            positions += velocity
        queue.finish()
        return time.perf_counter() - began
    cases = {kind: (lambda kind=kind: run(kind)) for kind in fields}
    for case in cases.values():
        case()
    seconds: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(rounds):
        for name, case in cases.items():
            seconds[name].append(case())
    print(f"\nparticles: {count} x {steps} steps x 3 fields of 3 octaves on the device, {rounds} interleaved rounds")
    for name, values in seconds.items():
        median = statistics.median(values)
        print(f"{name:10s} {median:7.2f} s  ({3 * count * steps / median / 1e6:.1f} M evaluations/s)")


def measure_curl_particles(queue, count: int, steps: int, rounds: int) -> None:
    """The README's curl-noise loop: particles (x, y, z, t) as rows of a (4, N) float32 device
    array, the 3D velocity of CurlNoise(octaves=3) at the (N, 4) transposed view, time as w
    (one launch a step: the curl at 4D points), Euler steps, ``steps`` a round."""
    import pyopencl.array as cl_array

    from pyperlin_cl import CurlNoise

    curl = CurlNoise("improved", seed=3, octaves=3, device=queue)
    dt = np.float32(0.02)
    start = np.random.default_rng(0).uniform(-5, 5, (4, count)).astype(np.float32)
    start[3] = 0

    def run() -> tuple[float, float]:
        particles = cl_array.to_device(queue, start)
        velocity = cl_array.empty(queue, (3, count), np.float32)
        queue.finish()
        began, in_curl = time.perf_counter(), 0.0
        for step in range(steps):
            t0 = time.perf_counter()
            curl.at(particles.T, out=velocity)
            queue.finish()
            in_curl += time.perf_counter() - t0
            particles[:3] += dt * velocity
            particles[3].fill(np.float32((step + 1) * dt))
        queue.finish()
        return time.perf_counter() - began, in_curl
    run()
    results = [run() for _ in range(rounds)]
    total = statistics.median(r[0] for r in results)
    in_curl = statistics.median(r[1] for r in results)
    print(f"\ncurl particles: {count} x {steps} steps, 4D curl of 3 octaves (fused: {curl.fused}), {rounds} rounds")
    print(f"  {total:.2f} s, {total / steps * 1e3:.1f} ms a step, of which CurlNoise.at {in_curl / steps * 1e3:.1f} ms "
          f"({count * steps / in_curl / 1e6:.1f} M velocities/s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=1 << 24)
    parser.add_argument("--dims", type=int, nargs="*", default=[3])
    parser.add_argument("--octaves", type=int, nargs="+", default=[1, 4])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--fastnoise2", metavar="PATH", help="FastNoise2's libFastNoise.so (speed only)")
    parser.add_argument("--particles", type=int, nargs=2, metavar=("N", "STEPS"),
                        help="also time a particle loop through three Noise fields: N particles, STEPS steps a round")
    parser.add_argument("--curl-particles", type=int, nargs=2, metavar=("N", "STEPS"),
                        help="also time the README's curl-noise particle loop: N particles, STEPS steps a round")
    args = parser.parse_args()
    queue = profiling_queue(None)
    if args.particles:
        measure_particles(queue, *args.particles, args.rounds)
    if args.curl_particles:
        measure_curl_particles(queue, *args.curl_particles, args.rounds)
    for dim in args.dims:
        for octaves in args.octaves:
            measure(queue, dim, octaves, args.points, args.rounds, args.fastnoise2)


if __name__ == "__main__":
    main()
