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

    def __str__(self) -> str:
        return "range (empty)" if self.low > self.high else f"range [{self.low:.4f}, {self.high:.4f}]"


@dataclass
class Written:
    """An output format writer's report: what it wrote, bytes on disk, values and sample count."""

    description: str
    nbytes: int
    samples: int
    values: ValueRange | None = field(default_factory=ValueRange)  # None: not tracked (chunked stores)

    def line(self, seconds: float, device: str = "") -> str:
        """``wrote <what>: <size>, range [lo, hi], <s> s (<rate> Msamples/s) on <device>``."""
        if self.samples == 0:
            return f"nothing to write: {self.description}"
        where = f" on {device}" if device else ""
        rate = self.samples / seconds / 1e6 if seconds > 0 else math.inf
        values = "" if self.values is None else f", {self.values}"
        return (f"wrote {self.description}: {human_bytes(self.nbytes)}{values}, "
                f"{seconds:.2f} s ({rate:.1f} Msamples/s){where}")
