"""Noise variants: the two independent changes of Perlin's 2002 paper, and the named presets.

A :class:`Variant` is one choice of fade curve and one choice of gradient set:

=============  ======================  ===========================================
preset         fade                    gradients
=============  ======================  ===========================================
``original``   ``cubic`` 3t^2 - 2t^3    ``random``: 256 pseudo-random unit vectors
``improved``   ``quintic`` 6t^5-15t^4+10t^3  ``edges``: 12 cube edges padded to 16
=============  ======================  ===========================================

The mixed pairs (``cubic`` + ``edges``, ``quintic`` + ``random``) isolate each change.
"""

from __future__ import annotations

from dataclasses import dataclass

FADES = ("cubic", "quintic")
GRADIENTS = ("random", "edges")


@dataclass(frozen=True)
class Variant:
    """A fade curve (``"cubic"`` or ``"quintic"``) and a gradient set (``"random"`` or ``"edges"``)."""

    fade: str = "quintic"
    gradients: str = "edges"

    def __post_init__(self) -> None:
        if self.fade not in FADES:
            raise ValueError(f"fade must be one of {FADES}, got {self.fade!r}")
        if self.gradients not in GRADIENTS:
            raise ValueError(f"gradients must be one of {GRADIENTS}, got {self.gradients!r}")

    @property
    def name(self) -> str:
        """The preset name when this is a preset, else ``"<fade>+<gradients>"``."""
        for name, preset in PRESETS.items():
            if preset == self:
                return name
        return f"{self.fade}+{self.gradients}"

    @classmethod
    def parse(cls, value: "str | Variant") -> "Variant":
        """A Variant from a preset name, a ``"fade+gradients"`` string, or a Variant."""
        if isinstance(value, Variant):
            return value
        if not isinstance(value, str):
            raise TypeError(f"variant must be a preset name, 'fade+gradients' or a Variant, "
                            f"got {type(value).__name__}")
        if value in PRESETS:
            return PRESETS[value]
        fade, sep, gradients = value.partition("+")
        if sep and fade in FADES and gradients in GRADIENTS:
            return cls(fade, gradients)
        raise ValueError(f"variant must be one of {sorted(PRESETS)} or 'fade+gradients' with fade in "
                         f"{FADES} and gradients in {GRADIENTS}, got {value!r}")


PRESETS: dict[str, Variant] = {
    "original": Variant("cubic", "random"),
    "improved": Variant("quintic", "edges"),
}

#: Every combination, presets first: what tests and benchmarks iterate over.
ALL_VARIANTS: tuple[Variant, ...] = (
    PRESETS["original"], PRESETS["improved"], Variant("quintic", "random"), Variant("cubic", "edges"),
)
