"""Cubic-spline planning of one walking cycle of gaits A, B and C (section III of the paper).

What is planned, in the world frame (x forward, z up, ground z = 0, origin at
the front (left) heel at ``t = 0``; the left leg leads in ``[0, Tc)``):

- the hip (the trunk frame's origin): a periodic cubic spline through the knots
  of eqs. (3)-(4) at ``0, Th, Td, Tc`` (x with its drift ``D t / Tc`` removed),
  so it is C2 everywhere, also from one step to the next; the trunk is upright;
- each foot as a pivot and angles: the foot pitch ``rho`` and the toe pitch
  ``sigma`` about +y (positive turns +z towards +x; ``rho > 0`` lifts the heel,
  ``rho < 0`` lifts the toes) are cubic pieces through the angles of Table I,
  and the ankle follows from the point the foot rotates about (see
  :mod:`heubr_gait.contacts`), so that point stays exactly still; every
  rotation starts and ends at rest with zero angular acceleration (the front
  foot lowering about its heel, the rear foot rolling about the ball and the
  tip, C's toe pushing off);
- the swing foot (right, ``[Td, Tc)``): the heel's x from lift-off to the next
  heel strike; the tip's height rising to the mid-swing height (at least
  ``clearance``), where the foot is flat and its pitch at rest, then the heel's
  height descending to the ground; foot and toe pitch to flat at mid-swing, then
  to the heel-strike pitch. Each piece starts with the state where the previous
  mode ends (position, velocity, acceleration) and ends at rest;
- the legs by inverse kinematics (knee bent forward), with exact velocities and
  accelerations from the derivatives of the constraint ``hip + thigh + shank =
  ankle`` (no finite differences).

Every piece is a cubic spline; a piece that must start and end with a
given velocity *and* acceleration gets one extra knot near each end, whose
value is solved for (:meth:`~heubr_gait.splines.Pieces.c2`; the planner builds
the same splines with :class:`~heubr_gait.splines.BatchPieces`, for many
candidate cycles at once: :func:`plan_cycles`). So position, velocity and
acceleration are continuous everywhere, at every contact event and across the
seam between cycles (C2, as the paper asks); only the jerk jumps.
:attr:`PlannedCycle.discontinuities` is empty.

The paper's knots are reproduced independently by :func:`knot_positions`
(eqs. (3)-(8) as printed, with the fixes of ``docs/conventions.md``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from heubr_gait.arrays import readonly_copy
from heubr_gait.contacts import contacts_at, phase_at, support_interval
from heubr_gait.exceptions import GroundPenetration, HeubrGaitError, InvalidParameter, UnreachableStance
from heubr_gait.gait_params import GaitParameters, check_gait
from heubr_gait.inputs import check_samples_per_cycle
from heubr_gait.params import CONTACT_NAMES, HEUBR1, RobotParameters
from heubr_gait.splines import BatchPieces, batch_const, batch_periodic

GROUND_TOLERANCE_M = 1e-9
"""A foot point may be at most this far below the ground [m]."""
_CHECK_SAMPLES = 2001  # the reach and ground checks also run on this grid over [0, Tc]


@dataclass(frozen=True)
class PlannedCycle:
    """One planned walking cycle sampled at ``t = k dt`` over ``[0, Tc)``.

    Attributes:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        params: the gait parameters.
        t: ``(N,)`` sample times [s].
        q: ``(N, 11)`` Pinocchio configuration (base_x [m], base_z [m], base_pitch [rad], 8 joints [rad]).
        v: ``(N, 11)`` its exact time derivative [m/s, rad/s].
        a: ``(N, 11)`` its exact second derivative [m/s^2, rad/s^2].
        phase: ``(N,)`` ``"DS"`` or ``"SS"``.
        contacts: ``(N, 6)`` which contact points are on the ground (CONTACT_NAMES order).
        support_min_x: ``(N,)`` smallest x of the points on the ground [m].
        support_max_x: ``(N,)`` largest x of the points on the ground [m].
        discontinuities: instants in ``[0, Tc)`` [s] where accelerations may jump (none: the plan is C2).
        locked_joints: the toe joints for gaits A and B (held at 0), ``()`` for C.
        contact_positions: ``(N, 6, 2)`` (x, z) of the contact points in the world [m].
    """

    gait: str
    params: GaitParameters
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    phase: np.ndarray
    contacts: np.ndarray
    support_min_x: np.ndarray
    support_max_x: np.ndarray
    discontinuities: tuple[float, ...]
    locked_joints: tuple[str, ...]
    contact_positions: np.ndarray

    @property
    def n_samples(self) -> int:
        """Number of samples ``N``."""
        return int(self.t.shape[0])


def _rot(theta: np.ndarray, vx: float, vz: float) -> np.ndarray:
    """``R_y(theta) (vx, vz)`` in (x, z), shape ``theta.shape + (2,)``."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([vx * c + vz * s, -vx * s + vz * c], axis=-1)


