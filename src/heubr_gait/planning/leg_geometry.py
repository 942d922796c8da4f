"""The planner's leg geometry: rotations about y in (x, z), a foot's state, and the leg's inverse kinematics.

Internal to the planner (:mod:`heubr_gait.planning.cycle`, :mod:`heubr_gait.planning.batch`): every function
takes and returns arrays of any leading shape, positions in metres, angles in radians, with their first
and second time derivatives where the name says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from heubr_gait.robots.params import RobotParameters


def _pair(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``np.stack([x, z], axis=-1)`` for two arrays of one shape, without stack's generic checks."""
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
    """x of ``R_y(theta) (vx, vz)`` from ``cos theta``, ``sin theta`` (the operations of :func:`_rot`)."""
    return vx * c + vz * s


def _rot_z(c: np.ndarray, s: np.ndarray, vx: float, vz: float) -> np.ndarray:
    """z of ``R_y(theta) (vx, vz)`` from ``cos theta``, ``sin theta`` (the operations of :func:`_rot`)."""
    return -vx * s + vz * c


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
