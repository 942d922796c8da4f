"""Section IV of the paper: run gait cases, tabulate peaks and check the paper's comparisons.

A case is a gait letter and its parameters. :func:`run_case` plans the cycle
(:mod:`heubr_gait.planning`) and computes its inverse dynamics
(:mod:`heubr_gait.dynamics`). :func:`evaluate_claims` states each comparison the
paper makes with our numbers and whether it holds.

Definitions used in the claims (over one cycle [0, Tc), both legs; one cycle
covers a whole stride of one leg because the legs swap at Tc):

- peak |angle|, |velocity|, |torque| of a joint kind (ankle, knee): the maximum
  over the two sides of the maximum over the cycle;
- "rear supporting leg" (gait B vs C): the right leg during double support
  [0, Td), when it trails;
- "smoother" rear-ankle velocity: smaller total variation of the right ankle's
  angular velocity over double support, ``sum |v[k+1] - v[k]|`` [rad/s]; the peak
  |angular acceleration| [rad/s^2] is reported beside it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from heubr_gait.dynamics import DEFAULT_FRICTION, CycleDynamics, cycle_dynamics
from heubr_gait.model import load
from heubr_gait.params import HEUBR1, JOINT_NAMES, RobotParameters
from heubr_gait.planning import PlannedCycle, plan_cycle

JOINT_SLICE = slice(3, 11)


@dataclass(frozen=True)
class Case:
    """One gait case: a name, a gait letter and its parameters (a ``GaitParameters``)."""

    name: str
    gait: str
    params: Any


@dataclass(frozen=True)
class CaseResult:
    """A case planned and analysed."""

    case: Case
    cycle: PlannedCycle
    dynamics: CycleDynamics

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

    def limit_violations(self, robot: RobotParameters = HEUBR1) -> list[dict[str, Any]]:
        """Where the cycle leaves the URDF's joint limits (our assumptions, ``docs/model.md``).

        Position for every joint; velocity and effort for the driving joints only
        (a locked toe's torque is a structural reaction, not a driving torque).
        """
        out: list[dict[str, Any]] = []
        q, v, tau = self.cycle.q[:, JOINT_SLICE], self.cycle.v[:, JOINT_SLICE], self.dynamics.tau
        for i, joint in enumerate(JOINT_NAMES):
            lim = robot.joint_limits[joint]
            lo, hi = float(q[:, i].min()), float(q[:, i].max())
            if lo < lim.lower_rad:
                out.append({"joint": joint, "quantity": "position", "value": lo, "limit": lim.lower_rad, "unit": "rad"})
            if hi > lim.upper_rad:
                out.append({"joint": joint, "quantity": "position", "value": hi, "limit": lim.upper_rad, "unit": "rad"})
            if joint in self.dynamics.locked_joints:
                continue
            peak_v, peak_tau = float(np.abs(v[:, i]).max()), float(np.abs(tau[:, i]).max())
            if peak_v > lim.velocity_radps:
                out.append(
                    {
                        "joint": joint,
                        "quantity": "velocity",
                        "value": peak_v,
                        "limit": lim.velocity_radps,
                        "unit": "rad/s",
                    }
                )
            if peak_tau > lim.effort_nm:
                out.append(
                    {"joint": joint, "quantity": "effort", "value": peak_tau, "limit": lim.effort_nm, "unit": "N m"}
                )
        return out

    @property
    def double_support(self) -> np.ndarray:
        """(N,) bool mask of the double-support samples."""
        return np.asarray(self.cycle.phase) == "DS"


def run_case(case: Case, dt: float = 1e-3, friction: float = DEFAULT_FRICTION, robot=None) -> CaseResult:
    """Plan and analyse one case."""
    robot = robot or load()
    cycle = plan_cycle(case.gait, case.params, dt=dt)
    return CaseResult(case=case, cycle=cycle, dynamics=cycle_dynamics(cycle, friction=friction, robot=robot))


def _claim(text: str, holds: bool, evidence: str) -> dict[str, Any]:
    return {"claim": text, "holds": bool(holds), "evidence": evidence}


def _compare_peaks(small: CaseResult, large: CaseResult, quantity: str, kind: str, unit: str) -> tuple[bool, str]:
    a, b = small.peak_of_kind(quantity, kind), large.peak_of_kind(quantity, kind)
    return a < b, f"peak |{quantity}| {kind}: {small.case.name} {a:.4g} {unit} vs {large.case.name} {b:.4g} {unit}"


def rear_ankle_smoothness(result: CaseResult) -> tuple[float, float]:
    """(total variation [rad/s], peak |acceleration| [rad/s^2]) of the right ankle during double support."""
    i = 3 + JOINT_NAMES.index("right_ankle_joint")
    ds = result.double_support
    v = result.cycle.v[ds, i]
    a = result.cycle.a[ds, i]
    return float(np.abs(np.diff(v)).sum()), float(np.abs(a).max())


def _rear_peak(result: CaseResult, joint: str, quantity: str) -> float:
    ds = result.double_support
    if quantity == "velocity":
        return float(np.abs(result.cycle.v[ds, 3 + JOINT_NAMES.index(joint)]).max())
    return float(np.abs(result.dynamics.tau[ds, JOINT_NAMES.index(joint)]).max())


UNITS = {"angle": "rad", "velocity": "rad/s", "torque": "N m"}


def evaluate_claims(results: dict[str, CaseResult]) -> list[dict[str, Any]]:
    """Every comparison of section IV that the cases present allow, with our numbers."""
    claims: list[dict[str, Any]] = []
    pairs = [
        ("A_D0.3", "A_D0.5", "gait A at D = 0.5 m needs larger {q} at the {k} than at D = 0.3 m"),
        ("C_D0.5", "A_D0.5", "gait C needs smaller {q} at the {k} than gait A at D = 0.5 m"),
    ]
    for small, large, template in pairs:
        if small not in results or large not in results:
            continue
        checks = [
            ("angle", "ankle"),
            ("angle", "knee"),
            ("velocity", "ankle"),
            ("velocity", "knee"),
            ("torque", "knee"),
        ]
        for quantity, kind in checks:
            holds, evidence = _compare_peaks(results[small], results[large], quantity, kind, UNITS[quantity])
            word = {"angle": "joint angles", "velocity": "angular velocities", "torque": "torques"}[quantity]
            claims.append(_claim(template.format(q=word, k=kind), holds, evidence))
    if "B_D0.5" in results and "C_D0.5" in results:
        b, c = results["B_D0.5"], results["C_D0.5"]
        for joint, quantity, text in (
            (
                "right_knee_joint",
                "velocity",
                "the rear supporting leg's knee angular velocity is smaller in gait C than B",
            ),
            ("right_ankle_joint", "torque", "the rear supporting leg's ankle torque is smaller in gait C than B"),
        ):
            vb, vc = _rear_peak(b, joint, quantity), _rear_peak(c, joint, quantity)
            unit = UNITS[quantity]
            evidence = f"peak |{quantity}| {joint} in double support: C {vc:.4g} {unit} vs B {vb:.4g} {unit}"
            claims.append(_claim(text, vc < vb, evidence))
        (tv_b, acc_b), (tv_c, acc_c) = rear_ankle_smoothness(b), rear_ankle_smoothness(c)
        claims.append(
            _claim(
                "the rear ankle's angular velocity changes more smoothly in gait C than B "
                "(smaller total variation over double support)",
                tv_c < tv_b,
                f"total variation: C {tv_c:.4g} rad/s vs B {tv_b:.4g} rad/s; "
                f"peak |acceleration|: C {acc_c:.4g} vs B {acc_b:.4g} rad/s^2",
            )
        )
    return claims
