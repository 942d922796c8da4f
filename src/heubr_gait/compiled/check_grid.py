"""The planner's reach and ground check on many instants, the positions evaluated and checked in one pass.

For each candidate row and each instant ``s`` this evaluates the hip, both ankles and the six contact
points' heights (the right foot in stance while ``s < Td``, else swinging, its height from the tip while
``s < t_mid``, else from the heel; the feet by :mod:`heubr_gait.compiled.foot`, as the plan's evaluation
does) and checks them, keeping per row only what the error needs: for each leg the instant of its longest
bad reach, and the first instant and contact below the ground. No (P, N) array is made.

The trajectories come packed (:data:`TRAJECTORIES` order): breakpoints ``xs`` (10, P, M + 1) and coefficients
``cs`` (10, P, 4, M), the layout of :mod:`heubr_gait.compiled.ppoly` with each trajectory's own piece count
``ms`` (10,) (the padding past it is never read). ``geometry`` starts with the robot's ``heel_back``,
``ball_front``, ``ankle_height`` and ``l_toe`` [m] (the plan's evaluation takes the same array, with the leg's
lengths and angle offsets after them).
"""

from __future__ import annotations

import math

import numpy as np

from heubr_gait.compiled.cache import njit
from heubr_gait.compiled.foot import contact_points, cos_sin, front_ankle, heel_ankle, heel_to_tip_z, stance_ankle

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

# int64 scalars, not Python ints: numba compiles a call with an int constant once per value (a literal type)
_HIP_X, _HIP_Z, _RHO_LEFT, _RHO_REAR, _SIGMA_REAR, _SWING_X, _SWING_RHO, _SWING_TAU, _TIP_Z, _HEEL_Z = (
    np.int64(i) for i in range(10)
)
POSITION_COLUMNS = 12
"""Columns of :func:`grid_positions`: hip x, z; left ankle x, z; right ankle x, z; the six contacts' z [m]."""
_MARGIN = 1e-9
"""Relative margin on the squared reach: a square strictly between ``shortest**2 (1 + margin)`` and
``limit**2 (1 - margin)`` is a good reach whatever the rounding of the squares, their sum and ``hypot`` (a few
1e-16 relative), so its ``hypot`` is not taken (only bad reaches' values are reported)."""


@njit(cache=True, error_model="numpy")
def _value(
    xs: np.ndarray, cs: np.ndarray, ms: np.ndarray, cursor: np.ndarray, j: int | np.int64, row: int, t: float
) -> float:
    """Trajectory ``j``'s value at ``t`` in row ``row`` (``ppoly_values``' arithmetic).

    The piece is ``_piece``'s (the number of inner breakpoints ``<= t``), found by moving ``cursor[j]`` (the
    piece of the previous instant; the instants mostly increase) rather than by a binary search.
    """
    m = ms[j]
    if t != t:  # NaN: no breakpoint is <= it, as in _piece
        k = 0
    else:
        k = cursor[j]
        while k > 0 and xs[j, row, k] > t:
            k -= 1
        while k < m - 1 and xs[j, row, k + 1] <= t:
            k += 1
        cursor[j] = k
    h = t - xs[j, row, k]
    return ((cs[j, row, 0, k] * h + cs[j, row, 1, k]) * h + cs[j, row, 2, k]) * h + cs[j, row, 3, k]


@njit(cache=True, error_model="numpy", inline="always")
def _heights(
    ax: float, az: float, c: float, s: float, c_toe: float, s_toe: float, cb: float, cf: float, h: float, l8: float
) -> tuple[float, float, float]:
    """A foot's heel, ball and tip heights [m] (:func:`heubr_gait.compiled.foot.contact_points`).

    From its ankle (``ax``, ``az``) [m], the cosine and sine of its pitch and of its toe's pitch, and the
    robot's lengths [m].
    """
    pts = contact_points(ax, az, c, s, c_toe, s_toe, cb, cf, h, l8)
    return pts[1], pts[3], pts[5]


