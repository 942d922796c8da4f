"""The planner's reach and ground check of a batch by the compiled kernel, without (P, N) position arrays.

:func:`failures` returns what ``_BatchPlan.failures(s)`` returns (the same errors, to the last printed
digit: the same instant, leg or contact and value), with the positions evaluated and checked instant by
instant in :func:`heubr_gait.compiled.check_grid.check_grid`; :func:`positions` gives that kernel's
positions as ``_BatchPlan.positions`` does (for the tests). Internal: the planner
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
    """``plan.positions(s)`` by the kernel: hip, ankles and contact heights at ``s`` (P, N) [s].

    Equal to numpy's to the last bit where numba's ``cos``/``sin`` are the C library's, as numpy's are on
    the machines this was tested on (the tests allow 1e-12 m).
    """
    p = plan.kernel_inputs()
    at = grid_positions(p.xs, p.cs, p.ms, p.times, p.geometry, np.ascontiguousarray(s, dtype=float))
    return _Positions((at[..., 0], at[..., 1]), (at[..., 2], at[..., 3]), (at[..., 4], at[..., 5]), at[..., 6:])


def failures(plan: _BatchPlan, s: np.ndarray) -> list[HeubrGaitError | None]:
    """Per candidate, the error ``plan.failures(s)`` gives at ``s`` (P, N) [s], or None.

    The precedence is that of ``_BatchPlan.failures``: the left leg's reach, then the right's (each at its
    longest bad reach), then the first (instant, contact) below the ground.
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
