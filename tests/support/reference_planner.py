"""The planner's evaluation in numpy: the reference the compiled kernels are tested against.

:class:`ReferencePlan` is the production plan (:class:`heubr_gait.planning.batch._BatchPlan`, its trajectories
built as the planner builds them) with every foot, the hip, the leg's inverse kinematics, the contact points
and the reach and ground check written again with numpy arrays, independently of
:mod:`heubr_gait.compiled.foot`, :mod:`~heubr_gait.compiled.leg_ik`, :mod:`~heubr_gait.compiled.plan_eval` and
:mod:`~heubr_gait.compiled.check_grid`. Methods take cycle times ``s`` (P, N), one row per candidate, and
return arrays with that leading shape; :class:`CyclePlan` is one candidate without the candidate axis.
Positions in metres, angles in radians, with their first and second time derivatives where named so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from heubr_gait.exceptions import GroundPenetration, HeubrGaitError, UnreachableStance
from heubr_gait.planning.batch import GROUND_TOLERANCE_M, _BatchPlan, _Positions
from heubr_gait.planning.gait_params import GaitParameters
from heubr_gait.robots.params import CONTACT_NAMES, RobotParameters


# ---------------------------------------------------------------- rotations about y in (x, z)
def _pair(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``np.stack([x, z], axis=-1)`` for two arrays of one shape."""
    out = np.empty(np.shape(x) + (2,))
    out[..., 0] = x
    out[..., 1] = z
    return out


def _rot(theta: np.ndarray, vx: float, vz: float) -> np.ndarray:
    """``R_y(theta) (vx, vz)`` in (x, z), shape ``theta.shape + (2,)``."""
    c, s = np.cos(theta), np.sin(theta)
    return _pair(vx * c + vz * s, -vx * s + vz * c)


def _rot_d(theta: np.ndarray, vx: float, vz: float) -> np.ndarray:
    """``dR_y/dtheta (vx, vz)``."""
    c, s = np.cos(theta), np.sin(theta)
    return _pair(-vx * s + vz * c, -vx * c - vz * s)


def _rot_x(c: np.ndarray, s: np.ndarray, vx: float, vz: float) -> np.ndarray:
    """x of ``R_y(theta) (vx, vz)`` from ``cos theta``, ``sin theta``."""
    return vx * c + vz * s


def _rot_z(c: np.ndarray, s: np.ndarray, vx: float, vz: float) -> np.ndarray:
    """z of ``R_y(theta) (vx, vz)`` from ``cos theta``, ``sin theta``."""
    return -vx * s + vz * c


def _rotating(th: tuple[np.ndarray, np.ndarray, np.ndarray], vx: float, vz: float) -> tuple[np.ndarray, ...]:
    """Position, velocity, acceleration of ``R(theta(t)) (vx, vz)``."""
    p, v, a = th
    r, rd = _rot(p, vx, vz), _rot_d(p, vx, vz)
    return r, v[..., None] * rd, a[..., None] * rd - (v**2)[..., None] * r


@dataclass
class FootState:
    """Ankle (x, z) and foot / toe pitch with their derivatives, each ``(..., 2)`` or ``(...)``."""

    ankle: tuple[np.ndarray, np.ndarray, np.ndarray]
    rho: tuple[np.ndarray, np.ndarray, np.ndarray]
    sigma: tuple[np.ndarray, np.ndarray, np.ndarray]

    def points(self, robot: RobotParameters) -> np.ndarray:
        """Heel, ball, tip (x, z), shape ``(..., 3, 2)``."""
        cb, cf, h = robot.heel_back, robot.ball_front, robot.ankle_height
        ankle, rho, sigma = self.ankle[0], self.rho[0], self.sigma[0]
        heel = ankle + _rot(rho, -cb, -h)
        ball = ankle + _rot(rho, cf, -h)
        tip = ball + _rot(sigma, robot.l_toe, 0.0)
        return np.stack([heel, ball, tip], axis=-2)


