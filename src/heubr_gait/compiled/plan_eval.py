"""The planned cycle's joint state and contact points at many instants, one compiled pass per sample.

From the plan's piecewise cubics: the hip, the front (left) foot turning about its heel, the rear (right)
foot in double support (turning about its tip, the toe about the ball) and in swing (heel x, tip then heel
height, pitch), each with its first and second time derivative (the feet by
:mod:`heubr_gait.compiled.foot`); then each leg's inverse kinematics
(:func:`heubr_gait.compiled.leg_ik.leg_sample`) and the six contact points. Only the branch a sample needs
(stance or swing, first or second half of the swing) is evaluated.

Trajectories come packed (:func:`pack_trajectories`): ``X`` (T, P, W + 1) breakpoints and ``Cc`` (T, P, 4, W)
coefficients of ``T`` piecewise cubics of ``P`` candidates, ``pieces`` (T,) each one's number of pieces, in
the order of :data:`heubr_gait.compiled.check_grid.TRAJECTORIES` (shared with the check kernel).
Lengths [m], angles [rad], times [s].
"""

from __future__ import annotations

import numpy as np

from heubr_gait.compiled.cache import njit
from heubr_gait.compiled.check_grid import TRAJECTORIES
from heubr_gait.compiled.foot import (
    contact_points,
    cos_sin,
    front_ankle,
    heel_ankle,
    heel_to_tip_z,
    stance_ankle,
    turning,
)
from heubr_gait.compiled.leg_ik import leg_sample
from heubr_gait.compiled.ppoly import _piece

_HIP_X, _HIP_Z, _RHO_L, _RHO_R, _SIG_R, _SW_X, _SW_RHO, _SW_TAU, _SW_TIP, _SW_HEEL = range(len(TRAJECTORIES))


