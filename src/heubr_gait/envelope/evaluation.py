"""One candidate's merit: plan it, analyse it, check it against the limits.

:func:`evaluate` runs one candidate through :func:`heubr_gait.analysis.comparison.run_case`, the code path of
``compare_gaits`` (the confirmation at 1 ms, the reported verdict). :func:`evaluate_batch` ranks a
whole population of candidates of one gait at once with the batched API
(:func:`heubr_gait.planning.cycle.plan_cycles`, :func:`heubr_gait.dynamics.inverse.cycle_dynamics_batch`), which
gives the same cycles and torques as ``run_case`` (tested by ``tests/planning/test_batch.py``).

The merit (lower is better): the peak normalised load (max over driving joints of |tau|/effort and
|v|/velocity limit) when every limit holds, so a feasible candidate has merit <= 1;
``1 + 49 V / (1 + V)`` when some limit fails (``V`` the summed violations); ``100 +`` the shortfall
in cm when the cycle cannot be planned (the leg cannot reach, a foot enters the ground). In
:func:`evaluate_batch` a candidate that already fails a limit that needs no force split (a joint's
position or velocity, the ZMP margin) is ranked on those limits alone, without the split (``detail``
:data:`SCREENED`): infeasible either way, and the split is what costs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.analysis.comparison import Case, check_case_result, run_case
from heubr_gait.dynamics.distributions import DEFAULT_FORCE_DISTRIBUTION
from heubr_gait.dynamics.inverse import cycle_dynamics_batch, sample_terms, zmp_from_base_wrench
from heubr_gait.exceptions import GroundPenetration, UnreachableStance
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.limits import LimitCheck, Limits, check_limits
from heubr_gait.planning.cycle import plan_cycles
from heubr_gait.robots import robot as robot_named
from heubr_gait.robots.params import JOINT_NAMES

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot


@dataclass(frozen=True)
class Evaluation:
    """One candidate evaluated: its merit, and its limit check (None when it could not be planned)."""

    merit: float
    check: LimitCheck | None
    failure: str | None = None
    detail: str = ""

    @property
    def binding(self) -> str | None:
        """The limit that fails: ``"reach"``, ``"ground clearance"``, a limit name, or None."""
        if self.failure is not None:
            return self.failure
        return self.check.binding if self.check is not None else None

    @property
    def feasible(self) -> bool:
        """Planned and within every limit it was checked against."""
        return self.check is not None and self.check.feasible

    @property
    def violated(self) -> tuple[str, ...]:
        """The names of the limits that fail (``"reach"`` or ``"ground clearance"`` when not planned)."""
        if self.check is None:
            return (self.failure or "?",)
        return tuple(k for k, u in self.check.usage.items() if u > 1.0)


def _unplanned(e: Exception) -> Evaluation:
    if isinstance(e, UnreachableStance):
        return Evaluation(100.0 + max(e.required_m - e.available_m, 0.0) / 0.01, None, "reach", str(e))
    assert isinstance(e, GroundPenetration)
    return Evaluation(100.0 + max(-e.z_m, 0.0) / 0.01, None, "ground clearance", str(e))


def _ranked(check: LimitCheck) -> Evaluation:
    violation = sum(max(0.0, u - 1.0) for u in check.usage.values())
    merit = check.peak_load if violation == 0.0 else 1.0 + 49.0 * violation / (1.0 + violation)
    return Evaluation(float(merit), check)


def evaluate(
    gait: str,
    params: GaitParameters,
    limits: Limits,
    dt: float,
    robot: Robot | None = None,
    force_split: str = DEFAULT_FORCE_DISTRIBUTION,
) -> Evaluation:
    """Plan and analyse one candidate by ``run_case`` (the comparison's code path) and rank it."""
    try:
        case = Case(f"{gait}_candidate", gait, params)
        result = run_case(case, dt=dt, friction=limits.friction, robot=robot, force_split=force_split)
    except (UnreachableStance, GroundPenetration) as e:
        return _unplanned(e)
    return _ranked(check_case_result(result, limits))


SCREENED = "screened: effort and friction not evaluated (a position, velocity or the ZMP margin already fails)"
"""The ``detail`` of a candidate the screen rejected before the force split (:func:`evaluate_batch`)."""


def _plan_each(gait: str, params_list: Sequence[GaitParameters], dt: float, robot_params: Any) -> list[Any]:
    """Per candidate its :class:`~heubr_gait.planning.cycle.PlannedCycle` or the planning error that stops it.

    One batched pass (``plan_cycles(..., errors="return")``), the same cycles.
    """
    return list(plan_cycles(gait, list(params_list), dt=dt, robot=robot_params, errors="return"))


def _screen(cycles: Sequence[Any], limits: Limits, robot: Robot) -> list[LimitCheck]:
    """The limits that need no force split, per planned cycle: positions, velocities, the ZMP margin.

    The ZMP comes from the base rows of ``M a + h`` (:func:`heubr_gait.dynamics.inverse.zmp_from_base_wrench`,
    the ZMP ``cycle_dynamics`` reports), so these usages are the full check's; effort (which needs the
    split's torques) is set to 0 and every sample counted as having a split (friction 0). A cycle whose
    screen already fails is infeasible whatever the split gives.
    """
    q = np.concatenate([c.q for c in cycles])
    terms = sample_terms(robot.wrapper, q, np.concatenate([c.v for c in cycles]), np.concatenate([c.a for c in cycles]))
    zmp = zmp_from_base_wrench(q, terms.tau_full)
    out, start = [], 0
    for c in cycles:
        rows = slice(start, start + len(c.t))
        start = rows.stop
        z = zmp[rows]
        margin = np.minimum(z - np.asarray(c.support_min_x), np.asarray(c.support_max_x) - z)
        n = len(c.t)
        tau = np.zeros((n, len(JOINT_NAMES)))
        out.append(check_limits(c.q, c.v, tau, margin, np.ones(n, bool), tuple(c.locked_joints), limits))
    return out


def evaluate_batch(
    gait: str,
    params_list: Sequence[GaitParameters],
    limits: Limits,
    dt: float,
    robot: Robot | None = None,
    force_split: str = DEFAULT_FORCE_DISTRIBUTION,
    screen: bool = True,
) -> list[Evaluation]:
    """Rank many candidates of one gait at once (the batched planner and dynamics), in order.

    A candidate that cannot be planned gets its own ``"reach"`` / ``"ground clearance"`` merit. With
    ``screen`` the limits that need no force split (joint positions and velocities, the ZMP margin,
    :func:`_screen`) are checked first, and a candidate that fails one of them is ranked on those alone
    (``detail`` :data:`SCREENED`; its merit's violation leaves out effort and friction): it is
    infeasible whatever the split, and the split is what costs (a sample without a valid split is
    solved one at a time). The others are analysed in one
    :func:`~heubr_gait.dynamics.inverse.cycle_dynamics_batch` call.
    """
    robot = robot or robot_named()
    out: list[Evaluation | None] = [None] * len(params_list)
    planned = []
    for i, r in enumerate(_plan_each(gait, params_list, dt, robot)):
        if isinstance(r, (UnreachableStance, GroundPenetration)):
            out[i] = _unplanned(r)
        elif isinstance(r, Exception):
            raise r
        else:
            planned.append((i, r))
    if planned and screen:
        checks = _screen([c for _, c in planned], limits, robot)
        kept = []
        for (i, cyc), check in zip(planned, checks, strict=True):
            if check.feasible:
                kept.append((i, cyc))
            else:
                ev = _ranked(check)
                out[i] = Evaluation(ev.merit, check, None, SCREENED)
        planned = kept
    if planned:
        dyns = cycle_dynamics_batch(
            [c for _, c in planned], friction=limits.friction, robot=robot, force_split=force_split
        )
        for (i, cyc), dyn in zip(planned, dyns, strict=True):
            check = check_limits(cyc.q, cyc.v, dyn.tau, dyn.margin_m, dyn.valid, tuple(dyn.locked_joints), limits)
            out[i] = _ranked(check)
    return [e for e in out if e is not None]
