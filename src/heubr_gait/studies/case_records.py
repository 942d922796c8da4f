"""report.json's record of one analysed case (:func:`case_record`), the one record every study reads.

compare-gaits writes it (:mod:`heubr_gait.reports.compare`); the robots' comparison
(:mod:`heubr_gait.studies.robot_comparison`) reads the same numbers from it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from heubr_gait.analysis.comparison import CaseResult, hip_least_forward_velocity, params_used, rear_foot_at_knots
from heubr_gait.dynamics.energy import energy, max_torque_step_nm
from heubr_gait.studies.verdicts import StepSearch, at_step_record, case_verdicts


def _params_dict(params: Any) -> dict[str, Any]:
    out = dataclasses.asdict(params)
    if getattr(params, "Th", "missing") is None and hasattr(params, "th"):
        out["Th"] = params.th
    return out


def case_record(result: CaseResult, searches: Mapping[str, StepSearch] | None = None) -> dict[str, Any]:
    """The ``cases[]`` entry of report.json for one case.

    ``searches``: the envelope's search at the step of the cases that fail a verdict, by case name
    (:func:`heubr_gait.studies.verdicts.searches_at_steps`); its ``at_step`` is null when not searched.
    """
    dyn = result.dynamics
    return {
        "name": result.case.name,
        "role": result.case.paper_case,
        "params_origin": result.case.origin,
        "gait": result.case.gait,
        "params": _params_dict(result.case.params),
        "params_used": list(params_used(result.case.gait)),
        "stable": dyn.stable,
        "min_zmp_margin_m": dyn.min_margin_m,
        "t_min_zmp_margin_s": dyn.t_min_margin_s,
        "invalid_split_samples": dyn.n_invalid,
        "samples": len(dyn.t),
        "peak_abs": result.peak_abs,
        "locked_joints": list(dyn.locked_joints),
        "driving_joints": list(dyn.driving_joints),
        "max_zmp_disagreement_m": _zmp_disagreement(result),
        "limit_violations": result.limit_violations(),
        "force_distribution": dyn.force_distribution,
        "energy": energy(result, result.robot.total_mass),
        "max_torque_step_nm": max_torque_step_nm(result),
        "event_order": result.case.params.event_order,
        "paper_event_order": result.case.params.is_paper_order,
        "hip_least_forward_velocity": hip_least_forward_velocity(result),
        "hip_backward_m": hip_backward_m(result),
        "rear_foot_at_knots": rear_foot_at_knots(result),
        "timeseries": f"{result.case.name}/timeseries.csv",
        **case_verdicts(result),
        "at_step": at_step_record(searches, result.case.name),
    }


def hip_backward_m(result: CaseResult) -> float:
    """The hip's largest backward excursion [m]: how far it falls behind the farthest point it reached.

    Over two cycles (the second shifted by ``D``), so a backward motion across the seam counts; 0 when the
    hip never moves backwards.
    """
    x = result.cycle.q[:, 0]
    xx = np.concatenate([x, x + result.case.params.D])
    return float(np.max(np.maximum.accumulate(xx) - xx))


def _zmp_disagreement(result: CaseResult) -> float:
    dyn = result.dynamics
    ok = dyn.valid & np.isfinite(dyn.cop_x)
    return float(np.max(np.abs(dyn.cop_x[ok] - dyn.zmp_x[ok]))) if ok.any() else math.nan
