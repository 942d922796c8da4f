"""The batched planner behind :func:`~heubr_gait.planning.cycle.plan_cycle` and
:func:`~heubr_gait.planning.cycle.plan_cycles`.

Builds every trajectory of ``P`` candidate cycles of one gait together (the spline pieces with
:class:`~heubr_gait.planning.splines.BatchPieces`). The planner evaluates them with the compiled pass
(:func:`_evaluate_compiled`, :mod:`heubr_gait.compiled.plan_eval`) and checks reach and ground penetration
with :mod:`heubr_gait.planning.check`; the numpy evaluation here (:meth:`_BatchPlan.state`, ``points``,
``positions``, ``failures``) is their reference (tested equal) and serves :func:`~heubr_gait.planning.cycle.plan_state`
and the knots. Internal: the public API and the planned cycle are in :mod:`heubr_gait.planning.cycle`; the leg
geometry in :mod:`heubr_gait.planning.leg_geometry`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from heubr_gait.compiled.check_grid import TRAJECTORIES
from heubr_gait.compiled.plan_eval import evaluate_plan, pack_trajectories
from heubr_gait.exceptions import GroundPenetration, HeubrGaitError, InvalidParameter, UnreachableStance
from heubr_gait.planning.gait_params import GaitParameters, check_gait
from heubr_gait.planning.leg_geometry import _FootState, _leg_ik, _pair, _rot_x, _rot_z, _rotating, _select
from heubr_gait.planning.splines import BatchPieces, batch_const, batch_periodic
from heubr_gait.robots.params import CONTACT_NAMES, RobotParameters

GROUND_TOLERANCE_M = 1e-9
"""A foot point may be at most this far below the ground [m]."""


def _check_parameters(gait: str, params: GaitParameters, robot: RobotParameters) -> None:
    """The planner's own checks of one candidate's parameters against the robot and the gait."""
    if abs(params.alpha - robot.alpha) > 1e-12:
        raise InvalidParameter("alpha", params.alpha, f"must equal the robot's alpha = {robot.alpha} rad")
    if abs(params.ball_alpha - robot.alpha_ball) > 1e-12:
        raise InvalidParameter(
            "alpha_ball", params.ball_alpha, f"must equal the robot's ankle-ball angle = {robot.alpha_ball} rad"
        )
    if gait == "C" and params.is_paper_order and params.foot_flat_fraction != 1.0:
        raise InvalidParameter(
            "foot_flat_fraction",
            params.foot_flat_fraction,
            "gait C in the paper's event order needs 1: Table I has C's toe still flat at Th and the text "
            "moves the rear pivot to the tip when the front foot is flat, so the front foot is flat at Th; "
            "set event_order = 'legacy' for another value",
        )


# ---------------------------------------------------------------- the plan
class _BatchPlan:
    """All trajectories of ``P`` candidate cycles ``[0, Tc]`` of one gait (left leads), built together.

    Every trajectory is a :class:`~heubr_gait.planning.splines.BatchTraj` (one row per candidate) and every method
    takes cycle times ``s`` of shape (P, N), one row per candidate, and returns arrays with that leading
    shape. One candidate is a batch of one (:class:`_CyclePlan`).
    """

    def __init__(self, gait: str, params: Sequence[GaitParameters], robot: RobotParameters) -> None:
        self.gait = check_gait(gait)
        for p in params:
            _check_parameters(gait, p, robot)
        self.params, self.robot = tuple(params), robot
        self._kernel_inputs: _KernelInputs | None = None
        P = self.size = len(params)

        def arr(name: str) -> np.ndarray:
            return np.array([float(getattr(p, name)) for p in params])

        r = robot
        c, cf, h, l8 = r.heel_back, r.ball_front, r.ankle_height, r.l_toe  # c: heel -> ankle, cf: ankle -> ball
        D, Tc, Td, Th = arr("D"), arr("Tc"), arr("Td"), arr("th")
        self.D, self.Tc, self.Td = D, Tc, Td
        a, a_ball = r.alpha_heel, r.alpha_ball  # bars ankle-heel (front foot) and ankle-ball (rear foot)
        toe_up = gait in ("B", "C")
        zero = np.zeros(P)
        self.rho_strike = (a - math.pi / 2 - arr("varphi1")) if toe_up else zero  # front foot pitch at strike
        t_ff = arr("t_foot_flat") if toe_up else zero
        t_ho = arr("t_heel_off") if toe_up else Td
        self.t_ff, self.t_ho = t_ff, t_ho

        # hip: periodic cubic splines through eqs. (3)-(4)
        x_h1, x_h3, H = arr("x_h1"), arr("x_h3"), arr("H")
        knots = [zero, Th, Td, Tc]
        xh = [-D + c + x_h1, -D + c + D / 2, c - x_h3, c + x_h1]
        resid = [xh[i] - D * knots[i] / Tc for i in range(4)]
        resid[3] = resid[0]
        self.hip_x_resid = batch_periodic(knots, resid, P)
        self.hip_z = batch_periodic(knots, [H, arr("mu") * H, H, H], P)

        rest = (0.0, 0.0)
        # front (left) foot: rotates about the heel at the origin until flat, then flat
        if toe_up:
            self.rho_left = (
                BatchPieces(0.0, P).c2([0.0, t_ff], [self.rho_strike, 0.0], rest, rest).const(Tc + 1.0, 0.0).build()
            )
        else:
            self.rho_left = batch_const(0.0, P)
        # rear (right) foot in double support: ankle = tip - R(sigma)(l8, 0) + R(rho)(-cf, h)
        self.rear_tip = np.stack([-D + c + cf + l8, zero], axis=-1)[:, None, :]
        rho_psi = math.pi / 2 - a_ball - arr("psi1")
        rho_phi = math.pi / 2 - a_ball - arr("phi1")
        if toe_up:
            self.rho_rear = (
                BatchPieces(0.0, P).const(t_ho, 0.0).c2([t_ho, Th, Td], [0.0, rho_psi, rho_phi], rest, rest).build()
            )
        else:
            self.rho_rear = batch_const(0.0, P)
        if gait == "C":
            sigma_gamma = -math.pi / 2 - arr("gamma")
            t_bt = arr("t_ball_to_tip")  # the toe leaves the ground here: foot and toe then turn about the tip
            self.sigma_rear = (
                BatchPieces(0.0, P).const(t_bt, 0.0).c2([t_bt, Td], [0.0, sigma_gamma], rest, rest).build()
            )
        elif gait == "B":
            self.sigma_rear = self.rho_rear  # toe locked to the foot
        else:
            self.sigma_rear = batch_const(0.0, P)

        # swing (right foot, [Td, Tc]) from the lift-off state to the next heel strike
        # The swing splines move the heel (the point that lands first), not the ankle.
        lo = self._rear_stance(Td[:, None])
        rho0, rhov0, rhoa0 = (x[:, 0] for x in lo.rho)
        tau0, tauv0, taua0 = (lo.sigma[i][:, 0] - lo.rho[i][:, 0] for i in range(3))
        heel_off = _rotating(lo.rho, -c, -h)
        (hx0, hz0), (hvx0, hvz0), (hax0, haz0) = ((lo.ankle[i][:, 0] + heel_off[i][:, 0]).T for i in range(3))
        tm = 0.5 * (Td + Tc)
        self.t_mid = tm
        # Every swing spline starts with the lift-off state (position, velocity, acceleration: C2) and ends at
        # the next heel strike at rest with zero acceleration. Height: the tip (the point that leaves last)
        # rises rest to rest to the mid-swing height, where the foot is flat; from there the heel (the point
        # that lands first) descends to the ground, so neither the lowest point of the first half nor that of
        # the second is left to chance.
        self.swing_x = BatchPieces(Td, P).c2([Td, Tc], [hx0, D], (hvx0, hax0), rest).build()
        # foot and toe pitch: to flat at mid-swing (at rest there), then to the heel-strike pitch
        self.swing_rho = (
            BatchPieces(Td, P)
            .c2([Td, tm], [rho0, 0.0], (rhov0, rhoa0), rest)
            .c2([tm, Tc], [0.0, self.rho_strike], rest, rest)
            .build()
        )
        self.swing_tau = BatchPieces(Td, P).c2([Td, tm], [tau0, 0.0], (tauv0, taua0), rest).const(Tc, 0.0).build()
        tip_z0 = hz0 + self._heel_to_tip_z(Td[:, None])[0][:, 0]  # the tip is the last point on the ground
        # The mid-swing sole height (clearance) and the tip's (first half) and heel's (second half) z: both
        # halves rest to rest, and at mid-swing the foot is flat with its pitch at rest, so heel and tip hand
        # over at equal height, velocity and acceleration.
        mid = arr("clearance")
        off = self._heel_to_tip_z(tm[:, None])
        self.sole_mid = mid
        self.swing_tip_z = BatchPieces(Td, P).c2([Td, tm], [tip_z0, mid], rest, rest).build()
        heel_start = (-off[1][:, 0], -off[2][:, 0])
        self.swing_heel_z = BatchPieces(tm, P).c2([tm, Tc], [mid - off[0][:, 0], 0.0], heel_start, rest).build()

    def kernel_inputs(self) -> _KernelInputs:
        """The plan as the compiled evaluation and check take it, made once (:class:`_KernelInputs`)."""
        if self._kernel_inputs is None:
            xs, cs, ms = pack_trajectories([getattr(self, name) for name in TRAJECTORIES])
            times = np.ascontiguousarray(np.stack([self.D, self.Tc, self.Td, self.t_mid, self.rear_tip[:, 0, 0]]))
            r = self.robot
            geometry = np.array([r.heel_back, r.ball_front, r.ankle_height, r.l_toe, r.l_thigh, r.l_shank])
            self._kernel_inputs = _KernelInputs(xs, cs, ms, times, geometry)
        return self._kernel_inputs

    def _heel_to_tip_z(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """z of tip minus heel of the swing foot [m], with its derivatives: ``R(rho)(2c, 0) + R(sigma)(l8, 0)``."""
        r = self.robot
        rho = self.swing_rho(s)
        tau = self.swing_tau(s)
        sigma = (rho[0] + tau[0], rho[1] + tau[1], rho[2] + tau[2])
        foot, toe = _rotating(rho, r.heel_back + r.ball_front, 0.0), _rotating(sigma, r.l_toe, 0.0)
        return foot[0][..., 1] + toe[0][..., 1], foot[1][..., 1] + toe[1][..., 1], foot[2][..., 1] + toe[2][..., 1]

    # --- feet over [0, Tc] with the left leading
    def _rear_stance(self, s: np.ndarray) -> _FootState:
        r = self.robot
        rho, sigma = self.rho_rear(s), self.sigma_rear(s)
        tp = _rotating(sigma, r.l_toe, 0.0)
        fp = _rotating(rho, -r.ball_front, r.ankle_height)
        ankle = (self.rear_tip - tp[0] + fp[0], fp[1] - tp[1], fp[2] - tp[2])
        return _FootState(ankle, rho, sigma)

    def _swing(self, s: np.ndarray) -> _FootState:
        r = self.robot
        x, rho, tau = self.swing_x(s), self.swing_rho(s), self.swing_tau(s)
        off = self._heel_to_tip_z(s)
        tip_z, heel_z = self.swing_tip_z(s), self.swing_heel_z(s)
        first = s < self.t_mid[:, None]
        z = tuple(np.where(first, tip_z[i] - off[i], heel_z[i]) for i in range(3))
        heel_to_ankle = _rotating(rho, r.heel_back, r.ankle_height)
        ankle = tuple(_pair(x[i], z[i]) + heel_to_ankle[i] for i in range(3))
        sigma = (rho[0] + tau[0], rho[1] + tau[1], rho[2] + tau[2])
        return _FootState((ankle[0], ankle[1], ankle[2]), rho, sigma)

    def left_foot(self, s: np.ndarray) -> _FootState:
        r = self.robot
        rho = self.rho_left(s)
        ankle = _rotating(rho, r.heel_back, r.ankle_height)  # about the heel at the origin
        return _FootState((ankle[0], ankle[1], ankle[2]), rho, rho)

    def right_foot(self, s: np.ndarray) -> _FootState:
        return _select(s < self.Td[:, None], self._rear_stance(s), self._swing(s))

    def hip(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        D, Tc = self.D[:, None], self.Tc[:, None]
        xr = self.hip_x_resid(s)
        x = (xr[0] + D * s / Tc, xr[1] + D / Tc, xr[2])
        z = self.hip_z(s)
        return (
            _pair(x[0], z[0]),
            _pair(x[1], z[1]),
            _pair(x[2], z[2]),
        )

    def positions(self, s: np.ndarray) -> _Positions:
        """What the reach and ground checks need at ``s`` (P, N): hip and ankles, the contact points' heights.

        The positions of :meth:`evaluate` and :meth:`points` by the same operations (tested equal to the
        last bit), without the rates and the points' x, each angle's cosine and sine taken once.
        """
        r = self.robot
        cb, cf, h, l8 = r.heel_back, r.ball_front, r.ankle_height, r.l_toe
        hip_x = self.hip_x_resid.position(s) + self.D[:, None] * s / self.Tc[:, None]
        hip_z = self.hip_z.position(s)
        rho_l = self.rho_left.position(s)
        cl, sl = np.cos(rho_l), np.sin(rho_l)
        left = (_rot_x(cl, sl, cb, h), _rot_z(cl, sl, cb, h))
        rho, sigma = self.rho_rear.position(s), self.sigma_rear.position(s)
        cr, sr, cs, ss = np.cos(rho), np.sin(rho), np.cos(sigma), np.sin(sigma)
        tip = self.rear_tip
        rear = (
            tip[..., 0] - _rot_x(cs, ss, l8, 0.0) + _rot_x(cr, sr, -cf, h),
            tip[..., 1] - _rot_z(cs, ss, l8, 0.0) + _rot_z(cr, sr, -cf, h),
        )
        x, srho, stau = self.swing_x.position(s), self.swing_rho.position(s), self.swing_tau.position(s)
        ssigma = srho + stau
        cw, sw, cws, sws = np.cos(srho), np.sin(srho), np.cos(ssigma), np.sin(ssigma)
        off = _rot_z(cw, sw, cb + cf, 0.0) + _rot_z(cws, sws, l8, 0.0)
        z = np.where(s < self.t_mid[:, None], self.swing_tip_z.position(s) - off, self.swing_heel_z.position(s))
        swing = (x + _rot_x(cw, sw, cb, h), z + _rot_z(cw, sw, cb, h))
        stance = s < self.Td[:, None]
        right = (np.where(stance, rear[0], swing[0]), np.where(stance, rear[1], swing[1]))
        c_rho, s_rho = np.where(stance, cr, cw), np.where(stance, sr, sw)
        c_sig, s_sig = np.where(stance, cs, cws), np.where(stance, ss, sws)
        heights = []
        for az, (c1, s1), (c2, s2) in ((left[1], (cl, sl), (cl, sl)), (right[1], (c_rho, s_rho), (c_sig, s_sig))):
            ball = az + _rot_z(c1, s1, cf, -h)
            heights += [az + _rot_z(c1, s1, -cb, -h), ball, ball + _rot_z(c2, s2, l8, 0.0)]
        return _Positions((hip_x, hip_z), left, right, np.stack(heights, axis=-1))

    def evaluate(self, s: np.ndarray) -> _Evaluation:
        """Hip and both feet at ``s`` (P, N), each trajectory evaluated once."""
        return _Evaluation(self.hip(s), self.left_foot(s), self.right_foot(s))

    def state(self, s: np.ndarray, ev: _Evaluation | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, v, a (P, N, 11) at cycle times ``s`` (P, N) in ``[0, Tc]`` (left leads)."""
        r = self.robot
        ev = ev or self.evaluate(s)
        hip = ev.hip
        q, v, a = (np.zeros(s.shape + (11,)) for _ in range(3))
        for out, i in ((q, 0), (v, 1), (a, 2)):
            out[..., 0:2] = hip[i]
        for col, foot in ((3, ev.left), (7, ev.right)):
            thigh, shank = _leg_ik(hip, foot.ankle, r.l_thigh, r.l_shank)
            for out, i in ((q, 0), (v, 1), (a, 2)):
                out[..., col] = thigh[i]  # hip joint (trunk upright)
                out[..., col + 1] = shank[i] - thigh[i]  # knee
                out[..., col + 2] = foot.rho[i] - shank[i]  # ankle
                out[..., col + 3] = foot.sigma[i] - foot.rho[i]  # toe
        return q, v, a

    def points(self, s: np.ndarray, ev: _Evaluation | None = None) -> np.ndarray:
        """Contact points (x, z) (P, N, 6, 2) at cycle times ``s`` (P, N)."""
        ev = ev or self.evaluate(s)
        return np.concatenate([ev.left.points(self.robot), ev.right.points(self.robot)], axis=-2)

    def failures(self, s: np.ndarray, positions: _Positions | None = None) -> list[HeubrGaitError | None]:
        """Per candidate, the error :meth:`check` raises for it at ``s`` (P, M), or None.

        ``positions``: :meth:`positions` at ``s``, if known.
        """
        r = self.robot
        at = positions if positions is not None else self.positions(s)
        available = np.array([p.max_leg_extension for p in self.params]) * r.leg_length
        shortest = abs(r.l_thigh - r.l_shank) + 1e-6
        out: list[HeubrGaitError | None] = [None] * self.size
        reach = []
        for ankle in (at.left, at.right):
            L = np.hypot(ankle[0] - at.hip[0], ankle[1] - at.hip[1])
            reach.append((L, (L > available[:, None]) | (L < shortest) | ~np.isfinite(L)))
        z = at.points_z
        below = ~(z >= -GROUND_TOLERANCE_M)
        for k in np.flatnonzero(reach[0][1].any(axis=1) | reach[1][1].any(axis=1) | below.any(axis=(1, 2))):
            for leg, (L, bad_mask) in zip(("left", "right"), reach, strict=True):
                bad = np.flatnonzero(bad_mask[k])
                if bad.size:
                    i = int(bad[np.argmax(L[k, bad])])
                    out[k] = UnreachableStance(self.gait, float(s[k, i]), leg, float(L[k, i]), float(available[k]))
                    break
            if out[k] is None:
                bad_i, bad_c = np.nonzero(below[k])
                i, c = int(bad_i[0]), int(bad_c[0])
                out[k] = GroundPenetration(self.gait, float(s[k, i]), CONTACT_NAMES[c], float(z[k, i, c]))
        return out

    def discontinuities(self) -> tuple[float, ...]:
        """None: every piece is C2 and hands over with equal velocity and acceleration (jerks jump)."""
        return ()


