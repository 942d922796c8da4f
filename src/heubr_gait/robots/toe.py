"""The toe we give a humanoid that has none: where the sole is split, how much mass the toe takes, its limits.

The reduction (:mod:`heubr_gait.robots.reduction`) splits a rigid foot's sole at a *ball point* and
hinges the front part as the toe link, by a :class:`ToeSplit`:

- ``ball_fraction``: the ball's distance from the heel over the sole's length (heel 0, front 1);
  default HEUBR_1's proportion, ``1 - l_toe / (sole + l_toe)``;
- ``toe_mass_fraction``: the toe's share of the 3D foot's mass; default (None) its share of the sole's
  length (uniform density). Foot + toe at toe angle 0 is the 3D foot exactly, whatever the split;
- the toe joint's assumed limits: range ``+-toe_range_rad`` [rad] (default HEUBR_1's 1.2), velocity
  ``toe_velocity_radps`` [rad/s] (default the robot's ankle pitch limit), effort ``toe_effort_nm``
  [N m] (default half the robot's ankle pitch effort, as HEUBR_1's 50 of 100 N m).

Every value is checked when the split is made and, for the mass rule, when it meets the foot it
splits (:meth:`ToeSplit.toe_mass`): a toe or foot without positive mass is refused (InvalidParameter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.robots.params import HEUBR1, JointLimit

HEUBR1_TOE_LENGTH_FRACTION: float = HEUBR1.l_toe / (2.0 * HEUBR1.half_sole + HEUBR1.l_toe)
"""HEUBR_1's toe length over its whole sole length, ``l_toe / (sole + l_toe)`` (0.1226)."""
DEFAULT_BALL_FRACTION: float = 1.0 - HEUBR1_TOE_LENGTH_FRACTION
"""The ball's distance from the heel over the sole's length, HEUBR_1's ratio (0.8774)."""
DEFAULT_TOE_RANGE_RAD = 1.2
"""Assumed toe position limit, +-1.2 rad (HEUBR_1's assumption)."""
DEFAULT_TOE_EFFORT_OVER_ANKLE = 0.5
"""Assumed toe effort limit over the robot's own ankle pitch effort limit (HEUBR_1's 50 / 100 N m)."""
MAX_TOE_RANGE_RAD = math.pi
"""A toe turning further than half a turn either way would fold through the foot."""
MAX_TOE_RATE = 1e4
"""Upper bound on an assumed toe velocity [rad/s] or effort [N m]: beyond it a number is a typo."""


