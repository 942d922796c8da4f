"""Strict replay: the planned torques integrated through Pinocchio's rigid-contact forward dynamics.

This checks that the plan's torques and its contact handling agree *over time*, not only sample by sample.
Over each contact phase ``[t0, t1)`` of a cycle (a constant contact set; every declared acceleration
discontinuity starts a phase) the points on the ground are bilateral x-z point contacts (``docs/conventions.md``):

- the input is the plan's joint torque ``tau(t)`` [N m] (:func:`heubr_gait.dynamics.inverse.inverse_dynamics` of
  :func:`heubr_gait.planning.cycle.plan_state`) at every Runge-Kutta stage time, not interpolated; the locked
  toes of gaits A and B are held by a joint constraint, as the plan assumes (``lock_toes``);
- the state starts from the plan's at ``t0``; classical RK4 at a fixed step (``step_s``, shortened so that
  whole steps fill the phase); the acceleration solves ``[M J^T; J 0][a; -f] = [S^T tau - h; -Jdot v]`` by the
  Schur complement with a least-squares solve (a flat foot makes ``J`` rank deficient: the acceleration is
  unique, the forces are the minimum-norm ones).

No Baumgarte stabilisation by default (``baumgarte_rate_hz``); reported: the contact points' drift and the
joint-angle error ``q_sim - q_plan`` at every step time (``docs/simulation.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg import cho_factor, cho_solve

from heubr_gait.arrays import readonly_copy
from heubr_gait.dynamics.distributions import DEFAULT_FORCE_DISTRIBUTION, ForceDistribution, force_distribution
from heubr_gait.dynamics.inverse import DEFAULT_FRICTION, inverse_dynamics
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import check_gait
from heubr_gait.gaits import gait as gait_named
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.planning.contacts import contact_timing, contacts_at, event_times
from heubr_gait.planning.cycle import plan_state
from heubr_gait.robots import Robot, as_robot
from heubr_gait.robots.params import CONTACT_NAMES, JOINT_NAMES

DEFAULT_STEP_S = 1e-3
"""RK4 step of the strict replay [s]."""
_LEFT_LIMIT_S = 1e-9
"""The last stage of a phase evaluates the plan this much before ``t1``, on the phase's own pieces [s]."""
_RCOND = 1e-10


@dataclass(frozen=True)
class ReplayPhase:
    """One contact phase replayed.

    Attributes:
        start_s, end_s: the phase ``[start_s, end_s)`` [s].
        contacts: (6,) bool, the points held on the ground (CONTACT_NAMES order).
        restart_is_declared_discontinuity: the phase starts at an instant the plan declares discontinuous.
        steps: number of RK4 steps; ``step_s`` the step used [s].
        max_abs_joint_error_rad: largest ``|q_sim - q_plan|`` over the 8 joints and the phase [rad].
        max_abs_base_position_error_m: largest base x or z error [m].
        max_abs_base_pitch_error_rad: largest base pitch error [rad].
        max_contact_drift_m: largest distance a held point moved from its place at ``start_s`` [m].
        max_force_error_n: largest difference between the replay's contact forces and the plan's
            (summed per foot, where the split is not unique) [N].
    """

    start_s: float
    end_s: float
    contacts: tuple[bool, ...]
    restart_is_declared_discontinuity: bool
    steps: int
    step_s: float
    max_abs_joint_error_rad: float
    max_abs_base_position_error_m: float
    max_abs_base_pitch_error_rad: float
    max_contact_drift_m: float
    max_force_error_n: float

    @property
    def contact_names(self) -> tuple[str, ...]:
        """Names of the points held on the ground."""
        return tuple(n for n, on in zip(CONTACT_NAMES, self.contacts, strict=True) if on)


