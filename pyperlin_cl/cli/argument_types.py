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


def _number_with_pi(text: str) -> float:
    """A number, a fraction, or a multiple of pi: ``6.5``, ``1/2``, ``pi``, ``2pi``, ``-pi/2``, ``2*pi/3``."""
    text = text.strip().replace("π", "pi")
    if "pi" not in text:
        return fraction(text)
    before, _, after = text.partition("pi")
    before = before.strip().rstrip("*").strip()
    coefficient = 1.0 if before in ("", "+") else -1.0 if before == "-" else fraction(before)
    after = after.strip()
    if not after:
        return coefficient * 3.141592653589793
    if not after.startswith("/"):
        raise ValueError(text)
    return coefficient * 3.141592653589793 / float(after[1:])


def domain_interval(text: str) -> tuple[float, float]:
    """``LO..HI`` of a domain axis, each end a number, a fraction or a multiple of pi, such as ``0..2pi``,
    ``-pi..pi`` or ``0..1/2`` (an argparse type)."""
    low, dots, high = text.partition("..")
    try:
        if not dots:
            raise ValueError(text)
        return _number_with_pi(low), _number_with_pi(high)
    except (ValueError, ZeroDivisionError, argparse.ArgumentTypeError):
        raise argparse.ArgumentTypeError(f"expected an interval LO..HI such as 0..2pi, -pi..pi or 0..1, got "
                                         f"{text!r}") from None


def domain_intervals(text: str) -> tuple[tuple[float, float], ...]:
    """One or more comma-separated ``LO..HI`` intervals (:func:`domain_interval`), so that intervals
    starting below zero can follow ``--domain=`` in one argument: ``--domain=-pi..pi,-pi..pi,0..1``."""
    return tuple(domain_interval(part) for part in text.split(","))
