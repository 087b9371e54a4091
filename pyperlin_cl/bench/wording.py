"""How the benchmark words a comparison of two speeds, so that a ratio never reads backwards.

A case that takes 0.95 times the time of another is 1.05 times faster, never "0.95× slower".
"""

from __future__ import annotations

#: Ratios this close to 1 (either way) are called the same speed.
SAME_SPEED = 0.005


def relative_speed(time_ratio: float) -> str:
    """``time_ratio`` (this case's time over the other's) as ``"1.25× slower"``, ``"1.05× faster"``
    or ``"the same speed"``; 1/ratio is the speed-up."""
    if not time_ratio > 0:
        raise ValueError(f"time_ratio must be positive, got {time_ratio!r}")
    if abs(time_ratio - 1.0) < SAME_SPEED:
        return "the same speed"
    if time_ratio > 1.0:
        return f"{time_ratio:.2f}× slower"
    return f"{1.0 / time_ratio:.2f}× faster"


def rate_comparison(rate: float, other_rate: float) -> str:
    """:func:`relative_speed` of a case running at ``rate`` against one at ``other_rate`` (both
    samples per second: the time ratio is their inverse ratio)."""
    if not (rate > 0 and other_rate > 0):
        raise ValueError(f"rates must be positive, got {rate!r} and {other_rate!r}")
    return relative_speed(other_rate / rate)
