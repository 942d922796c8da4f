"""Section IV of the paper: run gait cases and tabulate their peaks.

A case is a gait letter and its parameters. :func:`run_case` plans the cycle
(:mod:`heubr_gait.planning.cycle`) and computes its inverse dynamics
(:mod:`heubr_gait.dynamics.inverse`). The paper's comparisons are stated by
:mod:`heubr_gait.analysis.claims`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from heubr_gait.dynamics.distributions import DEFAULT_FORCE_DISTRIBUTION, ForceDistribution
from heubr_gait.dynamics.inverse import DEFAULT_FRICTION, CycleDynamics, cycle_dynamics
from heubr_gait.exceptions import InvalidParameter, value_or_type
from heubr_gait.gaits import ByLetter, letters_or
from heubr_gait.gaits import gait as gait_named
from heubr_gait.gaits.parameters import field_names
from heubr_gait.inputs.arguments import same_robot
from heubr_gait.limits import LimitCheck, Limits, check_limits, check_same_robot
from heubr_gait.planning.cycle import PlannedCycle, contact_points_in_world, plan_cycle, plan_state
from heubr_gait.robots import Robot, as_robot
from heubr_gait.robots import robot as robot_named
from heubr_gait.robots.params import CONTACT_NAMES, JOINT_NAMES

JOINT_SLICE = robot_named().joint_slice
"""Where the joints are in ``q`` and ``v`` (every robot of the family: after the 3 base coordinates)."""

PARAMS_UNUSED_BY_GAIT: ByLetter[tuple[str, ...]] = ByLetter(lambda g: g.motion_unused_fields)
"""The gait parameters a gait's motion does not depend on: the fields a case file refuses for it
(:data:`heubr_gait.gaits.UNUSED_FIELDS`; A keeps both feet flat, B's toe stays locked) and, where the rear foot
stays flat (A), ``alpha_ball`` (the rear foot's ball bar, which a case may still give)."""


def params_used(gait: str) -> tuple[str, ...]:
    """The names of the gait parameters the motion of ``gait`` (``"A"``, ``"B"``, ``"C"``) depends on, in order."""
    unused = gait_named(gait).motion_unused_fields
    return tuple(n for n in field_names() if n not in unused)


@dataclass(frozen=True)
class Case:
    """One gait case: a name, a gait letter and its parameters (a ``GaitParameters``).

    ``role``: the paper's case (``"A_D0.5"``, one of :data:`heubr_gait.analysis.cases.PAPER_CASES`) it stands
    for in the paper's comparisons when its name is another (a case scaled to a robot is named from its own
    step, ``A_D0.32``); None: its name is its role. ``origin``: where its parameters come from, in words
    (``"paper"``, ``"scaled from HEUBR_1's preset"``, ``"searched for g1 (...json)"``), or None.
    """

    name: str
    gait: str
    params: Any
    role: str | None = None
    origin: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidParameter("name", self.name, "must be a case name (a non-empty str)")
        if not isinstance(self.gait, str):
            raise InvalidParameter("gait", self.gait, f"must be a gait letter (a str: {letters_or()})")
        for key in ("role", "origin"):
            if getattr(self, key) is not None and not isinstance(getattr(self, key), str):
                raise InvalidParameter(key, getattr(self, key), "must be a str or None")

    @property
    def paper_case(self) -> str:
        """The paper's case it stands for in the comparisons: :attr:`role`, else its name."""
        return self.role if self.role is not None else self.name


@dataclass(frozen=True)
class CaseResult:
    """A case planned and analysed, on ``robot`` (HEUBR_1 unless told)."""

    case: Case
    cycle: PlannedCycle
    dynamics: CycleDynamics
    robot: Robot = field(default_factory=robot_named)

    def __post_init__(self) -> None:
        for key, kind in (("case", Case), ("cycle", PlannedCycle), ("dynamics", CycleDynamics), ("robot", Robot)):
            value = getattr(self, key)
            if not isinstance(value, kind):
                raise InvalidParameter(
                    key, value_or_type(value), f"must be a {kind.__name__}", fix="pass what hg.run_case returns"
                )
        for key in ("cycle", "dynamics"):
            own = getattr(self, key).robot
            if own != self.robot:
                raise InvalidParameter(
                    key,
                    f"a {key} of {own.name}",
                    f"the result is of {self.robot.name}: a result holds one robot's motion",
                    fix="pass the cycle and dynamics of one run_case",
                )

    @property
    def peak_abs(self) -> dict[str, dict[str, float]]:
        """Peak |angle| [rad], |velocity| [rad/s], |torque| [N m] per joint over the cycle."""
        q = np.abs(self.cycle.q[:, JOINT_SLICE]).max(axis=0)
        v = np.abs(self.cycle.v[:, JOINT_SLICE]).max(axis=0)
        tau = np.abs(self.dynamics.tau).max(axis=0)
        return {
            "angle": dict(zip(JOINT_NAMES, map(float, q), strict=True)),
            "velocity": dict(zip(JOINT_NAMES, map(float, v), strict=True)),
            "torque": dict(zip(JOINT_NAMES, map(float, tau), strict=True)),
        }

    def peak_of_kind(self, quantity: str, kind: str) -> float:
        """Peak of ``quantity`` ('angle', 'velocity', 'torque') over both joints of ``kind`` ('ankle', 'knee')."""
        peaks = self.peak_abs[quantity]
        return max(peaks[f"left_{kind}_joint"], peaks[f"right_{kind}_joint"])

    def limit_violations(self, robot: Robot | None = None) -> list[dict[str, Any]]:
        """Where the cycle leaves the robot's joint limits (its URDF's, or assumed: ``Robot.limits_source``).

        Position for every joint; velocity and effort for the driving joints only
        (a locked toe's torque is a structural reaction, not a driving torque). The records of the one check
        (:attr:`heubr_gait.limits.LimitCheck.violations`) against the robot's joint limits.

        Raises:
            InvalidParameter: ``robot`` is given and is not the case's own.
        """
        robot = same_robot(self.robot, robot, "the case was analysed")
        return list(check_case_result(self, Limits(robot.joint_limits, robot=robot.name)).violations)

    @property
    def double_support(self) -> np.ndarray:
        """(N,) bool mask of the double-support samples."""
        return np.asarray(self.cycle.phase) == "DS"


def check_case_result(result: CaseResult, limits: Limits) -> LimitCheck:
    """:func:`~heubr_gait.limits.check_limits` of a :class:`CaseResult` against its robot's limits.

    Raises:
        InvalidParameter: ``result`` is not a ``CaseResult``, ``limits`` not a :class:`~heubr_gait.limits.Limits`,
            or the limits of another robot than the result's (:func:`~heubr_gait.limits.check_same_robot`).
    """
    if not isinstance(result, CaseResult):
        raise InvalidParameter(
            "result",
            value_or_type(result),
            "must be a heubr_gait.CaseResult",
            fix="pass what hg.run_case(...) returns",
        )
    check_same_robot(limits, result.robot, f"case {result.case.name}")
    cyc, dyn = result.cycle, result.dynamics
    return check_limits(cyc.q, cyc.v, dyn.tau, dyn.margin_m, dyn.valid, tuple(dyn.locked_joints), limits)


def run_case(
    case: Case,
    dt: float | None = None,
    friction: float = DEFAULT_FRICTION,
    robot: Robot | None = None,
    force_split: str | ForceDistribution = DEFAULT_FORCE_DISTRIBUTION,
) -> CaseResult:
    """Plan and analyse one case on ``robot`` (:func:`heubr_gait.robots.robot`; HEUBR_1 by default).

    ``dt`` [s]: ``None`` takes the case's own ``params.dt``.

    Raises:
        InvalidParameter: ``robot`` is not a :class:`~heubr_gait.robots.Robot`; the planner's errors.
    """
    if not isinstance(case, Case):
        raise InvalidParameter(
            "case",
            value_or_type(case),
            "must be a heubr_gait.Case",
            fix='pass hg.Case(name, gait, params), e.g. hg.Case("A_D0.5", "A", hg.PRESETS["A_D0.5"][1])',
        )
    robot = as_robot(robot)
    cycle = plan_cycle(case.gait, case.params, dt=dt, robot=robot)
    dynamics = cycle_dynamics(cycle, friction=friction, force_split=force_split)
    return CaseResult(case=case, cycle=cycle, dynamics=dynamics, robot=robot)


def with_force_split(result: CaseResult, force_split: str | ForceDistribution) -> CaseResult:
    """The same planned cycle, on the same robot, analysed with another force distribution."""
    dyn = cycle_dynamics(result.cycle, friction=result.dynamics.friction, force_split=force_split)
    return CaseResult(case=result.case, cycle=result.cycle, dynamics=dyn, robot=result.robot)


def hip_least_forward_velocity(result: CaseResult) -> dict[str, float]:
    """The hip's least forward velocity over the cycle and when (``{"v_mps", "t_s"}``) [m/s, s].

    Negative means the hip moves backwards (eq. (3) read literally with negative
    ``x_h1, x_h3``, or the periodic spline's overshoot).
    """
    vx = result.cycle.v[:, 0]
    k = int(np.argmin(vx))
    return {"v_mps": float(vx[k]), "t_s": float(result.cycle.t[k])}


def rear_foot_at_knots(result: CaseResult) -> dict[str, dict[str, float]]:
    """The rear (right) foot at ``Th`` and ``Td``: heel height [m], foot pitch [rad], toe joint angle [rad].

    Exact instants (not the nearest sample), from the planner. The foot pitch is
    positive heel up; the toe joint angle is the toe's pitch relative to the
    foot (0 flat; negative when the foot rolls over a flat toe, as in gait C).
    """
    gait, p, geometry = result.case.gait, result.case.params, result.robot
    out = {}
    for label, t in (("Th", p.th), ("Td", p.Td)):
        q = plan_state(gait, p, t, robot=geometry)[0]
        points = contact_points_in_world(gait, p, t, robot=geometry)
        ankle_pitch_world = q[JOINT_SLICE][JOINT_NAMES.index("right_hip_joint")]
        for j in ("right_knee_joint", "right_ankle_joint"):
            ankle_pitch_world += q[JOINT_SLICE][JOINT_NAMES.index(j)]
        out[label] = {
            "t_s": float(t),
            "heel_height_m": float(points[CONTACT_NAMES.index("right_heel"), 1]),
            "foot_pitch_rad": float(ankle_pitch_world + q[2]),
            "toe_joint_rad": float(q[JOINT_SLICE][JOINT_NAMES.index("right_toe_joint")]),
        }
    return out
