"""The paper's 9-link sagittal model written by hand from its energies (eq. 2 and eq. 9), with sympy.

An independent reference for the tests; it imports no rigid-body library. Needs the test extra
(``pip install -e ".[test]"``, for sympy); importing it without sympy raises :class:`MissingDependency`.

Coordinates ``p = (x_h, z_h, q0, ..., q8)``: the hip point in the world [m] and the paper's nine
absolute bar angles [rad] (:mod:`heubr_gait.robots.paper_coords`); bars 0-3 are the left leg (toe,
foot, shank, thigh), 4 the trunk, 5-8 the right leg. From the links' COM positions it builds
``T`` and ``V``, derives ``M = d2T/dpdot2``, ``C pdot = (dpi/dp) pdot - dT/dp`` and ``G = dV/dp``
symbolically and lambdifies them, once per distinct :class:`~heubr_gait.robots.params.RobotParameters`
(cached). ``tau = M pddot + C + G`` are the generalised forces conjugate to ``p`` (forces [N] on
``x_h, z_h``, moments [N m] on ``q_i``); :func:`zmp_eq9` gives eq. (9)'s ZMP [m]. Every function
takes ``p`` (and ``pdot``, ``pddot``) of shape ``(11,)`` or a batch ``(n, 11)``.
The geometry and the derivation step by step: ``docs/model.md``.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from heubr_gait.arrays import readonly_copy
from heubr_gait.exceptions import InvalidConfiguration, InvalidParameter, MissingDependency
from heubr_gait.robots.params import CONTACT_NAMES, GRAVITY_MPS2, HEUBR1, RobotParameters

try:
    import sympy as sp
except ImportError as error:  # the test extra is not installed
    raise MissingDependency("sympy", "tests/support/lagrange9.py", 'pip install -e ".[test]"') from error

__all__ = [
    "BAR_LINKS",
    "N_COORDS",
    "HandModel",
    "center_of_mass",
    "com_accelerations",
    "com_positions",
    "contact_jacobian",
    "contact_points",
    "coriolis",
    "gravity",
    "hand_model",
    "inverse_dynamics",
    "kinetic_energy",
    "link_pitch",
    "mass_matrix",
    "potential_energy",
    "total_mass",
    "zmp_eq9",
]

N_COORDS = 11
"""Number of the paper's coordinates ``(x_h, z_h, q0..q8)``."""

BAR_LINKS: tuple[str, ...] = (
    "left_toe",
    "left_foot",
    "left_shank",
    "left_thigh",
    "trunk",
    "right_thigh",
    "right_shank",
    "right_foot",
    "right_toe",
)
"""URDF link of each bar 0..8."""

_BAR_KIND: tuple[str, ...] = ("toe", "foot", "shank", "thigh", "trunk", "thigh", "shank", "foot", "toe")
_FOOT_OVERRIDES = ("heel_setback", "ball_reach", "sole_depth")  # a reduced humanoid's foot: not this model's
_LEG_OVERRIDES = ("knee_origin", "ankle_origin")  # a leg off the vertical: not this model's
_NUMERIC_FIELDS: tuple[str, ...] = tuple(
    f.name
    for f in dataclasses.fields(RobotParameters)
    if f.name != "joint_limits" and f.name not in _FOOT_OVERRIDES + _LEG_OVERRIDES
)

Array = np.ndarray


