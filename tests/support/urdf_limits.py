"""HEUBR_1's URDF limits written again by hand, and the check of a gait against them at a 1 ms step.

The envelope's points are confirmed with this check, independent of the package's limit check: the numbers
are the URDF's (angles [rad], velocities [rad/s], efforts [N m]), typed here, not read through the package.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from heubr_gait.analysis.comparison import Case, run_case
from heubr_gait.robots.params import JOINT_NAMES

URDF_LIMITS = {"hip": (-1.6, 1.6, 6.0, 150.0), "knee": (0.0, 2.5, 6.0, 150.0), "ankle": (-1.0, 1.0, 6.0, 100.0),
               "toe": (-1.2, 1.2, 6.0, 50.0)}  # fmt: skip
"""Joint kind -> (lower [rad], upper [rad], velocity [rad/s], effort [N m]) of robots/heubr1_sagittal.urdf."""


def heubr1_limit(joint: str) -> tuple[float, float, float, float]:
    """HEUBR_1's (lower [rad], upper [rad], velocity [rad/s], effort [N m]) of ``joint``, from :data:`URDF_LIMITS`."""
    return URDF_LIMITS[joint.split("_")[1]]


def peak_load(cyc: Any, dyn: Any, limit: Callable[[str], tuple[float, float, float, float]] = heubr1_limit) -> float:
    """Assert every joint's angle of the cycle ``cyc`` within ``limit(joint)``'s range and, unless the dynamics
    ``dyn`` lock it, its peak speed and torque within the velocity and effort; the largest peak over limit [-]."""
    load = 0.0
    for i, name in enumerate(JOINT_NAMES):
        lower, upper, vel, eff = limit(name)
        q = cyc.q[:, 3 + i]
        assert q.min() >= lower and q.max() <= upper, name
        if name in dyn.locked_joints:
            continue
        v_peak, tau_peak = np.abs(cyc.v[:, 3 + i]).max(), np.abs(dyn.tau[:, i]).max()
        assert v_peak <= vel and tau_peak <= eff, name
        load = max(load, v_peak / vel, tau_peak / eff)
    return float(load)


def within_urdf_limits(gait: str, params) -> float:
    """``params`` run by ``run_case`` at 1 ms and checked against the URDF's numbers; the least ZMP margin [m]."""
    result = run_case(Case(f"{gait}_check", gait, params.replace(dt=1e-3)), dt=1e-3, friction=0.8)
    dyn = result.dynamics
    assert dyn.stable and dyn.valid.all()
    peak_load(result.cycle, dyn)
    assert dyn.min_margin_m >= 0.01
    return float(dyn.min_margin_m)
