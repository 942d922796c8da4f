"""The planner's reach and ground check on many instants, the positions evaluated and checked in one pass.

For each candidate row and each instant ``s`` this computes what ``_BatchPlan.positions`` computes (hip,
both ankles, the six contact points' heights; the right foot in stance while ``s < Td``, else swinging, its
height from the tip while ``s < t_mid``, else from the heel) by the same operations in the same order, and
checks it as ``_BatchPlan.failures`` does, keeping per row only what the error needs: for each leg the
instant of its longest bad reach, and the first instant and contact below the ground. No (P, N) array is
made. The numbers equal numpy's to the last bit where numba's ``cos``, ``sin`` and ``hypot`` are the ones
numpy calls (the C library's on the machines this was tested on; the tests allow 1e-12 m).

The trajectories come packed (:data:`TRAJECTORIES` order): breakpoints ``xs`` (10, P, M + 1) and coefficients
``cs`` (10, P, 4, M), the layout of :mod:`heubr_gait.compiled.ppoly` with each trajectory's own piece count
``ms`` (10,) (the padding past it is never read). ``geometry`` holds the robot's ``heel_back``,
``ball_front``, ``ankle_height`` and ``l_toe`` [m].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from heubr_gait.compiled.ppoly import _piece

TRAJECTORIES = (
    "hip_x_resid",
    "hip_z",
    "rho_left",
    "rho_rear",
    "sigma_rear",
    "swing_x",
    "swing_rho",
    "swing_tau",
    "swing_tip_z",
    "swing_heel_z",
)
"""The packed trajectories' order (the attributes of ``_BatchPlan`` of these names)."""

_HIP_X, _HIP_Z, _RHO_LEFT, _RHO_REAR, _SIGMA_REAR, _SWING_X, _SWING_RHO, _SWING_TAU, _TIP_Z, _HEEL_Z = range(10)
POSITION_COLUMNS = 12
"""Columns of :func:`grid_positions`: hip x, z; left ankle x, z; right ankle x, z; the six contacts' z [m]."""


@njit(cache=True, error_model="numpy")
def _value(xs: np.ndarray, cs: np.ndarray, ms: np.ndarray, j: int, row: int, t: float) -> float:
    """Trajectory ``j``'s value at ``t`` in row ``row`` (``ppoly_values``' arithmetic)."""
    x = xs[j]
    k = _piece(x, row, ms[j], t)
    h = t - x[row, k]
    return ((cs[j, row, 0, k] * h + cs[j, row, 1, k]) * h + cs[j, row, 2, k]) * h + cs[j, row, 3, k]


@njit(cache=True, error_model="numpy")
def _rot_x(c: float, s: float, vx: float, vz: float) -> float:
    return vx * c + vz * s


@njit(cache=True, error_model="numpy")
def _rot_z(c: float, s: float, vx: float, vz: float) -> float:
    return -vx * s + vz * c


