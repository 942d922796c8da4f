"""Cubic-spline planning of one walking cycle of gaits A, B and C (section III of the paper).

World frame: x forward, z up, ground z = 0, origin at the front (left) heel at ``t = 0``; the left leg leads
in ``[0, Tc)``. Planned: the hip (trunk origin, upright) as a periodic cubic spline through the knots of
eqs. (3)-(4); each foot as a pivot and angles (foot pitch ``rho``, toe pitch ``sigma`` about +y, positive
turning +z towards +x), the ankle following from the pivot (:mod:`heubr_gait.planning.contacts`) so that the
point on the ground stays still; the swing foot (right, ``[Td, Tc)``) from lift-off over the mid-swing
height (at least ``clearance``) to the next heel strike; the legs by inverse kinematics (knee forward), with
exact velocities and accelerations (no finite differences).

Every piece is a cubic spline (:class:`~heubr_gait.planning.splines.Pieces`, batched as
:class:`~heubr_gait.planning.splines.BatchPieces` by :func:`plan_cycles`), so position, velocity and
acceleration are continuous everywhere, across the seam between cycles too (C2); only the jerk jumps.
:func:`knot_positions` reproduces the paper's knots independently. ``docs/gaits.md`` gives the details.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from heubr_gait.arrays import readonly, readonly_copy
from heubr_gait.exceptions import (  # noqa: F401  (GroundPenetration, UnreachableStance: re-exported)
    GroundPenetration,
    HeubrGaitError,
    HipBelowFoot,
    InvalidParameter,
    UnreachableStance,
)
from heubr_gait.gaits import PRESETS, check_gait, gait_letters, gait_parameters
from heubr_gait.gaits import gait as gait_named
from heubr_gait.gaits.parameters import GaitParameters, finite_real
from heubr_gait.inputs.validation import check_batch_samples, check_batch_size, check_samples_per_cycle
from heubr_gait.planning.batch import (  # noqa: F401  (GROUND_TOLERANCE_M: re-exported)
    GROUND_TOLERANCE_M,
    _BatchPlan,
    _check_parameters,
    _evaluate_compiled,
)
from heubr_gait.planning.check import failures as compiled_failures
from heubr_gait.planning.check import positions as compiled_positions
from heubr_gait.planning.contacts import contacts_at, support_interval
from heubr_gait.robots import Robot, as_robot
from heubr_gait.robots.params import CONTACT_NAMES

_CHECK_SAMPLES = 2001  # the reach and ground checks also run on this grid over [0, Tc]
_PLAN_CHUNK_SAMPLES = 1 << 15
"""Samples of the candidates planned together at most (their states stay in the processor's caches; the
check grid is checked instant by instant and takes no memory)."""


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
        robot: the robot it was planned for; its dynamics (:func:`heubr_gait.dynamics.inverse.cycle_dynamics`)
            take this robot's model, weight and limits.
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
    robot: Robot

    @property
    def n_samples(self) -> int:
        """Number of samples ``N``."""
        return int(self.t.shape[0])


def _check_grid(Tc: np.ndarray) -> np.ndarray:
    """(P, _CHECK_SAMPLES) ``np.linspace(0, Tc, _CHECK_SAMPLES)`` of each cycle time ``Tc`` (P,) [s].

    By linspace's own arithmetic (``k * (Tc / (n - 1))``, the last instant ``Tc`` exactly): the same numbers.
    """
    grid = np.arange(_CHECK_SAMPLES, dtype=float)[None, :] * (Tc / (_CHECK_SAMPLES - 1))[:, None]
    grid[:, -1] = Tc
    return grid


def _sample_count(params: GaitParameters, dt: float) -> int:
    """Samples ``k dt`` in ``[0, Tc)`` (``Tc / dt`` within 1e-9 of an integer counts as that integer)."""
    n_float = params.Tc / dt
    return round(n_float) if abs(n_float - round(n_float)) < 1e-9 else math.ceil(n_float)


def _sample_times(params: GaitParameters, dt: float) -> np.ndarray:
    return np.arange(_sample_count(params, dt)) * dt


def _check_step(params: GaitParameters, dt: object) -> float:
    step = params.dt if dt is None else finite_real("dt", dt, "a finite real number")
    if not 0.0 < step < params.Tc:
        raise InvalidParameter("dt", dt, f"0 < dt < Tc = {params.Tc} s")
    check_samples_per_cycle(params.Tc, step)  # before anything is allocated
    return step


def _gait_and_params(gait: object, params: object) -> tuple[str, GaitParameters]:
    """The gait letter and parameters of :func:`plan_cycle`'s first two arguments (see there)."""
    if isinstance(gait, tuple) and len(gait) == 2 and params is None:  # an entry of PRESETS
        gait, params = gait
    if isinstance(gait, str) and gait in PRESETS:
        if params is not None:
            raise InvalidParameter(
                "params", params, f"must be None with the preset {gait!r}", fix=f"pass {gait[0]!r} and the parameters"
            )
        gait, params = PRESETS[gait]
    if gait not in gait_letters():
        letters = ", ".join(repr(g) for g in gait_letters())
        raise InvalidParameter("gait", gait, f"must be {letters} or a preset name {sorted(PRESETS)}")
    if isinstance(params, Mapping):
        params = gait_parameters(str(gait), params)
    if not isinstance(params, GaitParameters):
        raise InvalidParameter(
            "params",
            params,
            "must be a GaitParameters or a dict of its fields",
            fix=f"pass for example gait_parameters({gait!r}, {{'D': 0.4}}) or a preset name such as 'C_D0.5'",
        )
    return str(gait), params


