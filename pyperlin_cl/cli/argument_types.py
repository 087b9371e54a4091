"""argparse types of the options: a number also written as a fraction, and a range ``LO..HI``.

Apart from :mod:`.arguments` (which builds the library's objects from the parsed options), so
that building the parser imports neither numpy nor OpenCL.
"""

from __future__ import annotations

import argparse


def fraction(text: str) -> float:
    """A float, also written as a fraction such as 1/32 (an argparse type)."""
    numerator, slash, denominator = text.partition("/")
    try:
        return float(numerator) / float(denominator) if slash else float(text)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"expected a number or a fraction such as 1/32, got {text!r}") from None


def value_range(text: str) -> tuple[float, float]:
    """``LO..HI`` such as ``0..1`` or ``-1..1`` (an argparse type)."""
    low, dots, high = text.partition("..")
    try:
        if not dots:
            raise ValueError
        return float(low), float(high)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a range LO..HI such as 0..1, got {text!r}") from None
