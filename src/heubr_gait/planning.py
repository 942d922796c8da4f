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

Every piece is a cubic spline (scipy); a piece that must start and end with a
given velocity *and* acceleration gets one extra knot near each end, whose
value is solved for (:meth:`Pieces.c2`). So position, velocity and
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
from scipy.interpolate import CubicSpline

from heubr_gait.arrays import readonly_copy
from heubr_gait.contacts import contacts_at, phase_at, support_interval
from heubr_gait.exceptions import GroundPenetration, InvalidParameter, UnreachableStance
from heubr_gait.gait_params import GaitParameters, check_gait
from heubr_gait.inputs import check_samples_per_cycle
from heubr_gait.params import CONTACT_NAMES, HEUBR1, RobotParameters
from heubr_gait.splines import Pieces, Traj, const_traj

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
            m = mask if ui.ndim == 1 else mask[:, None]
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
    """
    d, dv, da = (ankle[i] - hip[i] for i in range(3))
    L = np.hypot(d[:, 0], d[:, 1])
    phi = np.arctan2(-d[:, 0], -d[:, 1])
    a3 = np.arccos(np.clip((l_thigh**2 + L**2 - l_shank**2) / (2 * l_thigh * L), -1.0, 1.0))
    a2 = np.arccos(np.clip((l_shank**2 + L**2 - l_thigh**2) / (2 * l_shank * L), -1.0, 1.0))
    tt, ts = phi - a3, phi + a2
    # J = [l_thigh w'(tt), l_shank w'(ts)], w'(th) = (-cos th, sin th)
    j00, j10 = -l_thigh * np.cos(tt), l_thigh * np.sin(tt)
    j01, j11 = -l_shank * np.cos(ts), l_shank * np.sin(ts)
    det = j00 * j11 - j01 * j10

    def solve(rx: np.ndarray, rz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (j11 * rx - j01 * rz) / det, (-j10 * rx + j00 * rz) / det

    tt_v, ts_v = solve(dv[:, 0], dv[:, 1])
    # J qdd = d'' + l_thigh w(tt) tt'^2 + l_shank w(ts) ts'^2, w(th) = (-sin th, -cos th)
    rx = da[:, 0] - l_thigh * np.sin(tt) * tt_v**2 - l_shank * np.sin(ts) * ts_v**2
    rz = da[:, 1] - l_thigh * np.cos(tt) * tt_v**2 - l_shank * np.cos(ts) * ts_v**2
    tt_a, ts_a = solve(rx, rz)
    return (tt, tt_v, tt_a), (ts, ts_v, ts_a)


# ---------------------------------------------------------------- the plan
class _CyclePlan:
    """All trajectories of one cycle ``[0, Tc]`` (left leads), built once."""

    def __init__(self, gait: str, params: GaitParameters, robot: RobotParameters) -> None:
        self.gait = check_gait(gait)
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
        self.p, self.robot = params, robot
        p, r = params, robot
        c, cf, h, l8 = r.heel_back, r.ball_front, r.ankle_height, r.l_toe  # c: heel -> ankle, cf: ankle -> ball
        D, Tc, Td, Th = p.D, p.Tc, p.Td, p.th
        a, a_ball = r.alpha_heel, r.alpha_ball  # bars ankle-heel (front foot) and ankle-ball (rear foot)
        toe_up = gait in ("B", "C")
        self.rho_strike = (a - math.pi / 2 - p.varphi1) if toe_up else 0.0  # front foot pitch at heel strike
        t_ff = p.t_foot_flat if toe_up else 0.0
        t_ho = p.t_heel_off if toe_up else Td
        self.t_ff, self.t_ho = t_ff, t_ho

        # hip: periodic cubic splines through eqs. (3)-(4)
        knots = [0.0, Th, Td, Tc]
        xh = [-D + c + p.x_h1, -D + c + D / 2, c - p.x_h3, c + p.x_h1]
        resid = [xh[i] - D * knots[i] / Tc for i in range(4)]
        resid[3] = resid[0]
        self.hip_x_resid = CubicSpline(knots, resid, bc_type="periodic")
        zh = [p.H, p.mu * p.H, p.H, p.H]
        self.hip_z = CubicSpline(knots, zh, bc_type="periodic")

        # front (left) foot: rotates about the heel at the origin until flat, then flat
        self.rho_left = (
            Pieces(0.0).c2([0.0, t_ff], [self.rho_strike, 0.0], (0.0, 0.0), (0.0, 0.0)).const(Tc + 1.0, 0.0).build()
            if toe_up
            else const_traj(0.0)
        )
        # rear (right) foot in double support: ankle = tip - R(sigma)(l8, 0) + R(rho)(-cf, h)
        self.rear_tip = np.array([-D + c + cf + l8, 0.0])
        rho_psi = math.pi / 2 - a_ball - p.psi1
        rho_phi = math.pi / 2 - a_ball - p.phi1
        if toe_up:
            self.rho_rear = (
                Pieces(0.0).const(t_ho, 0.0).c2([t_ho, Th, Td], [0.0, rho_psi, rho_phi], (0.0, 0.0), (0.0, 0.0))
            ).build()
        else:
            self.rho_rear = const_traj(0.0)
        if gait == "C":
            sigma_gamma = -math.pi / 2 - p.gamma
            t_bt = p.t_ball_to_tip  # the toe leaves the ground here: foot and toe then turn about the tip
            rest = (0.0, 0.0)
            self.sigma_rear = Pieces(0.0).const(t_bt, 0.0).c2([t_bt, Td], [0.0, sigma_gamma], rest, rest).build()
        elif gait == "B":
            self.sigma_rear = self.rho_rear  # toe locked to the foot
        else:
            self.sigma_rear = const_traj(0.0)

        # swing (right foot, [Td, Tc]) from the lift-off state to the next heel strike
        # The swing splines move the heel (the point that lands first), not the ankle.
        lo = self._rear_stance(np.array([Td]))
        rho0, rhov0, rhoa0 = (float(x[0]) for x in lo.rho)
        tau0, tauv0, taua0 = (float(lo.sigma[i][0] - lo.rho[i][0]) for i in range(3))
        heel_off = _rotating(lo.rho, -c, -h)
        (hx0, hz0), (hvx0, hvz0), (hax0, haz0) = (lo.ankle[i][0] + heel_off[i][0] for i in range(3))
        tm = 0.5 * (Td + Tc)
        self.t_mid = tm
        # Every swing spline starts with the lift-off state (position, velocity, acceleration: C2) and ends at
        # the next heel strike at rest with zero acceleration. Height: the tip (the point that leaves last)
        # rises rest to rest to the mid-swing height, where the foot is flat; from there the heel (the point
        # that lands first) descends to the ground, so neither the lowest point of the first half nor that of
        # the second is left to chance.
        self.swing_x = Pieces(Td).c2([Td, Tc], [hx0, D], (hvx0, hax0), (0.0, 0.0)).build()
        sw = [Td, tm, Tc]
        # foot and toe pitch: to flat at mid-swing (at rest there), then to the heel-strike pitch
        rest = (0.0, 0.0)
        self.swing_rho = (
            Pieces(Td).c2([Td, tm], [rho0, 0.0], (rhov0, rhoa0), rest).c2([tm, Tc], [0.0, self.rho_strike], rest, rest)
        ).build()
        self.swing_tau = Pieces(Td).c2([Td, tm], [tau0, 0.0], (tauv0, taua0), rest).const(Tc, 0.0).build()
        tip_z0 = float(hz0 + self._heel_to_tip_z(np.array([Td]))[0][0])  # the tip is the last point on the ground
        self.sole_mid, self.swing_tip_z, self.swing_heel_z = self._swing_height(sw, tip_z0)

    def _heel_to_tip_z(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """z of tip minus heel of the swing foot [m], with its derivatives: ``R(rho)(2c, 0) + R(sigma)(l8, 0)``."""
        r = self.robot
        rho = self.swing_rho(s)
        tau = self.swing_tau(s)
        sigma = (rho[0] + tau[0], rho[1] + tau[1], rho[2] + tau[2])
        foot, toe = _rotating(rho, r.heel_back + r.ball_front, 0.0), _rotating(sigma, r.l_toe, 0.0)
        return foot[0][..., 1] + toe[0][..., 1], foot[1][..., 1] + toe[1][..., 1], foot[2][..., 1] + toe[2][..., 1]

    def _swing_height(self, sw: list[float], tip_z0: float) -> tuple[float, Traj, Traj]:
        """The mid-swing sole height (``clearance``) [m] and the tip's (first half) and heel's (second half) z.

        Both halves are rest-to-rest pieces (the tip rises from the ground, the heel descends to it), and
        at mid-swing the foot is flat with its pitch at rest, so heel and tip hand over at equal height,
        velocity and acceleration.
        """
        Td, tm, Tc = sw
        mid = self.p.clearance
        off = self._heel_to_tip_z(np.array([tm]))
        tip = Pieces(Td).c2([Td, tm], [tip_z0, mid], (0.0, 0.0), (0.0, 0.0)).build()
        heel_start = (-float(off[1][0]), -float(off[2][0]))
        heel = Pieces(tm).c2([tm, Tc], [mid - float(off[0][0]), 0.0], heel_start, (0.0, 0.0)).build()
        return mid, tip, heel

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
        first = s < self.t_mid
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
        return _select(s < self.p.Td, self._rear_stance(s), self._swing(s))

    def hip(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        D, Tc = self.p.D, self.p.Tc
        x = (self.hip_x_resid(s) + D * s / Tc, self.hip_x_resid(s, 1) + D / Tc, self.hip_x_resid(s, 2))
        z = (self.hip_z(s), self.hip_z(s, 1), self.hip_z(s, 2))
        return (
            np.stack([x[0], z[0]], axis=-1),
            np.stack([x[1], z[1]], axis=-1),
            np.stack([x[2], z[2]], axis=-1),
        )

    def state(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, v, a ``(N, 11)`` at cycle times ``s`` in ``[0, Tc]`` (left leads)."""
        r = self.robot
        hip = self.hip(s)
        n = s.shape[0]
        q, v, a = np.zeros((n, 11)), np.zeros((n, 11)), np.zeros((n, 11))
        for out, i in ((q, 0), (v, 1), (a, 2)):
            out[:, 0:2] = hip[i]
        for col, foot in ((3, self.left_foot(s)), (7, self.right_foot(s))):
            thigh, shank = _leg_ik(hip, foot.ankle, r.l_thigh, r.l_shank)
            for out, i in ((q, 0), (v, 1), (a, 2)):
                out[:, col] = thigh[i]  # hip joint (trunk upright)
                out[:, col + 1] = shank[i] - thigh[i]  # knee
                out[:, col + 2] = foot.rho[i] - shank[i]  # ankle
                out[:, col + 3] = foot.sigma[i] - foot.rho[i]  # toe
        return q, v, a

    def points(self, s: np.ndarray) -> np.ndarray:
        """Contact points (x, z) ``(N, 6, 2)`` at cycle times ``s``."""
        return np.concatenate([self.left_foot(s).points(self.robot), self.right_foot(s).points(self.robot)], axis=1)

    def check(self, s: np.ndarray) -> None:
        """Raise if a leg cannot reach or a foot point is below the ground at some ``s``."""
        r, p = self.robot, self.p
        available = p.max_leg_extension * r.leg_length
        shortest = abs(r.l_thigh - r.l_shank) + 1e-6
        hip = self.hip(s)[0]
        for leg, foot in (("left", self.left_foot(s)), ("right", self.right_foot(s))):
            L = np.hypot(*(foot.ankle[0] - hip).T)
            bad = np.flatnonzero((L > available) | (L < shortest) | ~np.isfinite(L))
            if bad.size:
                i = int(bad[np.argmax(L[bad])])
                raise UnreachableStance(self.gait, float(s[i]), leg, float(L[i]), available)
        z = self.points(s)[..., 1]
        bad_i, bad_k = np.nonzero(~(z >= -GROUND_TOLERANCE_M))
        if bad_i.size:
            i, k = int(bad_i[0]), int(bad_k[0])
            raise GroundPenetration(self.gait, float(s[i]), CONTACT_NAMES[k], float(z[i, k]))

    def discontinuities(self) -> tuple[float, ...]:
        """None: every piece is C2 and hands over with equal velocity and acceleration (jerks jump)."""
        return ()


