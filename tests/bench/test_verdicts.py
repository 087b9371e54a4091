"""The bench's statistics on synthetic timings with known ratios and noise (no device needed).

Golden ranks come from published tables: the 95% interval of a median from 10 values is
(x_(2), x_(9)) (e.g. Conover, *Practical Nonparametric Statistics*, 3rd ed., table A3:
binomial, p = 1/2), and the two-sided 5% critical value of the Mann-Whitney U for two
samples of 5 is 2 (the standard table of U critical values), so its interval is bounded by
the 3rd smallest and largest pairwise difference.
"""

from __future__ import annotations

import numpy as np
import pytest

from pyperlin_cl.bench.verdicts import (Verdict, interleaved_until, mann_whitney_rank, median_converged,
                                        median_interval, order_statistic_rank, paired_ratio, ratios_converged,
                                        unpaired_ratio)


def test_order_statistic_rank_matches_the_binomial_table():
    assert order_statistic_rank(10)[0] == 2
    assert order_statistic_rank(10)[1] == pytest.approx(1 - 2 * 11 / 1024)
    assert order_statistic_rank(6)[0] == 1 and order_statistic_rank(6)[1] == pytest.approx(1 - 2 / 64)
    k, coverage = order_statistic_rank(5)     # too few values for 95%: the full range, and what it covers
    assert k == 1 and coverage == pytest.approx(1 - 2 / 32) and coverage < 0.95
    with pytest.raises(ValueError):
        order_statistic_rank(0)


def test_mann_whitney_rank_matches_the_u_table():
    assert mann_whitney_rank(5, 5)[0] == 3                   # critical U 2
    assert mann_whitney_rank(5, 5)[1] == pytest.approx(1 - 2 * 4 / 252)
    assert mann_whitney_rank(10, 10)[0] == 24                # critical U 23
    assert mann_whitney_rank(8, 6)[0] == 9                   # critical U 8


def test_median_interval_of_known_values():
    median, low, high, _ = median_interval([5, 1, 9, 3, 7, 2, 8, 4, 10, 6])
    assert (median, low, high) == (5.5, 2, 9)


def _paired(rng, ratio: float, noise: float, rounds: int):
    """Times of two kernels in interleaved rounds: each round's machine load (a factor up to 2)
    falls on both; each time has its own lognormal noise of ``noise``."""
    load = rng.uniform(1.0, 2.0, rounds)
    other = 0.01 * load * rng.lognormal(0.0, noise, rounds)
    this = ratio * 0.01 * load * rng.lognormal(0.0, noise, rounds)
    return this, other


@pytest.mark.parametrize("ratio", [1.0, 1.21, 0.8])
def test_paired_interval_covers_the_true_ratio(ratio):
    rng = np.random.default_rng(1)
    trials = 400
    verdicts = [paired_ratio(*_paired(rng, ratio, 0.05, 15)) for _ in range(trials)]
    covered = np.mean([v.low <= ratio <= v.high for v in verdicts])
    # at least 95% by construction (15 rounds: 96.5%); 3 binomial spreads of slack
    assert covered >= 0.95 - 3 * np.sqrt(0.05 * 0.95 / trials)


def test_no_difference_and_its_false_rate():
    rng = np.random.default_rng(2)
    verdicts = [paired_ratio(*_paired(rng, 1.0, 0.08, 12)) for _ in range(500)]
    false_rate = np.mean([not v.holds_one for v in verdicts])
    assert false_rate <= 0.05 + 3 * np.sqrt(0.05 * 0.95 / 500)
    assert sum(v.words().startswith("no difference") for v in verdicts) == sum(v.holds_one for v in verdicts)


def test_a_known_slowdown_is_found_and_worded():
    rng = np.random.default_rng(3)
    verdict = paired_ratio(*_paired(rng, 1.21, 0.02, 20))
    assert verdict.low > 1.15 and verdict.high < 1.27 and verdict.low <= 1.21 <= verdict.high
    assert verdict.words().startswith("1.2") and "× slower (" in verdict.words()
    assert verdict.slower_beyond(0.05) and not verdict.slower_beyond(0.5)
    faster = paired_ratio(*_paired(rng, 1 / 1.25, 0.02, 20))
    assert faster.words().startswith("1.2") and "× faster (" in faster.words() and faster.faster_beyond(0.1)


