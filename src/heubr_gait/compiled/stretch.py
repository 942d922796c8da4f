"""The force split's per-sample arrays gathered from a motion's rigid-body terms, in one pass.

For the samples ``ks`` with ``nc`` contact points on the ground, each sample's points in CONTACT_NAMES
order ``on`` (K, nc), and from the (N, 6, 2, nv) contact Jacobians (x and z rows) and the (N, nv) ``M a + h``:

- ``A`` (K, 3, 2nc): the base rows of ``sum J_c^T`` (columns: f_x, f_z of each point on the ground);
- ``b`` (K, 3): the base rows of ``M a + h`` [N, N, N m];
- ``Jd`` (K, n_driving, 2nc), ``bd`` (K, n_driving): the same for the driving joints' rows [N m].

The numpy gathers it replaces (fancy indexing, a transpose and contiguous copies of each array) cost a
1 kHz cycle more than the split of a sample itself; the values are the same elements, copied.
"""

from __future__ import annotations

import numpy as np
from numba import njit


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
            for j in range(nc):
                c = on[r, j]
                A[r, i, 2 * j] = jacobians[k, c, 0, i]
                A[r, i, 2 * j + 1] = jacobians[k, c, 1, i]
        for i in range(nd):
            dof = driving[i]
            bd[r, i] = tau_full[k, dof]
            for j in range(nc):
                c = on[r, j]
                Jd[r, i, 2 * j] = jacobians[k, c, 0, dof]
                Jd[r, i, 2 * j + 1] = jacobians[k, c, 1, dof]
    return A, b, Jd, bd