@dataclass(frozen=True)
class ReplayResult:
    """A whole cycle replayed phase by phase (arrays read-only, ``M`` step times over all phases).

    Attributes:
        gait: the gait letter; params: its parameters.
        step_s: the requested RK4 step [s] (each phase uses at most this).
        t: (M,) step times [s] (each phase's start included, its end excluded).
        q_sim, q_plan: (M, 11) simulated and planned configurations.
        joint_error_rad: (M, 8) ``q_sim - q_plan`` of the joints [rad].
        phases: the phases in time order.
        baumgarte_rate_hz: the constraint stabilisation used (0: none).
        locked_by_constraint: the locked toes held by a joint constraint (else driven by the plan's reaction).
    """

    gait: str
    params: GaitParameters
    step_s: float
    t: np.ndarray
    q_sim: np.ndarray
    q_plan: np.ndarray
    joint_error_rad: np.ndarray
    phases: tuple[ReplayPhase, ...]
    baumgarte_rate_hz: float
    locked_by_constraint: tuple[str, ...] = ()

    @property
    def max_abs_joint_error_rad(self) -> float:
        """Largest joint error over the cycle [rad]."""
        return max(p.max_abs_joint_error_rad for p in self.phases)

    @property
    def horizon_s(self) -> float:
        """Time span replayed [s] (the whole cycle)."""
        return float(self.phases[-1].end_s - self.phases[0].start_s)

    @property
    def longest_phase_s(self) -> float:
        """Longest stretch integrated without a restart [s]."""
        return max(p.end_s - p.start_s for p in self.phases)

    def worst_joint(self) -> tuple[str, float]:
        """(name, time [s]) of the largest joint error."""
        k, j = np.unravel_index(int(np.argmax(np.abs(self.joint_error_rad))), self.joint_error_rad.shape)
        return JOINT_NAMES[int(j)], float(self.t[int(k)])

    def to_dict(self) -> dict[str, object]:
        """The ``replay`` record of simulation.json."""
        joint, when = self.worst_joint()
        return {
            "max_abs_joint_error_rad": self.max_abs_joint_error_rad,
            "horizon_s": self.horizon_s,
            "step_s": self.step_s,
            "integrator": "RK4, plan torques evaluated at every stage",
            "restarts": "at the start of every contact phase, from the planned state",
            "baumgarte_rate_hz": self.baumgarte_rate_hz,
            "locked_toes": "joint constraint" if self.locked_by_constraint else "plan reaction torque as input",
            "worst_joint": joint,
            "worst_time_s": when,
            "longest_phase_s": self.longest_phase_s,
            "max_contact_drift_m": max(p.max_contact_drift_m for p in self.phases),
            "max_force_error_n": max(p.max_force_error_n for p in self.phases),
            "phases": [
                {
                    "start_s": p.start_s,
                    "end_s": p.end_s,
                    "contacts": list(p.contact_names),
                    "declared_discontinuity": p.restart_is_declared_discontinuity,
                    "steps": p.steps,
                    "step_s": p.step_s,
                    "max_abs_joint_error_rad": p.max_abs_joint_error_rad,
                    "max_abs_base_position_error_m": p.max_abs_base_position_error_m,
                    "max_abs_base_pitch_error_rad": p.max_abs_base_pitch_error_rad,
                    "max_contact_drift_m": p.max_contact_drift_m,
                    "max_force_error_n": p.max_force_error_n,
                }
                for p in self.phases
            ],
        }


