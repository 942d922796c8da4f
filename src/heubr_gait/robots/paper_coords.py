"""The paper's coordinates: hip position and the nine absolute bar angles q0..q8, and eq. (1) to joint angles.

Bar ``i`` points along ``(-sin q_i, cos q_i)`` in (x, z): its angle [rad] is measured from the vertical,
a rotation of ``-q_i`` about +y. Bars 0-3 are the left (front) leg's toe, foot, shank and thigh, 4 the
trunk, 5-8 the right (rear) leg's thigh, shank, foot and toe; bar 1 runs heel -> ankle, bar 7 ball ->
ankle, the toes ball -> tip (the table of bars: ``docs/model.md``).

The paper's hand coordinates are ``p = (x_h [m], z_h [m], q0, ..., q8)`` (11 numbers); Pinocchio's
configuration ``q = (base_x, base_z, base_pitch, 8 joints)`` is the affine image ``q = A p + b``
(:func:`pinocchio_from_paper_matrix`). Eq. (1), ``theta = Q q + Q'`` (:func:`eq1_matrices`), gives each
joint angle as the child's pitch minus the parent's about +y, zero in the zero configuration, for
example ``left_knee = q3 - q2``; the paper's printed Q and Q' are garbled, ``docs/model.md`` writes
them out.
"""

from __future__ import annotations

import math

import numpy as np

from heubr_gait.exceptions import InvalidConfiguration
from heubr_gait.robots.params import HEUBR1, RobotParameters

N_BARS = 9


def bar_angles_zero(alpha: float = HEUBR1.alpha) -> np.ndarray:
    """The nine bar angles of the zero configuration [rad]."""
    return np.array([-math.pi / 2, alpha - math.pi / 2, 0, 0, 0, 0, 0, math.pi / 2 - alpha, -math.pi / 2])


def eq1_matrices(alpha: float = HEUBR1.alpha) -> tuple[np.ndarray, np.ndarray]:
    """``Q`` (8 x 9) and ``Q'`` (8,) of eq. (1), ``theta = Q q + Q'``, joints in JOINT_NAMES order."""
    rows = {
        0: {4: 1, 3: -1},  # left_hip
        1: {3: 1, 2: -1},  # left_knee
        2: {2: 1, 1: -1},  # left_ankle
        3: {1: 1, 0: -1},  # left_toe
        4: {4: 1, 5: -1},  # right_hip
        5: {5: 1, 6: -1},  # right_knee
        6: {6: 1, 7: -1},  # right_ankle
        7: {7: 1, 8: -1},  # right_toe
    }
    Q = np.zeros((8, N_BARS))
    for r, entries in rows.items():
        for c, value in entries.items():
            Q[r, c] = value
    Q_offset = -Q @ bar_angles_zero(alpha)
    return Q, Q_offset


def pinocchio_from_paper_matrix(alpha: float = HEUBR1.alpha) -> tuple[np.ndarray, np.ndarray]:
    """``A`` (11 x 11) and ``b`` (11,) with ``q_pinocchio = A p + b`` and ``v_pinocchio = A p_dot``."""
    Q, Q_offset = eq1_matrices(alpha)
    A = np.zeros((11, 11))
    A[0, 0] = 1.0  # base_x = x_h
    A[1, 1] = 1.0  # base_z = z_h
    A[2, 2 + 4] = -1.0  # base_pitch = -q4
    A[3:, 2:] = Q
    b = np.concatenate([np.zeros(3), Q_offset])
    return A, b


def _as_vector(x: np.ndarray, n: int, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.shape[-1:] != (n,):
        raise InvalidConfiguration(f"{name} must have last dimension {n}, got shape {arr.shape}")
    return arr


def joint_angles_from_bar_angles(q_bars: np.ndarray, alpha: float = HEUBR1.alpha) -> np.ndarray:
    """Eq. (1): the 8 joint angles [rad] from the 9 bar angles [rad] (broadcasts over leading axes)."""
    Q, Q_offset = eq1_matrices(alpha)
    return _as_vector(q_bars, N_BARS, "q_bars") @ Q.T + Q_offset


def configuration_from_paper(p: np.ndarray, body: RobotParameters = HEUBR1) -> np.ndarray:
    """Pinocchio configuration (11,) from the paper's ``(x_h, z_h, q0..q8)`` (broadcasts); ``body``: the lengths."""
    A, b = pinocchio_from_paper_matrix(body.alpha)
    return _as_vector(p, 11, "p") @ A.T + b


def paper_from_configuration(q: np.ndarray, body: RobotParameters = HEUBR1) -> np.ndarray:
    """The paper's ``(x_h, z_h, q0..q8)`` from a Pinocchio configuration (broadcasts)."""
    A, b = pinocchio_from_paper_matrix(body.alpha)
    return np.linalg.solve(A, (_as_vector(q, 11, "q") - b).T).T


def velocity_from_paper(p_dot: np.ndarray, body: RobotParameters = HEUBR1) -> np.ndarray:
    """Pinocchio velocity (or acceleration) from the paper's coordinate rates."""
    A, _ = pinocchio_from_paper_matrix(body.alpha)
    return _as_vector(p_dot, 11, "p_dot") @ A.T


def paper_from_velocity(v: np.ndarray, body: RobotParameters = HEUBR1) -> np.ndarray:
    """The paper's coordinate rates from a Pinocchio velocity (or acceleration)."""
    A, _ = pinocchio_from_paper_matrix(body.alpha)
    return np.linalg.solve(A, _as_vector(v, 11, "v").T).T