def test_words_from_the_interval():
    assert Verdict(1.21, 1.17, 1.25, 10, 0.98).words() == "1.21× slower (1.17–1.25)"
    assert Verdict(1.01, 0.97, 1.04, 10, 0.98).words() == "no difference (0.97–1.04)"
    assert Verdict(0.8, 0.75, 0.85, 10, 0.98).words() == "1.25× faster (1.18–1.33)"


def test_load_that_falls_on_both_does_not_move_the_paired_ratio():
    """The issue's complaint: the same kernel 0.84x to 1.59x by wall time. Interleaved, the load
    cancels in each round's ratio: same code, no difference."""
    rng = np.random.default_rng(4)
    this, other = _paired(rng, 1.0, 0.01, 10)
    assert max(this) / min(this) > 1.3                        # the load spreads each timing widely
    assert paired_ratio(this, other).holds_one and paired_ratio(this, other).width < 0.05


def test_unpaired_interval_covers_and_finds_a_slowdown():
    rng = np.random.default_rng(5)
    trials = 300
    same = [unpaired_ratio(rng.lognormal(0, 0.05, 8) * 0.01, rng.lognormal(0, 0.05, 8) * 0.01)
            for _ in range(trials)]
    assert np.mean([v.holds_one for v in same]) >= 0.95 - 3 * np.sqrt(0.05 * 0.95 / trials)
    slower = unpaired_ratio(rng.lognormal(0, 0.03, 8) * 0.013, rng.lognormal(0, 0.03, 8) * 0.01)
    assert slower.low <= 1.3 <= slower.high and slower.slower_beyond(0.05)


def test_paired_needs_matching_rounds():
    with pytest.raises(ValueError, match="as many rounds"):
        paired_ratio([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="positive"):
        paired_ratio([1.0, 0.0], [1.0, 1.0])


class FakeClock:
    """A clock that each timer advances by its own duration."""

    def __init__(self) -> None:
        self.now = 0.0

    def timer(self, rng, seconds: float, noise: float):
        def run() -> float:
            took = seconds * rng.lognormal(0.0, noise)
            self.now += took
            return took
        return run


def test_rounds_stop_at_the_precision():
    clock, rng = FakeClock(), np.random.default_rng(6)
    runs = {"a": clock.timer(rng, 0.01, 0.01), "b": clock.timer(rng, 0.012, 0.01)}
    rounds = interleaved_until(runs, ratios_converged([("b", "a")], 0.05), min_rounds=3, budget_s=100,
                               clock=lambda: clock.now)
    assert not rounds.budget_ran_out and 6 <= rounds.count < 30
    assert paired_ratio(rounds.seconds["b"], rounds.seconds["a"]).width <= 0.05


def test_rounds_say_when_the_budget_ran_out_first():
    clock, rng = FakeClock(), np.random.default_rng(7)
    runs = {"a": clock.timer(rng, 0.1, 0.5), "b": clock.timer(rng, 0.1, 0.5)}
    rounds = interleaved_until(runs, ratios_converged([("b", "a")], 0.01), min_rounds=3, budget_s=2.0,
                               clock=lambda: clock.now)
    assert rounds.budget_ran_out and rounds.elapsed_s >= 2.0 and rounds.count >= 3
    single = interleaved_until({"a": clock.timer(rng, 0.1, 0.001)}, median_converged(["a"], 0.05),
                               min_rounds=1, budget_s=10, clock=lambda: clock.now)
    assert not single.budget_ran_out and single.count == 6  # the first count whose interval reaches 95%


def test_ranks_for_many_rounds_are_quick_and_agree_with_the_exact_ones():
    import time
    start = time.perf_counter()
    k, coverage = order_statistic_rank(1000)
    assert 0.95 <= coverage < 0.96 and abs(k - (500 - 1.96 * np.sqrt(1000) / 2)) < 2   # normal: n/2 - z sqrt(n)/2
    big, big_coverage = mann_whitney_rank(300, 300)
    assert 0.95 <= big_coverage < 0.96 and time.perf_counter() - start < 1.0
    # just above the exact limit, the normal rank is within one of the exact one
    exact = mann_whitney_rank.__wrapped__
    import pyperlin_cl.bench.verdicts as verdicts
    limit = verdicts.EXACT_PAIRS
    try:
        verdicts.EXACT_PAIRS = 10**9
        exact_k = exact(60, 50)[0]
    finally:
        verdicts.EXACT_PAIRS = limit
    assert abs(mann_whitney_rank(60, 50)[0] - exact_k) <= 1
