"""The batched planner behind :func:`~heubr_gait.planning.cycle.plan_cycle` and ``plan_cycles``.

Builds every trajectory of ``P`` candidate cycles of one gait together (the spline pieces with
:class:`~heubr_gait.planning.splines.BatchPieces`); the feet's geometry at lift-off and mid-swing, the
evaluation (:func:`_evaluate_compiled`) and the reach and ground check (:mod:`heubr_gait.planning.check`)
are the compiled kernels' (:mod:`heubr_gait.compiled.plan_eval`, :mod:`heubr_gait.compiled.check_grid`).
Internal: the public API and the planned cycle are in :mod:`heubr_gait.planning.cycle`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from heubr_gait.compiled.check_grid import TRAJECTORIES
from heubr_gait.compiled.plan_eval import evaluate_plan, pack_trajectories, stance_heel, swing_heel_to_tip_z
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import gait as gait_named
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.planning.splines import BatchPieces, BatchTraj, batch_const, batch_periodic
from heubr_gait.robots.params import RobotParameters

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
    gait_named(gait).check_parameters(params)


# ---------------------------------------------------------------- the plan
class _BatchPlan:
    """All trajectories of ``P`` candidate cycles ``[0, Tc]`` of one gait (left leads), built together.

    Every trajectory is a :class:`~heubr_gait.planning.splines.BatchTraj` (one row per candidate), named as in
    :data:`~heubr_gait.compiled.check_grid.TRAJECTORIES`; one candidate is a batch of one. The compiled
    kernels evaluate it (:meth:`kernel_inputs`).
    """

    def __init__(self, gait: str, params: Sequence[GaitParameters], robot: RobotParameters) -> None:
        g = gait_named(gait)
        self.gait = g.letter
        for p in params:
            _check_parameters(gait, p, robot)
        self.params, self.robot = tuple(params), robot
        self._kernel_inputs: _KernelInputs | None = None
        P = self.size = len(params)

        def arr(name: str) -> np.ndarray:
            return np.array([float(getattr(p, name)) for p in params])

        r = robot
        c, cf, h, l8 = r.heel_back, r.ball_front, r.ankle_height, r.l_toe  # c: heel -> ankle, cf: ankle -> ball
        self.geometry = np.array([c, cf, h, l8, r.l_thigh, r.l_shank, *r.joint_angle_offsets])
        D, Tc, Td, Th = arr("D"), arr("Tc"), arr("Td"), arr("th")
        self.D, self.Tc, self.Td = D, Tc, Td
        a, a_ball = r.alpha_heel, r.alpha_ball  # bars ankle-heel (front foot) and ankle-ball (rear foot)
        heel_strike, rear_rolls = g.heel_strike, g.rear_rolls  # the front foot rolls off its heel; the rear heel lifts
        zero = np.zeros(P)
        self.rho_strike = (a - math.pi / 2 - arr("varphi1")) if heel_strike else zero  # front foot pitch at strike
        t_ff = arr("t_foot_flat") if heel_strike else zero
        t_ho = arr("t_heel_off") if rear_rolls else Td
        self.t_ff, self.t_ho = t_ff, t_ho

        # hip: periodic cubic splines through eqs. (3)-(4)
        x_h1, x_h3, H = arr("x_h1"), arr("x_h3"), arr("H")
        knots = [zero, Th, Td, Tc]
        xh = [-D + c + x_h1, -D + c + D / 2, c - x_h3, c + x_h1]
        resid = [xh[i] - D * knots[i] / Tc for i in range(4)]
        resid[3] = resid[0]
        paths = {p.hip_path for p in params}
        if len(paths) > 1:
            raise InvalidParameter("hip_path", sorted(paths), "one batch plans one hip_path", fix="plan them apart")
        if paths == {"monotone"}:
            self.hip_x_resid = _hip_without_overshoot(knots, xh, D, Tc, P)
        else:
            self.hip_x_resid = batch_periodic(knots, resid, P)
        self.hip_z = batch_periodic(knots, [H, arr("mu") * H, H, H], P)

        rest = (0.0, 0.0)
        # front (left) foot: rotates about the heel at the origin until flat, then flat
        if heel_strike:
            self.rho_left = (
                BatchPieces(0.0, P).c2([0.0, t_ff], [self.rho_strike, 0.0], rest, rest).const(Tc + 1.0, 0.0).build()
            )
        else:
            self.rho_left = batch_const(0.0, P)
        # rear (right) foot in double support: ankle = tip - R(sigma)(l8, 0) + R(rho)(-cf, h), the tip at z = 0
        self.rear_tip_x = -D + c + cf + l8
        rho_psi = math.pi / 2 - a_ball - arr("psi1")
        rho_phi = math.pi / 2 - a_ball - arr("phi1")
        if rear_rolls:
            self.rho_rear = (
                BatchPieces(0.0, P).const(t_ho, 0.0).c2([t_ho, Th, Td], [0.0, rho_psi, rho_phi], rest, rest).build()
            )
        else:
            self.rho_rear = batch_const(0.0, P)
        if not g.toe_locked:
            sigma_gamma = -math.pi / 2 - arr("gamma")
            t_bt = arr("t_ball_to_tip")  # the toe leaves the ground here: foot and toe then turn about the tip
            self.sigma_rear = (
                BatchPieces(0.0, P).const(t_bt, 0.0).c2([t_bt, Td], [0.0, sigma_gamma], rest, rest).build()
            )
        elif rear_rolls:
            self.sigma_rear = self.rho_rear  # toe locked to the foot
        else:
            self.sigma_rear = batch_const(0.0, P)  # foot and toe flat

        # swing (right foot, [Td, Tc]) from the lift-off state to the next heel strike
        # The swing splines move the heel (the point that lands first), not the ankle.
        rho_lo, sigma_lo = _angles(self.rho_rear, Td), _angles(self.sigma_rear, Td)
        rho0, rhov0, rhoa0 = rho_lo
        tau0, tauv0, taua0 = sigma_lo - rho_lo
        hx0, hz0, hvx0, hvz0, hax0, haz0 = stance_heel(rho_lo, sigma_lo, self.rear_tip_x, self.geometry)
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
        tip_z0 = hz0 + self._heel_to_tip_z(Td)[0]  # the tip is the last point on the ground
        # The mid-swing sole height (clearance) and the tip's (first half) and heel's (second half) z: both
        # halves rest to rest, and at mid-swing the foot is flat with its pitch at rest, so heel and tip hand
        # over at equal height, velocity and acceleration.
        mid = arr("clearance")
        off = self._heel_to_tip_z(tm)
        self.sole_mid = mid
        self.swing_tip_z = BatchPieces(Td, P).c2([Td, tm], [tip_z0, mid], rest, rest).build()
        heel_start = (-off[1], -off[2])
        self.swing_heel_z = BatchPieces(tm, P).c2([tm, Tc], [mid - off[0], 0.0], heel_start, rest).build()

    def kernel_inputs(self) -> _KernelInputs:
        """The plan as the compiled evaluation and check take it, made once (:class:`_KernelInputs`)."""
        if self._kernel_inputs is None:
            xs, cs, ms = pack_trajectories([getattr(self, name) for name in TRAJECTORIES])
            times = np.ascontiguousarray(np.stack([self.D, self.Tc, self.Td, self.t_mid, self.rear_tip_x]))
            self._kernel_inputs = _KernelInputs(xs, cs, ms, times, self.geometry)
        return self._kernel_inputs

    def _heel_to_tip_z(self, s: np.ndarray) -> np.ndarray:
        """(3, P) z of tip minus heel of the swing foot [m] at ``s`` (P,) [s], with its rate and acceleration."""
        return swing_heel_to_tip_z(_angles(self.swing_rho, s), _angles(self.swing_tau, s), self.geometry)

    def discontinuities(self) -> tuple[float, ...]:
        """None: every piece is C2 and hands over with equal velocity and acceleration (jerks jump)."""
        return ()


def _knot_slope(m_a: np.ndarray, m_b: np.ndarray, h_a: np.ndarray, h_b: np.ndarray) -> np.ndarray:
    """Fritsch-Butland velocity at a knot between secants ``m_a`` (interval ``h_a``) and ``m_b`` [m/s]: 0 at a turn."""
    w1, w2 = 2 * h_b + h_a, h_b + 2 * h_a
    same = m_a * m_b > 0
    safe_a, safe_b = np.where(same, m_a, 1.0), np.where(same, m_b, 1.0)
    return np.where(same, (w1 + w2) / (w1 / safe_a + w2 / safe_b), 0.0)


def _hip_without_overshoot(
    knots: list[np.ndarray], xh: list[np.ndarray], D: np.ndarray, Tc: np.ndarray, P: int
) -> BatchTraj:
    """The hip's x minus ``D t / Tc`` [m] through eq. (3)'s knots ``xh`` at ``knots`` (0, Th, Td, Tc), C2.

    Knot velocities by :func:`_knot_slope` (periodic: the interval before 0 is the one before ``Tc``), zero
    acceleration at 0, ``Td`` and ``Tc``; one C2 piece over ``[0, Td]`` through ``Th``, one over ``[Td, Tc]``.
    Where two neighbouring knots are level the hip stands still between them.
    """
    h = [knots[i + 1] - knots[i] for i in range(3)]
    m = [(xh[i + 1] - xh[i]) / h[i] for i in range(3)]
    v0, v2 = _knot_slope(m[2], m[0], h[2], h[0]), _knot_slope(m[1], m[2], h[1], h[2])
    drift = D / Tc
    r = [xh[i] - drift * knots[i] for i in range(4)]
    return (
        BatchPieces(0.0, P)
        .c2(knots[:3], r[:3], (v0 - drift, 0.0), (v2 - drift, 0.0))
        .c2(knots[2:], r[2:], (v2 - drift, 0.0), (v0 - drift, 0.0))
        .build()
    )


def _angles(traj: BatchTraj, s: np.ndarray) -> np.ndarray:
    """(3, P) value, rate and acceleration of ``traj`` at one instant per candidate ``s`` (P,) [s]."""
    p, v, a = traj(s[:, None])
    return np.stack([p[:, 0], v[:, 0], a[:, 0]])


@dataclass(frozen=True)
class _Positions:
    """Hip, left and right ankle as (x, z) pairs of (P, N) arrays, and the contact points' z (P, N, 6) [m]."""

    hip: tuple[np.ndarray, np.ndarray]
    left: tuple[np.ndarray, np.ndarray]
    right: tuple[np.ndarray, np.ndarray]
    points_z: np.ndarray


