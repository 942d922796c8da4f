"""Friction: at every sample some split of the contact forces lies inside the friction cone of ``friction``.

Usage ``1 +`` the fraction of samples with no such split, or 0 when every sample has one; a sample whose ZMP is
outside the support also has none, and counts under the ZMP margin only. Read from a limit file's ``friction``
(in :data:`FRICTION_RANGE`; the URDF has none). Scaled: the coefficient times the scale.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.limits.base import Motion, MotionLimitKind

if TYPE_CHECKING:
    from heubr_gait.limits.limit_set import Limits

DEFAULT_FRICTION = 0.8
FRICTION_RANGE = (0.0, 10.0)
"""Admissible Coulomb friction coefficient, ``0 < mu <= 10``."""


class Friction(MotionLimitKind):
    """The friction cone of the force split (module docstring)."""

    name = "friction"
    unit = ""
    file_keys = {"friction": "friction"}
    scalable = True

    def usage(self, motion: Motion, limits: Limits, joint: str | None) -> float:
        """``1 + n_bad / N`` when some sample inside the support has no valid split, else 0."""
        outside = motion.margin_m < 0.0
        n_bad = int(np.count_nonzero(~motion.valid & ~outside))
        return 1.0 + n_bad / len(motion.valid) if n_bad else 0.0

    def in_range(self, value: float) -> bool:
        """Whether a limit file's ``value`` is admissible."""
        lo, hi = FRICTION_RANGE
        return lo < value <= hi

    def range_text(self) -> str:
        """The admissible range, in words."""
        lo, hi = FRICTION_RANGE
        return f"{lo:g} < friction <= {hi:g}"

    def scaled(self, limits: Limits, scale: float, joints: tuple[str, ...]) -> dict[str, Any]:
        """The coefficient times ``scale``."""
        return {"friction": limits.friction * scale}