@njit(cache=True, error_model="numpy")
def _positions_at(
    xs: np.ndarray,
    cs: np.ndarray,
    ms: np.ndarray,
    times: np.ndarray,
    geometry: np.ndarray,
    row: int,
    t: float,
    out: np.ndarray,
) -> None:
    """The :data:`POSITION_COLUMNS` positions of row ``row`` at ``t`` into ``out``.

    ``times`` (5, P): ``D``, ``Tc``, ``Td``, ``t_mid`` [m, s, s, s] and the rear tip's x [m] (its z is 0).
    """
    cb, cf, h, l8 = geometry[0], geometry[1], geometry[2], geometry[3]
    out[0] = _value(xs, cs, ms, _HIP_X, row, t) + times[0, row] * t / times[1, row]
    out[1] = _value(xs, cs, ms, _HIP_Z, row, t)
    rho_l = _value(xs, cs, ms, _RHO_LEFT, row, t)
    cl, sl = math.cos(rho_l), math.sin(rho_l)
    out[2] = _rot_x(cl, sl, cb, h)
    left_z = _rot_z(cl, sl, cb, h)
    out[3] = left_z
    if t < times[2, row]:  # the right foot in stance
        rho = _value(xs, cs, ms, _RHO_REAR, row, t)
        sigma = _value(xs, cs, ms, _SIGMA_REAR, row, t)
        c1, s1, c2, s2 = math.cos(rho), math.sin(rho), math.cos(sigma), math.sin(sigma)
        out[4] = times[4, row] - _rot_x(c2, s2, l8, 0.0) + _rot_x(c1, s1, -cf, h)
        right_z = 0.0 - _rot_z(c2, s2, l8, 0.0) + _rot_z(c1, s1, -cf, h)
    else:  # swinging
        x = _value(xs, cs, ms, _SWING_X, row, t)
        srho = _value(xs, cs, ms, _SWING_RHO, row, t)
        ssigma = srho + _value(xs, cs, ms, _SWING_TAU, row, t)
        c1, s1, c2, s2 = math.cos(srho), math.sin(srho), math.cos(ssigma), math.sin(ssigma)
        if t < times[3, row]:
            off = _rot_z(c1, s1, cb + cf, 0.0) + _rot_z(c2, s2, l8, 0.0)
            z = _value(xs, cs, ms, _TIP_Z, row, t) - off
        else:
            z = _value(xs, cs, ms, _HEEL_Z, row, t)
        out[4] = x + _rot_x(c1, s1, cb, h)
        right_z = z + _rot_z(c1, s1, cb, h)
    out[5] = right_z
    for first, z, c, sn, ct, st in ((6, left_z, cl, sl, cl, sl), (9, right_z, c1, s1, c2, s2)):
        ball = z + _rot_z(c, sn, cf, -h)
        out[first] = z + _rot_z(c, sn, -cb, -h)  # heel
        out[first + 1] = ball
        out[first + 2] = ball + _rot_z(ct, st, l8, 0.0)  # tip


@njit(cache=True, error_model="numpy")
def grid_positions(
    xs: np.ndarray, cs: np.ndarray, ms: np.ndarray, times: np.ndarray, geometry: np.ndarray, s: np.ndarray
) -> np.ndarray:
    """(P, N, :data:`POSITION_COLUMNS`) positions [m] at the instants ``s`` (P, N) [s] (for the tests)."""
    P, N = s.shape
    out = np.empty((P, N, POSITION_COLUMNS))
    for row in range(P):
        for j in range(N):
            _positions_at(xs, cs, ms, times, geometry, row, s[row, j], out[row, j])
    return out


@njit(cache=True, error_model="numpy")
def check_grid(
    xs: np.ndarray,
    cs: np.ndarray,
    ms: np.ndarray,
    times: np.ndarray,
    geometry: np.ndarray,
    available: np.ndarray,
    shortest: float,
    tolerance: float,
    s: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The reach and ground verdicts of each row at the instants ``s`` (P, N) [s].

    A leg's reach (hip-ankle distance) is bad if above ``available`` (P,) [m], below ``shortest`` [m] or not
    finite; a contact is below the ground unless its z >= ``-tolerance`` [m]. Returns ``reach_at`` (P, 2)
    (left, right: the instant of the longest bad reach, the first of equals, a NaN before any number as
    ``np.argmax`` takes it; -1 if none), ``reach`` (P, 2) the distance there [m], ``ground_at`` (P, 2) the
    first (instant, contact) below the ground in row-major order (-1, -1 if none) and ``ground_z`` (P,) its
    z [m].
    """
    P, N = s.shape
    reach_at = np.full((P, 2), -1, dtype=np.int64)
    reach = np.zeros((P, 2))
    ground_at = np.full((P, 2), -1, dtype=np.int64)
    ground_z = np.zeros(P)
    at = np.empty(POSITION_COLUMNS)
    for row in range(P):
        limit = available[row]
        for j in range(N):
            _positions_at(xs, cs, ms, times, geometry, row, s[row, j], at)
            for leg in range(2):
                L = math.hypot(at[2 + 2 * leg] - at[0], at[3 + 2 * leg] - at[1])
                if not (L > limit or L < shortest or not math.isfinite(L)):
                    continue
                best = reach_at[row, leg]
                if best < 0 or (not math.isnan(reach[row, leg]) and (math.isnan(L) or L > reach[row, leg])):
                    reach_at[row, leg] = j
                    reach[row, leg] = L
            if ground_at[row, 0] < 0:
                for c in range(6):
                    if not (at[6 + c] >= -tolerance):
                        ground_at[row, 0], ground_at[row, 1] = j, c
                        ground_z[row] = at[6 + c]
                        break
    return reach_at, reach, ground_at, ground_z
