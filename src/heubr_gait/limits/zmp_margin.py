"""ZMP margin: the ZMP stays at least ``min_zmp_margin_m`` [m] inside the support over the whole cycle.

Usage ``1 + (required - least margin) / MARGIN_SCALE_M`` (the deficit in units of 1 cm, to rank it against the
other limits). Read from a limit file's ``min_zmp_margin_m`` (in :data:`ZMP_MARGIN_RANGE`; the URDF has none).
Scaled: the required margin times the scale, so a scale above 1 is the stricter one.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from heubr_gait.limits.base import Motion, MotionLimitKind

if TYPE_CHECKING:
    from heubr_gait.limits.limit_set import Limits

DEFAULT_MIN_ZMP_MARGIN_M = 0.01
MARGIN_SCALE_M = 0.01
"""A ZMP-margin deficit is normalised by this length [m] to rank it against the other limits."""
ZMP_MARGIN_RANGE = (0.0, 0.1)
"""Admissible least ZMP margin of a limit file or ``--min-margin``, ``0 <= margin <= 0.1`` [m]."""


class ZmpMargin(MotionLimitKind):
    """The least ZMP margin of the motion (module docstring)."""

    name = "zmp margin"
    unit = "m"
    file_keys = {"min_zmp_margin_m": "min_zmp_margin_m"}
    scalable = True

    def usage(self, motion: Motion, limits: Limits, joint: str | None) -> float:
        """``1 + (required - least) / MARGIN_SCALE_M``."""
        return 1.0 + (limits.min_zmp_margin_m - motion.least_margin_m) / MARGIN_SCALE_M

    def in_range(self, value: float) -> bool:
        """Whether a limit file's ``value`` [m] is admissible."""
        lo, hi = ZMP_MARGIN_RANGE
        return lo <= value <= hi

    def range_text(self) -> str:
        """The admissible range, in words."""
        lo, hi = ZMP_MARGIN_RANGE
        return f"{lo:g} <= min_zmp_margin_m <= {hi:g} m"

    def scaled(self, limits: Limits, scale: float, joints: tuple[str, ...]) -> dict[str, Any]:
        """The required margin times ``scale``."""
        return {"min_zmp_margin_m": limits.min_zmp_margin_m * scale}

    def is_tighter(self, scale: float) -> bool:
        """A larger required margin is stricter."""
        return scale > 1.0
