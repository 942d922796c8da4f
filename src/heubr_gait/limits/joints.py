"""The joints every limit names: the 8 revolute joints of the 9-link family and one joint's limits.

These names sat in :mod:`heubr_gait.robots.params` (and :data:`BASE_NAMES` in :mod:`heubr_gait.robots.model`),
which still give them; they live here because :mod:`heubr_gait.limits` sits below :mod:`heubr_gait.robots`
(``robots.base`` imports the limits for ``Robot.limits``), so the limits may not import the robots' room.
"""

from __future__ import annotations

from dataclasses import dataclass

from heubr_gait.exceptions import InvalidParameter, require_real

SIDES: tuple[str, str] = ("left", "right")
JOINT_KINDS: tuple[str, str, str, str] = ("hip", "knee", "ankle", "toe")
JOINT_NAMES: tuple[str, ...] = tuple(f"{s}_{k}_joint" for s in SIDES for k in JOINT_KINDS)
BASE_NAMES: tuple[str, str, str] = ("base_x", "base_z", "base_pitch")
"""The planar base's coordinates, first in ``q`` and ``v`` (:mod:`heubr_gait.robots.model`)."""
JOINT_SLICE = slice(len(BASE_NAMES), len(BASE_NAMES) + len(JOINT_NAMES))
"""Where the joints are in ``q`` and ``v``: after the planar base (``slice(3, 11)``)."""


@dataclass(frozen=True)
class JointLimit:
    """Limits of one revolute joint.

    Attributes:
        lower_rad: lower position limit [rad].
        upper_rad: upper position limit [rad].
        velocity_radps: velocity limit |v| [rad/s].
        effort_nm: torque limit |tau| [N m].
    """

    lower_rad: float
    upper_rad: float
    velocity_radps: float
    effort_nm: float

    def __post_init__(self) -> None:
        for name in ("lower_rad", "upper_rad", "velocity_radps", "effort_nm"):
            require_real(name, getattr(self, name))
        if not self.lower_rad < self.upper_rad:
            raise InvalidParameter("lower_rad", self.lower_rad, f"must be < upper_rad = {self.upper_rad}")
        for name in ("velocity_radps", "effort_nm"):
            value = getattr(self, name)
            if not value > 0:
                raise InvalidParameter(name, value, "must be > 0")