@dataclass(frozen=True)
class HandModel:
    """The compiled hand-derived model of one set of robot parameters.

    Attributes:
        masses_kg: mass of bars 0..8 [kg], read-only.
        inertias_kgm2: pitch inertia of bars 0..8 about their COM [kg m^2], read-only.
        derivation_time_s: wall time the symbolic derivation and lambdify took [s].
        com_fn: ``p -> (9, 2)`` COM (x, z) of each bar [m].
        pitch_fn: ``p -> (9,)`` link pitch about +y [rad].
        mass_matrix_fn: ``p -> (11, 11)``.
        coriolis_fn: ``(p, pdot) -> (11,)`` the vector ``C(p, pdot) pdot``.
        gravity_fn: ``p -> (11,)``.
        com_acc_fn: ``(p, pdot, pddot) -> (9, 2)`` COM accelerations [m/s^2].
        contact_fn: ``p -> (6, 2)`` contact points in CONTACT_NAMES order [m].
        contact_jac_fn: ``p -> (12, 11)`` stacked ``d(x, z)/dp`` of the contacts.
    """

    masses_kg: Array
    inertias_kgm2: Array
    derivation_time_s: float
    com_fn: Callable[..., Any]
    pitch_fn: Callable[..., Any]
    mass_matrix_fn: Callable[..., Any]
    coriolis_fn: Callable[..., Any]
    gravity_fn: Callable[..., Any]
    com_acc_fn: Callable[..., Any]
    contact_fn: Callable[..., Any]
    contact_jac_fn: Callable[..., Any]


def _parameters_key(params: RobotParameters) -> tuple[float, ...]:
    """The numeric fields of ``params``, a hashable cache key (the joint limits do not enter)."""
    given = [name for name in _FOOT_OVERRIDES if getattr(params, name) is not None]
    if given:
        from heubr_gait.exceptions import InvalidParameter

        raise InvalidParameter(
            given[0], getattr(params, given[0]), "must be None: the hand model's foot is HEUBR_1's triangle"
        )
    straight = [name for name in _LEG_OVERRIDES if getattr(params, name) is not None]
    if straight:
        from heubr_gait.exceptions import InvalidParameter

        raise InvalidParameter(
            straight[0], getattr(params, straight[0]), "must be None: the hand model's legs are straight bars"
        )
    return tuple(float(getattr(params, name)) for name in _NUMERIC_FIELDS)


def hand_model(params: RobotParameters = HEUBR1) -> HandModel:
    """The compiled model for ``params``, derived on the first call and cached afterwards.

    Raises:
        InvalidParameter: ``params`` is not a :class:`RobotParameters`.
    """
    if not isinstance(params, RobotParameters):
        raise InvalidParameter("params", type(params).__name__, "must be a heubr_gait.robots.params.RobotParameters")
    return _derive(_parameters_key(params))


