"""The planner's foot geometry, one sample at a time: the ankle of each foot mode and the contact points.

Shared by the plan's evaluation (:mod:`heubr_gait.compiled.plan_eval`) and its reach and ground check
(:mod:`heubr_gait.compiled.check_grid`), inlined into both. Rotations are about y in (x, z): ``R(theta) (vx,
vz) = (vx cos + vz sin, -vx sin + vz cos)``, positive ``theta`` turning +z towards +x. An angle is passed as
its cosine and sine with its first and second time derivative; each result is a position (x, z) with its
first and second time derivative, a check that needs only positions passes zero rates and drops them.
Lengths [m], angles [rad], rates per second and per second squared. ``cb, cf, h, l8``: the robot's
``heel_back``, ``ball_front``, ``ankle_height`` and ``l_toe`` [m].
"""

from __future__ import annotations

import math

from heubr_gait.compiled.cache import njit


@njit(cache=True, error_model="numpy", inline="always")
def cos_sin(a: float) -> tuple[float, float]:
    """``cos a``, ``sin a``; at ``a = 0`` (the feet are flat most of the cycle) exactly theirs, 1 and ``a``."""
    if a == 0.0:
        return 1.0, a
    return math.cos(a), math.sin(a)


@njit(cache=True, error_model="numpy", inline="always")
def rot_x(c: float, s: float, vx: float, vz: float) -> float:
    """The x component of ``R(theta) (vx, vz)`` from ``c = cos theta``, ``s = sin theta``."""
    return vx * c + vz * s


@njit(cache=True, error_model="numpy", inline="always")
def rot_z(c: float, s: float, vx: float, vz: float) -> float:
    """The z component of ``R(theta) (vx, vz)`` from ``c = cos theta``, ``s = sin theta``."""
    return -vx * s + vz * c


@njit(cache=True, error_model="numpy", inline="always")
def turning(c: float, s: float, v: float, a: float, vx: float, vz: float) -> tuple:
    """(x, z) of ``R(theta) (vx, vz)`` and of its first and second time derivative.

    Theta has cosine ``c``, sine ``s``, rate ``v`` [rad/s] and acceleration ``a`` [rad/s^2].
    """
    rx, rz = rot_x(c, s, vx, vz), rot_z(c, s, vx, vz)
    dx, dz = -vx * s + vz * c, -vx * c - vz * s
    return rx, rz, v * dx, v * dz, a * dx - v**2 * rx, a * dz - v**2 * rz


@njit(cache=True, error_model="numpy", inline="always")
def front_ankle(c: float, s: float, v: float, a: float, cb: float, h: float) -> tuple:
    """The front foot's ankle turning about its heel at the origin, foot pitch (``c``, ``s``, ``v``, ``a``)."""
    return turning(c, s, v, a, cb, h)


@njit(cache=True, error_model="numpy", inline="always")
def stance_ankle(
    cr: float, sr: float, rv: float, ra: float, cs: float, ss: float, sv: float, sa: float,
    tip_x: float, cf: float, h: float, l8: float,
) -> tuple:  # fmt: skip
    """The rear foot's ankle in double support, its toe tip at (``tip_x``, 0).

    ``tip - R(sigma) (l8, 0) + R(rho) (-cf, h)``, foot pitch rho (``cr, sr, rv, ra``) and toe pitch sigma
    (``cs, ss, sv, sa``).
    """
    tpx, tpz, tpvx, tpvz, tpax, tpaz = turning(cs, ss, sv, sa, l8, 0.0)
    fpx, fpz, fpvx, fpvz, fpax, fpaz = turning(cr, sr, rv, ra, -cf, h)
    return tip_x - tpx + fpx, 0.0 - tpz + fpz, fpvx - tpvx, fpvz - tpvz, fpax - tpax, fpaz - tpaz


@njit(cache=True, error_model="numpy", inline="always")
def heel_to_tip_z(
    cr: float, sr: float, rv: float, ra: float, cs: float, ss: float, sv: float, sa: float,
    cb: float, cf: float, l8: float,
) -> tuple[float, float, float]:  # fmt: skip
    """The z of a foot's toe tip minus its heel [m], with its first and second time derivative.

    ``R(rho) (cb + cf, 0) + R(sigma) (l8, 0)``, angles as in :func:`stance_ankle`.
    """
    fo = turning(cr, sr, rv, ra, cb + cf, 0.0)
    to = turning(cs, ss, sv, sa, l8, 0.0)
    return fo[1] + to[1], fo[3] + to[3], fo[5] + to[5]


@njit(cache=True, error_model="numpy", inline="always")
def heel_ankle(
    cr: float, sr: float, rv: float, ra: float,
    x: float, xv: float, xa: float, z: float, zv: float, za: float, cb: float, h: float,
) -> tuple:  # fmt: skip
    """The ankle of a foot whose heel is at (``x``, ``z``): ``heel + R(rho) (cb, h)``.

    Heel rates (``xv``, ``zv``), accelerations (``xa``, ``za``); foot pitch rho (``cr, sr, rv, ra``).
    """
    hax, haz, havx, havz, haax, haaz = turning(cr, sr, rv, ra, cb, h)
    return x + hax, z + haz, xv + havx, zv + havz, xa + haax, za + haaz


@njit(cache=True, error_model="numpy", inline="always")
def contact_points(
    ax: float, az: float, cr: float, sr: float, cs: float, ss: float, cb: float, cf: float, h: float, l8: float
) -> tuple:
    """Heel, ball and tip (x, z) [m] of a foot with its ankle at (``ax``, ``az``).

    Foot pitch cosine and sine ``cr``, ``sr``, toe pitch ``cs``, ``ss``: ``ankle + R(rho) (-cb, -h)``,
    ``ball = ankle + R(rho) (cf, -h)``, ``ball + R(sigma) (l8, 0)``.
    """
    bx, bz = ax + rot_x(cr, sr, cf, -h), az + rot_z(cr, sr, cf, -h)
    return ax + rot_x(cr, sr, -cb, -h), az + rot_z(cr, sr, -cb, -h), bx, bz, bx + l8 * cs, bz + -l8 * ss