class ConstrainedDynamics:
    """Forward dynamics of the planar HEUBR_1 with a set of contact points held by bilateral x-z constraints.

    Args:
        robot: the planar-base Pinocchio model (``heubr_gait.load()``).
        contacts: (6,) bool, which of CONTACT_NAMES are held.
        anchors: (6, 2) where the held points must stay (x, z) [m]; only used with Baumgarte.
        baumgarte_rate_hz: ``omega / 2 pi`` of a critically damped constraint correction; 0 for none.
    """

    def __init__(
        self,
        robot: pin.RobotWrapper,
        contacts: np.ndarray,
        anchors: np.ndarray | None = None,
        baumgarte_rate_hz: float = 0.0,
        locked_joints: tuple[str, ...] = (),
    ) -> None:
        self.model = robot.model
        self.locked = [3 + JOINT_NAMES.index(j) for j in locked_joints]
        self.data = self.model.createData()
        self.fids = [self.model.getFrameId(CONTACT_NAMES[c]) for c in np.flatnonzero(contacts)]
        self.anchors = None if anchors is None else np.asarray(anchors, float)[np.asarray(contacts, bool)]
        self.omega = 2.0 * math.pi * baumgarte_rate_hz
        self._lock_rows = np.zeros((len(self.locked), self.model.nv))
        for r, i in enumerate(self.locked):
            self._lock_rows[r, i] = 1.0
        self._zero = np.zeros(self.model.nv)

    def points(self, q: np.ndarray) -> np.ndarray:
        """(n_held, 2) world (x, z) of the held points [m]."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array([self.data.oMf[f].translation[[0, 2]] for f in self.fids])

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(a (11,), f (n_held, 2))``: constrained acceleration and the ground forces on the robot [N].

        ``tau``: (8,) joint torques [N m]; the base is unactuated.
        """
        model, data = self.model, self.data
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(model, data, q, v)
        rhs = -h
        rhs[3:] += tau
        fac = cho_factor(M)
        a_free = cho_solve(fac, rhs)
        pin.forwardKinematics(model, data, q, v, self._zero)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        world = pin.LOCAL_WORLD_ALIGNED
        J = np.vstack([pin.getFrameJacobian(model, data, f, world)[[0, 2], :] for f in self.fids])
        drift = np.concatenate(
            [pin.getFrameClassicalAcceleration(model, data, f, world).linear[[0, 2]] for f in self.fids]
        )
        target = -drift
        if self.omega > 0.0 and self.anchors is not None:
            pos = np.concatenate([data.oMf[f].translation[[0, 2]] for f in self.fids])
            target -= 2.0 * self.omega * (J @ v) + self.omega**2 * (pos - self.anchors.reshape(-1))
        if self.locked:  # a locked joint: its acceleration is zero (its velocity is zero from the start)
            J = np.vstack([J, self._lock_rows])
            target = np.concatenate([target, np.zeros(len(self.locked))])
        minv_jt = cho_solve(fac, J.T)
        schur = J @ minv_jt
        lam = np.linalg.lstsq(schur, target - J @ a_free, rcond=_RCOND)[0]
        nf = 2 * len(self.fids)
        return a_free + minv_jt @ lam, lam[:nf].reshape(-1, 2)


def _phases(gait: str, params: GaitParameters) -> list[tuple[float, float]]:
    times = sorted({t for t in event_times(gait, params).values() if 0.0 <= t <= params.Tc})
    return [(a, b) for a, b in zip(times[:-1], times[1:], strict=True) if b > a]


def _declared(gait: str, params: GaitParameters) -> set[float]:
    ev = event_times(gait, params)
    return {ev[n] for n in ("heel_strike", "foot_flat", "heel_off", "toe_off") if n in ev}


@dataclass(frozen=True)
class ReplaySettings:
    """Settings of the strict replay (validated; :func:`replay_cycle`'s arguments).

    Attributes:
        step_s: RK4 step [s], in (0, 0.01].
        friction: Coulomb coefficient of the plan's force split.
        baumgarte_rate_hz: constraint stabilisation [Hz], 0 for none.
        lock_toes: gaits A and B: hold the locked toes by a joint constraint (else the plan's reaction torque
            drives them).
        force_split: the plan's force distribution (name or object).
    """

    step_s: float = DEFAULT_STEP_S
    friction: float = DEFAULT_FRICTION
    baumgarte_rate_hz: float = 0.0
    lock_toes: bool = True
    force_split: str | ForceDistribution = DEFAULT_FORCE_DISTRIBUTION

    def __post_init__(self) -> None:
        step = self.step_s
        if isinstance(step, bool) or not isinstance(step, (int, float)) or not 0.0 < step <= 0.01:
            raise InvalidParameter("step_s", step, "0 < step_s <= 0.01 s")
        if not (math.isfinite(self.baumgarte_rate_hz) and self.baumgarte_rate_hz >= 0.0):
            raise InvalidParameter("baumgarte_rate_hz", self.baumgarte_rate_hz, "must be a finite number >= 0 Hz")
        self.distribution()  # validates force_split

    def distribution(self) -> ForceDistribution:
        """The force distribution object (validated)."""
        return force_distribution(self.force_split)


@dataclass(frozen=True)
class _PhasePlan:
    """The plan over one phase ``[t0, t1)`` at the RK4 stage times (``2 steps + 1`` of them).

    ``stage_t`` the stage times [s] (the last one evaluated just before ``t1``); ``contacts`` (6,) the
    points held; ``q``, ``v`` (2 steps + 1, 11) the planned state; ``tau`` (.., 8) the planned torques
    [N m]; ``contact_forces`` (.., 6, 2) the plan's forces [N].
    """

    t0: float
    t1: float
    steps: int
    h: float
    stage_t: np.ndarray
    contacts: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    contact_forces: np.ndarray