def _hip_above_feet(
    gait: str, t: np.ndarray, q: np.ndarray, points: np.ndarray, errors: list[HeubrGaitError | None]
) -> None:
    """Put a :class:`HipBelowFoot` in ``errors`` for each candidate whose hip is not above every contact point.

    Only candidates still without an error; the hip is ``q[..., 1]``, the points ``points`` (P, N, 6, 2), at
    every sample.
    """
    highest = points[..., 1].max(axis=2)  # (P, N)
    bad = ~(q[..., 1] > highest)
    for k in np.flatnonzero(bad.any(axis=1)):
        if errors[k] is None:
            i = int(np.argmax(bad[k]))
            c = int(np.argmax(points[k, i, :, 1]))
            hip, point = float(q[k, i, 1]), float(points[k, i, c, 1])
            errors[k] = HipBelowFoot(gait, float(t[k, i]), CONTACT_NAMES[c], hip, point)


def _planned(gait: str, params: Sequence[GaitParameters], steps: Sequence[float], robot: Robot) -> list:
    """The planned cycles of candidates with the same number of samples, or the errors that stop them.

    One :class:`_BatchPlan` for all; the joint state and contact points on each candidate's samples in one
    compiled pass, the reach and ground check on its samples and its check grid in another. Returns, per
    candidate, a :class:`PlannedCycle` or the error :func:`plan_cycle` raises for it.
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # a phase far too short overflows its spline pieces: the check below reports it (PhaseTooShort)
        plan = _BatchPlan(gait, params, robot.params)
    t = np.stack([_sample_times(p, dt) for p, dt in zip(params, steps, strict=True)])
    grid = _check_grid(np.array([p.Tc for p in params]))
    s = np.concatenate([t, grid], axis=1)
    # the joint state and contact points on the samples by the compiled evaluation; the reach and ground check
    # on the samples and the grid, compiled, instant by instant (both tested against the numpy reference of
    # tests/support/reference_planner.py)
    ev = _evaluate_compiled(plan, t)
    q, v, a, points = ev.q, ev.v, ev.a, ev.points
    for x in (q, v, a, points):
        x.setflags(write=False)  # made here: a batch of one hands them to its cycle as they are
    errors = compiled_failures(plan, s)
    locked = gait_named(gait).locked_joints
    contacts = np.stack([contacts_at(gait, p, t[k]) for k, p in enumerate(params)])
    support_lo, support_hi = support_interval(points[..., 0], contacts)  # all candidates at once
    phases = np.where(t < np.array([p.Td for p in params])[:, None], "DS", "SS")  # contacts.phase_at, row by row
    _hip_above_feet(gait, t, q, points, errors)
    out: list = []
    for k, p in enumerate(params):
        if errors[k] is not None:
            out.append(errors[k])
            continue
        tk = t[k]
        out.append(
            PlannedCycle(
                gait=gait,
                params=p,
                t=readonly_copy(tk),
                q=readonly(q[k]),
                v=readonly(v[k]),
                a=readonly(a[k]),
                phase=readonly_copy(phases[k]),
                contacts=readonly_copy(contacts[k]),
                support_min_x=readonly_copy(support_lo[k]),
                support_max_x=readonly_copy(support_hi[k]),
                discontinuities=plan.discontinuities(),
                locked_joints=locked,
                contact_positions=readonly(points[k]),
                robot=robot,
            )
        )
    return out


def plan_cycle(
    gait: str | tuple[str, GaitParameters],
    params: GaitParameters | Mapping[str, object] | None = None,
    dt: float | None = None,
    robot: Robot | None = None,
) -> PlannedCycle:
    """Plan one walking cycle of gait ``gait`` and sample it at ``t = k dt`` over ``[0, Tc)``.

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``; or a preset's name (``"C_D0.5"``, :data:`heubr_gait.PRESETS`) or
            entry ``(gait, params)``, with ``params`` None.
        params: the gait parameters, or a dict of the fields that differ from the gait's defaults (refused,
            as in a case file, if the gait does not use one). Fields a gait does not use are ignored.
        dt: sampling step [s] (any real number type); ``None`` takes ``params.dt`` (1 ms by default).
        robot: the robot (``hg.robot("talos")``; HEUBR_1 if None): its geometry plans the cycle, and the
            cycle carries it (:attr:`PlannedCycle.robot`) into its dynamics.

    Raises:
        InvalidParameter: unknown gait or preset, parameters of the wrong type, bad ``dt``, ``robot`` not a
            :class:`~heubr_gait.robots.base.Robot` (a name is refused), or ``params.alpha`` differs from the
            robot's; ``TooMuchWork`` (a subclass) if ``Tc / dt`` exceeds
            ``heubr_gait.inputs.validation.MAX_SAMPLES_PER_CYCLE``.
        UnreachableStance: a leg would have to be longer than ``max_leg_extension`` of its length.
        GroundPenetration: a foot point would go below the ground.
        HipBelowFoot: the hip would not be above the feet.
    """
    gait, params = _gait_and_params(gait, params)
    robot = as_robot(robot)
    step = _check_step(params, dt)
    result = _planned(gait, [params], [step], robot)[0]
    if isinstance(result, HeubrGaitError):
        raise result
    return result


def plan_cycles(
    gait: str,
    params_list: Sequence[GaitParameters],
    dt: float | None = None,
    robot: Robot | None = None,
    errors: str = "raise",
) -> list:
    """:func:`plan_cycle` of many candidate parameter sets of one gait, in order.

    Equal to ``[plan_cycle(gait, p, dt, robot) for p in params_list]`` (tested), and faster for a search:
    the candidates with the same number of samples are planned as one batch (their spline pieces solved
    together, every trajectory evaluated once for all of them). The first candidate that
    :func:`plan_cycle` would refuse raises its error.

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        params_list: the candidates' gait parameters.
        dt: sampling step [s]; ``None`` takes each candidate's ``params.dt``.
        robot: the robot (HEUBR_1 if None), carried by every cycle.
        errors: ``"raise"`` (default): the first candidate that cannot be planned (a leg cannot reach, a
            foot enters the ground) raises its error; ``"return"``: its error takes its place in the list
            (a search ranks it). Bad input (gait, ``dt``, parameters against the robot) raises either way.

    Returns:
        A list of :class:`PlannedCycle` (with ``errors="return"``, some may be
        :class:`~heubr_gait.exceptions.HeubrGaitError` instances instead).

    Raises:
        TooMuchWork: more than :data:`heubr_gait.inputs.validation.MAX_BATCH_CANDIDATES` candidates, or more than
            :data:`heubr_gait.inputs.validation.MAX_BATCH_SAMPLES` samples in all (bounding a call's memory with its
            dynamics); call it on chunks of the list.
    """
    check_gait(gait)
    robot = as_robot(robot)
    if errors not in ("raise", "return"):
        raise InvalidParameter("errors", errors, "must be 'raise' or 'return'")
    if isinstance(params_list, (str, bytes, GaitParameters)) or not isinstance(params_list, Iterable):
        raise InvalidParameter("params_list", params_list, "must be a list of GaitParameters")
    params_list = list(params_list)
    check_batch_size("params_list", len(params_list))
    steps = []
    for j, p in enumerate(params_list):
        try:
            if not isinstance(p, GaitParameters):
                raise InvalidParameter(f"params_list[{j}]", p, "must be a GaitParameters")
            steps.append(_check_step(p, dt))
            _check_parameters(gait, p, robot.params)
        except HeubrGaitError:
            if errors == "raise":
                plan_cycles(gait, params_list[:j], dt, robot)  # an earlier candidate's error comes first
            raise
    check_batch_samples("params_list", sum(_sample_count(p, s) for p, s in zip(params_list, steps, strict=True)))
    groups: dict[tuple[int, str], list[int]] = {}
    for k, (p, step) in enumerate(zip(params_list, steps, strict=True)):
        groups.setdefault((_sample_count(p, step), p.hip_path), []).append(k)
    results: list = [None] * len(params_list)
    for (n_samples, _), same_length in groups.items():
        chunk = max(1, _PLAN_CHUNK_SAMPLES // n_samples)
        for i in range(0, len(same_length), chunk):
            members = same_length[i : i + chunk]
            planned = _planned(gait, [params_list[k] for k in members], [steps[k] for k in members], robot)
            for k, r in zip(members, planned, strict=True):
                results[k] = r
    if errors == "raise":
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
    gait: str, params: GaitParameters, t: float | np.ndarray, robot: Robot | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Configuration, velocity and acceleration at any time(s) ``t`` [s], the cycle repeated, of ``robot``.

    Step ``k`` (``t`` in ``[k Tc, (k+1) Tc)``) is step 0 shifted by ``k D`` in x,
    with the legs swapped when ``k`` is odd. Returns arrays of shape ``(11,)``
    for a scalar ``t``, else ``(N, 11)``. The cycle is checked as in
    :func:`plan_cycle` (same errors). ``robot``: HEUBR_1 if None.
    """
    check_gait(gait)
    plan = _BatchPlan(gait, [params], as_robot(robot).params)
    for error in compiled_failures(plan, _check_grid(np.array([params.Tc]))):
        if error is not None:
            raise error
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    k, s = _periodic(params, tt)
    ev = _evaluate_compiled(plan, s[None])
    q, v, a = ev.q[0], ev.v[0], ev.a[0]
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
    gait: str, params: GaitParameters, t: float | np.ndarray, robot: Robot | None = None
) -> np.ndarray:
    """(x, z) [m] of the six contact points (CONTACT_NAMES order) at time(s) ``t``, shape ``(..., 6, 2)``.

    Computed with the planner's own planar kinematics (the tests check it
    against Pinocchio's frames). ``robot``: HEUBR_1 if None.
    """
    check_gait(gait)
    plan = _BatchPlan(gait, [params], as_robot(robot).params)
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    k, s = _periodic(params, tt)
    pts = _evaluate_compiled(plan, s[None]).points[0]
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
    g = gait_named(gait)
    flat1, flat7, flat8 = alpha - math.pi / 2, math.pi / 2 - alpha, -math.pi / 2
    p = params
    q1 = (p.varphi1, flat1, flat1) if g.heel_strike else (flat1,) * 3
    q7 = (flat7, p.psi1, p.phi1) if g.rear_rolls else (flat7,) * 3
    if not g.toe_locked:
        q8 = (flat8, flat8, p.gamma)
    elif g.rear_rolls:
        q8 = (flat8, p.psi1 + alpha - math.pi, p.phi1 + alpha - math.pi)  # the toe turns with the foot
    else:
        q8 = (flat8,) * 3
    return {"q1": q1, "q7": q7, "q8": q8}


