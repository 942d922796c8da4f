"""Joint position: each joint stays within its range ``lower <= q <= upper`` [rad], a locked toe too.

Usage: the largest distance from the middle of the range over half the range, ``max |q - mid| / half``.
Read from the URDF's ``<limit lower upper>`` (a limit file's ``joints.<joint>.lower`` / ``upper``).
Scaled: the range about its middle.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.limits.base import LimitKind, Motion

if TYPE_CHECKING:
    from heubr_gait.limits.limit_set import Limits


class JointPosition(LimitKind):
    """The position range of every joint (module docstring)."""

    name = "position"
    unit = "rad"
    locked_toe = True
    file_keys = {"lower": "lower_rad", "upper": "upper_rad"}
    scalable = True

    def usage(self, motion: Motion, limits: Limits, joint: str | None) -> float:
        """``max |q - mid| / half`` over the motion."""
        assert joint is not None
        lim = limits.joints[joint]
        mid, half = 0.5 * (lim.upper_rad + lim.lower_rad), 0.5 * (lim.upper_rad - lim.lower_rad)
        return float(np.max(np.abs(motion.position(joint) - mid)) / half)

    def violations(self, motion: Motion, limits: Limits, joint: str | None) -> list[dict[str, Any]]:
        """A record for the least position below ``lower`` and one for the largest above ``upper``."""
        assert joint is not None
        lim = limits.joints[joint]
        q = motion.position(joint)
        lo, hi = float(q.min()), float(q.max())
        out: list[dict[str, Any]] = []
        if lo < lim.lower_rad:
            out.append({"joint": joint, "quantity": self.name, "value": lo, "limit": lim.lower_rad, "unit": self.unit})
        if hi > lim.upper_rad:
            out.append({"joint": joint, "quantity": self.name, "value": hi, "limit": lim.upper_rad, "unit": self.unit})
        return out

    def scaled(self, limits: Limits, scale: float, joints: tuple[str, ...]) -> dict[str, Any]:
        """The range of ``joints`` scaled by ``scale`` about its middle."""
        out = dict(limits.joints)
        for j in joints:
            lim = out[j]
            mid, half = 0.5 * (lim.upper_rad + lim.lower_rad), 0.5 * (lim.upper_rad - lim.lower_rad)
            out[j] = dataclasses.replace(lim, lower_rad=mid - half * scale, upper_rad=mid + half * scale)
        return {"joints": out}