def _phase_plan(
    gait: str,
    params: GaitParameters,
    phase: tuple[float, float],
    settings: ReplaySettings,
    method: ForceDistribution,
    robot: Robot,
    locked: tuple[str, ...],
) -> _PhasePlan:
    """The plan's state and inverse dynamics at the stage times of the phase ``(t0, t1)``."""
    t0, t1 = phase
    n = max(1, math.ceil((t1 - t0) / settings.step_s - 1e-9))
    h = (t1 - t0) / n
    stage_t = t0 + 0.5 * h * np.arange(2 * n + 1)
    eval_t = stage_t.copy()
    eval_t[-1] = t1 - _LEFT_LIMIT_S
    contact_set = contacts_at(gait, params, np.array([0.5 * (t0 + t1)]))[0]
    cset = np.broadcast_to(contact_set, (len(eval_t), 6))
    q_p, v_p, a_p = plan_state(gait, params, eval_t, robot=robot)
    zeros = np.zeros(len(eval_t))
    timing = contact_timing(gait, params, eval_t) if method.needs_contact_timing else None
    dyn = inverse_dynamics(
        eval_t,
        q_p,
        v_p,
        a_p,
        cset,
        zeros,
        zeros,
        locked_joints=locked,
        friction=settings.friction,
        robot=robot,
        force_split=method,
        contact_timing=timing,
    )
    return _PhasePlan(t0, t1, n, h, stage_t, contact_set, q_p, v_p, dyn.tau, dyn.contact_forces)


def _held_dynamics(
    robot: Robot, plan: _PhasePlan, settings: ReplaySettings, locked: tuple[str, ...]
) -> tuple[ConstrainedDynamics, np.ndarray]:
    """The phase's constrained dynamics and its anchors (6, 2): where the held points are at its start [m]."""
    anchors = np.zeros((6, 2))
    anchors[plan.contacts] = ConstrainedDynamics(robot.wrapper, plan.contacts).points(plan.q[0])
    fd = ConstrainedDynamics(
        robot.wrapper, plan.contacts, anchors, settings.baumgarte_rate_hz, locked if settings.lock_toes else ()
    )
    return fd, anchors


def _max_foot_force_error(err: float, f_sim: np.ndarray, f_plan: np.ndarray, contacts: np.ndarray) -> float:
    """``err`` or, if larger, the largest per-foot difference of the summed forces ``f_sim`` and ``f_plan`` [N].

    ``f_sim`` is (held points, 2), ``f_plan`` (6, 2); summed per foot because the split among a foot's points
    is not unique.
    """
    sim_f = np.zeros((6, 2))
    sim_f[contacts] = f_sim
    for sl in (slice(0, 3), slice(3, 6)):
        err = max(err, float(np.abs(sim_f[sl].sum(0) - f_plan[sl].sum(0)).max()))
    return err


def _integrate(fd: ConstrainedDynamics, plan: _PhasePlan) -> tuple[np.ndarray, np.ndarray, float]:
    """RK4 over the phase from the plan's state at ``t0``.

    Returns (steps, 11) the configuration at each step's start, (11,) the one at ``t1``, and the largest
    foot force error [N].
    """
    h, tau = plan.h, plan.tau
    q, v = plan.q[0].copy(), plan.v[0].copy()
    sim_q = np.empty((plan.steps, 11))
    force_err = 0.0
    for k in range(plan.steps):
        sim_q[k] = q
        i = 2 * k
        a1, f1 = fd.acceleration(q, v, tau[i])
        force_err = _max_foot_force_error(force_err, f1, plan.contact_forces[i], plan.contacts)
        q2, v2 = q + 0.5 * h * v, v + 0.5 * h * a1
        a2, _ = fd.acceleration(q2, v2, tau[i + 1])
        q3, v3 = q + 0.5 * h * v2, v + 0.5 * h * a2
        a3, _ = fd.acceleration(q3, v3, tau[i + 1])
        q4, v4 = q + h * v3, v + h * a3
        a4, _ = fd.acceleration(q4, v4, tau[i + 2])
        q = q + h / 6.0 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
    return sim_q, q, force_err