@functools.lru_cache(maxsize=8)
def _derive(key: tuple[float, ...]) -> HandModel:
    start = time.perf_counter()
    fields: dict[str, Any] = dict(zip(_NUMERIC_FIELDS, key, strict=True))
    prm = RobotParameters(**fields)
    fl = sp.Float

    x_h, z_h = sp.symbols("x_h z_h", real=True)
    q = sp.symbols("q0:9", real=True)
    p = sp.Matrix([x_h, z_h, *q])
    pd = sp.Matrix(sp.symbols("xd_h zd_h qd0:9", real=True))
    pdd = sp.Matrix(sp.symbols("xdd_h zdd_h qdd0:9", real=True))

    def u(i: int) -> Any:
        return sp.Matrix([-sp.sin(q[i]), sp.cos(q[i])])

    def in_frame(phi: Any, point: tuple[float, float]) -> Any:
        bx, bz = fl(point[0]), fl(point[1])
        return sp.Matrix([bx * sp.cos(phi) + bz * sp.sin(phi), -bx * sp.sin(phi) + bz * sp.cos(phi)])

    alpha = fl(prm.alpha)
    half_pi = sp.pi / 2
    phi_left = -(q[1] - (alpha - half_pi))
    phi_right = -(q[7] - (half_pi - alpha))

    hip = sp.Matrix([x_h, z_h])
    knee_l = hip - fl(prm.l_thigh) * u(3)
    ankle_l = knee_l - fl(prm.l_shank) * u(2)
    knee_r = hip - fl(prm.l_thigh) * u(5)
    ankle_r = knee_r - fl(prm.l_shank) * u(6)
    ball_l = ankle_l + in_frame(phi_left, prm.ball_in_foot)
    ball_r = ankle_r + in_frame(phi_right, prm.ball_in_foot)
    contacts = {
        "left_heel": ankle_l + in_frame(phi_left, prm.heel_in_foot),
        "left_ball": ball_l,
        "left_tip": ball_l + fl(prm.l_toe) * u(0),
        "right_heel": ankle_r + in_frame(phi_right, prm.heel_in_foot),
        "right_ball": ball_r,
        "right_tip": ball_r + fl(prm.l_toe) * u(8),
    }
    coms = [
        ball_l + fl(prm.l_toe_com) * u(0),
        ankle_l + in_frame(phi_left, prm.foot_com_in_foot),
        knee_l - fl(prm.l_shank_com) * u(2),
        hip - fl(prm.l_thigh_com) * u(3),
        hip + fl(prm.l_trunk_com) * u(4),
        hip - fl(prm.l_thigh_com) * u(5),
        knee_r - fl(prm.l_shank_com) * u(6),
        ankle_r + in_frame(phi_right, prm.foot_com_in_foot),
        ball_r + fl(prm.l_toe_com) * u(8),
    ]
    pitches = [
        -q[0] - half_pi,
        phi_left,
        -q[2],
        -q[3],
        -q[4],
        -q[5],
        -q[6],
        phi_right,
        -q[8] - half_pi,
    ]
    mass_of = {"toe": prm.m_toe, "foot": prm.m_foot, "shank": prm.m_shank, "thigh": prm.m_thigh, "trunk": prm.m_trunk}
    masses = np.array([mass_of[k] for k in _BAR_KIND])
    inertia_of = prm.pitch_inertias
    inertias = np.array([inertia_of[k] for k in _BAR_KIND])

    # Kinetic and potential energy.
    jacobians = [r.jacobian(p) for r in coms]
    velocities = [jac * pd for jac in jacobians]
    kinetic = sp.Integer(0)
    for i in range(9):
        omega_y = -pd[2 + i]  # link angular velocity about +y
        kinetic += fl(masses[i]) / 2 * velocities[i].dot(velocities[i]) + fl(inertias[i]) / 2 * omega_y**2
    potential = sum((fl(GRAVITY_MPS2 * masses[i]) * coms[i][1] for i in range(9)), sp.Integer(0))

    # Lagrange: M = Hessian of T in pdot; C pdot = (d pi/dp) pdot - dT/dp; G = dV/dp.
    momentum = sp.Matrix([sp.diff(kinetic, v) for v in pd])
    mass_mat = momentum.jacobian(pd)
    coriolis_vec = momentum.jacobian(p) * pd - sp.Matrix([sp.diff(kinetic, c) for c in p])
    gravity_vec = sp.Matrix([sp.diff(potential, c) for c in p])

    # COM accelerations: second time derivative of r_i.
    com_acc = sp.Matrix.vstack(*[(jacobians[i] * pdd + velocities[i].jacobian(p) * pd).T for i in range(9)])

    contact_mat = sp.Matrix.vstack(*[contacts[n].T for n in CONTACT_NAMES])
    contact_jac = sp.Matrix.vstack(*[contacts[n].jacobian(p) for n in CONTACT_NAMES])
    com_mat = sp.Matrix.vstack(*[r.T for r in coms])

    def compile_(args: list[Any], expr: Any) -> Callable[..., Any]:
        return sp.lambdify(args, expr, modules="numpy", cse=True)  # type: ignore[no-any-return]

    ps, pds, pdds = list(p), list(pd), list(pdd)
    model = HandModel(
        masses_kg=readonly_copy(masses, float),
        inertias_kgm2=readonly_copy(inertias, float),
        derivation_time_s=0.0,
        com_fn=compile_([ps], com_mat),
        pitch_fn=compile_([ps], sp.Matrix(pitches)),
        mass_matrix_fn=compile_([ps], mass_mat),
        coriolis_fn=compile_([ps, pds], coriolis_vec),
        gravity_fn=compile_([ps], gravity_vec),
        com_acc_fn=compile_([ps, pds, pdds], com_acc),
        contact_fn=compile_([ps], contact_mat),
        contact_jac_fn=compile_([ps], contact_jac),
    )
    return dataclasses.replace(model, derivation_time_s=time.perf_counter() - start)


