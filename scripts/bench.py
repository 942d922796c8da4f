#!/usr/bin/env python3
"""Time each stage of one planned cycle at 1 kHz, and the whole cycle against a straightforward loop.

Stages (median of ``--repeat`` runs, one core):
  planning           plan_cycle (splines, pivots, leg IK, analytic derivatives)
  inverse kinematics the leg IK on the cycle's hip/ankle trajectories (inside planning)
  inverse dynamics   one Pinocchio pass per sample: RNEA, contact Jacobians, COM
  force split        batched KKT + batched active-set QP (proxsuite fallback)
  zmp                ZMP from the base wrench
  whole cycle        plan_cycle + cycle_dynamics
and the baseline: a per-sample Python loop over the same Pinocchio calls (RNEA,
joint Jacobians, frame Jacobians, centroidal momentum rate for the ZMP) with a
generic QP wrapper (qpsolvers -> proxqp) per sample.

Prints times per sample and per cycle, and the speed-up as a ratio measured in this run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from heubr_gait import planning
from heubr_gait.dynamics import cycle_dynamics, sample_terms, split_all, zmp_from_base_wrench
from heubr_gait.force_split import _objective_terms as objective_terms
from heubr_gait.force_split import cone_inequalities
from heubr_gait.gait_params import PRESETS
from heubr_gait.model import load
from heubr_gait.params import CONTACT_NAMES, HEUBR1, JOINT_NAMES
from heubr_gait.planning import plan_cycle


def median_time(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def straightforward_cycle(cycle, robot, friction: float = 0.8) -> np.ndarray:
    """The baseline: per sample, the Pinocchio calls one would write first and qpsolvers' generic QP."""
    import qpsolvers

    model, data = robot.model, robot.data
    fids = [model.getFrameId(n) for n in CONTACT_NAMES]
    driving = [3 + i for i, j in enumerate(JOINT_NAMES) if j not in cycle.locked_joints]
    tau = np.zeros((len(cycle.t), 8))
    for k in range(len(cycle.t)):
        q, v, a = cycle.q[k], cycle.v[k], cycle.a[k]
        tau_full = pin.rnea(model, data, q, v, a).copy()
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        on = np.flatnonzero(cycle.contacts[k])
        Jt = np.hstack([pin.getFrameJacobian(model, data, fids[c], pin.LOCAL_WORLD_ALIGNED)[[0, 2], :].T for c in on])
        Jd = Jt[driving]
        # the split's objective, assembled as the library assembles it (one assembly for every method)
        H, g = (x[0] for x in objective_terms(Jt[None, :3], Jd[None], tau_full[None, driving]))
        C = cone_inequalities(len(on), friction)
        f = qpsolvers.solve_qp(H, g, G=-C, h=np.zeros(len(C)), A=Jt[:3], b=tau_full[:3], solver="proxqp")
        if f is None:
            f = np.zeros(Jt.shape[1])
        tau[k] = tau_full[3:] - Jt[3:] @ f
        pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
    return tau


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--case", default="C_D0.5", choices=sorted(PRESETS), help="preset to time (default C_D0.5)")
    parser.add_argument("--repeat", type=int, default=7, help="runs per stage; the median is reported (default 7)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON instead of a table")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error(f"--repeat {args.repeat} must be >= 1")

    robot = load()
    gait, params = PRESETS[args.case]
    cycle = plan_cycle(gait, params)
    n = len(cycle.t)
    terms = sample_terms(robot, cycle.q, cycle.v, cycle.a)
    driving = np.array([3 + i for i, j in enumerate(JOINT_NAMES) if j not in cycle.locked_joints])

    # Leg IK inputs: hip and left ankle trajectories of this cycle (positions, velocities, accelerations).
    model, data = robot.model, robot.data
    ankle_id = model.getFrameId("left_ankle_joint")
    ank = np.zeros((3, n, 2))
    for k in range(n):
        pin.forwardKinematics(model, data, cycle.q[k], cycle.v[k], cycle.a[k])
        pin.updateFramePlacements(model, data)
        ank[0, k] = data.oMf[ankle_id].translation[[0, 2]]
        ank[1, k] = pin.getFrameVelocity(model, data, ankle_id, pin.LOCAL_WORLD_ALIGNED).linear[[0, 2]]
        ank[2, k] = pin.getFrameClassicalAcceleration(model, data, ankle_id, pin.LOCAL_WORLD_ALIGNED).linear[[0, 2]]
    hip = (cycle.q[:, :2].copy(), cycle.v[:, :2].copy(), cycle.a[:, :2].copy())
    ankle = (ank[0], ank[1], ank[2])

    stages = {
        "planning": lambda: plan_cycle(gait, params),
        "inverse kinematics": lambda: planning._leg_ik(hip, ankle, HEUBR1.l_thigh, HEUBR1.l_shank),
        "inverse dynamics": lambda: sample_terms(robot, cycle.q, cycle.v, cycle.a),
        "force split": lambda: split_all(terms, np.asarray(cycle.contacts), driving, 0.8),
        "zmp": lambda: zmp_from_base_wrench(np.asarray(cycle.q), terms.tau_full),
        # the baseline is the minimum-torque QP, so ours is timed with the same split
        "whole cycle": lambda: cycle_dynamics(plan_cycle(gait, params), robot=robot, force_split="min-torque"),
        "whole cycle, smooth split (the default)": lambda: cycle_dynamics(plan_cycle(gait, params), robot=robot),
    }
    stages["inverse dynamics of the planned cycle (ours)"] = lambda: cycle_dynamics(
        cycle, robot=robot, force_split="min-torque"
    )
    figures = {name: median_time(fn, args.repeat) for name, fn in stages.items()}
    baseline_runs = max(1, min(args.repeat, 3))
    loop = median_time(lambda: straightforward_cycle(cycle, robot), baseline_runs)
    figures["inverse dynamics, straightforward loop (qpsolvers)"] = loop
    figures["whole cycle, planning + straightforward loop"] = figures["planning"] + loop
    ours_dynamics = figures["inverse dynamics of the planned cycle (ours)"]
    ratio_dynamics = loop / ours_dynamics
    ratio_whole = figures["whole cycle, planning + straightforward loop"] / figures["whole cycle"]
    ours = cycle_dynamics(cycle, robot=robot, force_split="min-torque").tau
    agreement = float(np.abs(straightforward_cycle(cycle, robot) - ours).max())

    if args.json:
        summary = {
            "case": args.case,
            "samples": n,
            "seconds": figures,
            "speedup_dynamics": ratio_dynamics,
            "speedup_whole_cycle": ratio_whole,
            "max_torque_difference_nm": agreement,
        }
        print(json.dumps(summary, indent=2))
        return 0
    print(f"case {args.case}: {n} samples at dt = {cycle.t[1] - cycle.t[0]:.4g} s, median of {args.repeat} runs")
    print(f"{'stage':52s} {'per cycle [ms]':>15s} {'per sample [us]':>16s}")
    for name, seconds in figures.items():
        print(f"{name:52s} {seconds * 1e3:15.2f} {seconds / n * 1e6:16.2f}")
    print(f"speed-up, inverse dynamics of a planned cycle (same planner in both): {ratio_dynamics:.1f}x")
    print(f"speed-up, whole cycle (planning + dynamics): {ratio_whole:.1f}x")
    verdict_time = "met" if figures["whole cycle"] <= 0.060 else "NOT met"
    verdict_ratio = "met" if ratio_dynamics >= 5 else "NOT met"
    print(f"target: whole cycle <= 60 ms ({verdict_time}); >= 5x over the straightforward loop ({verdict_ratio})")
    print(f"max |torque difference| ours vs straightforward: {agreement:.2e} N m")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
