"""Verdicts on speed ratios, worded from their uncertainty: the bench's statistics.

Two timings are compared by the ratio of their times (above 1: the first is slower).

* Measured together (:func:`paired_ratio`): the two run in interleaved rounds, so a busy
  spell of a shared machine falls on both alike; each round gives one ratio, and the verdict
  is the median of the per-round ratios with its distribution-free interval from order
  statistics (:func:`median_interval`: the interval between the k-th smallest and k-th
  largest ratio holds the true median with a probability from the binomial distribution,
  whatever the distribution of the ratios).
* Measured apart (:func:`unpaired_ratio`, this run against a saved one): the ratio is the
  Hodges-Lehmann estimate, the median of all pairwise ratios of a time of one run to a time
  of the other, with the distribution-free interval that the Mann-Whitney statistic gives
  it (exact for two samples that differ by a factor, a shift of their logarithms).

:func:`interleaved_until` repeats rounds until every interval asked for is narrower than a
precision, or a time budget runs out first (which it records). :meth:`Verdict.words` says
"1.21× slower (1.17–1.25)", or "no difference (0.97–1.04)" when the interval holds 1.
"""

from __future__ import annotations

import functools
import math
import statistics
import time
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

#: Coverage asked of every interval.
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Verdict:
    """A time ratio (this over the other: above 1, this is slower) with its interval."""

    ratio: float
    low: float
    high: float
    rounds: int
    coverage: float

    @property
    def width(self) -> float:
        """Relative width of the interval, high / low - 1."""
        return self.high / self.low - 1.0

    @property
    def holds_one(self) -> bool:
        return self.low <= 1.0 <= self.high

    def slower_beyond(self, threshold: float) -> bool:
        """Whether even the interval's low end is slower than ``threshold`` (0.05: 5% slower)."""
        return self.low > 1.0 + threshold

    def faster_beyond(self, threshold: float) -> bool:
        return self.high < 1.0 / (1.0 + threshold)

    def words(self) -> str:
        """"1.21× slower (1.17–1.25)", "1.10× faster (1.05–1.16)" or "no difference (0.97–1.04)"
        (three significant digits: "248× faster (189–392)")."""
        if self.holds_one:
            return f"no difference ({_figure(self.low)}–{_figure(self.high)})"
        if self.low > 1.0:
            return f"{_figure(self.ratio)}× slower ({_figure(self.low)}–{_figure(self.high)})"
        return f"{_figure(1 / self.ratio)}× faster ({_figure(1 / self.high)}–{_figure(1 / self.low)})"

    def as_dict(self) -> dict:
        return {"ratio": self.ratio, "low": self.low, "high": self.high, "rounds": self.rounds,
                "coverage": self.coverage, "words": self.words()}


def _figure(value: float) -> str:
    """A ratio to three significant digits, at least two decimals below 10."""
    return f"{value:.2f}" if value < 10 else f"{value:.1f}" if value < 100 else f"{value:.0f}"


