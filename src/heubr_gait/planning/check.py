"""The planner's reach and ground check of a batch by the compiled kernel, without (P, N) position arrays.

:func:`failures` gives each candidate's planning error (the first bad reach of a leg, else the first contact
below the ground), the positions evaluated and checked instant by instant in
:func:`heubr_gait.compiled.check_grid.check_grid`; :func:`positions` gives that kernel's positions (the
knots of :func:`heubr_gait.planning.cycle.planned_knots`). Internal: the planner
(:mod:`heubr_gait.planning.cycle`) calls it on its sparse samples and the check grid.
"""

from __future__ import annotations

import math

import numpy as np

from heubr_gait.compiled.check_grid import check_grid, grid_positions
from heubr_gait.exceptions import GroundPenetration, HeubrGaitError, PhaseTooShort, UnreachableStance
from heubr_gait.planning.batch import GROUND_TOLERANCE_M, _BatchPlan, _Positions
from heubr_gait.robots.params import CONTACT_NAMES


def positions(plan: _BatchPlan, s: np.ndarray) -> _Positions:
    """Hip, ankles and contact heights of ``plan`` at cycle times ``s`` (P, N) [s], by the check's kernel."""
    p = plan.kernel_inputs()
    at = grid_positions(p.xs, p.cs, p.ms, p.times, p.geometry, np.ascontiguousarray(s, dtype=float))
    return _Positions((at[..., 0], at[..., 1]), (at[..., 2], at[..., 3]), (at[..., 4], at[..., 5]), at[..., 6:])


def failures(plan: _BatchPlan, s: np.ndarray) -> list[HeubrGaitError | None]:
    """Per candidate, its planning error at cycle times ``s`` (P, N) [s], or None.

    The left leg's reach, then the right's (each at its longest bad reach: :class:`UnreachableStance`, or
    :class:`PhaseTooShort` where the motion is not finite), then the first (instant, contact) below the
    ground (:class:`GroundPenetration`, beyond :data:`GROUND_TOLERANCE_M`).
    """
    r = plan.robot
    s = np.ascontiguousarray(s, dtype=float)
    available = np.array([p.max_leg_extension for p in plan.params]) * r.leg_length
    shortest = abs(r.l_thigh - r.l_shank) + 1e-6
    p = plan.kernel_inputs()
    reach_at, reach, ground_at, ground_z = check_grid(
        p.xs, p.cs, p.ms, p.times, p.geometry, available, shortest, GROUND_TOLERANCE_M, s
    )
    out: list[HeubrGaitError | None] = [None] * plan.size
    for k in np.flatnonzero((reach_at >= 0).any(axis=1) | (ground_at[:, 0] >= 0)):
        for leg, name in enumerate(("left", "right")):
            i = int(reach_at[k, leg])
            if i >= 0:
                L = float(reach[k, leg])
                at = float(s[k, i])
                out[k] = (
                    UnreachableStance(plan.gait, at, name, L, float(available[k]))
                    if math.isfinite(L)
                    else PhaseTooShort(plan.gait, at)
                )
                break
        if out[k] is None:
            i, c = int(ground_at[k, 0]), int(ground_at[k, 1])
            out[k] = GroundPenetration(plan.gait, float(s[k, i]), CONTACT_NAMES[c], float(ground_z[k]))
    return out