def knot_positions(gait: str, params: GaitParameters, robot: Robot | None = None) -> dict[str, np.ndarray]:
    """Eqs. (3)-(8) for ``k = 0``: hip, rear ankle, front ankle (x, z) at :func:`knot_times`, each ``(4, 2)`` [m].

    Written from the paper's formulas and Table I, independently of the
    planner, with the fixes of ``docs/conventions.md`` (``q71`` in eq. (7)'s last line,
    eq. (6) is ``Y_ra``). ``robot``: HEUBR_1 if None.
    """
    p, body = params, as_robot(robot).params
    ang = table1_angles(gait, p, body.alpha)
    l1 = l7 = body.l_foot
    l8 = body.l_toe
    ca = math.cos(body.alpha)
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


def planned_knots(gait: str, params: GaitParameters, robot: Robot | None = None) -> dict[str, np.ndarray]:
    """The planner's hip, rear (right) and front (left) ankle at :func:`knot_times`, each ``(4, 2)`` [m]."""
    at = compiled_positions(_BatchPlan(gait, [params], as_robot(robot).params), np.array([knot_times(params)]))
    return {
        key: np.stack([x[0], z[0]], axis=-1)
        for key, (x, z) in (("hip", at.hip), ("rear_ankle", at.right), ("front_ankle", at.left))
    }


def check_planned_cycle(name: str, cycle: object) -> None:
    """Raise :class:`InvalidParameter` unless ``cycle`` is a :class:`PlannedCycle`."""
    if not isinstance(cycle, PlannedCycle):
        raise InvalidParameter(name, cycle, "must be a PlannedCycle", fix="plan one with heubr_gait.plan_cycle")