def _phase_result(
    plan: _PhasePlan,
    fd: ConstrainedDynamics,
    anchors: np.ndarray,
    sim: tuple[np.ndarray, np.ndarray, float],
    declared: bool,
) -> ReplayPhase:
    """The phase's errors.

    ``sim`` is :func:`_integrate`'s result; the state at ``t1`` is compared with the plan's left limit there.
    """
    sim_q, q_end, force_err = sim
    n = plan.steps
    held = anchors[plan.contacts]
    err = sim_q - plan.q[0 : 2 * n : 2]
    drift = max(float(np.abs(fd.points(sim_q[k]) - held).max()) for k in range(n))
    end_err = q_end - plan.q[-1]
    return ReplayPhase(
        start_s=float(plan.t0),
        end_s=float(plan.t1),
        contacts=tuple(bool(c) for c in plan.contacts),
        restart_is_declared_discontinuity=declared,
        steps=n,
        step_s=float(plan.h),
        max_abs_joint_error_rad=max(float(np.abs(err[:, 3:]).max()), float(np.abs(end_err[3:]).max())),
        max_abs_base_position_error_m=max(float(np.abs(err[:, :2]).max()), float(np.abs(end_err[:2]).max())),
        max_abs_base_pitch_error_rad=max(float(np.abs(err[:, 2]).max()), float(abs(end_err[2]))),
        max_contact_drift_m=max(drift, float(np.abs(fd.points(q_end) - held).max())),
        max_force_error_n=force_err,
    )


def replay_cycle(
    gait: str,
    params: GaitParameters,
    step_s: float = DEFAULT_STEP_S,
    friction: float = DEFAULT_FRICTION,
    robot: Robot | None = None,
    baumgarte_rate_hz: float = 0.0,
    lock_toes: bool = True,
    force_split: str | ForceDistribution = DEFAULT_FORCE_DISTRIBUTION,
) -> ReplayResult:
    """Replay one planned cycle ``[0, Tc)`` phase by phase (see the module docstring).

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        params: the gait parameters.
        step_s: RK4 step [s], in (0, 0.01].
        friction: Coulomb coefficient of the plan's force split.
        force_split: the plan's force distribution (name or object).
        robot: the :class:`~heubr_gait.robots.Robot` (HEUBR_1 by default): its foot geometry plans
            the cycle, its planar-base model replays it.
        baumgarte_rate_hz: constraint stabilisation, 0 (default) for none.
        lock_toes: gaits A and B: hold the locked toes by a joint constraint (default). If False
            they get the plan's reaction torque as an input instead; that is consistent at every
            sample but open-loop unstable (``docs/simulation.md``).

    Raises:
        InvalidParameter: bad gait, step or Baumgarte rate; planning errors as in
            :func:`heubr_gait.planning.cycle.plan_state`.
    """
    check_gait(gait)
    settings = ReplaySettings(step_s, friction, baumgarte_rate_hz, lock_toes, force_split)
    method = settings.distribution()
    robot = as_robot(robot)
    locked = gait_named(gait).locked_joints
    declared = _declared(gait, params)
    all_t, all_sim, all_plan, phases = [], [], [], []
    for phase in _phases(gait, params):
        plan = _phase_plan(gait, params, phase, settings, method, robot, locked)
        fd, anchors = _held_dynamics(robot, plan, settings, locked)
        sim = _integrate(fd, plan)
        phases.append(_phase_result(plan, fd, anchors, sim, phase[0] in declared))
        all_t.append(plan.stage_t[0 : 2 * plan.steps : 2])
        all_sim.append(sim[0])
        all_plan.append(plan.q[0 : 2 * plan.steps : 2])
    q_sim = np.concatenate(all_sim)
    q_plan = np.concatenate(all_plan)
    return ReplayResult(
        gait=gait,
        params=params,
        step_s=float(step_s),
        t=readonly_copy(np.concatenate(all_t)),
        q_sim=readonly_copy(q_sim),
        q_plan=readonly_copy(q_plan),
        joint_error_rad=readonly_copy(q_sim[:, 3:] - q_plan[:, 3:]),
        phases=tuple(phases),
        baumgarte_rate_hz=float(baumgarte_rate_hz),
        locked_by_constraint=locked if lock_toes else (),
    )