def pack_trajectories(trajs: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``X``, ``Cc``, ``pieces`` (module docstring) of :class:`~heubr_gait.planning.splines.BatchTraj` objects.

    Short ones are padded with their last breakpoint (never reached: the piece search stops at each one's own
    count).
    """
    width = max(t.c.shape[2] for t in trajs)
    P = trajs[0].c.shape[0]
    X = np.empty((len(trajs), P, width + 1))
    Cc = np.zeros((len(trajs), P, 4, width))
    pieces = np.empty(len(trajs), dtype=np.int64)
    for i, t in enumerate(trajs):
        m = t.c.shape[2]
        X[i, :, : m + 1] = t.x
        X[i, :, m + 1 :] = t.x[:, -1:]
        Cc[i, :, :, :m] = t.c
        pieces[i] = m
    return X, Cc, pieces


@njit(cache=True, error_model="numpy", inline="always")
def _traj(X: np.ndarray, Cc: np.ndarray, pieces: np.ndarray, i: int, row: int, s: float) -> tuple:
    """Value, first and second derivative of trajectory ``i`` of candidate ``row`` at ``s``."""
    k = _piece(X[i], row, pieces[i], s)
    h = s - X[i, row, k]
    c0, c1, c2, c3 = Cc[i, row, 0, k], Cc[i, row, 1, k], Cc[i, row, 2, k], Cc[i, row, 3, k]
    return ((c0 * h + c1) * h + c2) * h + c3, (3.0 * c0 * h + 2.0 * c1) * h + c2, 6.0 * c0 * h + 2.0 * c1


@njit(cache=True, error_model="numpy")
def evaluate_plan(
    X: np.ndarray, Cc: np.ndarray, pieces: np.ndarray, times: np.ndarray, geometry: np.ndarray, s: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``q, v, a`` (P, N, 11) and the contact points (P, N, 6, 2).

    ``times`` (5, P) per candidate, as :func:`heubr_gait.compiled.check_grid.check_grid` takes them: step
    ``D`` [m], cycle, lift-off and mid-swing times [s] and the rear toe tip's x in double support [m] (its z is
    0: on the ground); ``geometry`` = (heel_back, ball_front, ankle_height, l_toe, l_thigh, l_shank) [m] and the
    hip, knee and ankle angle offsets [rad] (the check reads the first four); ``s`` (P, N) cycle times [s].
    """
    P, N = s.shape
    cb, cf, h, l8, lt, ls = geometry[0], geometry[1], geometry[2], geometry[3], geometry[4], geometry[5]
    off_hip, off_knee, off_ankle = geometry[6], geometry[7], geometry[8]
    q = np.zeros((P, N, 11))
    v = np.zeros((P, N, 11))
    a = np.zeros((P, N, 11))
    points = np.empty((P, N, 6, 2))
    for row in range(P):
        D, Tc, Td, t_mid, tip_x = times[0, row], times[1, row], times[2, row], times[3, row], times[4, row]
        slope = D / Tc
        for j in range(N):
            t = s[row, j]
            # hip: the periodic residual plus the mean advance
            xr, xrv, xra = _traj(X, Cc, pieces, _HIP_X, row, t)
            hz, hzv, hza = _traj(X, Cc, pieces, _HIP_Z, row, t)
            hx, hxv, hxa = xr + D * t / Tc, xrv + slope, xra
            q[row, j, 0], q[row, j, 1] = hx, hz
            v[row, j, 0], v[row, j, 1] = hxv, hzv
            a[row, j, 0], a[row, j, 1] = hxa, hza
            # front (left) foot: turns about its heel at the origin
            rl, rlv, rla = _traj(X, Cc, pieces, _RHO_L, row, t)
            cl, sl = cos_sin(rl)
            lx, lz, lvx, lvz, lax, laz = front_ankle(cl, sl, rlv, rla, cb, h)
            # rear (right) foot: stance before lift-off, swing after
            if t < Td:
                rr, rrv, rra = _traj(X, Cc, pieces, _RHO_R, row, t)
                sr, srv, sra = _traj(X, Cc, pieces, _SIG_R, row, t)
                (cr, s_r), (cs, ss) = cos_sin(rr), cos_sin(sr)
                rx, rz, rvx, rvz, rax, raz = stance_ankle(cr, s_r, rrv, rra, cs, ss, srv, sra, tip_x, cf, h, l8)
            else:
                wx, wxv, wxa = _traj(X, Cc, pieces, _SW_X, row, t)
                rr, rrv, rra = _traj(X, Cc, pieces, _SW_RHO, row, t)
                ta, tav, taa = _traj(X, Cc, pieces, _SW_TAU, row, t)
                sr, srv, sra = rr + ta, rrv + tav, rra + taa
                (cr, s_r), (cs, ss) = cos_sin(rr), cos_sin(sr)
                if t < t_mid:  # the tip rises: the heel's height from it
                    oz, ozv, oza = heel_to_tip_z(cr, s_r, rrv, rra, cs, ss, srv, sra, cb, cf, l8)
                    tz, tzv, tza = _traj(X, Cc, pieces, _SW_TIP, row, t)
                    wz, wzv, wza = tz - oz, tzv - ozv, tza - oza
                else:  # the heel descends
                    wz, wzv, wza = _traj(X, Cc, pieces, _SW_HEEL, row, t)
                rx, rz, rvx, rvz, rax, raz = heel_ankle(cr, s_r, rrv, rra, wx, wxv, wxa, wz, wzv, wza, cb, h)
            for col, ax, az, avx, avz, aax, aaz, fr, frv, fra, fs, fsv, fsa in (
                (3, lx, lz, lvx, lvz, lax, laz, rl, rlv, rla, rl, rlv, rla),
                (7, rx, rz, rvx, rvz, rax, raz, rr, rrv, rra, sr, srv, sra),
            ):
                leg_sample(
                    hx, hz, hxv, hzv, hxa, hza, ax, az, avx, avz, aax, aaz,
                    fr, frv, fra, fs, fsv, fsa, lt, ls, off_hip, off_knee, off_ankle, q, v, a, row, j, col,
                )  # fmt: skip
            # contact points: heel, ball, tip of the left foot, then of the right
            for base, ax, az, c1, s1, c2, s2 in ((0, lx, lz, cl, sl, cl, sl), (3, rx, rz, cr, s_r, cs, ss)):
                hx_, hz_, bx, bz, tx, tz_ = contact_points(ax, az, c1, s1, c2, s2, cb, cf, h, l8)
                points[row, j, base, 0], points[row, j, base, 1] = hx_, hz_
                points[row, j, base + 1, 0], points[row, j, base + 1, 1] = bx, bz
                points[row, j, base + 2, 0], points[row, j, base + 2, 1] = tx, tz_
    return q, v, a, points


@njit(cache=True, error_model="numpy")
def stance_heel(rho: np.ndarray, sigma: np.ndarray, tip_x: np.ndarray, geometry: np.ndarray) -> np.ndarray:
    """The rear foot's heel in double support: (6, P) x, z, their rates and accelerations [m, m/s, m/s^2].

    ``rho``, ``sigma`` (3, P): the foot's and the toe's pitch with rates and accelerations [rad, rad/s,
    rad/s^2]; ``tip_x`` (P,) the toe tip's x [m] (its z is 0); ``geometry`` as :func:`evaluate_plan` takes it.
    """
    cb, cf, h, l8 = geometry[0], geometry[1], geometry[2], geometry[3]
    out = np.empty((6, rho.shape[1]))
    for k in range(rho.shape[1]):
        (cr, sr), (cs, ss) = cos_sin(rho[0, k]), cos_sin(sigma[0, k])
        ankle = stance_ankle(cr, sr, rho[1, k], rho[2, k], cs, ss, sigma[1, k], sigma[2, k], tip_x[k], cf, h, l8)
        heel = turning(cr, sr, rho[1, k], rho[2, k], -cb, -h)
        for i in range(6):
            out[i, k] = ankle[i] + heel[i]
    return out


@njit(cache=True, error_model="numpy")
def swing_heel_to_tip_z(rho: np.ndarray, tau: np.ndarray, geometry: np.ndarray) -> np.ndarray:
    """(3, P) z of the swing foot's tip minus its heel [m] with its rate and acceleration.

    From the foot's pitch ``rho`` and the toe's pitch relative to it ``tau`` (3, P) [rad, rad/s, rad/s^2].
    """
    cb, cf, l8 = geometry[0], geometry[1], geometry[3]
    out = np.empty((3, rho.shape[1]))
    for k in range(rho.shape[1]):
        sigma = rho[0, k] + tau[0, k], rho[1, k] + tau[1, k], rho[2, k] + tau[2, k]
        (cr, sr), (cs, ss) = cos_sin(rho[0, k]), cos_sin(sigma[0])
        out[0, k], out[1, k], out[2, k] = heel_to_tip_z(
            cr, sr, rho[1, k], rho[2, k], cs, ss, sigma[1], sigma[2], cb, cf, l8
        )
    return out