def _check(x: Array, name: str) -> Array:
    arr = np.asarray(x, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != N_COORDS:
        raise InvalidConfiguration(f"{name} must have shape (11,) or (n, 11), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidConfiguration(f"{name} must be finite, got {arr}")
    return arr


def _evaluate(fn: Callable[..., Any], shape: tuple[int, ...], *arrays: Array) -> Array:
    """Evaluate a lambdified function on single samples or on a leading batch axis."""
    names = ("p", "pdot", "pddot")
    checked = [_check(a, n) for a, n in zip(arrays, names, strict=False)]
    ndims = {a.ndim for a in checked}
    if len(ndims) != 1:
        raise InvalidConfiguration(f"p, pdot, pddot must all be single samples or all batches, got {ndims}")
    if checked[0].ndim == 1:
        return np.asarray(fn(*checked), dtype=float).reshape(shape)
    n = checked[0].shape[0]
    if any(a.shape[0] != n for a in checked):
        raise InvalidConfiguration(f"batch sizes differ: {[a.shape for a in checked]}")
    return np.stack([np.asarray(fn(*row), dtype=float).reshape(shape) for row in zip(*checked, strict=True)])


def com_positions(p: Array, params: RobotParameters = HEUBR1) -> Array:
    """COM (x, z) of bars 0..8 in the world [m], shape (9, 2) (or (n, 9, 2))."""
    return _evaluate(hand_model(params).com_fn, (9, 2), p)


def link_pitch(p: Array, params: RobotParameters = HEUBR1) -> Array:
    """Pitch about +y of the link of each bar 0..8 [rad], shape (9,) (or (n, 9)).

    ``-q_i`` for bars 2-6, ``-(q1 - (alpha - pi/2))`` and ``-(q7 - (pi/2 - alpha))``
    for the feet, ``-q_i - pi/2`` for the toes: zero in the zero configuration.
    """
    return _evaluate(hand_model(params).pitch_fn, (9,), p)


def mass_matrix(p: Array, params: RobotParameters = HEUBR1) -> Array:
    """Mass matrix ``M(p)`` in the paper's coordinates, shape (11, 11) (or (n, 11, 11)).

    Units follow the coordinates: [kg] in the (x_h, z_h) block, [kg m] in the
    mixed blocks, [kg m^2] in the angle block.
    """
    return _evaluate(hand_model(params).mass_matrix_fn, (N_COORDS, N_COORDS), p)


def coriolis(p: Array, pdot: Array, params: RobotParameters = HEUBR1) -> Array:
    """The vector ``C(p, pdot) pdot`` of Coriolis and centrifugal terms, shape (11,) ([N], [N m])."""
    return _evaluate(hand_model(params).coriolis_fn, (N_COORDS,), p, pdot)


def gravity(p: Array, params: RobotParameters = HEUBR1) -> Array:
    """``G(p) = dV/dp``, shape (11,): [N] on (x_h, z_h), [N m] on the bar angles."""
    return _evaluate(hand_model(params).gravity_fn, (N_COORDS,), p)


def inverse_dynamics(p: Array, pdot: Array, pddot: Array, params: RobotParameters = HEUBR1) -> Array:
    """``M pddot + C + G``: the generalised forces conjugate to p without contact forces, shape (11,).

    Subtract ``sum_c contact_jacobian(p, c).T @ f_c`` for contact forces ``f_c``
    (x, z) [N] acting on the robot.
    """
    model = hand_model(params)
    m = _evaluate(model.mass_matrix_fn, (N_COORDS, N_COORDS), p)
    acc = _check(pddot, "pddot")
    if acc.shape != _check(p, "p").shape:
        raise InvalidConfiguration(f"pddot shape {acc.shape} differs from p shape {np.shape(p)}")
    return (
        np.einsum("...ij,...j->...i", m, acc)
        + _evaluate(model.coriolis_fn, (N_COORDS,), p, pdot)
        + _evaluate(model.gravity_fn, (N_COORDS,), p)
    )


def contact_points(p: Array, params: RobotParameters = HEUBR1) -> dict[str, Array]:
    """World (x, z) [m] of the six contact points, keyed by CONTACT_NAMES, each (2,) (or (n, 2))."""
    pts = _evaluate(hand_model(params).contact_fn, (len(CONTACT_NAMES), 2), p)
    return {name: pts[..., k, :] for k, name in enumerate(CONTACT_NAMES)}


def contact_jacobian(p: Array, name: str, params: RobotParameters = HEUBR1) -> Array:
    """``d(x, z)/dp`` of the contact point ``name``, shape (2, 11) (or (n, 2, 11)).

    Raises:
        InvalidParameter: ``name`` is not one of CONTACT_NAMES.
    """
    if name not in CONTACT_NAMES:
        raise InvalidParameter("name", name, f"must be one of {list(CONTACT_NAMES)}")
    k = CONTACT_NAMES.index(name)
    jac = _evaluate(hand_model(params).contact_jac_fn, (2 * len(CONTACT_NAMES), N_COORDS), p)
    return jac[..., 2 * k : 2 * k + 2, :]


def com_accelerations(p: Array, pdot: Array, pddot: Array, params: RobotParameters = HEUBR1) -> Array:
    """COM accelerations (xdd, zdd) of bars 0..8 [m/s^2], shape (9, 2) (or (n, 9, 2))."""
    return _evaluate(hand_model(params).com_acc_fn, (9, 2), p, pdot, pddot)


def zmp_eq9(p: Array, pdot: Array, pddot: Array, params: RobotParameters = HEUBR1) -> float | Array:
    """The ZMP x [m] of eq. (9) on the ground z = 0 (a float, or (n,) for a batch).

    ``x_zmp = [sum m (zdd + g) x - sum m xdd z - sum I thetadd] / sum m (zdd + g)``
    with ``thetadd_i = -qddot_i`` the link's angular acceleration about +y (see
    the module docstring). Infinite when the vertical ground force vanishes.
    """
    model = hand_model(params)
    r = com_positions(p, params)
    a = com_accelerations(p, pdot, pddot, params)
    theta_dd = -_check(pddot, "pddot")[..., 2:]
    m, inertia, g = model.masses_kg, model.inertias_kgm2, GRAVITY_MPS2
    num = (
        np.sum(m * (a[..., 1] + g) * r[..., 0], axis=-1)
        - np.sum(m * a[..., 0] * r[..., 1], axis=-1)
        - np.sum(inertia * theta_dd, axis=-1)
    )
    den = np.sum(m * (a[..., 1] + g), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = num / den
    return float(x) if np.ndim(x) == 0 else np.asarray(x)


def total_mass(params: RobotParameters = HEUBR1) -> float:
    """Sum of the nine bar masses [kg]."""
    return float(np.sum(hand_model(params).masses_kg))


def center_of_mass(p: Array, params: RobotParameters = HEUBR1) -> Array:
    """Whole-body COM (x, z) in the world [m], shape (2,) (or (n, 2))."""
    m = hand_model(params).masses_kg
    return np.einsum("i,...ij->...j", m, com_positions(p, params)) / float(np.sum(m))


def kinetic_energy(p: Array, pdot: Array, params: RobotParameters = HEUBR1) -> float | Array:
    """``T = pdot^T M pdot / 2`` [J]."""
    m = mass_matrix(p, params)
    v = _check(pdot, "pdot")
    t = 0.5 * np.einsum("...i,...ij,...j->...", v, m, v)
    return float(t) if np.ndim(t) == 0 else np.asarray(t)


def potential_energy(p: Array, params: RobotParameters = HEUBR1) -> float | Array:
    """``V = g sum m_i z_i`` [J], zero at z = 0."""
    m = hand_model(params).masses_kg
    v = GRAVITY_MPS2 * np.einsum("i,...i->...", m, com_positions(p, params)[..., 1])
    return float(v) if np.ndim(v) == 0 else np.asarray(v)
