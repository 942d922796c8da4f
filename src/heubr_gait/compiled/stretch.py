"""The force split's per-sample arrays gathered from a motion's rigid-body terms, in one pass.

For the samples ``ks`` with ``nc`` contact points on the ground, each sample's points in CONTACT_NAMES
order ``on`` (K, nc), and from the (N, 6, 2, nv) contact Jacobians (x and z rows) and the (N, nv) ``M a + h``:

- ``A`` (K, 3, 2nc): the base rows of ``sum J_c^T`` (columns: f_x, f_z of each point on the ground);
- ``b`` (K, 3): the base rows of ``M a + h`` [N, N, N m];
- ``Jd`` (K, n_driving, 2nc), ``bd`` (K, n_driving): the same for the driving joints' rows [N m].

Also the per-point timing at the points on the ground, the stretch's split scattered back into the
(N, 6, 2) forces [N], and the joint torques [N m] the forces leave.
"""

from __future__ import annotations

import numpy as np

from heubr_gait.compiled.cache import njit


@njit(cache=True, error_model="numpy")
def points_on_ground(contacts: np.ndarray, ks: np.ndarray, nc: int) -> np.ndarray:
    """(K, nc) the indices of the points on the ground of each sample ``ks`` (each has exactly ``nc``)."""
    K = ks.shape[0]
    on = np.empty((K, nc), dtype=np.int64)
    for r in range(K):
        j = 0
        for c in range(contacts.shape[1]):
            if contacts[ks[r], c]:
                on[r, j] = c
                j += 1
    return on


@njit(cache=True, error_model="numpy")
def gather_stretch(
    jacobians: np.ndarray, tau_full: np.ndarray, ks: np.ndarray, on: np.ndarray, driving: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``A, b, Jd, bd`` (module docstring) of the samples ``ks`` with their points on the ground ``on``."""
    K, nc = on.shape
    nd = driving.shape[0]
    A = np.empty((K, 3, 2 * nc))
    b = np.empty((K, 3))
    Jd = np.empty((K, nd, 2 * nc))
    bd = np.empty((K, nd))
    for r in range(K):
        k = ks[r]
        for i in range(3):
            b[r, i] = tau_full[k, i]
        for i in range(nd):
            bd[r, i] = tau_full[k, driving[i]]
        for j in range(nc):  # each point's two Jacobian rows are read along their contiguous columns
            c = on[r, j]
            for axis in range(2):
                for i in range(3):
                    A[r, i, 2 * j + axis] = jacobians[k, c, axis, i]
                for i in range(nd):
                    Jd[r, i, 2 * j + axis] = jacobians[k, c, axis, driving[i]]
    return A, b, Jd, bd


@njit(cache=True, error_model="numpy")
def gather_points(values: np.ndarray, ks: np.ndarray, on: np.ndarray) -> np.ndarray:
    """(K, nc) ``values[ks[r], on[r, j]]``: a per-point (N, 6) array at each sample's points on the ground."""
    K, nc = on.shape
    out = np.empty((K, nc))
    for r in range(K):
        for j in range(nc):
            out[r, j] = values[ks[r], on[r, j]]
    return out


@njit(cache=True, error_model="numpy")
def scatter_forces(forces: np.ndarray, ks: np.ndarray, on: np.ndarray, f: np.ndarray) -> None:
    """``forces[ks[r], on[r, j]] = f[r, 2j : 2j + 2]``: a stretch's split (K, 2nc) into the (N, 6, 2) forces [N]."""
    K, nc = on.shape
    for r in range(K):
        for j in range(nc):
            forces[ks[r], on[r, j], 0] = f[r, 2 * j]
            forces[ks[r], on[r, j], 1] = f[r, 2 * j + 1]


@njit(cache=True, error_model="numpy")
def joint_torques(tau_full: np.ndarray, jacobians: np.ndarray, forces: np.ndarray, first: int) -> np.ndarray:
    """(N, nv - first) joint rows of ``M a + h - sum_c J_c^T f_c`` [N m]: the torques the split forces leave.

    ``tau_full`` (N, nv), ``jacobians`` (N, 6, 2, nv) the contact frames' x and z rows, ``forces`` (N, 6, 2) [N]
    (zero at the points off the ground); ``first`` the first joint row (3: after the planar base).
    """
    N, n_c, _, nv = jacobians.shape
    out = np.empty((N, nv - first))
    for k in range(N):
        for i in range(first, nv):
            out[k, i - first] = tau_full[k, i]
        for c in range(n_c):  # the points on the ground; each Jacobian row read along its columns
            fx, fz = forces[k, c, 0], forces[k, c, 1]
            if fx != 0.0 or fz != 0.0:
                for i in range(first, nv):
                    out[k, i - first] -= jacobians[k, c, 0, i] * fx + jacobians[k, c, 1, i] * fz
    return out