@dataclass(frozen=True)
class _Evaluation:
    """Hip (p, v, a) and both feet of a batch at some cycle times."""

    hip: tuple[np.ndarray, np.ndarray, np.ndarray]
    left: _FootState
    right: _FootState


@dataclass(frozen=True)
class _Positions:
    """Hip, left and right ankle as (x, z) pairs of (P, N) arrays, and the contact points' z (P, N, 6) [m]."""

    hip: tuple[np.ndarray, np.ndarray]
    left: tuple[np.ndarray, np.ndarray]
    right: tuple[np.ndarray, np.ndarray]
    points_z: np.ndarray

    @staticmethod
    def of(plan: _BatchPlan, s: np.ndarray, ev: _Evaluation) -> _Positions:
        """The positions of a full evaluation ``ev`` at ``s``."""

        def pair(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return x[..., 0], x[..., 1]

        return _Positions(pair(ev.hip[0]), pair(ev.left.ankle[0]), pair(ev.right.ankle[0]), plan.points(s, ev)[..., 1])


def _squeeze(foot: _FootState) -> _FootState:
    def one(x: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return x[0][0], x[1][0], x[2][0]

    return _FootState(one(foot.ankle), one(foot.rho), one(foot.sigma))


class _CyclePlan:
    """All trajectories of one cycle ``[0, Tc]`` (left leads): a :class:`_BatchPlan` of one candidate.

    Its methods take cycle times ``s`` of shape (N,) and return arrays without the candidate axis.
    """

    def __init__(self, gait: str, params: GaitParameters, robot: RobotParameters) -> None:
        self.batch = _BatchPlan(gait, [params], robot)
        self.gait, self.p, self.robot = self.batch.gait, params, robot

    def left_foot(self, s: np.ndarray) -> _FootState:
        return _squeeze(self.batch.left_foot(np.asarray(s, dtype=float)[None]))

    def right_foot(self, s: np.ndarray) -> _FootState:
        return _squeeze(self.batch.right_foot(np.asarray(s, dtype=float)[None]))

    def hip(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        hip = self.batch.hip(np.asarray(s, dtype=float)[None])
        return hip[0][0], hip[1][0], hip[2][0]

    def state(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, v, a ``(N, 11)`` at cycle times ``s`` in ``[0, Tc]`` (left leads)."""
        q, v, a = self.batch.state(np.asarray(s, dtype=float)[None])
        return q[0], v[0], a[0]

    def points(self, s: np.ndarray) -> np.ndarray:
        """Contact points (x, z) ``(N, 6, 2)`` at cycle times ``s``."""
        return self.batch.points(np.asarray(s, dtype=float)[None])[0]

    def discontinuities(self) -> tuple[float, ...]:
        return self.batch.discontinuities()


# ---------------------------------------------------------------- public functions


@dataclass(frozen=True)
class _KernelInputs:
    """A plan as the compiled kernels take it (:mod:`heubr_gait.compiled.plan_eval`, ``check_grid``).

    ``xs`` (10, P, M + 1) breakpoints [s], ``cs`` (10, P, 4, M) coefficients, ``ms`` (10,) piece counts of the
    trajectories in :data:`heubr_gait.compiled.check_grid.TRAJECTORIES` order; ``times`` (5, P) ``D`` [m],
    ``Tc``, ``Td``, ``t_mid`` [s] and the rear tip's x [m]; ``geometry`` (6,) the robot's ``heel_back``,
    ``ball_front``, ``ankle_height``, ``l_toe``, ``l_thigh``, ``l_shank`` [m].
    """

    xs: np.ndarray
    cs: np.ndarray
    ms: np.ndarray
    times: np.ndarray
    geometry: np.ndarray


@dataclass(frozen=True)
class _Compiled:
    """The joint state and contact points of a batch at some cycle times (P, N), from the compiled
    evaluation (:mod:`heubr_gait.compiled.plan_eval`).

    Attributes:
        q, v, a: (P, N, 11) as :meth:`_BatchPlan.state` [m, rad and their rates].
        points: (P, N, 6, 2) as :meth:`_BatchPlan.points` [m].
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    points: np.ndarray


def _evaluate_compiled(plan: _BatchPlan, s: np.ndarray) -> _Compiled:
    """:meth:`_BatchPlan.state` and :meth:`_BatchPlan.points` at ``s`` (P, N) in one compiled pass (equal to
    the numpy evaluation to rounding, tested)."""
    k = plan.kernel_inputs()
    q, v, a, points = evaluate_plan(k.xs, k.cs, k.ms, k.times, k.geometry, np.ascontiguousarray(s, dtype=float))
    return _Compiled(q, v, a, points)