# ---------------------------------------------------------------- public functions


@dataclass(frozen=True)
class _KernelInputs:
    """A plan as the compiled kernels take it (:mod:`heubr_gait.compiled.plan_eval`, ``check_grid``).

    ``xs`` (10, P, M + 1) breakpoints [s], ``cs`` (10, P, 4, M) coefficients, ``ms`` (10,) piece counts of the
    trajectories in :data:`heubr_gait.compiled.check_grid.TRAJECTORIES` order; ``times`` (5, P) ``D`` [m],
    ``Tc``, ``Td``, ``t_mid`` [s] and the rear tip's x [m]; ``geometry`` (9,) the robot's ``heel_back``,
    ``ball_front``, ``ankle_height``, ``l_toe``, ``l_thigh``, ``l_shank`` [m] and ``joint_angle_offsets``
    (hip, knee, ankle) [rad].
    """

    xs: np.ndarray
    cs: np.ndarray
    ms: np.ndarray
    times: np.ndarray
    geometry: np.ndarray


@dataclass(frozen=True)
class _Compiled:
    """The joint state and contact points of a batch at some cycle times (P, N).

    From the compiled evaluation (:mod:`heubr_gait.compiled.plan_eval`).

    Attributes:
        q, v, a: (P, N, 11) configuration, velocity, acceleration [m, rad and their rates].
        points: (P, N, 6, 2) contact points (x, z) in :data:`~heubr_gait.robots.params.CONTACT_NAMES` order [m].
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    points: np.ndarray


def _evaluate_compiled(plan: _BatchPlan, s: np.ndarray) -> _Compiled:
    """The joint state and contact points of ``plan`` at cycle times ``s`` (P, N) [s] in one compiled pass."""
    k = plan.kernel_inputs()
    q, v, a, points = evaluate_plan(k.xs, k.cs, k.ms, k.times, k.geometry, np.ascontiguousarray(s, dtype=float))
    return _Compiled(q, v, a, points)
