"""Mechanical work of the driving joints over one cycle, the cost of transport, and the largest torque step.

Over one cycle ``[0, Tc)`` sampled at ``dt`` (the driving joints only; a
locked toe's torque is a reaction and does no work on the motion it does not
drive):

- ``positive_work_J`` = ``sum max(tau v, 0) dt`` [J];
- ``absolute_work_J`` = ``sum |tau v| dt`` [J] (what actuators without
  regeneration spend);
- ``cost_of_transport`` = ``absolute_work_J / (m g D)``: one cycle advances
  the robot by one step ``D``;
- ``max_torque_step_nm``: the largest change of a driving torque between two
  consecutive samples [N m], the seam to the next cycle included (its first
  sample is this one's with the legs swapped).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from heubr_gait.robots.params import GRAVITY_MPS2, JOINT_NAMES

_SWAP = [JOINT_NAMES.index(j.replace("left_", "tmp_").replace("right_", "left_").replace("tmp_", "right_"))
         for j in JOINT_NAMES]  # fmt: skip


def joint_power_w(result: Any) -> np.ndarray:
    """(N, n_driving) mechanical power ``tau v`` of each driving joint [W]."""
    dyn = result.dynamics
    drive = [i for i, j in enumerate(JOINT_NAMES) if j not in dyn.locked_joints]
    return dyn.tau[:, drive] * result.cycle.v[:, 3:][:, drive]


def energy(result: Any, total_mass_kg: float) -> dict[str, float]:
    """``{"positive_work_J", "absolute_work_J", "cost_of_transport"}`` of one analysed cycle."""
    dt = float(result.cycle.t[1] - result.cycle.t[0])
    power = joint_power_w(result)
    positive = float(np.clip(power, 0.0, None).sum() * dt)
    absolute = float(np.abs(power).sum() * dt)
    D = float(result.case.params.D)
    return {
        "positive_work_J": positive,
        "absolute_work_J": absolute,
        "cost_of_transport": absolute / (total_mass_kg * GRAVITY_MPS2 * D),
    }


def max_torque_step_nm(result: Any) -> float:
    """The largest change of a driving torque between consecutive samples, the seam included [N m]."""
    dyn = result.dynamics
    drive = [i for i, j in enumerate(JOINT_NAMES) if j not in dyn.locked_joints]
    tau = np.vstack([dyn.tau, dyn.tau[:1, _SWAP]])
    return float(np.abs(np.diff(tau[:, drive], axis=0)).max())
