"""What a robot can and cannot do in a case: two verdicts, ZMP-stable and within every limit.

- **stable**: the ZMP inside the support, with a valid force split, at every sample
  (:attr:`heubr_gait.dynamics.inverse.CycleDynamics.stable`);
- **within limits**: every joint's position limit and every driving joint's velocity and effort limit (the
  robot's own URDF or assumed: ``Robot.limits_source``; a locked toe's torque is a reaction), and friction:
  a force split inside the friction cone wherever the ZMP is inside the support.

Where a case fails either, :func:`search_at_step` asks the envelope's search
(:func:`heubr_gait.envelope.point.search_feasible`) whether other parameters of the same gait at the same
step ``D`` and cycle time ``Tc`` pass both, with the envelope's ZMP margin, and which limit binds if it finds
none (``docs/outputs.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.analysis.comparison import CaseResult, check_case_result
from heubr_gait.envelope.point import search_feasible
from heubr_gait.limits import DEFAULT_MIN_ZMP_MARGIN_M

if TYPE_CHECKING:
    from heubr_gait.envelope.point import PointResult


def exceeded_limits(result: CaseResult) -> list[dict[str, Any]]:
    """Every limit the case exceeds: ``{"joint", "quantity", "value", "limit", "unit", "source"}`` each.

    The joints' as :meth:`~heubr_gait.analysis.comparison.CaseResult.limit_violations` (``source``: ``"urdf"``
    or ``"assumed"``); friction as ``{"joint": None, "quantity": "friction", "value": <samples with the ZMP in
    the support and no force split inside the friction cone>, "limit": 0, "unit": "samples",
    "friction_coefficient": mu, "source": "run"}``.
    """
    source = result.robot.limits_source
    out = [{**v, "source": source[v["joint"]]} for v in result.limit_violations()]
    dyn = result.dynamics
    short = int(np.count_nonzero(~np.asarray(dyn.valid) & (np.asarray(dyn.margin_m) >= 0.0)))
    if short:
        out.append(
            {
                "joint": None,
                "quantity": "friction",
                "value": short,
                "limit": 0,
                "unit": "samples",
                "friction_coefficient": dyn.friction,
                "source": "run",
            }
        )
    return out


def binding_limit(result: CaseResult) -> str | None:
    """The limit the case violates most (``"right_ankle_joint effort"``, ``"zmp margin"``, ``"friction"``).

    As the envelope names limits (:class:`heubr_gait.limits.LimitCheck`), with a required ZMP
    margin of 0 (the ``stable`` verdict's); None when the case is stable and within every limit.
    """
    limits = result.robot.limits.replace(min_zmp_margin_m=0.0, friction=result.dynamics.friction)
    return check_case_result(result, limits).binding


def case_verdicts(result: CaseResult) -> dict[str, Any]:
    """report.json's verdict fields of one case: ``within_limits``, ``exceeded``, ``binding`` (see above)."""
    exceeded = exceeded_limits(result)
    ok = result.dynamics.stable and not exceeded
    return {"within_limits": not exceeded, "exceeded": exceeded, "binding": None if ok else binding_limit(result)}


@dataclass(frozen=True)
class StepSearch:
    """The envelope's search of a case's gait at its step and cycle time.

    Attributes:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        D: step [m]; Tc: cycle time [s].
        feasible: the search found parameters within every limit, confirmed at 1 ms.
        binding: None when feasible, else the limit that stops the best candidate.
        min_zmp_margin_m: the least ZMP margin of the reported candidate [m] (NaN if none was planned).
        required_zmp_margin_m: the ZMP margin the search asks for [m].
        params: the parameters found (feasible) or the best candidate's, as a dict, or None.
        evaluations: candidates evaluated.
    """

    gait: str
    D: float
    Tc: float
    feasible: bool
    binding: str | None
    min_zmp_margin_m: float
    required_zmp_margin_m: float
    params: dict[str, Any] | None
    evaluations: int

    @classmethod
    def from_point(cls, point: PointResult, required_zmp_margin_m: float) -> StepSearch:
        """From :func:`heubr_gait.envelope.point.search_feasible`'s result."""
        return cls(
            point.gait,
            point.D,
            point.Tc,
            point.feasible,
            point.binding,
            point.min_zmp_margin_m,
            required_zmp_margin_m,
            point.params_dict(),
            point.evaluations,
        )

    def record(self) -> dict[str, Any]:
        """report.json's ``at_step`` record (NaN written as null)."""
        margin = self.min_zmp_margin_m
        return {
            "searched": True,
            "gait": self.gait,
            "D": self.D,
            "Tc": self.Tc,
            "feasible": self.feasible,
            "binding": self.binding,
            "min_zmp_margin_m": margin if math.isfinite(margin) else None,
            "required_zmp_margin_m": self.required_zmp_margin_m,
            "params": self.params,
            "evaluations": self.evaluations,
            "method": "heubr_gait.envelope.point.search_feasible (DEFAULT_SEARCH, the robot's URDF limits)",
        }


def search_at_step(result: CaseResult) -> StepSearch:
    """Whether other parameters of the case's gait, at its ``D`` and ``Tc``, are stable and within every limit.

    The envelope's search with its defaults (the robot's URDF limits, the case's friction coefficient, the
    envelope's ZMP margin :data:`heubr_gait.limits.DEFAULT_MIN_ZMP_MARGIN_M`).
    """
    p, robot = result.case.params, result.robot
    limits = robot.limits.replace(friction=result.dynamics.friction)
    point = search_feasible(result.case.gait, p.D, p.Tc, limits=limits, robot=robot)
    return StepSearch.from_point(point, DEFAULT_MIN_ZMP_MARGIN_M)


def searches_at_steps(
    results: Sequence[CaseResult], progress: Callable[[str], None] | None = None
) -> dict[str, StepSearch]:
    """:func:`search_at_step` of each paper case that is not stable or not within its limits, by case name.

    Only the cases standing for one of the paper's (``Case.role`` set: the paper's, scaled or searched ones),
    so a run searches at most four steps; a case of a ``--cases`` file is not searched.
    """
    out = {}
    for r in results:
        if r.case.role is None or (r.dynamics.stable and not exceeded_limits(r)):
            continue
        if progress is not None:
            progress(f"{r.case.name}: searching gait {r.case.gait} at D = {r.case.params.D:.3g} m within every limit")
        out[r.case.name] = search_at_step(r)
    return out


def at_step_record(searches: Mapping[str, StepSearch] | None, name: str) -> dict[str, Any] | None:
    """report.json's ``at_step`` of case ``name``: its search's record, or None (not searched)."""
    found = (searches or {}).get(name)
    return None if found is None else found.record()
