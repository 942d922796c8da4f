"""The force split's QP for many samples, one compiled primal-dual active set per sample.

Per sample ``k`` (forces ``f`` of ``n`` contact points, ``2n`` unknowns [N])::

    minimise    1/2 f^T H f + g^T f,   H = Jd^T Jd + eps s I (+ s w_c on each f_z,c^2),  g = -Jd^T bd
    subject to  A f = b            (the 3 base rows)
                C f >= d           (4 rows per contact: f_z >= 0, the friction cone, -f_z >= -fz_max)

with ``s = max(1, trace(Jd^T Jd + ...)/2n)`` (:func:`heubr_gait.dynamics.force_split._objective_terms`). The
method is :func:`heubr_gait.dynamics.force_split.range_space_qp`'s: ``H = L L^T``, a working set ``R`` gives
``W = L^{-1} [A; C_R]^T`` and the Gram system ``W^T W nu = r``. A sample starts from the set that solved the
sample before it (warm start), else cold from the equality-constrained optimum; either start ends at the QP's
unique optimum (two sets differ only where it is degenerate, by the tolerances, about 1e-9 N), then projected
onto the base rows and checked. ``W`` is kept transposed; ``C``'s rows are used over their non-zero span.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from heubr_gait.compiled.cache import njit
from heubr_gait.compiled.linalg import cholesky, lu_solve, spd_solve


class SampleQP(NamedTuple):
    """One sample's constraints: base rows ``A f = b`` (3, 2n), (3,); ``C f >= d`` (4n, 2n), (4n,).

    ``span`` (4n, 2) each row's non-zero columns (:func:`_row_spans`) and ``mu`` the friction coefficient.
    """

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    span: np.ndarray
    d: np.ndarray
    mu: float


class RangeSpace(NamedTuple):
    """One sample's objective in the range space of ``H = L L^T`` (work arrays, rewritten per sample).

    ``L`` (2n, 2n) and ``inv_diag`` (2n,) = 1 / diag(L); ``u0`` (2n,) = -H^{-1} g; ``WAt`` (3, 2n) the base
    rows' ``(L^{-1} A^T)^T`` and ``rA`` (3,) = b - A u0; ``WCt`` (4n, 2n) and ``rC`` (4n,) the same of the
    inequalities, made when a row is first held (``wc_ready`` (4n,) bool).
    """

    L: np.ndarray
    inv_diag: np.ndarray
    u0: np.ndarray
    WAt: np.ndarray
    rA: np.ndarray
    WCt: np.ndarray
    rC: np.ndarray
    wc_ready: np.ndarray


class WorkingSet(NamedTuple):
    """The inequalities held as equalities: ``working`` (4n,) bool, ``held`` (4n,) int their indices.

    ``held`` is in order, the first ``nh`` valid; kept from one sample to the next (the warm start).
    """

    working: np.ndarray
    held: np.ndarray


class Scratch(NamedTuple):
    """Work arrays of one sample's solve.

    ``JdT`` (2n, n_driving), ``H`` (2n, 2n) the objective; ``x`` (2n,) the forces of a working set, ``nu``
    (3 + 4n,) its multipliers, ``G`` and ``Wr`` its Gram system and rows, ``y`` (2n,); ``slack`` (4n,) =
    C x - d; ``fixed`` (n,) contacts whose force two held rows fix; ``AAt`` (3, 3) and ``res`` (3,) the final
    projection.
    """

    JdT: np.ndarray
    H: np.ndarray
    x: np.ndarray
    nu: np.ndarray
    G: np.ndarray
    Wr: np.ndarray
    y: np.ndarray
    slack: np.ndarray
    fixed: np.ndarray
    AAt: np.ndarray
    res: np.ndarray


class Limits(NamedTuple):
    """The active set's tolerances and iteration limit.

    ``feasibility_tol`` [N] of the inequalities, ``dual_tol`` of the multipliers, at most ``max_changes``
    changes of the working set after its start.
    """

    feasibility_tol: float
    dual_tol: float
    max_changes: int


@njit(cache=True, error_model="numpy", inline="always")
def _forward(L: np.ndarray, inv_diag: np.ndarray, x: np.ndarray, start: int, n: int) -> None:
    """``x <- L^{-1} x`` in place for ``x`` zero before ``start`` (``inv_diag`` = 1 / diag(L))."""
    for i in range(start, n):
        acc = x[i]
        for j in range(start, i):
            acc -= L[i, j] * x[j]
        x[i] = acc * inv_diag[i]


@njit(cache=True, error_model="numpy", inline="always")
def _forward_row(L: np.ndarray, inv_diag: np.ndarray, X: np.ndarray, r: int, start: int, n: int) -> None:
    """``X[r] <- L^{-1} X[r]`` in place for a row zero before ``start``.

    No view of the row is made: numba counts references of views.
    """
    for i in range(start, n):
        acc = X[r, i]
        for j in range(start, i):
            acc -= L[i, j] * X[r, j]
        X[r, i] = acc * inv_diag[i]


@njit(cache=True, error_model="numpy", inline="always")
def _backward(L: np.ndarray, inv_diag: np.ndarray, x: np.ndarray, n: int) -> None:
    """``x <- L^{-T} x`` in place."""
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for j in range(i + 1, n):
            acc -= L[j, i] * x[j]
        x[i] = acc * inv_diag[i]


@njit(cache=True, error_model="numpy", inline="always")
def _solve_held(
    WAt: np.ndarray,
    WCt: np.ndarray,
    rA: np.ndarray,
    rC: np.ndarray,
    L: np.ndarray,
    inv_diag: np.ndarray,
    u0: np.ndarray,
    held: np.ndarray,
    nh: int,
    x: np.ndarray,
    nu: np.ndarray,
    G: np.ndarray,
    Wr: np.ndarray,
    y: np.ndarray,
) -> bool:
    """Forces ``x`` and multipliers ``nu`` (base rows first, then ``held[:nh]``) of one working set."""
    m, n2 = WAt.shape
    nr = m + nh
    for i in range(m):
        for p in range(n2):
            Wr[i, p] = WAt[i, p]
        nu[i] = rA[i]
    for h in range(nh):
        row = held[h]
        for p in range(n2):
            Wr[m + h, p] = WCt[row, p]
        nu[m + h] = rC[row]
    for i in range(nr):
        for j in range(i + 1):  # the lower triangle (spd_solve reads no more)
            acc = 0.0
            for p in range(n2):
                acc += Wr[i, p] * Wr[j, p]
            G[i, j] = acc
    if not spd_solve(G, nu, nr):  # the Gram matrix of independent rows is positive definite
        return False
    for p in range(n2):
        y[p] = 0.0
    for i in range(nr):
        w = nu[i]
        for p in range(n2):
            y[p] += Wr[i, p] * w
    _backward(L, inv_diag, y, n2)
    for p in range(n2):
        x[p] = u0[p] + y[p]
        if not np.isfinite(x[p]):
            return False
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _row_times(C: np.ndarray, span: np.ndarray, i: int, x: np.ndarray) -> float:
    """``C[i] @ x`` over the row's non-zero span."""
    acc = 0.0
    for p in range(span[i, 0], span[i, 1]):
        acc += C[i, p] * x[p]
    return acc


