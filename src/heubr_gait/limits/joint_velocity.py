"""Joint velocity: ``|v| <= velocity`` [rad/s] at each driving joint (a locked toe's velocity is zero).

Usage ``max |v| / velocity``; read from the URDF's ``<limit velocity>`` (``joints.<joint>.velocity``); counted
in the check's peak load; scaled: the limit times the scale.
"""

from __future__ import annotations

import numpy as np

from heubr_gait.limits.base import JointFieldKind, Motion


class JointVelocity(JointFieldKind):
    """The velocity limit of every driving joint (module docstring)."""

    name = "velocity"
    unit = "rad/s"
    peak_load = True
    file_keys = {"velocity": "velocity_radps"}
    field_name = "velocity_radps"

    def peak(self, motion: Motion, joint: str) -> float:
        """``max |v|`` [rad/s]."""
        return float(np.max(np.abs(motion.velocity(joint))))
