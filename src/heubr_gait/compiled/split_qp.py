"""The force split's QP for many samples, one compiled primal-dual active set per sample.

Per sample ``k`` (forces ``f`` of ``n`` contact points, ``2n`` unknowns [N])::

    minimise    1/2 f^T H f + g^T f,   H = Jd^T Jd + eps s I (+ s w_c on each f_z,c^2),  g = -Jd^T bd
    subject to  A f = b            (the 3 base rows)
                C f >= d           (4 rows per contact: f_z >= 0, the friction cone, -f_z >= -fz_max)

with ``s = max(1, trace(Jd^T Jd + ...)/2n)`` as :func:`heubr_gait.force_split._objective_terms` builds it.
The method is the range-space active set of :func:`heubr_gait.force_split.range_space_qp`: ``H = L L^T``
(Cholesky), ``u0 = -H^{-1} g``; a working set ``R`` (the base rows and the inequalities held as equalities)
gives ``W = L^{-1} [A; C_R]^T``, the Gram system ``W^T W nu = r`` and ``f = u0 + L^{-T} W nu``. Start: the
equality-constrained optimum (no inequality held); if it violates some, hold the first violated row of each
contact; then add the most violated row, or drop the held row with the most negative multiplier, until
primal and dual feasible (``H`` positive definite: the QP's unique optimum). Finally ``f`` is projected onto
the base rows (minimum-norm correction) and checked.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from heubr_gait.compiled.linalg import backward, cholesky, forward, lu_solve


@njit(cache=True, error_model="numpy")
def _solve_held(
    WA: np.ndarray,
    WC: np.ndarray,
    rA: np.ndarray,
    rC: np.ndarray,
    L: np.ndarray,
    u0: np.ndarray,
    held: np.ndarray,
    nh: int,
    x: np.ndarray,
    nu: np.ndarray,
    G: np.ndarray,
    y: np.ndarray,
) -> bool:
    """Forces ``x`` and multipliers ``nu`` (base rows first, then ``held[:nh]``) of one working set."""
    n2, m = WA.shape
    nr = m + nh
    for i in range(nr):
        for j in range(i, nr):
            acc = 0.0
            for p in range(n2):
                wi = WA[p, i] if i < m else WC[p, held[i - m]]
                wj = WA[p, j] if j < m else WC[p, held[j - m]]
                acc += wi * wj
            G[i, j] = acc
            G[j, i] = acc
        nu[i] = rA[i] if i < m else rC[held[i - m]]
    if not lu_solve(G, nu, nr):
        return False
    for p in range(n2):
        acc = 0.0
        for i in range(nr):
            acc += (WA[p, i] if i < m else WC[p, held[i - m]]) * nu[i]
        y[p] = acc
    backward(L, y, n2)
    for p in range(n2):
        x[p] = u0[p] + y[p]
        if not np.isfinite(x[p]):
            return False
    return True


@njit(cache=True, error_model="numpy")
def _rows_hold(
    A: np.ndarray, b: np.ndarray, C: np.ndarray, d: np.ndarray, held: np.ndarray, nh: int, x: np.ndarray
) -> bool:
    """True if ``x`` satisfies the base rows and the held rows as equalities to ``1e-7`` of their scale.

    A nearly singular Gram system (a working set that is nearly dependent) solves to rounding noise that
    can look feasible; this catches it, and the sample goes to the caller's fallbacks.
    """
    m, n2 = A.shape
    scale = 1.0
    for i in range(m):
        scale = max(scale, abs(b[i]))
    for h in range(nh):
        scale = max(scale, abs(d[held[h]]))
    for i in range(m + nh):
        acc = 0.0
        for p in range(n2):
            acc += (A[i, p] if i < m else C[held[i - m], p]) * x[p]
        target = b[i] if i < m else d[held[i - m]]
        if not abs(acc - target) <= 1e-7 * scale:
            return False
    return True


@njit(cache=True, error_model="numpy")
def _held_rows(working: np.ndarray, held: np.ndarray) -> int:
    """Writes the indices of the ``working`` rows, in order, into ``held``; returns their number."""
    nh = 0
    for i in range(working.shape[0]):
        if working[i]:
            held[nh] = i
            nh += 1
    return nh


@njit(cache=True, error_model="numpy")
def _snap_fixed_contacts(working: np.ndarray, d: np.ndarray, mu: float, x: np.ndarray, fixed: np.ndarray) -> None:
    """A contact with two of its rows held has its force fixed by them: set it exactly (``fixed[c]`` True).

    Rows per contact: ``f_z >= 0``, ``mu f_z - f_x >= 0``, ``mu f_z + f_x >= 0``, ``-f_z >= -fz_max``. Two of
    the first three held fix the force at zero; the bound with a cone row fixes it on that cone edge at
    ``fz_max``. The contact's other rows then hold exactly, so they are not candidates to enter the working
    set (they would make it dependent: rounding of the solve, about 1e-9 N, can show them violated).
    """
    for c in range(fixed.shape[0]):
        r = 4 * c
        count = 0
        for j in range(4):
            if working[r + j]:
                count += 1
        fixed[c] = False
        if count < 2:
            continue
        if working[r + 3] and not working[r]:  # on the bound, and on a cone edge
            fz = -d[r + 3]
            x[2 * c + 1] = fz
            x[2 * c] = mu * fz if working[r + 1] else -mu * fz
            fixed[c] = True
        elif not working[r + 3]:  # two of f_z >= 0 and the cone's edges: no force
            x[2 * c] = 0.0
            x[2 * c + 1] = 0.0
            fixed[c] = True


@njit(cache=True, error_model="numpy")
def split_qp(
    A: np.ndarray,
    b: np.ndarray,
    Jd: np.ndarray,
    bd: np.ndarray,
    C: np.ndarray,
    d: np.ndarray,
    fz_weight: np.ndarray,
    mu: float,
    eps: float,
    feasibility_tol: float,
    dual_tol: float,
    max_changes: int,
) -> tuple[np.ndarray, np.ndarray]:
    """(K, 2n) forces [N] and (K,) True where they are the QP optimum, feasible to ``feasibility_tol`` and with
    ``|A f - b| <= 1e-8``.

    Args: A (K, 3, 2n), b (K, 3), Jd (K, n_driving, 2n), bd (K, n_driving), C (4n, 2n) the rows of
        :func:`heubr_gait.force_split._inequalities` for the friction coefficient ``mu``, d (K, 4n);
        fz_weight (K, n) extra relative weights on the normal forces' squares (zeros: none); ``eps`` the
        relative regularisation; at most ``max_changes`` changes of the working set after its start.
    """
    K, m, n2 = A.shape
    nd = Jd.shape[1]
    n_in = C.shape[0]
    f = np.zeros((K, n2))
    ok = np.zeros(K, dtype=np.bool_)
    if n2 < m:
        return f, ok
    H = np.empty((n2, n2))
    L = np.empty((n2, n2))
    Linv = np.empty((n2, n2))
    u0 = np.empty(n2)
    WA = np.empty((n2, m))
    WC = np.empty((n2, n_in))
    rA = np.empty(m)
    rC = np.empty(n_in)
    col = np.empty(n2)
    x = np.empty(n2)
    y = np.empty(n2)
    nu = np.empty(m + n_in)
    G = np.empty((m + n_in, m + n_in))
    slack = np.empty(n_in)
    held = np.empty(n_in, dtype=np.int64)
    working = np.zeros(n_in, dtype=np.bool_)
    wc_ready = np.zeros(n_in, dtype=np.bool_)
    fixed = np.zeros(n_in // 4, dtype=np.bool_)
    AAt = np.empty((m, m))
    res = np.empty(m)
    for k in range(K):
        # the objective
        trace = 0.0
        for i in range(n2):
            for j in range(i, n2):
                acc = 0.0
                for r in range(nd):
                    acc += Jd[k, r, i] * Jd[k, r, j]
                H[i, j] = acc
                H[j, i] = acc
            trace += H[i, i]
            acc = 0.0
            for r in range(nd):
                acc += Jd[k, r, i] * bd[k, r]
            u0[i] = acc  # -g
        scale = max(1.0, trace / n2)
        for i in range(n2):
            H[i, i] += eps * scale
        for c in range(n2 // 2):
            H[2 * c + 1, 2 * c + 1] += scale * fz_weight[k, c]
        if not cholesky(H, L, n2):
            continue
        forward(L, u0, n2)
        backward(L, u0, n2)  # u0 = -H^{-1} g
        # L^{-1}, column by column (lower triangular), then W = L^{-1} [A; C]^T from it; C is sparse
        for j in range(n2):
            for p in range(n2):
                col[p] = 1.0 if p == j else 0.0
            forward(L, col, n2)
            for p in range(n2):
                Linv[p, j] = col[p]
        for i in range(m):
            acc = b[k, i]
            for p in range(n2):
                acc -= A[k, i, p] * u0[p]
                WA[p, i] = 0.0
            rA[i] = acc
            for j in range(n2):
                a_ij = A[k, i, j]
                if a_ij != 0.0:
                    for p in range(j, n2):
                        WA[p, i] += Linv[p, j] * a_ij
        for i in range(n_in):
            wc_ready[i] = False  # an inequality's column of W is made when it is first held
        # the equality-constrained optimum, then the working sets
        nh = 0
        for i in range(n_in):
            working[i] = False
        done = False
        for it in range(max_changes + 2):
            for h in range(nh):
                i = held[h]
                if not wc_ready[i]:
                    wc_ready[i] = True
                    acc = d[k, i]
                    for p in range(n2):
                        acc -= C[i, p] * u0[p]
                        WC[p, i] = 0.0
                    rC[i] = acc
                    for j in range(n2):
                        c_ij = C[i, j]
                        if c_ij != 0.0:
                            for p in range(j, n2):
                                WC[p, i] += Linv[p, j] * c_ij
            if m + nh > n2 or not _solve_held(WA, WC, rA, rC, L, u0, held, nh, x, nu, G, y):
                break  # more rows held than unknowns (dependent), or a singular system: the fallbacks decide
            if not _rows_hold(A[k], b[k], C, d[k], held, nh, x):
                break
            _snap_fixed_contacts(working, d[k], mu, x, fixed)
            worst_primal, worst_slack = -1, np.inf
            for i in range(n_in):
                acc = -d[k, i]
                for p in range(n2):
                    acc += C[i, p] * x[p]
                slack[i] = acc
                if not working[i] and not fixed[i // 4] and acc < worst_slack:
                    worst_slack, worst_primal = acc, i
            if it == 0:
                if worst_slack >= -feasibility_tol:
                    done = True
                    break
                # hold the first violated row of each contact (usually the optimal set)
                for c in range(n_in // 4):
                    for r in range(4):
                        if slack[4 * c + r] < -feasibility_tol:
                            working[4 * c + r] = True
                            break
                nh = _held_rows(working, held)
                # no more rows than free directions (2n - 3): else keep the most violated ones only
                while nh > n2 - m:
                    least, least_i = np.inf, -1
                    for h in range(nh):
                        if -slack[held[h]] < least:
                            least, least_i = -slack[held[h]], h
                    working[held[least_i]] = False
                    for h in range(least_i, nh - 1):
                        held[h] = held[h + 1]
                    nh -= 1
                continue
            worst_dual, worst_nu = -1, np.inf
            for h in range(nh):
                if nu[m + h] < worst_nu:
                    worst_nu, worst_dual = nu[m + h], h
            primal_bad = worst_slack < -feasibility_tol
            dual_bad = worst_nu < -dual_tol
            if not primal_bad and not dual_bad:
                done = True
                break
            if primal_bad and (m + nh < n2 or not dual_bad):
                working[worst_primal] = True  # (a full working set with no negative multiplier: fails next)
            else:  # a negative multiplier, or a full working set: drop first
                working[held[worst_dual]] = False
            nh = _held_rows(working, held)
        if not done:
            continue
        # project onto the base rows (minimum-norm correction): removes the rounding of the range-space solve
        for i in range(m):
            acc = b[k, i]
            for p in range(n2):
                acc -= A[k, i, p] * x[p]
            res[i] = acc
            for j in range(m):
                acc2 = 0.0
                for p in range(n2):
                    acc2 += A[k, i, p] * A[k, j, p]
                AAt[i, j] = acc2
        if not lu_solve(AAt, res, m):
            continue
        for p in range(n2):
            acc = x[p]
            for i in range(m):
                acc += A[k, i, p] * res[i]
            f[k, p] = acc
        worst = np.inf
        for i in range(n_in):
            acc = -d[k, i]
            for p in range(n2):
                acc += C[i, p] * f[k, p]
            worst = min(worst, acc)
        norm2 = 0.0
        for i in range(m):
            acc = -b[k, i]
            for p in range(n2):
                acc += A[k, i, p] * f[k, p]
            norm2 += acc * acc
        ok[k] = worst >= -feasibility_tol and np.sqrt(norm2) <= 1e-8
    return f, ok