# ---------------------------------------------------------------- public functions
def _sample_times(params: GaitParameters, dt: float) -> np.ndarray:
    n_float = params.Tc / dt
    n = round(n_float) if abs(n_float - round(n_float)) < 1e-9 else math.ceil(n_float)
    return np.arange(n) * dt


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
    step = params.dt if dt is None else dt
    if isinstance(step, bool) or not isinstance(step, (int, float)) or not 0.0 < step < params.Tc:
        raise InvalidParameter("dt", step, f"0 < dt < Tc = {params.Tc} s")
    check_samples_per_cycle(params.Tc, float(step))  # before anything is allocated
    plan = _CyclePlan(gait, params, robot)
    t = _sample_times(params, float(step))
    plan.check(np.concatenate([t, np.linspace(0.0, params.Tc, _CHECK_SAMPLES)]))
    q, v, a = plan.state(t)
    points = plan.points(t)
    contacts = contacts_at(gait, params, t)
    lo, hi = support_interval(points[..., 0], contacts)
    return PlannedCycle(
        gait=gait,
        params=params,
        t=readonly_copy(t),
        q=readonly_copy(q),
        v=readonly_copy(v),
        a=readonly_copy(a),
        phase=readonly_copy(phase_at(params, t)),
        contacts=readonly_copy(contacts),
        support_min_x=readonly_copy(lo),
        support_max_x=readonly_copy(hi),
        discontinuities=plan.discontinuities(),
        locked_joints=("left_toe_joint", "right_toe_joint") if gait in ("A", "B") else (),
        contact_positions=readonly_copy(points),
    )


def plan_cycles(
    gait: str, params_list: Sequence[GaitParameters], dt: float | None = None, robot: RobotParameters = HEUBR1
) -> list[PlannedCycle]:
    """:func:`plan_cycle` of many candidate parameter sets of one gait, in order.

    Equal to ``[plan_cycle(gait, p, dt, robot) for p in params_list]`` (tested); meant for searches that
    evaluate many candidates. An error of any candidate is raised as :func:`plan_cycle` raises it.

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        params_list: the candidates' gait parameters.
        dt: sampling step [s]; ``None`` takes each candidate's ``params.dt``.
        robot: the robot's geometry.
    """
    check_gait(gait)
    return [plan_cycle(gait, params, dt=dt, robot=robot) for params in params_list]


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
