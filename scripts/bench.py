#!/usr/bin/env python3
"""Time each stage of one planned 1 kHz cycle, the whole cycle against a straightforward loop, and a batch of cycles.

Stages of one cycle (after a warm-up round, the median of 3 x ``--repeat`` runs in three rounds, one core):
  planning           plan_cycle (spline pieces, pivots, leg IK, analytic derivatives)
  plan evaluation    the planner's compiled pass on the cycle's samples (part of planning)
  inverse dynamics   one Pinocchio pass per sample: RNEA, contact Jacobians, COM
  force split        range-space active set, compiled per sample (numba); batched KKT / proxsuite as fallbacks
  zmp                ZMP from the base wrench
  whole cycle        plan_cycle + cycle_dynamics
against a per-sample Python loop over the same Pinocchio calls with a generic QP wrapper (qpsolvers -> proxqp).
Also: the public API without a robot against a loaded robot; ``--candidates`` candidates at ``--batch-dt``
(plan_cycles + cycle_dynamics_batch) against one-at-a-time calls; proxsuite's BatchQP against our force split;
the peak resident memory of one cycle and of the batch (fresh interpreters, Linux /proc).

Prints times per sample and per cycle, the ratios, and whether each target is met.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

import heubr_gait as hg
from heubr_gait.cli.helptext import more_in_docs
from heubr_gait.dynamics.force_split import _inequalities, cone_inequalities, inequality_bounds
from heubr_gait.dynamics.force_split import _objective_terms as objective_terms
from heubr_gait.dynamics.inverse import cycle_dynamics, sample_terms, split_all, zmp_from_base_wrench
from heubr_gait.gaits import PRESETS
from heubr_gait.planning.batch import _BatchPlan, _evaluate_compiled
from heubr_gait.planning.cycle import plan_cycle
from heubr_gait.robots.params import CONTACT_NAMES, HEUBR1, JOINT_NAMES

TARGET_CYCLE_S = 0.010
TARGET_CYCLE_RATIO = 20.0
TARGET_NO_ROBOT_RATIO = 1.25
TARGET_BATCH_PER_CANDIDATE_S = 0.001
TARGET_BATCH_RATIO = 10.0


STAGE_ROUNDS = 3


def run_times(fn: Callable[[], object], repeat: int) -> list[float]:
    """``repeat`` wall-clock times of ``fn()`` [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return times


def median_time(fn: Callable[[], object], repeat: int) -> float:
    return statistics.median(run_times(fn, repeat))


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


def proxsuite_batch_split(terms, contacts: np.ndarray, driving: np.ndarray, friction: float) -> np.ndarray:
    """The minimum-torque split of every sample by proxsuite's BatchQP and ``solve_in_parallel`` (one thread).

    The same QP as ours (objective, base rows, cone and the normal-force row), one dense QP per sample
    initialised in the batch, then solved in proxsuite's C++ loop. Returns the (N, 6, 2) forces.
    """
    import proxsuite

    dense = proxsuite.proxqp.dense
    batch = dense.BatchQP()
    n = len(contacts)
    forces = np.zeros((n, 6, 2))
    ons = [np.flatnonzero(c) for c in contacts]
    for k in range(n):
        on = ons[k]
        Jt = terms.jacobians[k, on].reshape(2 * len(on), -1).T
        H, g = (x[0] for x in objective_terms(Jt[None, :3], Jt[None, driving], terms.tau_full[None, k, driving]))
        C = _inequalities(len(on), friction)
        d = inequality_bounds(np.full(len(on), np.inf))
        qp = batch.init_qp_in_place(H.shape[0], 3, C.shape[0])
        qp.settings.eps_abs = 1e-9
        qp.settings.eps_rel = 0.0
        qp.settings.eps_primal_inf = 1e-12
        qp.init(H, g, Jt[:3], terms.tau_full[k, :3], C, d, np.full(C.shape[0], 1e20))
    dense.solve_in_parallel(batch, num_threads=1)
    for k in range(n):
        forces[k, ons[k]] = np.asarray(batch.get(k).results.x).reshape(-1, 2)
    return forces


_MEMORY_SCRIPT = """
import dataclasses, sys
import heubr_gait as hg
from heubr_gait.gaits import PRESETS
gait, params = PRESETS[sys.argv[1]]
robot = hg.robot().wrapper  # the model the calls below use, loaded into the baseline
if sys.argv[-1] == "warm":  # the compiled kernels loaded first (numba's runtime: once per process)
    hg.cycle_dynamics_batch(hg.plan_cycles(gait, [params], dt=0.05))
def status_kb(key):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    raise RuntimeError(key)
with open("/proc/self/clear_refs", "w") as f:  # resets the peak (VmHWM) to the current resident set
    f.write("5")
base = status_kb("VmRSS")
if sys.argv[2] == "cycle":
    hg.cycle_dynamics(hg.plan_cycle(gait, params))
else:
    count, dt = int(sys.argv[3]), float(sys.argv[4])  # sys.argv[5]: warm or cold
    cands = [dataclasses.replace(params, x_h1=params.x_h1 + 0.01 * ((i + 0.5) / count - 0.5)) for i in range(count)]
    hg.cycle_dynamics_batch(hg.plan_cycles(gait, cands, dt=dt))
print(max(0, status_kb("VmHWM") - base) / 1024.0)
"""


def peak_memory_mb(case: str, what: str, *extra: str, warm: bool = False) -> float:
    """Peak RSS over the baseline (after imports and the model load) of one computation, in a fresh interpreter.

    Linux: the peak (``VmHWM``) is reset to the current resident set just before the computation
    (``/proc/self/clear_refs``), so it is the computation's own peak, not the imports'. ``warm``: a small
    computation runs first, so that the compiled kernels (numba's runtime, loaded on first use) are in the
    baseline; cold, the figure includes loading them.
    """
    argv = [sys.executable, "-c", _MEMORY_SCRIPT, case, what, *extra, "warm" if warm else "cold"]
    out = subprocess.run(argv, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def candidates(params: hg.GaitParameters, count: int) -> list[hg.GaitParameters]:
    """``count`` nearby candidates (the hip knot x_h1 varied by +-5 mm), as a search makes them."""
    return [dataclasses.replace(params, x_h1=params.x_h1 + 0.01 * ((i + 0.5) / count - 0.5)) for i in range(count)]


def verdict(ok: bool) -> str:
    return "met" if ok else "NOT met"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, epilog=more_in_docs("dynamics.md"), formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--case", default="C_D0.5", choices=sorted(PRESETS), help="preset to time (default C_D0.5)")
    parser.add_argument(
        "--repeat", type=int, default=7, help="runs per stage in each of three rounds; the median is shown (default 7)"
    )
    parser.add_argument("--candidates", type=int, default=64, help="candidates in the batch (default 64)")
    parser.add_argument("--batch-dt", type=float, default=0.01, help="the batch's sampling step [s] (default 0.01)")
    parser.add_argument("--no-memory", action="store_true", help="skip the peak-memory measurements")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON instead of a table")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error(f"--repeat {args.repeat} must be >= 1")
    if args.candidates < 1:
        parser.error(f"--candidates {args.candidates} must be >= 1")

    robot = hg.robot()
    gait, params = PRESETS[args.case]
    cycle = plan_cycle(gait, params)
    n = len(cycle.t)
    terms = sample_terms(robot, cycle.q, cycle.v, cycle.a)
    driving = np.array([3 + i for i, j in enumerate(JOINT_NAMES) if j not in cycle.locked_joints])
    contacts = np.asarray(cycle.contacts)

    plan = _BatchPlan(gait, [params], HEUBR1)
    samples = cycle.t[None]
    stages = {
        "planning": lambda: plan_cycle(gait, params),
        "plan evaluation": lambda: _evaluate_compiled(plan, samples),
        "inverse dynamics": lambda: sample_terms(robot, cycle.q, cycle.v, cycle.a),
        "force split": lambda: split_all(terms, contacts, driving, 0.8),
        "zmp": lambda: zmp_from_base_wrench(np.asarray(cycle.q), terms.tau_full),
        # the baseline is the minimum-torque QP, so ours is timed with the same split
        "whole cycle": lambda: cycle_dynamics(plan_cycle(gait, params), robot=robot, force_split="min-torque"),
        "whole cycle, smooth split (the default)": lambda: cycle_dynamics(plan_cycle(gait, params), robot=robot),
        "whole cycle, no robot passed (public API)": lambda: hg.cycle_dynamics(hg.plan_cycle(gait, params)),
    }
    stages["inverse dynamics of the planned cycle (ours)"] = lambda: cycle_dynamics(
        cycle, robot=robot, force_split="min-torque"
    )
    # a first round unrecorded (every cache warm: the shared model, per-model constants, the memory
    # allocator's reuse of the arrays' blocks, as in a search's thousands of calls), then each stage timed in
    # three rounds spread over the stages' run, the median over all its runs: a few seconds of a slow spell
    # on a shared machine then move every stage alike instead of one
    runs: dict[str, list[float]] = {name: [] for name in stages}
    for round_ in range(1 + STAGE_ROUNDS):
        for name, fn in stages.items():
            times = run_times(fn, args.repeat)
            if round_:
                runs[name] += times
    figures = {name: statistics.median(times) for name, times in runs.items()}
    baseline_runs = max(1, min(args.repeat, 3))
    loop = median_time(lambda: straightforward_cycle(cycle, robot), baseline_runs)
    figures["inverse dynamics, straightforward loop (qpsolvers)"] = loop
    figures["whole cycle, planning + straightforward loop"] = figures["planning"] + loop
    ours_dynamics = figures["inverse dynamics of the planned cycle (ours)"]
    ratio_dynamics = loop / ours_dynamics
    ratio_whole = figures["whole cycle, planning + straightforward loop"] / figures["whole cycle"]
    ours = cycle_dynamics(cycle, robot=robot, force_split="min-torque")
    agreement = float(np.abs(straightforward_cycle(cycle, robot) - ours.tau).max())
    # the public API's two calls measured back to back, alternating, so that the machine's load hits both alike
    with_robot, without_robot = [], []
    for _ in range(max(args.repeat, 5)):
        with_robot.append(median_time(lambda: hg.cycle_dynamics(hg.plan_cycle(gait, params), robot=robot), 1))
        without_robot.append(median_time(lambda: hg.cycle_dynamics(hg.plan_cycle(gait, params)), 1))
    ratio_no_robot = statistics.median(without_robot) / statistics.median(with_robot)

    # the force split by proxsuite's BatchQP against ours (the same minimum-torque QP, the whole cycle)
    split_ours = median_time(lambda: split_all(terms, contacts, driving, 0.8), args.repeat)
    split_proxsuite = median_time(lambda: proxsuite_batch_split(terms, contacts, driving, 0.8), baseline_runs)
    proxsuite_forces = proxsuite_batch_split(terms, contacts, driving, 0.8)
    proxsuite_difference = float(np.abs(proxsuite_forces - split_all(terms, contacts, driving, 0.8)[0]).max())

    # a batch of candidates at the search's step against one-at-a-time calls
    cands = candidates(params, args.candidates)

    def one_at_a_time() -> list:
        return [hg.cycle_dynamics(hg.plan_cycle(gait, p, dt=args.batch_dt), robot=robot) for p in cands]

    def batch() -> list:
        return hg.cycle_dynamics_batch(hg.plan_cycles(gait, cands, dt=args.batch_dt), robot=robot)

    batch(), one_at_a_time()
    batch_repeat = max(3, min(args.repeat, 5))
    t_batch, t_single = [], []
    for _ in range(batch_repeat):  # alternating, so that the machine's load hits both alike
        t_batch.append(median_time(batch, 1))
        t_single.append(median_time(one_at_a_time, 1))
    batch_s, single_s = statistics.median(t_batch), statistics.median(t_single)
    plan_batch_s = median_time(lambda: hg.plan_cycles(gait, cands, dt=args.batch_dt), batch_repeat)
    batch_cycles = hg.plan_cycles(gait, cands, dt=args.batch_dt)
    dyn_batch_s = median_time(lambda: hg.cycle_dynamics_batch(batch_cycles, robot=robot), batch_repeat)
    per_candidate = batch_s / args.candidates
    ratio_batch = single_s / batch_s
    batch_samples = len(batch_cycles[0].t)

    memory = {}
    if not args.no_memory:
        batch_args = (str(args.candidates), str(args.batch_dt))
        memory = {
            "one_cycle_1khz_mb": peak_memory_mb(args.case, "cycle"),
            "batch_mb": peak_memory_mb(args.case, "batch", *batch_args),
            "one_cycle_1khz_warm_mb": peak_memory_mb(args.case, "cycle", warm=True),
            "batch_warm_mb": peak_memory_mb(args.case, "batch", *batch_args, warm=True),
        }

    whole = figures["whole cycle"]
    targets = {
        "whole_cycle_at_most_10_ms": whole <= TARGET_CYCLE_S,
        "whole_cycle_at_least_20x_the_straightforward_loop": ratio_whole >= TARGET_CYCLE_RATIO,
        "no_robot_within_1.25x_of_a_loaded_robot": ratio_no_robot <= TARGET_NO_ROBOT_RATIO,
        "batch_at_most_1_ms_per_candidate": per_candidate <= TARGET_BATCH_PER_CANDIDATE_S,
        "batch_at_least_10x_one_at_a_time": ratio_batch >= TARGET_BATCH_RATIO,
    }

    if args.json:
        summary = {
            "case": args.case,
            "samples": n,
            "seconds": figures,
            "speedup_dynamics": ratio_dynamics,
            "speedup_whole_cycle": ratio_whole,
            "max_torque_difference_nm": agreement,
            "no_robot_over_loaded_robot": ratio_no_robot,
            "batch": {
                "candidates": args.candidates,
                "dt_s": args.batch_dt,
                "samples_per_candidate": batch_samples,
                "seconds": batch_s,
                "seconds_per_candidate": per_candidate,
                "planning_seconds": plan_batch_s,
                "dynamics_seconds": dyn_batch_s,
                "one_at_a_time_seconds": single_s,
                "speedup": ratio_batch,
            },
            "force_split_seconds": {"ours": split_ours, "proxsuite_batchqp": split_proxsuite},
            "proxsuite_over_ours": split_proxsuite / split_ours,
            "proxsuite_max_force_difference_n": proxsuite_difference,
            "peak_memory_mb": memory,
            "targets_met": targets,
        }
        print(json.dumps(summary, indent=2))
        return 0
    step = cycle.t[1] - cycle.t[0]
    print(f"case {args.case}: {n} samples at dt = {step:.4g} s, median of {STAGE_ROUNDS} x {args.repeat} runs")
    print(f"{'stage':52s} {'per cycle [ms]':>15s} {'per sample [us]':>16s}")
    for name, seconds in figures.items():
        print(f"{name:52s} {seconds * 1e3:15.2f} {seconds / n * 1e6:16.2f}")
    print(f"speed-up, inverse dynamics of a planned cycle (same planner in both): {ratio_dynamics:.1f}x")
    print(f"speed-up, whole cycle (planning + dynamics): {ratio_whole:.1f}x")
    print(f"max |torque difference| ours vs straightforward: {agreement:.2e} N m")
    print(f"public API, no robot passed / loaded robot passed: {ratio_no_robot:.2f}x")
    print(
        f"batch of {args.candidates} candidates at dt = {args.batch_dt:g} s ({batch_samples} samples each): "
        f"{batch_s * 1e3:.1f} ms ({per_candidate * 1e3:.3f} ms per candidate; planning {plan_batch_s * 1e3:.1f} ms, "
        f"dynamics {dyn_batch_s * 1e3:.1f} ms); one at a time {single_s * 1e3:.1f} ms: {ratio_batch:.1f}x"
    )
    print(
        f"force split of the cycle: ours {split_ours * 1e3:.2f} ms, proxsuite BatchQP (solve_in_parallel, one thread) "
        f"{split_proxsuite * 1e3:.2f} ms: ours {split_proxsuite / split_ours:.1f}x faster "
        f"(max |force difference| {proxsuite_difference:.1e} N)"
    )
    if memory:
        print(
            f"peak memory over the interpreter's baseline, first computation of a process (the compiled kernels "
            f"loaded by it): one 1 kHz cycle {memory['one_cycle_1khz_mb']:.1f} MB, batch of {args.candidates} "
            f"{memory['batch_mb']:.1f} MB; with the kernels already loaded: one 1 kHz cycle "
            f"{memory['one_cycle_1khz_warm_mb']:.1f} MB, batch {memory['batch_warm_mb']:.1f} MB"
        )
    labels = {
        "whole_cycle_at_most_10_ms": "whole cycle <= 10 ms median",
        "whole_cycle_at_least_20x_the_straightforward_loop": ">= 20x over planning + the straightforward loop",
        "no_robot_within_1.25x_of_a_loaded_robot": "no robot passed within 1.25x of a loaded robot",
        "batch_at_most_1_ms_per_candidate": f"batch of {args.candidates} <= 1 ms per candidate",
        "batch_at_least_10x_one_at_a_time": f"batch of {args.candidates} >= 10x one-at-a-time calls",
    }
    for key, label in labels.items():
        print(f"target: {label} ({verdict(targets[key])})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