@functools.lru_cache(maxsize=None)
def order_statistic_rank(n: int, confidence: float = CONFIDENCE) -> tuple[int, float]:
    """The rank k (1-based) such that [x_(k), x_(n+1-k)] of n sorted values holds their
    distribution's median with probability ``coverage`` >= ``confidence``, k as large as that
    allows; where no k reaches it (n < 6 at 95%) k = 1, the full range, with its lower coverage.
    The coverage is 1 - 2 P(Binomial(n, 1/2) <= k - 1), summed exactly in integers."""
    if n < 1:
        raise ValueError(f"need at least one value, got {n}")
    total, below, term = 2**n, 1, 1          # below = sum of C(n, i) for i <= k - 1, from k = 1
    best, best_coverage = 1, 1.0 - 2.0 * below / total
    for k in range(2, n // 2 + 1):
        term = term * (n - k + 2) // (k - 1)  # C(n, k - 1)
        coverage = 1.0 - 2.0 * (below + term) / total
        if coverage < confidence:
            break
        below += term
        best, best_coverage = k, coverage
    return best, best_coverage


def median_interval(values: Sequence[float], confidence: float = CONFIDENCE) -> tuple[float, float, float, float]:
    """(median, low, high, coverage) of ``values``: the distribution-free interval of the median."""
    ordered = np.sort(np.asarray(values, dtype=np.float64))
    if ordered.size == 0:
        raise ValueError("need at least one value")
    k, coverage = order_statistic_rank(ordered.size, confidence)
    return float(np.median(ordered)), float(ordered[k - 1]), float(ordered[ordered.size - k]), coverage


def paired_ratio(seconds: Sequence[float], other_seconds: Sequence[float],
                 confidence: float = CONFIDENCE) -> Verdict:
    """The median per-round time ratio of two timings measured in interleaved rounds."""
    a, b = np.asarray(seconds, dtype=np.float64), np.asarray(other_seconds, dtype=np.float64)
    if a.shape != b.shape or a.ndim != 1 or a.size == 0:
        raise ValueError(f"paired timings need as many rounds each, got {a.size} and {b.size}")
    if not (np.all(a > 0) and np.all(b > 0)):
        raise ValueError("timings must be positive")
    ratio, low, high, coverage = median_interval(a / b, confidence)
    return Verdict(ratio, low, high, int(a.size), coverage)


def _mann_whitney_counts(m: int, n: int) -> np.ndarray:
    """Counts of each value 0..m*n of the Mann-Whitney U statistic over all C(m+n, m) orderings
    (the recurrence N(u; m, n) = N(u - n; m - 1, n) + N(u; m, n - 1)), as floats."""
    # table[j][u]: counts for samples of sizes (i, j) with i the current row
    table = [np.zeros(1) + 1.0 for _ in range(n + 1)]  # i = 0: U = 0 once, for every j
    for i in range(1, m + 1):
        row = [np.ones(1)]                              # j = 0: U = 0 once
        for j in range(1, n + 1):
            counts = np.zeros(i * j + 1)
            shifted = table[j]                          # N(u - j; i - 1, j)
            counts[j:j + shifted.size] += shifted
            left = row[j - 1]                           # N(u; i, j - 1)
            counts[:left.size] += left
            row.append(counts)
        table = row
    return table[n]


#: Above this many pairs (m * n) the Mann-Whitney ranks use the normal approximation of U.
EXACT_PAIRS = 2500


@functools.lru_cache(maxsize=None)
def mann_whitney_rank(m: int, n: int, confidence: float = CONFIDENCE) -> tuple[int, float]:
    """The rank k (1-based) of the m*n sorted pairwise differences whose k-th smallest and k-th
    largest bound the shift with ``coverage`` >= ``confidence`` (k = 1 and its coverage where the
    samples are too small to reach it). Exact up to EXACT_PAIRS pairs; beyond, from the normal
    approximation of U (mean mn/2, variance mn(m+n+1)/12, with a continuity correction)."""
    if m * n > EXACT_PAIRS:
        z = statistics.NormalDist().inv_cdf(0.5 + confidence / 2)
        mean, spread = m * n / 2, math.sqrt(m * n * (m + n + 1) / 12)
        k = max(1, int(math.floor(mean - z * spread + 0.5)))

        def covered(rank: int) -> float:
            return 1.0 - 2.0 * statistics.NormalDist(mean, spread).cdf(rank - 1 + 0.5)
        while k > 1 and covered(k) < confidence:
            k -= 1
        return k, covered(k)
    counts = _mann_whitney_counts(m, n)
    cdf = np.cumsum(counts) / counts.sum()
    best = 1
    for k in range(1, m * n // 2 + 1):
        if 1.0 - 2.0 * cdf[k - 1] >= confidence:
            best = k
        else:
            break
    return best, float(1.0 - 2.0 * cdf[best - 1])


def unpaired_ratio(seconds: Sequence[float], other_seconds: Sequence[float],
                   confidence: float = CONFIDENCE) -> Verdict:
    """The time ratio of two timings measured apart (not in the same rounds): Hodges-Lehmann
    on the logarithms, with the Mann-Whitney interval."""
    a, b = np.log(np.asarray(seconds, dtype=np.float64)), np.log(np.asarray(other_seconds, dtype=np.float64))
    if a.size == 0 or b.size == 0:
        raise ValueError("need at least one time on each side")
    differences = np.sort((a[:, None] - b[None, :]).ravel())
    k, coverage = mann_whitney_rank(a.size, b.size, confidence)
    return Verdict(float(np.exp(np.median(differences))), float(np.exp(differences[k - 1])),
                   float(np.exp(differences[differences.size - k])), int(min(a.size, b.size)), coverage)


@dataclass
class Rounds:
    """The seconds of every timer, round by round, and how the rounds stopped."""

    seconds: dict[str, list[float]]
    elapsed_s: float
    budget_ran_out: bool

    @property
    def count(self) -> int:
        return len(next(iter(self.seconds.values()))) if self.seconds else 0


def interleaved_until(runs: dict[str, Callable[[], float]], converged: Callable[[dict[str, list[float]]], bool],
                      min_rounds: int, budget_s: float, max_rounds: int = 1000, warmup: int = 1,
                      clock: Callable[[], float] = time.perf_counter) -> Rounds:
    """Rounds calling every timer of ``runs`` once (each returns its own seconds), in turn and
    in reversed turn on alternate rounds (so that a drift within a round falls on all alike),
    after ``warmup`` rounds; at least ``min_rounds``, then until ``converged(seconds)`` or the
    budget (seconds of wall time from the first timed round) is spent."""
    if min_rounds < 1:
        raise ValueError(f"min_rounds must be at least 1, got {min_rounds}")
    names = list(runs)
    for _ in range(warmup):
        for name in names:
            runs[name]()
    seconds: dict[str, list[float]] = {name: [] for name in names}
    start = clock()
    rounds = 0
    while True:
        for name in (names if rounds % 2 == 0 else reversed(names)):
            seconds[name].append(runs[name]())
        rounds += 1
        if rounds < min_rounds:
            continue
        if converged(seconds):
            return Rounds(seconds, clock() - start, False)
        if clock() - start >= budget_s or rounds >= max_rounds:
            return Rounds(seconds, clock() - start, True)


def ratios_converged(pairs: Sequence[tuple[str, str]], precision: float,
                     confidence: float = CONFIDENCE) -> Callable[[dict[str, list[float]]], bool]:
    """A ``converged`` test for :func:`interleaved_until`: every pair's paired-ratio interval
    reaches ``confidence`` and is narrower than ``precision``."""
    def converged(seconds: dict[str, list[float]]) -> bool:
        for name, other in pairs:
            verdict = paired_ratio(seconds[name], seconds[other], confidence)
            if verdict.coverage < confidence or verdict.width > precision:
                return False
        return True
    return converged


def median_converged(names: Sequence[str], precision: float,
                     confidence: float = CONFIDENCE) -> Callable[[dict[str, list[float]]], bool]:
    """A ``converged`` test: the interval of every named timer's median time is narrower than
    ``precision`` (relative: high / low - 1)."""
    def converged(seconds: dict[str, list[float]]) -> bool:
        for name in names:
            _, low, high, coverage = median_interval(seconds[name], confidence)
            if coverage < confidence or high / low - 1.0 > precision:
                return False
        return True
    return converged