def _finite_in(field: str, value: object, low: float, high: float, bound: str, fix: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidParameter(field, value, bound, fix=fix)
    x = float(value)
    if not (low < x < high):
        raise InvalidParameter(field, value, bound, fix=fix)
    return x


@dataclass(frozen=True)
class ToeSplit:
    """How a toeless foot is split into foot and toe (module docstring), checked on construction.

    Attributes:
        ball_fraction: ball point's distance from the heel over the sole length, in (0, 1).
        toe_mass_fraction: toe's share of the foot mass, in (0, 1); None: ``1 - ball_fraction``
            (uniform density along the sole).
        toe_range_rad: toe position limit, the range is ``[-toe_range_rad, +toe_range_rad]`` [rad].
        toe_velocity_radps: toe velocity limit [rad/s]; None: the robot's ankle pitch velocity limit.
        toe_effort_nm: toe effort limit [N m]; None: half the robot's ankle pitch effort limit.

    Raises:
        InvalidParameter: a value outside its range (the message names it, the bound and the fix).
    """

    ball_fraction: float = DEFAULT_BALL_FRACTION
    toe_mass_fraction: float | None = None
    toe_range_rad: float = DEFAULT_TOE_RANGE_RAD
    toe_velocity_radps: float | None = None
    toe_effort_nm: float | None = None

    def __post_init__(self) -> None:
        _finite_in(
            "ball_fraction",
            self.ball_fraction,
            0.0,
            1.0,
            "must be in (0, 1) (0 = heel, 1 = front of the sole)",
            f"give a fraction such as {DEFAULT_BALL_FRACTION:.4f} (HEUBR_1's)",
        )
        if self.toe_mass_fraction is not None:
            self.toe_mass_fraction_checked(self.toe_mass_fraction)
        _finite_in(
            "toe_range_rad",
            self.toe_range_rad,
            0.0,
            MAX_TOE_RANGE_RAD + 1e-12,
            f"must be in (0, {MAX_TOE_RANGE_RAD:.4f}] rad",
            f"give a range such as {DEFAULT_TOE_RANGE_RAD} rad",
        )
        for field in ("toe_velocity_radps", "toe_effort_nm"):
            value = getattr(self, field)
            if value is not None:
                bound = f"must be in (0, {MAX_TOE_RATE:g})"
                _finite_in(field, value, 0.0, MAX_TOE_RATE, bound, "give a positive limit")

    @staticmethod
    def toe_mass_fraction_checked(fraction: object) -> float:
        """``fraction`` as a float if the toe and the foot both keep a positive mass with it.

        Raises:
            InvalidParameter: ``fraction`` <= 0 (the toe's mass would be zero or negative) or >= 1
                (the foot's would be).
        """
        return _finite_in(
            "toe_mass_fraction",
            fraction,
            0.0,
            1.0,
            "must be in (0, 1): the toe takes this share of the foot's mass and both must keep a positive mass",
            "omit it for the uniform-density rule (the toe's share of the sole length)",
        )

    @property
    def toe_length_fraction(self) -> float:
        """The toe's share of the sole length, ``1 - ball_fraction``.

        For the default, HEUBR_1's ratio as computed, so that the committed URDFs do not move by the rounding of
        ``1 - (1 - x)``.
        """
        if self.ball_fraction == DEFAULT_BALL_FRACTION:
            return HEUBR1_TOE_LENGTH_FRACTION
        return 1.0 - self.ball_fraction

    @property
    def mass_fraction(self) -> float:
        """The toe's share of the foot's mass under the rule in force."""
        return self.toe_length_fraction if self.toe_mass_fraction is None else self.toe_mass_fraction

    def toe_mass(self, foot_mass_kg: float) -> float:
        """The toe's mass [kg] taken from a foot of ``foot_mass_kg``.

        Raises:
            InvalidParameter: the rule leaves the toe or the foot without a positive mass.
        """
        m_toe = self.mass_fraction * foot_mass_kg
        if not (0.0 < m_toe < foot_mass_kg):
            raise InvalidParameter(
                "toe mass",
                f"{m_toe:.6g} kg of a {foot_mass_kg:.6g} kg foot",
                "the toe and the rest of the foot must both keep a positive mass",
                fix="choose --toe-mass-fraction in (0, 1) or a ball fraction in (0, 1)",
            )
        return m_toe

    def limit(self, ankle: JointLimit) -> JointLimit:
        """The toe joint's limits, next to the robot's own ankle pitch limits."""
        velocity = ankle.velocity_radps if self.toe_velocity_radps is None else self.toe_velocity_radps
        effort = DEFAULT_TOE_EFFORT_OVER_ANKLE * ankle.effort_nm if self.toe_effort_nm is None else self.toe_effort_nm
        return JointLimit(-self.toe_range_rad, self.toe_range_rad, velocity, effort)

    @property
    def is_default(self) -> bool:
        """Whether this is the split the committed planar URDFs were made with."""
        return self == ToeSplit()

    def record(self) -> dict[str, Any]:
        """The ``toe`` record of ``report.json``'s ``model`` (what was assumed for the toe)."""
        return {
            "ball_fraction": self.ball_fraction,
            "toe_mass_fraction": self.mass_fraction,
            "toe_mass_rule": "uniform density" if self.toe_mass_fraction is None else "given fraction",
            "toe_range_rad": self.toe_range_rad,
            "toe_velocity_radps": self.toe_velocity_radps,
            "toe_effort_nm": self.toe_effort_nm,
        }