@njit(cache=True, error_model="numpy")
def _scan(
    xs: np.ndarray,
    cs: np.ndarray,
    ms: np.ndarray,
    times: np.ndarray,
    geometry: np.ndarray,
    available: np.ndarray,
    shortest: float,
    tolerance: float,
    s: np.ndarray,
    positions: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`check_grid`, and the positions into ``positions`` (P, N, :data:`POSITION_COLUMNS`) unless empty.

    One loop body: a called function per instant would pay its arrays' reference counts.
    """
    P, N = s.shape
    keep = positions.shape[0] > 0
    reach_at = np.full((P, 2), -1, dtype=np.int64)
    reach = np.zeros((P, 2))
    ground_at = np.full((P, 2), -1, dtype=np.int64)
    ground_z = np.zeros(P)
    cursor = np.zeros(len(ms), dtype=np.int64)  # each trajectory's piece at the row's previous instant
    cb, cf, h, l8 = geometry[0], geometry[1], geometry[2], geometry[3]
    for row in range(P):
        cursor[:] = 0
        limit = available[row]
        # squared distances strictly inside these are inside [shortest, limit] whatever hypot's rounding
        inner, outer = shortest * shortest * (1.0 + _MARGIN), limit * limit * (1.0 - _MARGIN)
        for j in range(N):
            t = s[row, j]
            hip_x = _value(xs, cs, ms, cursor, _HIP_X, row, t) + times[0, row] * t / times[1, row]
            hip_z = _value(xs, cs, ms, cursor, _HIP_Z, row, t)
            rho_l = _value(xs, cs, ms, cursor, _RHO_LEFT, row, t)
            cl, sl = cos_sin(rho_l)
            left_x, left_z = front_ankle(cl, sl, 0.0, 0.0, cb, h)[:2]
            if t < times[2, row]:  # the right foot in stance
                rho = _value(xs, cs, ms, cursor, _RHO_REAR, row, t)
                sigma = _value(xs, cs, ms, cursor, _SIGMA_REAR, row, t)
                (c1, s1), (c2, s2) = cos_sin(rho), cos_sin(sigma)
                right_x, right_z = stance_ankle(c1, s1, 0.0, 0.0, c2, s2, 0.0, 0.0, times[4, row], cf, h, l8)[:2]
            else:  # swinging
                x = _value(xs, cs, ms, cursor, _SWING_X, row, t)
                srho = _value(xs, cs, ms, cursor, _SWING_RHO, row, t)
                ssigma = srho + _value(xs, cs, ms, cursor, _SWING_TAU, row, t)
                (c1, s1), (c2, s2) = cos_sin(srho), cos_sin(ssigma)
                if t < times[3, row]:
                    off = heel_to_tip_z(c1, s1, 0.0, 0.0, c2, s2, 0.0, 0.0, cb, cf, l8)[0]
                    z = _value(xs, cs, ms, cursor, _TIP_Z, row, t) - off
                else:
                    z = _value(xs, cs, ms, cursor, _HEEL_Z, row, t)
                right_x, right_z = heel_ankle(c1, s1, 0.0, 0.0, x, 0.0, 0.0, z, 0.0, 0.0, cb, h)[:2]
            lh, lb, lt = _heights(left_x, left_z, cl, sl, cl, sl, cb, cf, h, l8)
            rh, rb, rt = _heights(right_x, right_z, c1, s1, c2, s2, cb, cf, h, l8)
            if keep:
                out = positions[row, j]
                out[0], out[1], out[2], out[3], out[4], out[5] = hip_x, hip_z, left_x, left_z, right_x, right_z
                out[6], out[7], out[8], out[9], out[10], out[11] = lh, lb, lt, rh, rb, rt
            for leg in range(2):
                dx, dz = (left_x, left_z) if leg == 0 else (right_x, right_z)
                dx, dz = dx - hip_x, dz - hip_z
                squared = dx * dx + dz * dz
                if inner < squared < outer:
                    continue  # a good reach, no need of its value
                L = math.hypot(dx, dz)
                if not (L > limit or L < shortest or not math.isfinite(L)):
                    continue
                best = reach_at[row, leg]
                if best < 0 or (not math.isnan(reach[row, leg]) and (math.isnan(L) or L > reach[row, leg])):
                    reach_at[row, leg] = j
                    reach[row, leg] = L
            if ground_at[row, 0] < 0:
                for c, z in enumerate((lh, lb, lt, rh, rb, rt)):
                    if not (z >= -tolerance):
                        ground_at[row, 0], ground_at[row, 1] = j, c
                        ground_z[row] = z
                        break
    return reach_at, reach, ground_at, ground_z


@njit(cache=True, error_model="numpy")
def grid_positions(
    xs: np.ndarray, cs: np.ndarray, ms: np.ndarray, times: np.ndarray, geometry: np.ndarray, s: np.ndarray
) -> np.ndarray:
    """(P, N, :data:`POSITION_COLUMNS`) positions [m] at the instants ``s`` (P, N) [s] (for the tests)."""
    P, N = s.shape
    out = np.empty((P, N, POSITION_COLUMNS))
    _scan(xs, cs, ms, times, geometry, np.ones(P), 0.0, 0.0, s, out)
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

    ``xs``, ``cs``, ``ms``: the packed trajectories; ``times`` (5, P): ``D``, ``Tc``, ``Td``, ``t_mid``
    [m, s, s, s] and the rear tip's x [m] (its z is 0); ``geometry``: the robot's lengths (module docstring).
    """
    return _scan(xs, cs, ms, times, geometry, available, shortest, tolerance, s, np.empty((0, 0, POSITION_COLUMNS)))
