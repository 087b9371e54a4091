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
    """Running minimum and maximum over the chunks of an output."""

    low: float = math.inf
    high: float = -math.inf

    def update(self, values: np.ndarray) -> None:
        if values.size:
            self.low = min(self.low, float(np.min(values)))
            self.high = max(self.high, float(np.max(values)))

    def merge(self, other: "ValueRange") -> None:
        """Widen this range to cover ``other`` too (the range of another part of the same output)."""
        self.low, self.high = min(self.low, other.low), max(self.high, other.high)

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