@njit(cache=True, error_model="numpy", inline="always")
def _rows_hold(
    A: np.ndarray,
    b: np.ndarray,
    C: np.ndarray,
    span: np.ndarray,
    d: np.ndarray,
    held: np.ndarray,
    nh: int,
    x: np.ndarray,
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
    for i in range(m):
        acc = 0.0
        for p in range(n2):
            acc += A[i, p] * x[p]
        if not abs(acc - b[i]) <= 1e-7 * scale:
            return False
    for h in range(nh):
        i = held[h]
        if not abs(_row_times(C, span, i, x) - d[i]) <= 1e-7 * scale:
            return False
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _held_rows(working: np.ndarray, held: np.ndarray) -> int:
    """Writes the indices of the ``working`` rows, in order, into ``held``; returns their number."""
    nh = 0
    for i in range(working.shape[0]):
        if working[i]:
            held[nh] = i
            nh += 1
    return nh


@njit(cache=True, error_model="numpy", inline="always")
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


@njit(cache=True, error_model="numpy", inline="always")
def _prepare(
    k: int,
    A: np.ndarray,
    b: np.ndarray,
    Jd: np.ndarray,
    bd: np.ndarray,
    fz_weight: np.ndarray,
    eps: float,
    JdT: np.ndarray,
    H: np.ndarray,
    L: np.ndarray,
    inv_diag: np.ndarray,
    u0: np.ndarray,
    WAt: np.ndarray,
    rA: np.ndarray,
) -> bool:
    """One sample's objective ``H = L L^T``, ``u0 = -H^{-1} g``, ``W_A^T = (L^{-1} A^T)^T`` and ``r_A = b - A u0``.

    Sample ``k`` of ``A`` (K, 3, 2n), ``b`` (K, 3), ``Jd`` (K, n_driving, 2n), ``bd`` (K, n_driving),
    ``fz_weight`` (K, n). False if ``H`` is not positive definite.
    """
    m, n2 = A.shape[1], A.shape[2]
    nd = Jd.shape[1]
    for r in range(nd):  # Jd^T, its columns as contiguous rows: the products below run along them
        for i in range(n2):
            JdT[i, r] = Jd[k, r, i]
    trace = 0.0
    for i in range(n2):  # H = Jd^T Jd and -g = Jd^T bd
        for j in range(i, n2):
            acc = 0.0
            for r in range(nd):
                acc += JdT[i, r] * JdT[j, r]
            H[i, j] = acc
            H[j, i] = acc
        trace += H[i, i]
        acc = 0.0
        for r in range(nd):
            acc += JdT[i, r] * bd[k, r]
        u0[i] = acc
    scale = max(1.0, trace / n2)
    for i in range(n2):
        H[i, i] += eps * scale
    for c in range(n2 // 2):
        H[2 * c + 1, 2 * c + 1] += scale * fz_weight[k, c]
    if not cholesky(H, L, n2):
        return False
    for i in range(n2):
        inv_diag[i] = 1.0 / L[i, i]
    _forward(L, inv_diag, u0, 0, n2)
    _backward(L, inv_diag, u0, n2)  # u0 = -H^{-1} g
    for i in range(m):
        acc = b[k, i]
        for p in range(n2):
            acc -= A[k, i, p] * u0[p]
            WAt[i, p] = A[k, i, p]
        rA[i] = acc
        _forward_row(L, inv_diag, WAt, i, 0, n2)
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _inequality_row(
    C: np.ndarray,
    span: np.ndarray,
    d: np.ndarray,
    i: int,
    L: np.ndarray,
    inv_diag: np.ndarray,
    u0: np.ndarray,
    WCt: np.ndarray,
    rC: np.ndarray,
) -> None:
    """Row ``i`` of ``W_C^T`` (``L^{-1} C_i^T``) and ``r_C[i] = d_i - C_i u0``.

    The solve starts at the row's first non-zero.
    """
    n2 = C.shape[1]
    lo = span[i, 0]
    for p in range(n2):
        WCt[i, p] = C[i, p] if p >= lo else 0.0
    rC[i] = d[i] - _row_times(C, span, i, u0)
    _forward_row(L, inv_diag, WCt, i, lo, n2)


@njit(cache=True, error_model="numpy", inline="always")
def _worst_violation(
    C: np.ndarray,
    span: np.ndarray,
    d: np.ndarray,
    working: np.ndarray,
    fixed: np.ndarray,
    x: np.ndarray,
    slack: np.ndarray,
) -> tuple[int, float]:
    """``slack = C x - d``; (row, slack) of the most violated row neither held nor of a ``fixed`` contact.

    (-1, inf) if there is none.
    """
    worst_primal, worst_slack = -1, np.inf
    for i in range(C.shape[0]):
        acc = _row_times(C, span, i, x) - d[i]
        slack[i] = acc
        if not working[i] and not fixed[i // 4] and acc < worst_slack:
            worst_slack, worst_primal = acc, i
    return worst_primal, worst_slack


@njit(cache=True, error_model="numpy", inline="always")
def _hold_first_violated(
    working: np.ndarray, held: np.ndarray, slack: np.ndarray, free: int, feasibility_tol: float
) -> int:
    """The cold start's second set: hold the first violated row of each contact; returns the number held.

    Usually the optimal set; at most ``free`` rows (the most violated ones).
    """
    for c in range(slack.shape[0] // 4):
        for r in range(4):
            if slack[4 * c + r] < -feasibility_tol:
                working[4 * c + r] = True
                break
    nh = _held_rows(working, held)
    while nh > free:  # no more rows than free directions (2n - 3)
        least, least_i = np.inf, -1
        for h in range(nh):
            if -slack[held[h]] < least:
                least, least_i = -slack[held[h]], h
        working[held[least_i]] = False
        for h in range(least_i, nh - 1):
            held[h] = held[h + 1]
        nh -= 1
    return nh


@njit(cache=True, error_model="numpy", inline="always")
def _worst_multiplier(nu: np.ndarray, m: int, nh: int) -> tuple[int, float]:
    """(index in ``held``, value) of the most negative multiplier of the held rows (-1, inf: none held)."""
    worst_dual, worst_nu = -1, np.inf
    for h in range(nh):
        if nu[m + h] < worst_nu:
            worst_nu, worst_dual = nu[m + h], h
    return worst_dual, worst_nu


@njit(cache=True, error_model="numpy", inline="always")
def _active_set(
    qp: SampleQP,
    space: RangeSpace,
    ws: WorkingSet,
    nh: int,
    cold: bool,
    x: np.ndarray,
    nu: np.ndarray,
    G: np.ndarray,
    Wr: np.ndarray,
    y: np.ndarray,
    slack: np.ndarray,
    fixed: np.ndarray,
    limits: Limits,
) -> bool:
    """The working sets of one sample from ``ws`` (``ws.held[:nh]`` its rows) until primal and dual feasible.

    ``cold``: the start holds no inequality (the equality-constrained optimum); if it violates some, the first
    violated row of each contact is held next. Else the start is a guess (the previous sample's optimal set).
    True with ``x`` the optimum and ``ws`` its set; False where a system is singular or dependent, a
    solve does not hold its rows, or ``limits.max_changes`` changes did not finish. ``x`` ... ``fixed``: the
    arrays of :class:`Scratch` the iterations use, passed one by one (each array taken out of a tuple adds
    a reference count per call).
    """
    A, b, C, span, d, mu = qp
    L, inv_diag, u0, WAt, rA, WCt, rC, wc_ready = space
    working, held = ws
    feasibility_tol, dual_tol, max_changes = limits
    m, n2 = A.shape
    for it in range(max_changes + 2):
        for h in range(nh):
            i = held[h]
            if not wc_ready[i]:
                wc_ready[i] = True
                _inequality_row(C, span, d, i, L, inv_diag, u0, WCt, rC)
        if m + nh > n2 or not _solve_held(WAt, WCt, rA, rC, L, inv_diag, u0, held, nh, x, nu, G, Wr, y):
            return False  # more rows held than unknowns (dependent), or a singular system: the fallbacks decide
        if not _rows_hold(A, b, C, span, d, held, nh, x):
            return False
        _snap_fixed_contacts(working, d, mu, x, fixed)
        worst_primal, worst_slack = _worst_violation(C, span, d, working, fixed, x, slack)
        if cold and it == 0:
            if worst_slack >= -feasibility_tol:
                return True
            nh = _hold_first_violated(working, held, slack, n2 - m, feasibility_tol)
            continue
        worst_dual, worst_nu = _worst_multiplier(nu, m, nh)
        primal_bad = worst_slack < -feasibility_tol
        dual_bad = worst_nu < -dual_tol
        if not primal_bad and not dual_bad:
            return True
        if primal_bad and (m + nh < n2 or not dual_bad):
            working[worst_primal] = True  # (a full working set with no negative multiplier: fails next)
        else:  # a negative multiplier, or a full working set: drop first
            working[held[worst_dual]] = False
        nh = _held_rows(working, held)
    return False


@njit(cache=True, error_model="numpy", inline="always")
def _project_and_check(
    A: np.ndarray,
    b: np.ndarray,
    C: np.ndarray,
    span: np.ndarray,
    d: np.ndarray,
    x: np.ndarray,
    f: np.ndarray,
    AAt: np.ndarray,
    res: np.ndarray,
    feasibility_tol: float,
) -> bool:
    """``f`` = ``x`` projected onto the base rows; True if it is feasible.

    The minimum-norm correction removes the rounding of the range-space solve. Feasible: to ``feasibility_tol``
    and ``|A f - b| <= 1e-8``.
    """
    m, n2 = A.shape
    n_in = C.shape[0]
    for i in range(m):
        acc = b[i]
        for p in range(n2):
            acc -= A[i, p] * x[p]
        res[i] = acc
        for j in range(m):
            acc2 = 0.0
            for p in range(n2):
                acc2 += A[i, p] * A[j, p]
            AAt[i, j] = acc2
    if not lu_solve(AAt, res, m):
        return False
    for p in range(n2):
        acc = x[p]
        for i in range(m):
            acc += A[i, p] * res[i]
        f[p] = acc
    worst = np.inf
    for i in range(n_in):
        worst = min(worst, _row_times(C, span, i, f) - d[i])
    norm2 = 0.0
    for i in range(m):
        acc = -b[i]
        for p in range(n2):
            acc += A[i, p] * f[p]
        norm2 += acc * acc
    return bool(worst >= -feasibility_tol and np.sqrt(norm2) <= 1e-8)


@njit(cache=True, error_model="numpy", inline="always")
def _row_spans(C: np.ndarray) -> np.ndarray:
    """(rows, 2) the first non-zero column of each row of ``C`` and one past its last (0, 0: an empty row)."""
    n_in, n2 = C.shape
    span = np.zeros((n_in, 2), dtype=np.int64)
    for i in range(n_in):
        lo, hi = n2, 0
        for p in range(n2):
            if C[i, p] != 0.0:
                lo = min(lo, p)
                hi = p + 1
        if hi > 0:
            span[i, 0], span[i, 1] = lo, hi
    return span


@njit(cache=True, error_model="numpy", inline="always")
def _work_arrays(m: int, n2: int, n_in: int, nd: int) -> tuple[RangeSpace, WorkingSet, Scratch]:
    """The work arrays of :func:`split_qp`, allocated once per call and reused by every sample.

    For ``m`` base rows, ``n2`` forces, ``n_in`` inequalities and ``nd`` driving joints.
    """
    space = RangeSpace(
        np.empty((n2, n2)),
        np.empty(n2),
        np.empty(n2),
        np.empty((m, n2)),
        np.empty(m),
        np.empty((n_in, n2)),
        np.empty(n_in),
        np.zeros(n_in, dtype=np.bool_),
    )
    ws = WorkingSet(np.zeros(n_in, dtype=np.bool_), np.empty(n_in, dtype=np.int64))
    work = Scratch(
        np.empty((n2, nd)),
        np.empty((n2, n2)),
        np.empty(n2),
        np.empty(m + n_in),
        np.empty((m + n_in, m + n_in)),
        np.empty((m + n_in, n2)),
        np.empty(n2),
        np.empty(n_in),
        np.zeros(n_in // 4, dtype=np.bool_),
        np.empty((m, m)),
        np.empty(m),
    )
    return space, ws, work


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
    warm_start: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """(K, 2n) forces [N] and (K,) True where they are the QP optimum.

    The optimum is feasible to ``feasibility_tol`` and has ``|A f - b| <= 1e-8``.

    Args: A (K, 3, 2n), b (K, 3), Jd (K, n_driving, 2n), bd (K, n_driving), C (4n, 2n) the rows of
        :func:`heubr_gait.dynamics.force_split._inequalities` for the friction coefficient ``mu``, d (K, 4n);
        fz_weight (K, n) extra relative weights on the normal forces' squares (zeros: none); ``eps`` the
        relative regularisation; at most ``max_changes`` changes of the working set after its start;
        ``warm_start``: start each sample from the working set that solved the sample before it (consecutive
        samples of a motion mostly share it), from the cold start where that guess fails.
    """
    K, m, n2 = A.shape
    n_in = C.shape[0]
    f = np.zeros((K, n2))
    ok = np.zeros(K, dtype=np.bool_)
    if n2 < m:
        return f, ok
    span = _row_spans(C)
    limits = Limits(feasibility_tol, dual_tol, max_changes)
    space, ws, work = _work_arrays(m, n2, n_in, Jd.shape[1])
    L, inv_diag, u0, WAt, rA, wc_ready = space.L, space.inv_diag, space.u0, space.WAt, space.rA, space.wc_ready
    working, held = ws
    JdT, H, x, AAt, res = work.JdT, work.H, work.x, work.AAt, work.res
    nu, G, Wr, y, slack, fixed = work.nu, work.G, work.Wr, work.y, work.slack, work.fixed
    guess = False  # True while ``ws`` holds the set that solved the previous sample
    for k in range(K):
        if not _prepare(k, A, b, Jd, bd, fz_weight, eps, JdT, H, L, inv_diag, u0, WAt, rA):
            guess = False
            continue
        for i in range(n_in):
            wc_ready[i] = False  # an inequality's row of W^T is made when it is first held
        qp = SampleQP(A[k], b[k], C, span, d[k], mu)
        nh = _held_rows(working, held) if guess else 0
        cold = nh == 0  # (an empty guess is the cold start)
        done = False
        for _start in range(2):  # the guess, then the cold start where it fails: one call site, inlined once
            if cold:
                for i in range(n_in):
                    working[i] = False
                nh = 0
            done = _active_set(qp, space, ws, nh, cold, x, nu, G, Wr, y, slack, fixed, limits)
            if done or cold:
                break
            cold = True
        ok[k] = done and _project_and_check(A[k], b[k], C, span, d[k], x, f[k], AAt, res, feasibility_tol)
        guess = warm_start and ok[k]
    return f, ok
