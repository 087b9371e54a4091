"""What a command wrote, and the one line it prints about it at the end."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def human_bytes(count: int) -> str:
    """``count`` bytes as B / KiB / MiB / GiB / TiB with three significant digits."""
    value = float(count)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if value < 1024:
            return f"{value:.0f} {unit}" if unit == "B" else f"{value:.3g} {unit}"
        value /= 1024
    return f"{value:.3g} TiB"


@dataclass
class ValueRange:
    """Running minimum and maximum over the chunks of an output, and how many samples hold each
    (so that the samples a remap clamped to its ends can be counted: :meth:`clamped`)."""

    low: float = math.inf
    high: float = -math.inf
    at_low: int = 0
    at_high: int = 0

    def update(self, values: np.ndarray) -> None:
        if values.size:
            low, high = float(np.min(values)), float(np.max(values))
            self._take(low, int(np.count_nonzero(values == values.dtype.type(low))),
                       high, int(np.count_nonzero(values == values.dtype.type(high))))

    def _take(self, low: float, at_low: int, high: float, at_high: int) -> None:
        if low < self.low:
            self.low, self.at_low = low, at_low
        elif low == self.low:
            self.at_low += at_low
        if high > self.high:
            self.high, self.at_high = high, at_high
        elif high == self.high:
            self.at_high += at_high

    def merge(self, other: "ValueRange") -> None:
        """Widen this range to cover ``other`` too (the range of another part of the same output)."""
        if other.low <= other.high:
            self._take(other.low, other.at_low, other.high, other.at_high)

    def clamped(self, remap) -> int:
        """Samples held at the ends of a clamping remap (``sd``: at or beyond mean ± k sd); 0 for
        no remap or one that does not clamp."""
        if remap is None or not remap.clamps:
            return 0
        return (self.at_low if self.low <= remap.lo else 0) + (self.at_high if self.high >= remap.hi else 0)

    def __str__(self) -> str:
        return "range (empty)" if self.low > self.high else f"range [{self.low:.4f}, {self.high:.4f}]"


@dataclass
class Written:
    """An output format writer's report: what it wrote, bytes on disk, values and sample count."""

    description: str
    nbytes: int
    samples: int
    values: ValueRange | None = field(default_factory=ValueRange)  # None: not tracked (chunked stores)

    def line(self, seconds: float, device: str = "", build_seconds: float | None = None,
             kernel_seconds: float | None = None) -> str:
        """``wrote <what>: <size>, range [lo, hi]; <s> s generating and writing (<rate> Msamples/s), of which
        kernels <k> s (<rate>), after <b> s building the program, on <device>``.

        ``seconds`` is the write's wall time (kernels, transfers, files; on PoCL a kernel's first
        launch also compiles it); ``kernel_seconds`` the device time of its kernels, the speed of
        the noise itself; ``build_seconds`` the time spent before, building the program. The
        parts left out (None) are not printed.
        """
        if self.samples == 0:
            return f"nothing to write: {self.description}"
        values = "" if self.values is None else f", {self.values}"
        parts = [f"{seconds:.2f} s generating and writing ({_rate(self.samples, seconds)})"]
        if kernel_seconds is not None and kernel_seconds > 0:
            parts.append(f"of which kernels {_seconds(kernel_seconds)} ({_rate(self.samples, kernel_seconds)})")
        if build_seconds is not None:
            parts.append(f"after {build_seconds:.2f} s building the program")
        where = f", on {device}" if device else ""
        return f"wrote {self.description}: {human_bytes(self.nbytes)}{values}; {', '.join(parts)}{where}"


def _rate(samples: int, seconds: float) -> str:
    rate = samples / seconds / 1e6 if seconds > 0 else math.inf
    return f"{rate:.1f} Msamples/s"


def _seconds(value: float) -> str:
    """Seconds with three significant digits (kernel times are often milliseconds)."""
    return f"{value:.3g} s"
