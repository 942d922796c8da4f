"""Split of the ground reaction between the contact points on the ground.

The motion fixes the total contact wrench (the three unactuated base rows of
the equations of motion) but not how it is shared between the points on the
ground. We choose, per sample, the split that minimises the driving joint
torques::

    minimise    sum_j tau_j(f)**2  +  eps * |f|**2        (j: driving joints)
    subject to  J_base^T f = tau_full[base]                 (3 base rows, exact)
                f_z >= 0,   |f_x| <= mu_friction * f_z      (every contact)

with ``tau(f) = tau_full[joints] - J_joints^T f`` affine in the forces. A
locked toe (gaits A and B) is not a driving joint: its torque is a structural
reaction and is left out of the objective. ``eps`` (1e-6 relative) only makes
the minimiser unique where several points of one rigid foot share a load.

Solver: first the equality-constrained least-squares optimum (one KKT solve);
if it already satisfies the unilateral and friction constraints it is the QP's
solution. Otherwise proxsuite's dense QP solves the full problem. The result
is projected back onto the equality (so the base rows hold to rounding) and
checked; a sample with no split inside the cone (ZMP outside the support) is
flagged, never forced.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import proxsuite

METHOD_NAME = "min-sum-squared-driving-torque QP (proxsuite), unilateral + friction cone"
FEASIBILITY_TOL_N = 1e-9
_EPS = 1e-6


@dataclass(frozen=True)
class ForceSplit:
    """One sample's contact forces.

    Attributes:
        forces: (n_contacts, 2) world (f_x, f_z) on the robot at each point [N].
        valid: True if the split satisfies f_z >= 0 and the friction cone.
        used_qp: True if the QP solver was needed (the unconstrained optimum violated a bound).
    """

    forces: np.ndarray
    valid: bool
    used_qp: bool


def _inequalities(n: int, mu: float) -> np.ndarray:
    """Rows C with C f >= 0: f_z >= 0, mu f_z - f_x >= 0, mu f_z + f_x >= 0 per contact."""
    C = np.zeros((3 * n, 2 * n))
    for k in range(n):
        C[3 * k, 2 * k + 1] = 1.0
        C[3 * k + 1, 2 * k] = -1.0
        C[3 * k + 1, 2 * k + 1] = mu
        C[3 * k + 2, 2 * k] = 1.0
        C[3 * k + 2, 2 * k + 1] = mu
    return C


def split_forces(
    base_jacobian_t: np.ndarray,
    base_rhs: np.ndarray,
    joint_jacobian_t: np.ndarray,
    joint_rhs: np.ndarray,
    mu_friction: float,
) -> ForceSplit:
    """Solve the split for one sample.

    Args:
        base_jacobian_t: (3, 2n) the base rows of sum J_c^T.
        base_rhs: (3,) the base rows of M a + h [N, N, N m].
        joint_jacobian_t: (n_driving, 2n) the driving joints' rows of sum J_c^T.
        joint_rhs: (n_driving,) the driving joints' rows of M a + h [N m].
        mu_friction: Coulomb friction coefficient.
    """
    n2 = base_jacobian_t.shape[1]
    n = n2 // 2
    H = joint_jacobian_t.T @ joint_jacobian_t
    scale = max(1.0, float(np.trace(H)) / max(n2, 1))
    H = H + _EPS * scale * np.eye(n2)
    g = -joint_jacobian_t.T @ joint_rhs
    A, b = base_jacobian_t, base_rhs
    C = _inequalities(n, mu_friction)
    # Equality-constrained optimum via the KKT system.
    kkt = np.block([[H, A.T], [A, np.zeros((A.shape[0], A.shape[0]))]])
    try:
        sol = np.linalg.solve(kkt, np.concatenate([-g, b]))
        f = sol[:n2]
        kkt_ok = bool(np.all(np.isfinite(f)))
    except np.linalg.LinAlgError:
        f = np.linalg.lstsq(A, b, rcond=None)[0]
        kkt_ok = False
    used_qp = False
    if not kkt_ok or np.min(C @ f) < -FEASIBILITY_TOL_N:
        used_qp = True
        res = proxsuite.proxqp.dense.solve(
            H,
            g,
            A,
            b,
            C,
            np.zeros(3 * n),
            np.full(3 * n, 1e20),
            eps_abs=1e-11,
            eps_rel=0.0,
            max_iter=10_000,
            primal_infeasibility_solving=True,
        )
        if res.info.status in (proxsuite.proxqp.PROXQP_SOLVED, proxsuite.proxqp.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE):
            f = np.asarray(res.x, dtype=float)
    # Project onto the equality exactly (minimum-norm correction).
    f = f + np.linalg.lstsq(A, b - A @ f, rcond=None)[0]
    valid = bool(np.min(C @ f) >= -FEASIBILITY_TOL_N) and bool(np.linalg.norm(A @ f - b) <= 1e-8)
    return ForceSplit(forces=f.reshape(n, 2), valid=valid, used_qp=used_qp)
