"""HEUBR_1's physical parameters: the one source of truth for the URDF and every model.

Tables II and III of the paper give lengths, COM positions and masses. What the
paper leaves out is an assumption stated here and in ``docs/model.md``:

- every link is a uniform thin rod about its COM, ``I = m l**2 / 12`` (the foot
  with ``l = 0.20 m``), the rod along the link's long axis;
- the foot is a rigid triangle heel - ankle - ball with both legs ``l_foot`` at
  ``alpha`` above the sole; its COM is directly below the ankle at half the
  ankle height (the paper puts it on bar 1 for the front foot and on bar 7 for
  the rear one, which one physical foot cannot do; we take the mean);
- the trunk's COM is ``l_trunk_com`` above the hip point;
- joint limits (position, velocity, effort) are ours: the paper gives none.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields

from heubr_gait.exceptions import InvalidParameter, require_real, value_or_type
from heubr_gait.limits.joints import JOINT_KINDS, JOINT_NAMES, SIDES, JointLimit

LINK_NAMES: tuple[str, ...] = ("trunk",) + tuple(f"{s}_{p}" for s in SIDES for p in ("thigh", "shank", "foot", "toe"))
CONTACT_NAMES: tuple[str, ...] = tuple(f"{s}_{p}" for s in SIDES for p in ("heel", "ball", "tip"))
GRAVITY_MPS2: float = 9.81


def _default_limits() -> dict[str, JointLimit]:
    # Assumptions (the paper gives none): a hip swings +-1.6 rad, a knee bends
    # forward only, an ankle +-1.0 rad, a toe +-1.2 rad; 6 rad/s for every
    # joint; efforts scaled to a 27 kg robot with 1 m legs.
    kinds = {
        "hip": JointLimit(-1.6, 1.6, 6.0, 150.0),
        "knee": JointLimit(0.0, 2.5, 6.0, 150.0),
        "ankle": JointLimit(-1.0, 1.0, 6.0, 100.0),
        "toe": JointLimit(-1.2, 1.2, 6.0, 50.0),
    }
    return {f"{s}_{k}_joint": kinds[k] for s in SIDES for k in JOINT_KINDS}


@dataclass(frozen=True)
class RobotParameters:
    """Geometry and mass of HEUBR_1 in the sagittal plane (Tables II and III).

    Lengths [m], masses [kg], angles [rad]. Bars as in the paper: 0/8 toe,
    1/7 foot ("thenar"), 2/6 shank, 3/5 thigh, 4 trunk.

    The foot is HEUBR_1's symmetric triangle heel - ankle - ball (``l_foot``,
    ``alpha``) unless ``heel_setback``, ``ball_reach`` and ``sole_depth`` are all
    given: then the ankle is ``heel_setback`` ahead of the heel, ``ball_reach``
    behind the ball and ``sole_depth`` above the sole [m] (a reduced humanoid,
    :mod:`heubr_gait.robots`), and ``alpha`` is the heel bar's angle above the sole.

    The leg is straight down at the nominal pose (knee ``l_thigh`` below the hip, ankle ``l_shank`` below
    the knee) unless ``knee_origin`` (the knee joint's origin in the thigh frame) or ``ankle_origin`` (the
    ankle's in the shank frame) gives the segment's (x, z) vector [m], its length then ``l_thigh`` or
    ``l_shank``; a vector off the vertical turns each joint's angle by a constant
    (:attr:`joint_angle_offsets`).
    """

    l_toe: float = 0.05
    l_toe_com: float = 0.025
    l_foot: float = 0.20
    l_shank: float = 0.50
    l_shank_com: float = 0.25
    l_thigh: float = 0.50
    l_thigh_com: float = 0.25
    l_trunk: float = 0.20
    l_trunk_com: float = 0.20
    m_toe: float = 0.5
    m_foot: float = 1.0
    m_shank: float = 4.0
    m_thigh: float = 5.0
    m_trunk: float = 6.0
    alpha: float = 0.4636
    hip_offset_y: float = 0.1
    joint_limits: dict[str, JointLimit] = field(default_factory=_default_limits)
    heel_setback: float | None = None
    ball_reach: float | None = None
    sole_depth: float | None = None
    knee_origin: tuple[float, float] | None = None
    ankle_origin: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name in ("heel_setback", "ball_reach", "sole_depth"):
                require_real(f.name, getattr(self, f.name), optional=True)
            elif f.name not in ("joint_limits", "knee_origin", "ankle_origin"):
                require_real(f.name, getattr(self, f.name))
        limits = self.joint_limits
        if not isinstance(limits, Mapping) or not all(isinstance(v, JointLimit) for v in limits.values()):
            raise InvalidParameter(
                "joint_limits",
                value_or_type(limits),
                f"must be a dict of {list(JOINT_NAMES)} to JointLimit",
            )
        for name in (
            "l_toe",
            "l_foot",
            "l_shank",
            "l_thigh",
            "l_trunk",
            "m_toe",
            "m_foot",
            "m_shank",
            "m_thigh",
            "m_trunk",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InvalidParameter(name, value, "must be finite and > 0")
        if not 0.0 < self.alpha < math.pi / 2:
            raise InvalidParameter("alpha", self.alpha, "must be in (0, pi/2) rad")
        for name, bar in (("l_toe_com", "l_toe"), ("l_shank_com", "l_shank"), ("l_thigh_com", "l_thigh")):
            value, length = getattr(self, name), getattr(self, bar)
            if not 0.0 <= value <= length:
                raise InvalidParameter(name, value, f"must be in [0, {bar} = {length}] m")
        overrides = (self.heel_setback, self.ball_reach, self.sole_depth)
        if any(x is not None for x in overrides):
            for name in ("heel_setback", "ball_reach", "sole_depth"):
                value = getattr(self, name)
                if value is None or not (math.isfinite(value) and value > 0):
                    raise InvalidParameter(
                        name, value, "must be finite and > 0 when any of heel_setback, ball_reach, sole_depth is given"
                    )
        for name, bar, below in (("knee_origin", "l_thigh", "hip"), ("ankle_origin", "l_shank", "knee")):
            self._check_segment(name, bar, below)
        unknown = set(self.joint_limits) - set(JOINT_NAMES)
        missing = set(JOINT_NAMES) - set(self.joint_limits)
        if unknown or missing:
            raise InvalidParameter(
                "joint_limits",
                sorted(unknown or missing),
                f"keys must be exactly {list(JOINT_NAMES)}",
            )

    def _check_segment(self, name: str, bar: str, below: str) -> None:
        """``name`` is None or an (x, z) pair [m] below ``below`` whose length is ``bar``'s (to 1e-12 m)."""
        vector, length = getattr(self, name), getattr(self, bar)
        if vector is None:
            return
        if (
            not isinstance(vector, tuple)
            or len(vector) != 2
            or not all(isinstance(x, (int, float)) and math.isfinite(x) for x in vector)
        ):
            raise InvalidParameter(name, vector, "must be None or a tuple (x, z) of two finite numbers [m]")
        if not vector[1] < 0.0:
            raise InvalidParameter(name, vector, f"z must be < 0 (the joint below the {below} at the nominal pose)")
        norm = math.hypot(*vector)
        if abs(norm - length) > 1e-12:
            raise InvalidParameter(
                bar, length, f"must equal the length of {name} = {vector}, {norm!r} m", fix=f"pass {bar}={norm!r}"
            )

    # --- derived geometry of the leg (each link frame at its joint, unrotated at the nominal pose)
    @property
    def thigh_vector(self) -> tuple[float, float]:
        """The knee joint's origin (x, z) in the thigh frame [m]: ``knee_origin``, else ``(0, -l_thigh)``."""
        return self.knee_origin if self.knee_origin is not None else (0.0, -self.l_thigh)

    @property
    def shank_vector(self) -> tuple[float, float]:
        """The ankle joint's origin (x, z) in the shank frame [m]: ``ankle_origin``, else ``(0, -l_shank)``."""
        return self.ankle_origin if self.ankle_origin is not None else (0.0, -self.l_shank)

    @property
    def segment_angles(self) -> tuple[float, float]:
        """Angles (thigh, shank) [rad] of :attr:`thigh_vector` and :attr:`shank_vector` from straight down.

        A vector (x, z) of length l is ``R(delta) (0, -l)`` with ``delta = atan2(-x, -z)``, positive turning
        +z towards +x (so a knee behind the hip, x < 0, has delta > 0); 0 (never -0) for a straight leg.
        """
        (xt, zt), (xs, zs) = self.thigh_vector, self.shank_vector
        return (math.atan2(-xt, -zt) + 0.0, math.atan2(-xs, -zs) + 0.0)

    @property
    def joint_angle_offsets(self) -> tuple[float, float, float]:
        """(hip, knee, ankle) [rad]: each URDF joint angle is the planner's minus this constant.

        The planner's leg is two bars, hip-knee and knee-ankle, at absolute pitches ``th_t``, ``th_s`` (a bar
        at pitch th points along ``(-sin th, -cos th)``); the thigh frame's pitch is then ``th_t -
        delta_t`` and the shank's ``th_s - delta_s`` (:attr:`segment_angles`), so hip = ``th_t - delta_t``,
        knee = ``(th_s - th_t) - (delta_s - delta_t)``, ankle = ``(rho - th_s) - (-delta_s)`` for a foot at
        pitch rho. All three are 0 for a straight leg.
        """
        d_t, d_s = self.segment_angles
        return (d_t, (d_s - d_t) + 0.0, -d_s + 0.0)

    # --- derived geometry of the foot (foot frame at the ankle)
    @property
    def ankle_height(self) -> float:
        """Height of the ankle above the sole [m]: ``sole_depth``, else ``l_foot sin(alpha)``."""
        return self.sole_depth if self.sole_depth is not None else self.l_foot * math.sin(self.alpha)

    @property
    def half_sole(self) -> float:
        """Horizontal distance ankle-heel = ankle-ball of the symmetric foot, ``l_foot cos(alpha)`` [m]."""
        return self.l_foot * math.cos(self.alpha)

    @property
    def heel_back(self) -> float:
        """Horizontal distance heel -> ankle [m]: ``heel_setback``, else :attr:`half_sole`."""
        return self.heel_setback if self.heel_setback is not None else self.half_sole

    @property
    def ball_front(self) -> float:
        """Horizontal distance ankle -> ball (the toe joint) [m]: ``ball_reach``, else :attr:`half_sole`."""
        return self.ball_reach if self.ball_reach is not None else self.half_sole

    @property
    def alpha_heel(self) -> float:
        """Angle of the bar ankle-heel above the sole [rad] (``alpha`` for the symmetric foot)."""
        return self.alpha if self.heel_setback is None else math.atan2(self.ankle_height, self.heel_back)

    @property
    def alpha_ball(self) -> float:
        """Angle of the bar ankle-ball above the sole [rad] (``alpha`` for the symmetric foot)."""
        return self.alpha if self.ball_reach is None else math.atan2(self.ankle_height, self.ball_front)

    @property
    def foot_com_in_foot(self) -> tuple[float, float]:
        """Foot COM (x, z) in the foot frame (origin at the ankle) of HEUBR_1's foot [m]."""
        return (0.0, -0.5 * self.ankle_height)

    @property
    def heel_in_foot(self) -> tuple[float, float]:
        """Heel (x, z) in the foot frame [m]."""
        return (-self.heel_back, -self.ankle_height)

    @property
    def ball_in_foot(self) -> tuple[float, float]:
        """Ball, the sole point under the toe joint, (x, z) in the foot frame [m]."""
        return (self.ball_front, -self.ankle_height)

    @property
    def leg_length(self) -> float:
        """Hip-to-ankle length with the knee straight [m]."""
        return self.l_thigh + self.l_shank

    @property
    def total_mass(self) -> float:
        """Total mass [kg]."""
        return self.m_trunk + 2 * (self.m_thigh + self.m_shank + self.m_foot + self.m_toe)

    def rod_inertia(self, mass: float, length: float) -> float:
        """Moment of inertia of a uniform thin rod about its COM, ``m l**2 / 12`` [kg m^2]."""
        return mass * length**2 / 12.0

    @property
    def pitch_inertias(self) -> dict[str, float]:
        """Inertia about y at the COM of each link kind [kg m^2]."""
        return {
            "trunk": self.rod_inertia(self.m_trunk, self.l_trunk),
            "thigh": self.rod_inertia(self.m_thigh, self.l_thigh),
            "shank": self.rod_inertia(self.m_shank, self.l_shank),
            "foot": self.rod_inertia(self.m_foot, self.l_foot),
            "toe": self.rod_inertia(self.m_toe, self.l_toe),
        }


HEUBR1 = RobotParameters()
"""The robot of the paper."""
