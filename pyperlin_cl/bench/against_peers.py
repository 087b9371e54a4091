"""Our kernels against the peers, in interleaved rounds: per (dimension, octave count), our
improved float32 case (kernel only and end to end) and every available peer take turns, and
each ratio of times per sample gets its interval (:mod:`.verdicts`).

Peers are timed by wall clock: their thread counts differ from our kernel's (FastNoise2 at 1
and 2 threads, the Python peers at one), so CPU time would compare the work done, not the
speed; interleaving the rounds is what keeps a shared machine's load off the ratio.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..engine import engine_for
from ..noise import Noise
from .cases import Case, grid_spacing
from .grouped import RoundSettings
from .measuring import Timing, kernel_timers, wall
from .peers import peer_timers
from .verdicts import interleaved_until, paired_ratio, ratios_converged


def peer_comparable(case) -> bool:
    """Whether the peers implement ``case`` (a :class:`Case` or its JSON dict): the improved
    variant (their gradient and fade choices), without a period (they have none), fBm (the sum
    they are timed with)."""
    get = (lambda key, default=None: case.get(key, default)) if isinstance(case, dict) else (
        lambda key, default=None: getattr(case, key, default))
    return get("variant") == "improved" and not get("periodic") and get("fractal", "fbm") == "fbm"


def our_reference(cases: list[Case], dim: int, octaves: int, device) -> Case | None:
    """The case the peers of (dim, octaves) are compared with: improved float32 (else float64),
    the device's default implementation where it was selected."""
    default = engine_for("auto", device).name
    candidates = [c for c in cases if c.dim == dim and c.octaves == octaves and peer_comparable(c)]
    candidates.sort(key=lambda c: (c.dtype != "float32", c.impl != default))
    return candidates[0] if candidates else None


def measure_against_peers(cases: list[Case], queue, settings: RoundSettings, fastnoise2: str | None,
                          python_peers: bool = True, progress: Callable[[str], None] = lambda line: None
                          ) -> dict[str, dict]:
    """Per ``"3D 4oct"`` key: every peer's rates, samples and its verdicts against our case."""
    result: dict[str, dict] = {}
    for dim, octaves in sorted({(c.dim, c.octaves) for c in cases if peer_comparable(c)}):
        ours = our_reference(cases, dim, octaves, queue.device)
        peers = peer_timers(dim, octaves, ours.shape, fastnoise2, python_peers)
        key = f"{dim}D {octaves}oct"
        if not peers:
            continue
        noise = Noise(ours.variant, octaves=octaves, dtype=ours.dtype, impl=ours.impl, device=queue)
        origin, step = grid_spacing(ours.shape)
        out = np.empty(ours.shape, noise.dtype)
        runs = {"ours|kernel": kernel_timers(noise, ours.shape, origin, step, cpu=False)["kernel"],
                "ours|reused": lambda: wall(lambda: noise.grid(ours.shape, origin=origin, step=step, out=out))}
        runs.update({name: timer for name, (timer, _) in peers.items()})
        pairs = [(f"ours|{timer}", name) for name in peers for timer in ("kernel", "reused")]
        rounds = interleaved_until(runs, ratios_converged(pairs, settings.precision), settings.min_rounds,
                                   settings.budget_s)
        ours_samples = int(np.prod(ours.shape))
        result[key] = {}
        for name, (_, samples) in peers.items():
            scale = samples / ours_samples                   # times per sample: ours / the peer's
            verdicts = {}
            for timer in ("kernel", "reused"):
                v = paired_ratio(rounds.seconds[f"ours|{timer}"], rounds.seconds[name])
                verdicts[timer] = type(v)(v.ratio * scale, v.low * scale, v.high * scale, v.rounds,
                                          v.coverage).as_dict()
            result[key][name] = {"samples": samples, **Timing(rounds.seconds[name], samples).rates(),
                                 "ours": ours.label, "ours_kernel": verdicts["kernel"],
                                 "ours_e2e": verdicts["reused"], "rounds": rounds.count,
                                 "budget_ran_out": rounds.budget_ran_out}
        progress(f"peers {key}: " + ", ".join(f"{n} {r['median']:.1f} Ms/s" for n, r in result[key].items())
                 + f", {rounds.count} rounds" + (" (budget ran out)" if rounds.budget_ran_out else ""))
    return result