def _rot_d(theta: np.ndarray, vx: float, vz: float) -> np.ndarray:
    """``dR_y/dtheta (vx, vz)``."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([-vx * s + vz * c, -vx * c - vz * s], axis=-1)


def _rotating(th: tuple[np.ndarray, np.ndarray, np.ndarray], vx: float, vz: float) -> tuple[np.ndarray, ...]:
    """Position, velocity, acceleration of ``R(theta(t)) (vx, vz)``."""
    p, v, a = th
    r, rd = _rot(p, vx, vz), _rot_d(p, vx, vz)
    return r, v[..., None] * rd, a[..., None] * rd - (v**2)[..., None] * r


@dataclass
class _FootState:
    """Ankle (x, z) and foot / toe pitch with their derivatives, each ``(N, 2)`` or ``(N,)``."""

    ankle: tuple[np.ndarray, np.ndarray, np.ndarray]
    rho: tuple[np.ndarray, np.ndarray, np.ndarray]
    sigma: tuple[np.ndarray, np.ndarray, np.ndarray]

    def points(self, robot: RobotParameters) -> np.ndarray:
        """Heel, ball, tip (x, z), shape ``(N, 3, 2)``."""
        cb, cf, h = robot.heel_back, robot.ball_front, robot.ankle_height
        ankle, rho, sigma = self.ankle[0], self.rho[0], self.sigma[0]
        heel = ankle + _rot(rho, -cb, -h)
        ball = ankle + _rot(rho, cf, -h)
        tip = ball + _rot(sigma, robot.l_toe, 0.0)
        return np.stack([heel, ball, tip], axis=-2)


def _select(mask: np.ndarray, x: _FootState, y: _FootState) -> _FootState:
    """``x`` where ``mask`` else ``y``."""

    def sel(u: tuple[np.ndarray, ...], w: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for ui, wi in zip(u, w, strict=True):
            m = mask if ui.ndim == mask.ndim else mask[..., None]
            out.append(np.where(m, ui, wi))
        return out[0], out[1], out[2]

    return _FootState(sel(x.ankle, y.ankle), sel(x.rho, y.rho), sel(x.sigma, y.sigma))


def _leg_ik(
    hip: tuple[np.ndarray, ...], ankle: tuple[np.ndarray, ...], l_thigh: float, l_shank: float
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """Thigh and shank pitch (p, v, a) from hip and ankle (p, v, a), knee bent forward.

    The thigh points from the hip along ``w(th_t) = (-sin th_t, -cos th_t)``, the
    shank from the knee along ``w(th_s)``; ``l_thigh w(th_t) + l_shank w(th_s) =
    ankle - hip`` is differentiated once and twice and solved for the rates.
    Arrays ``(..., 2)`` in, ``(...)`` out.
    """
    d, dv, da = (ankle[i] - hip[i] for i in range(3))
    L = np.hypot(d[..., 0], d[..., 1])
    phi = np.arctan2(-d[..., 0], -d[..., 1])
    a3 = np.arccos(np.clip((l_thigh**2 + L**2 - l_shank**2) / (2 * l_thigh * L), -1.0, 1.0))
    a2 = np.arccos(np.clip((l_shank**2 + L**2 - l_thigh**2) / (2 * l_shank * L), -1.0, 1.0))
    tt, ts = phi - a3, phi + a2
    # J = [l_thigh w'(tt), l_shank w'(ts)], w'(th) = (-cos th, sin th)
    ct, st, cs, ss = np.cos(tt), np.sin(tt), np.cos(ts), np.sin(ts)
    j00, j10 = -l_thigh * ct, l_thigh * st
    j01, j11 = -l_shank * cs, l_shank * ss
    det = j00 * j11 - j01 * j10

    def solve(rx: np.ndarray, rz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (j11 * rx - j01 * rz) / det, (-j10 * rx + j00 * rz) / det

    tt_v, ts_v = solve(dv[..., 0], dv[..., 1])
    # J qdd = d'' + l_thigh w(tt) tt'^2 + l_shank w(ts) ts'^2, w(th) = (-sin th, -cos th)
    rx = da[..., 0] - l_thigh * st * tt_v**2 - l_shank * ss * ts_v**2
    rz = da[..., 1] - l_thigh * ct * tt_v**2 - l_shank * cs * ts_v**2
    tt_a, ts_a = solve(rx, rz)
    return (tt, tt_v, tt_a), (ts, ts_v, ts_a)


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

    Every trajectory is a :class:`~heubr_gait.splines.BatchTraj` (one row per candidate) and every method
    takes cycle times ``s`` of shape (P, N), one row per candidate, and returns arrays with that leading
    shape. One candidate is a batch of one (:class:`_CyclePlan`).
    """

    def __init__(self, gait: str, params: Sequence[GaitParameters], robot: RobotParameters) -> None:
        self.gait = check_gait(gait)
        for p in params:
            _check_parameters(gait, p, robot)
        self.params, self.robot = tuple(params), robot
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
        ankle = tuple(np.stack([x[i], z[i]], axis=-1) + heel_to_ankle[i] for i in range(3))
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
            np.stack([x[0], z[0]], axis=-1),
            np.stack([x[1], z[1]], axis=-1),
            np.stack([x[2], z[2]], axis=-1),
        )

    def positions(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Hip, left and right ankle (P, N, 2) and the contact points (P, N, 6, 2) at ``s`` (P, N) [m].

        The positions of :meth:`evaluate` and :meth:`points` (the same operations, tested equal), without
        the rates: what the reach and ground checks need on their grid.
        """
        r = self.robot
        hip = np.stack(
            [self.hip_x_resid.position(s) + self.D[:, None] * s / self.Tc[:, None], self.hip_z.position(s)], -1
        )
        rho_l = self.rho_left.position(s)
        left_ankle = _rot(rho_l, r.heel_back, r.ankle_height)
        rho, sigma = self.rho_rear.position(s), self.sigma_rear.position(s)
        rear_ankle = self.rear_tip - _rot(sigma, r.l_toe, 0.0) + _rot(rho, -r.ball_front, r.ankle_height)
        x, srho, stau = self.swing_x.position(s), self.swing_rho.position(s), self.swing_tau.position(s)
        ssigma = srho + stau
        off = _rot(srho, r.heel_back + r.ball_front, 0.0)[..., 1] + _rot(ssigma, r.l_toe, 0.0)[..., 1]
        z = np.where(s < self.t_mid[:, None], self.swing_tip_z.position(s) - off, self.swing_heel_z.position(s))
        swing_ankle = np.stack([x, z], axis=-1) + _rot(srho, r.heel_back, r.ankle_height)
        stance = s < self.Td[:, None]
        right_ankle = np.where(stance[..., None], rear_ankle, swing_ankle)
        right_rho, right_sigma = np.where(stance, rho, srho), np.where(stance, sigma, ssigma)
        cb, cf, h = r.heel_back, r.ball_front, r.ankle_height
        points = []
        for ankle, fr, fs in ((left_ankle, rho_l, rho_l), (right_ankle, right_rho, right_sigma)):
            ball = ankle + _rot(fr, cf, -h)
            points += [ankle + _rot(fr, -cb, -h), ball, ball + _rot(fs, r.l_toe, 0.0)]
        return hip, left_ankle, right_ankle, np.stack(points, axis=-2)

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

    def failures(
        self,
        s: np.ndarray,
        positions: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None,
    ) -> list[HeubrGaitError | None]:
        """Per candidate, the error :meth:`check` raises for it at ``s`` (P, M), or None.

        ``positions``: :meth:`positions` at ``s``, if known.
        """
        r = self.robot
        hip, left_ankle, right_ankle, points = positions if positions is not None else self.positions(s)
        available = np.array([p.max_leg_extension for p in self.params]) * r.leg_length
        shortest = abs(r.l_thigh - r.l_shank) + 1e-6
        out: list[HeubrGaitError | None] = [None] * self.size
        reach = []
        for ankle in (left_ankle, right_ankle):
            d = ankle - hip
            L = np.hypot(d[..., 0], d[..., 1])
            reach.append((L, (L > available[:, None]) | (L < shortest) | ~np.isfinite(L)))
        z = points[..., 1]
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

    def check(self, s: np.ndarray) -> None:
        """Raise (for the first failing candidate) if a leg cannot reach or a foot point is below the ground."""
        for error in self.failures(s):
            if error is not None:
                raise error

    def discontinuities(self) -> tuple[float, ...]:
        """None: every piece is C2 and hands over with equal velocity and acceleration (jerks jump)."""
        return ()


@dataclass(frozen=True)
class _Evaluation:
    """Hip (p, v, a) and both feet of a batch at some cycle times."""

    hip: tuple[np.ndarray, np.ndarray, np.ndarray]
    left: _FootState
    right: _FootState


def _take(x: tuple[np.ndarray, ...], idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A (p, v, a) triple of arrays (P, W, ...) at the instants ``idx`` (P, N) of each row."""

    def one(y: np.ndarray) -> np.ndarray:
        return np.take_along_axis(y, idx if y.ndim == 2 else idx[..., None], axis=1)

    return one(x[0]), one(x[1]), one(x[2])


def _take_foot(foot: _FootState, idx: np.ndarray) -> _FootState:
    return _FootState(_take(foot.ankle, idx), _take(foot.rho, idx), _take(foot.sigma, idx))


def _distinct(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each row's distinct values ``u`` (P, W; short rows padded with their last value) and ``where`` (P, M)
    with ``s = u[where]`` row by row."""
    order = np.argsort(s, axis=1, kind="stable")
    ss = np.take_along_axis(s, order, axis=1)
    new = np.concatenate([np.ones((len(s), 1), dtype=bool), np.diff(ss, axis=1) != 0], axis=1)
    rank = np.cumsum(new, axis=1) - 1
    where = np.empty_like(rank)
    np.put_along_axis(where, order, rank, axis=1)
    u = np.repeat(ss[:, -1:], int(rank.max()) + 1, axis=1)
    np.put_along_axis(u, rank, ss, axis=1)
    return u, where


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

    def check(self, s: np.ndarray) -> None:
        """Raise if a leg cannot reach or a foot point is below the ground at some ``s``."""
        self.batch.check(np.asarray(s, dtype=float)[None])

    def discontinuities(self) -> tuple[float, ...]:
        return self.batch.discontinuities()


# ---------------------------------------------------------------- public functions
def _sample_times(params: GaitParameters, dt: float) -> np.ndarray:
    n_float = params.Tc / dt
    n = round(n_float) if abs(n_float - round(n_float)) < 1e-9 else math.ceil(n_float)
    return np.arange(n) * dt


def _check_step(params: GaitParameters, dt: float | None) -> float:
    step = params.dt if dt is None else dt
    if isinstance(step, bool) or not isinstance(step, (int, float)) or not 0.0 < step < params.Tc:
        raise InvalidParameter("dt", step, f"0 < dt < Tc = {params.Tc} s")
    check_samples_per_cycle(params.Tc, float(step))  # before anything is allocated
    return float(step)


def _planned(gait: str, params: Sequence[GaitParameters], steps: Sequence[float], robot: RobotParameters) -> list:
    """The planned cycles of candidates with the same number of samples, or the errors that stop them.

    One :class:`_BatchPlan` for all; every trajectory is evaluated once, on each candidate's samples and
    its check grid together. Returns, per candidate, a :class:`PlannedCycle` or the error
    :func:`plan_cycle` raises for it.
    """
    plan = _BatchPlan(gait, params, robot)
    t = np.stack([_sample_times(p, dt) for p, dt in zip(params, steps, strict=True)])
    grid = np.stack([np.linspace(0.0, p.Tc, _CHECK_SAMPLES) for p in params])
    s = np.concatenate([t, grid], axis=1)
    n = t.shape[1]
    if n > _CHECK_SAMPLES // 2:
        # dense samples (1 ms) fall on the check grid: evaluate each distinct instant once (the same numbers)
        u, where = _distinct(s)
        ev = plan.evaluate(u)
        at = where[:, :n]
        sampled = _Evaluation(_take(ev.hip, at), _take_foot(ev.left, at), _take_foot(ev.right, at))
        at_u = (ev.hip[0], ev.left.ankle[0], ev.right.ankle[0], plan.points(u, ev))
        checked = tuple(np.take_along_axis(x, where.reshape(where.shape + (1,) * (x.ndim - 2)), axis=1) for x in at_u)
    else:
        # sparse samples: rates on the samples, positions only on the check grid
        sampled = plan.evaluate(t)
        on_grid = plan.positions(grid)
        at_t = (sampled.hip[0], sampled.left.ankle[0], sampled.right.ankle[0], plan.points(t, sampled))
        checked = tuple(np.concatenate([x, y], axis=1) for x, y in zip(at_t, on_grid, strict=True))
    errors = plan.failures(s, checked)  # type: ignore[arg-type]
    failing = any(e is not None for e in errors)  # their states are dropped: no warnings from them
    with np.errstate(divide="ignore" if failing else "warn", invalid="ignore" if failing else "warn"):
        q, v, a = plan.state(t, sampled)
        points = plan.points(t, sampled)
    locked = ("left_toe_joint", "right_toe_joint") if gait in ("A", "B") else ()
    out: list = []
    for k, p in enumerate(params):
        if errors[k] is not None:
            out.append(errors[k])
            continue
        tk = t[k]
        contacts = contacts_at(gait, p, tk)
        lo, hi = support_interval(points[k, ..., 0], contacts)
        out.append(
            PlannedCycle(
                gait=gait,
                params=p,
                t=readonly_copy(tk),
                q=readonly_copy(q[k]),
                v=readonly_copy(v[k]),
                a=readonly_copy(a[k]),
                phase=readonly_copy(phase_at(p, tk)),
                contacts=readonly_copy(contacts),
                support_min_x=readonly_copy(lo),
                support_max_x=readonly_copy(hi),
                discontinuities=plan.discontinuities(),
                locked_joints=locked,
                contact_positions=readonly_copy(points[k]),
            )
        )
    return out


def plan_cycle(
    gait: str, params: GaitParameters, dt: float | None = None, robot: RobotParameters = HEUBR1
) -> PlannedCycle:
    """Plan one walking cycle of gait ``gait`` and sample it at ``t = k dt`` over ``[0, Tc)``.

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        params: the gait parameters.
        dt: sampling step [s]; ``None`` takes ``params.dt`` (1 ms by default).
        robot: the robot's geometry.

    Raises:
        InvalidParameter: unknown gait, bad ``dt``, or ``params.alpha`` differs from the robot's;
            ``TooMuchWork`` (a subclass) if ``Tc / dt`` exceeds ``heubr_gait.inputs.MAX_SAMPLES_PER_CYCLE``.
        UnreachableStance: a leg would have to be longer than ``max_leg_extension`` of its length.
        GroundPenetration: a foot point would go below the ground.
    """
    check_gait(gait)
    step = _check_step(params, dt)
    result = _planned(gait, [params], [step], robot)[0]
    if isinstance(result, HeubrGaitError):
        raise result
    return result


def plan_cycles(
    gait: str, params_list: Sequence[GaitParameters], dt: float | None = None, robot: RobotParameters = HEUBR1
) -> list[PlannedCycle]:
    """:func:`plan_cycle` of many candidate parameter sets of one gait, in order.

    Equal to ``[plan_cycle(gait, p, dt, robot) for p in params_list]`` (tested), and faster for a search:
    the candidates with the same number of samples are planned as one batch (their spline pieces solved
    together, every trajectory evaluated once for all of them). The first candidate that
    :func:`plan_cycle` would refuse raises its error.

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        params_list: the candidates' gait parameters.
        dt: sampling step [s]; ``None`` takes each candidate's ``params.dt``.
        robot: the robot's geometry.
    """
    check_gait(gait)
    params_list = list(params_list)
    steps = []
    for j, p in enumerate(params_list):
        try:
            steps.append(_check_step(p, dt))
            _check_parameters(gait, p, robot)
        except HeubrGaitError:
            plan_cycles(gait, params_list[:j], dt, robot)  # an earlier candidate's error comes first
            raise
    groups: dict[int, list[int]] = {}
    for k, (p, step) in enumerate(zip(params_list, steps, strict=True)):
        groups.setdefault(len(_sample_times(p, step)), []).append(k)
    results: list = [None] * len(params_list)
    for members in groups.values():
        planned = _planned(gait, [params_list[k] for k in members], [steps[k] for k in members], robot)
        for k, r in zip(members, planned, strict=True):
            results[k] = r
    for r in results:
        if isinstance(r, HeubrGaitError):
            raise r
    return results


def _periodic(params: GaitParameters, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    k = np.floor(t / params.Tc)
    s = t - k * params.Tc
    s = np.clip(s, 0.0, params.Tc)
    return k.astype(int), s


def plan_state(
    gait: str, params: GaitParameters, t: float | np.ndarray, robot: RobotParameters = HEUBR1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Configuration, velocity and acceleration at any time(s) ``t`` [s], the cycle repeated.

    Step ``k`` (``t`` in ``[k Tc, (k+1) Tc)``) is step 0 shifted by ``k D`` in x,
    with the legs swapped when ``k`` is odd. Returns arrays of shape ``(11,)``
    for a scalar ``t``, else ``(N, 11)``. The cycle is checked as in
    :func:`plan_cycle` (same errors).
    """
    check_gait(gait)
    plan = _CyclePlan(gait, params, robot)
    plan.check(np.linspace(0.0, params.Tc, _CHECK_SAMPLES))
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    k, s = _periodic(params, tt)
    q, v, a = plan.state(s)
    odd = (k % 2) == 1
    for x in (q, v, a):
        left = x[odd, 3:7].copy()
        x[odd, 3:7] = x[odd, 7:11]
        x[odd, 7:11] = left
    q[:, 0] += k * params.D
    if np.ndim(t) == 0:
        return q[0], v[0], a[0]
    return q, v, a


def contact_points_in_world(
    gait: str, params: GaitParameters, t: float | np.ndarray, robot: RobotParameters = HEUBR1
) -> np.ndarray:
    """(x, z) [m] of the six contact points (CONTACT_NAMES order) at time(s) ``t``, shape ``(..., 6, 2)``.

    Computed with the planner's own planar kinematics (the tests check it
    against Pinocchio's frames).
    """
    check_gait(gait)
    plan = _CyclePlan(gait, params, robot)
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    k, s = _periodic(params, tt)
    pts = plan.points(s)
    odd = (k % 2) == 1
    left = pts[odd, 0:3].copy()
    pts[odd, 0:3] = pts[odd, 3:6]
    pts[odd, 3:6] = left
    pts[..., 0] += (k * params.D)[:, None]
    return pts[0] if np.ndim(t) == 0 else pts


def knot_times(params: GaitParameters) -> tuple[float, float, float, float]:
    """The knot instants ``0, Th, Td, Tc`` [s] of eqs. (3)-(8) for ``k = 0``."""
    return (0.0, params.th, params.Td, params.Tc)


def table1_angles(gait: str, params: GaitParameters, alpha: float) -> dict[str, tuple[float, float, float]]:
    """Table I: ``q1i``, ``q7i``, ``q8i`` (i = 1, 2, 3) [rad] of a gait."""
    check_gait(gait)
    flat1, flat7, flat8 = alpha - math.pi / 2, math.pi / 2 - alpha, -math.pi / 2
    if gait == "A":
        return {"q1": (flat1,) * 3, "q7": (flat7,) * 3, "q8": (flat8,) * 3}
    p = params
    q1 = (p.varphi1, flat1, flat1)
    q7 = (flat7, p.psi1, p.phi1)
    if gait == "B":
        q8 = (flat8, p.psi1 + alpha - math.pi, p.phi1 + alpha - math.pi)
    else:
        q8 = (flat8, flat8, p.gamma)
    return {"q1": q1, "q7": q7, "q8": q8}


def knot_positions(gait: str, params: GaitParameters, robot: RobotParameters = HEUBR1) -> dict[str, np.ndarray]:
    """Eqs. (3)-(8) for ``k = 0``: hip, rear ankle, front ankle (x, z) at :func:`knot_times`, each ``(4, 2)`` [m].

    Written from the paper's formulas and Table I, independently of the
    planner, with the fixes of ``docs/conventions.md`` (``q71`` in eq. (7)'s last line,
    eq. (6) is ``Y_ra``).
    """
    p = params
    ang = table1_angles(gait, p, robot.alpha)
    l1 = l7 = robot.l_foot
    l8 = robot.l_toe
    ca = math.cos(robot.alpha)
    D, k = p.D, 0
    q1, q7, q8 = ang["q1"], ang["q7"], ang["q8"]
    q11, q71, q81 = q1[0], q7[0], q8[0]
    hip = [
        ((k - 1) * D + l1 * ca + p.x_h1, p.H),
        ((k - 1) * D + l1 * ca + D / 2, p.mu * p.H),
        (k * D + l1 * ca - p.x_h3, p.H),
        (k * D + l1 * ca + p.x_h1, p.H),
    ]
    rear = [
        (
            (k - 1) * D + l7 * (2 * ca - math.sin(q7[i])) + l8 * (1 + math.sin(q8[i])),
            l7 * math.cos(q7[i]) - l8 * math.cos(q8[i]),
        )
        for i in range(3)
    ] + [((k + 1) * D + l1 * (-math.sin(q11)), l1 * math.cos(q11))]
    front = [(k * D + l1 * (-math.sin(q1[i])), l1 * math.cos(q1[i])) for i in range(3)] + [
        (k * D + l1 * (2 * ca - math.sin(q71)) + l8 * (1 + math.sin(q81)), l7 * math.cos(q71) - l8 * math.cos(q81))
    ]
    return {"hip": np.array(hip), "rear_ankle": np.array(rear), "front_ankle": np.array(front)}


def planned_knots(gait: str, params: GaitParameters, robot: RobotParameters = HEUBR1) -> dict[str, np.ndarray]:
    """The planner's hip, rear (right) and front (left) ankle at :func:`knot_times`, each ``(4, 2)`` [m]."""
    plan = _CyclePlan(gait, params, robot)
    s = np.array(knot_times(params))
    return {
        "hip": plan.hip(s)[0],
        "rear_ankle": plan.right_foot(s).ankle[0],
        "front_ankle": plan.left_foot(s).ankle[0],
    }
