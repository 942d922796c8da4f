"""One candidate's merit: plan it, analyse it, check it against the limits.

:func:`evaluate` runs one candidate through :func:`heubr_gait.comparison.run_case`, the code path of
``compare_gaits`` (the confirmation at 1 ms, the reported verdict). :func:`evaluate_batch` ranks a
whole population of candidates of one gait at once with the batched API
(:func:`heubr_gait.planning.plan_cycles`, :func:`heubr_gait.dynamics.cycle_dynamics_batch`), which
gives the same cycles and torques as ``run_case`` (tested by ``tests/test_batch.py``).

The merit (lower is better): the peak normalised load (max over driving joints of |tau|/effort and
|v|/velocity limit) when every limit holds, so a feasible candidate has merit <= 1;
``1 + 49 V / (1 + V)`` when some limit fails (``V`` the summed violations); ``100 +`` the shortfall
in cm when the cycle cannot be planned (the leg cannot reach, a foot enters the ground).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from heubr_gait.comparison import Case, run_case
from heubr_gait.exceptions import GroundPenetration, UnreachableStance
from heubr_gait.force_distributions import DEFAULT_FORCE_DISTRIBUTION
from heubr_gait.gait_params import GaitParameters
from heubr_gait.limits import LimitCheck, Limits, check_limits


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
    robot: Any = None,
    force_split: str = DEFAULT_FORCE_DISTRIBUTION,
) -> Evaluation:
    """Plan and analyse one candidate by ``run_case`` (the comparison's code path) and rank it."""
    from heubr_gait.limits import check_case_result

    try:
        case = Case(f"{gait}_candidate", gait, params)
        result = run_case(case, dt=dt, friction=limits.friction, robot=robot, force_split=force_split)
    except (UnreachableStance, GroundPenetration) as e:
        return _unplanned(e)
    return _ranked(check_case_result(result, limits))


def evaluate_batch(
    gait: str,
    params_list: Sequence[GaitParameters],
    limits: Limits,
    dt: float,
    robot: Any = None,
    force_split: str = DEFAULT_FORCE_DISTRIBUTION,
) -> list[Evaluation]:
    """Rank many candidates of one gait at once (the batched planner and dynamics), in order.

    A candidate that cannot be planned gets its own ``"reach"`` / ``"ground clearance"`` merit; the
    others are analysed in one :func:`~heubr_gait.dynamics.cycle_dynamics_batch` call.
    """
    from heubr_gait.dynamics import cycle_dynamics_batch
    from heubr_gait.planning import plan_cycles
    from heubr_gait.robots import robot as robot_named

    robot = robot or robot_named()
    out: list[Evaluation | None] = [None] * len(params_list)
    try:
        cycles = plan_cycles(gait, list(params_list), dt=dt, robot=robot.params)
        planned = list(enumerate(cycles))
    except (UnreachableStance, GroundPenetration):  # find which ones, one at a time
        planned = []
        for i, p in enumerate(params_list):
            try:
                planned.append((i, plan_cycles(gait, [p], dt=dt, robot=robot.params)[0]))
            except (UnreachableStance, GroundPenetration) as e:
                out[i] = _unplanned(e)
    if planned:
        dyns = cycle_dynamics_batch(
            [c for _, c in planned], friction=limits.friction, robot=robot.wrapper, force_split=force_split
        )
        for (i, cyc), dyn in zip(planned, dyns, strict=True):
            check = check_limits(cyc.q, cyc.v, dyn.tau, dyn.margin_m, dyn.valid, tuple(dyn.locked_joints), limits)
            out[i] = _ranked(check)
    return [e for e in out if e is not None]
