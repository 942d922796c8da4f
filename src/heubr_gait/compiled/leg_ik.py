"""The leg's inverse kinematics with its rates, and the joint state it gives, per sample.

One sample at a time, writing the hip, knee, ankle and toe angles and their first and second derivatives
straight into the configuration arrays: the thigh points from the hip along ``w(th_t) = (-sin th_t, -cos
th_t)``, the shank from the knee along ``w(th_s)``, and ``l_thigh w(th_t) + l_shank w(th_s) = ankle - hip`` is
differentiated once and twice and solved for the rates (knee bent forward). The joint angles are the bars'
differences minus the robot's constant offsets (:attr:`heubr_gait.robots.params.RobotParameters.joint_angle_offsets`:
a segment whose joint origin is off the vertical). Positions in metres, angles in radians, rates per second
and per second squared.
"""

from __future__ import annotations

import numpy as np

from heubr_gait.compiled.cache import njit


@njit(cache=True, error_model="numpy")
def _clip_unit(x: float) -> float:
    """``np.clip(x, -1, 1)`` (NaN stays NaN)."""
    if x < -1.0:
        return -1.0
    if x > 1.0:
        return 1.0
    return x


@njit(cache=True, error_model="numpy", inline="always")
def leg_sample(
    hx: float,
    hz: float,
    hvx: float,
    hvz: float,
    hax: float,
    haz: float,
    ax: float,
    az: float,
    avx: float,
    avz: float,
    aax: float,
    aaz: float,
    rho: float,
    rho_v: float,
    rho_a: float,
    sigma: float,
    sigma_v: float,
    sigma_a: float,
    l_thigh: float,
    l_shank: float,
    off_hip: float,
    off_knee: float,
    off_ankle: float,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    row: int,
    j: int,
    col: int,
) -> None:
    """One leg's four joints at one sample, into ``q[row, j, col : col + 4]`` (and ``v``, ``a``).

    Hip ``(hx, hz)`` and ankle ``(ax, az)`` with their velocities and accelerations [m, m/s, m/s^2], the
    foot's pitch ``rho`` and the toe's ``sigma`` with theirs [rad, rad/s, rad/s^2]. Columns: hip joint
    (trunk upright: the thigh bar's pitch), knee (shank bar minus thigh bar), ankle (foot minus shank bar),
    each minus its constant offset ``off_*`` [rad], and toe (toe minus foot).
    """
    dx, dz = ax - hx, az - hz
    dvx, dvz = avx - hvx, avz - hvz
    dax, daz = aax - hax, aaz - haz
    L = np.hypot(dx, dz)
    phi = np.arctan2(-dx, -dz)
    a3 = np.arccos(_clip_unit((l_thigh**2 + L**2 - l_shank**2) / (2 * l_thigh * L)))
    a2 = np.arccos(_clip_unit((l_shank**2 + L**2 - l_thigh**2) / (2 * l_shank * L)))
    tt, ts = phi - a3, phi + a2
    ct, st, cs, ss = np.cos(tt), np.sin(tt), np.cos(ts), np.sin(ts)
    j00, j10 = -l_thigh * ct, l_thigh * st
    j01, j11 = -l_shank * cs, l_shank * ss
    det = j00 * j11 - j01 * j10
    tt_v, ts_v = (j11 * dvx - j01 * dvz) / det, (-j10 * dvx + j00 * dvz) / det
    rx = dax - l_thigh * st * tt_v**2 - l_shank * ss * ts_v**2
    rz = daz - l_thigh * ct * tt_v**2 - l_shank * cs * ts_v**2
    tt_a, ts_a = (j11 * rx - j01 * rz) / det, (-j10 * rx + j00 * rz) / det
    q[row, j, col], v[row, j, col], a[row, j, col] = tt - off_hip, tt_v, tt_a
    q[row, j, col + 1], v[row, j, col + 1], a[row, j, col + 1] = (ts - tt) - off_knee, ts_v - tt_v, ts_a - tt_a
    q[row, j, col + 2], v[row, j, col + 2], a[row, j, col + 2] = (rho - ts) - off_ankle, rho_v - ts_v, rho_a - ts_a
    q[row, j, col + 3], v[row, j, col + 3], a[row, j, col + 3] = sigma - rho, sigma_v - rho_v, sigma_a - rho_a
