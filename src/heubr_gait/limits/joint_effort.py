"""Joint effort (torque): ``|tau| <= effort`` [N m] at each driving joint.

A locked toe is not counted: its torque is a structural reaction, not a driving torque. Usage
``max |tau| / effort``; read from the URDF's ``<limit effort>`` (``joints.<joint>.effort``); counted in the
check's peak load; scaled: the limit times the scale.
"""

from __future__ import annotations

import numpy as np

from heubr_gait.limits.base import JointFieldKind, Motion


class JointEffort(JointFieldKind):
    """The torque limit of every driving joint (module docstring)."""

    name = "effort"
    unit = "N m"
    peak_load = True
    file_keys = {"effort": "effort_nm"}
    field_name = "effort_nm"

    def peak(self, motion: Motion, joint: str) -> float:
        """``max |tau|`` [N m]."""
        return float(np.max(np.abs(motion.torque(joint))))