def _select(mask: np.ndarray, x: FootState, y: FootState) -> FootState:
    """``x`` where ``mask`` else ``y``."""

    def sel(u: tuple[np.ndarray, ...], w: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for ui, wi in zip(u, w, strict=True):
            m = mask if ui.ndim == mask.ndim else mask[..., None]
            out.append(np.where(m, ui, wi))
        return out[0], out[1], out[2]

    return FootState(sel(x.ankle, y.ankle), sel(x.rho, y.rho), sel(x.sigma, y.sigma))


def leg_ik(
    hip: tuple[np.ndarray, ...], ankle: tuple[np.ndarray, ...], l_thigh: float, l_shank: float
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """Thigh and shank pitch (p, v, a) from hip and ankle (p, v, a), knee bent forward.

    The thigh points from the hip along ``w(th_t) = (-sin th_t, -cos th_t)``, the shank from the knee along
    ``w(th_s)``; ``l_thigh w(th_t) + l_shank w(th_s) = ankle - hip`` is differentiated once and twice and
    solved for the rates. Arrays ``(..., 2)`` in, ``(...)`` out.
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


@dataclass(frozen=True)
class Evaluation:
    """Hip (p, v, a) and both feet of a batch at some cycle times."""

    hip: tuple[np.ndarray, np.ndarray, np.ndarray]
    left: FootState
    right: FootState


# ---------------------------------------------------------------- the plan, evaluated with numpy
class ReferencePlan(_BatchPlan):
    """The planner's plan of ``P`` candidates (left leads), evaluated and checked with numpy."""

    def rear_stance(self, s: np.ndarray) -> FootState:
        """The rear (right) foot in double support: ankle = tip - R(sigma)(l8, 0) + R(rho)(-cf, h)."""
        r = self.robot
        rho, sigma = self.rho_rear(s), self.sigma_rear(s)
        tp = _rotating(sigma, r.l_toe, 0.0)
        fp = _rotating(rho, -r.ball_front, r.ankle_height)
        tip = np.stack([self.rear_tip_x, np.zeros(self.size)], axis=-1)[:, None, :]
        return FootState((tip - tp[0] + fp[0], fp[1] - tp[1], fp[2] - tp[2]), rho, sigma)

    def heel_to_tip_z(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """z of tip minus heel of the swing foot [m], with its derivatives: ``R(rho)(2c, 0) + R(sigma)(l8, 0)``."""
        r = self.robot
        rho, tau = self.swing_rho(s), self.swing_tau(s)
        sigma = (rho[0] + tau[0], rho[1] + tau[1], rho[2] + tau[2])
        foot, toe = _rotating(rho, r.heel_back + r.ball_front, 0.0), _rotating(sigma, r.l_toe, 0.0)
        return foot[0][..., 1] + toe[0][..., 1], foot[1][..., 1] + toe[1][..., 1], foot[2][..., 1] + toe[2][..., 1]

    def swing(self, s: np.ndarray) -> FootState:
        """The swing (right) foot: the heel's x, the tip's then the heel's height, foot and toe pitch."""
        r = self.robot
        x, rho, tau = self.swing_x(s), self.swing_rho(s), self.swing_tau(s)
        off = self.heel_to_tip_z(s)
        tip_z, heel_z = self.swing_tip_z(s), self.swing_heel_z(s)
        first = s < self.t_mid[:, None]
        z = tuple(np.where(first, tip_z[i] - off[i], heel_z[i]) for i in range(3))
        heel_to_ankle = _rotating(rho, r.heel_back, r.ankle_height)
        ankle = tuple(_pair(x[i], z[i]) + heel_to_ankle[i] for i in range(3))
        sigma = (rho[0] + tau[0], rho[1] + tau[1], rho[2] + tau[2])
        return FootState((ankle[0], ankle[1], ankle[2]), rho, sigma)

    def left_foot(self, s: np.ndarray) -> FootState:
        r = self.robot
        rho = self.rho_left(s)
        ankle = _rotating(rho, r.heel_back, r.ankle_height)  # about the heel at the origin
        return FootState((ankle[0], ankle[1], ankle[2]), rho, rho)

    def right_foot(self, s: np.ndarray) -> FootState:
        return _select(s < self.Td[:, None], self.rear_stance(s), self.swing(s))

    def hip(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        D, Tc = self.D[:, None], self.Tc[:, None]
        xr = self.hip_x_resid(s)
        x = (xr[0] + D * s / Tc, xr[1] + D / Tc, xr[2])
        z = self.hip_z(s)
        return _pair(x[0], z[0]), _pair(x[1], z[1]), _pair(x[2], z[2])

    def positions(self, s: np.ndarray) -> _Positions:
        """What the reach and ground checks need at ``s`` (P, N): hip and ankles, the contact points' heights,
        by the operations of :meth:`evaluate` and :meth:`points` without the rates."""
        r = self.robot
        cb, cf, h, l8 = r.heel_back, r.ball_front, r.ankle_height, r.l_toe
        hip_x = self.hip_x_resid.position(s) + self.D[:, None] * s / self.Tc[:, None]
        hip_z = self.hip_z.position(s)
        rho_l = self.rho_left.position(s)
        cl, sl = np.cos(rho_l), np.sin(rho_l)
        left = (_rot_x(cl, sl, cb, h), _rot_z(cl, sl, cb, h))
        rho, sigma = self.rho_rear.position(s), self.sigma_rear.position(s)
        cr, sr, cs, ss = np.cos(rho), np.sin(rho), np.cos(sigma), np.sin(sigma)
        tip_x = self.rear_tip_x[:, None]
        rear = (
            tip_x - _rot_x(cs, ss, l8, 0.0) + _rot_x(cr, sr, -cf, h),
            0.0 - _rot_z(cs, ss, l8, 0.0) + _rot_z(cr, sr, -cf, h),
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

    def evaluate(self, s: np.ndarray) -> Evaluation:
        """Hip and both feet at ``s`` (P, N), each trajectory evaluated once."""
        return Evaluation(self.hip(s), self.left_foot(s), self.right_foot(s))

    def state(self, s: np.ndarray, ev: Evaluation | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, v, a (P, N, 11) at cycle times ``s`` (P, N) in ``[0, Tc]`` (left leads)."""
        r = self.robot
        ev = ev or self.evaluate(s)
        hip = ev.hip
        q, v, a = (np.zeros(s.shape + (11,)) for _ in range(3))
        for out, i in ((q, 0), (v, 1), (a, 2)):
            out[..., 0:2] = hip[i]
        # a link frame's pitch is its bar's minus the bar's angle from the link's straight-down axis: the knee
        # (ankle) joint origin (x, z) in the thigh (shank) frame is the bar turned by atan2(-x, -z)
        bends = [np.arctan2(-x, -z) for x, z in (r.thigh_vector, r.shank_vector)]
        for col, foot in ((3, ev.left), (7, ev.right)):
            thigh, shank = leg_ik(hip, foot.ankle, r.l_thigh, r.l_shank)
            for out, i in ((q, 0), (v, 1), (a, 2)):
                thigh_frame = thigh[i] - (bends[0] if i == 0 else 0.0)
                shank_frame = shank[i] - (bends[1] if i == 0 else 0.0)
                out[..., col] = thigh_frame  # hip joint (trunk upright)
                out[..., col + 1] = shank_frame - thigh_frame  # knee
                out[..., col + 2] = foot.rho[i] - shank_frame  # ankle
                out[..., col + 3] = foot.sigma[i] - foot.rho[i]  # toe
        return q, v, a

    def points(self, s: np.ndarray, ev: Evaluation | None = None) -> np.ndarray:
        """Contact points (x, z) (P, N, 6, 2) at cycle times ``s`` (P, N)."""
        ev = ev or self.evaluate(s)
        return np.concatenate([ev.left.points(self.robot), ev.right.points(self.robot)], axis=-2)

    def positions_of(self, s: np.ndarray, ev: Evaluation) -> _Positions:
        """The positions of a full evaluation ``ev`` at ``s``."""

        def pair(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return x[..., 0], x[..., 1]

        return _Positions(pair(ev.hip[0]), pair(ev.left.ankle[0]), pair(ev.right.ankle[0]), self.points(s, ev)[..., 1])

    def failures(self, s: np.ndarray, positions: _Positions | None = None) -> list[HeubrGaitError | None]:
        """Per candidate, the error the planner's check raises for it at ``s`` (P, M), or None.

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


def _squeeze(foot: FootState) -> FootState:
    def one(x: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return x[0][0], x[1][0], x[2][0]

    return FootState(one(foot.ankle), one(foot.rho), one(foot.sigma))


class CyclePlan:
    """One cycle ``[0, Tc]`` (left leads): a :class:`ReferencePlan` of one candidate (``batch``), its methods
    taking cycle times ``s`` (N,) and returning arrays without the candidate axis."""

    def __init__(self, gait: str, params: GaitParameters, robot: RobotParameters) -> None:
        self.batch = ReferencePlan(gait, [params], robot)
        self.gait, self.p, self.robot = self.batch.gait, params, robot

    def left_foot(self, s: np.ndarray) -> FootState:
        return _squeeze(self.batch.left_foot(np.asarray(s, dtype=float)[None]))

    def right_foot(self, s: np.ndarray) -> FootState:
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
