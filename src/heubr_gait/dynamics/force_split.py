"""The QP that splits the ground reaction between the contact points on the ground.

One assembly serves every force distribution of :mod:`heubr_gait.dynamics.distributions`. The motion fixes
the total contact wrench (the three unactuated base rows) but not its share per point; per sample::

    minimise    sum_j tau_j(f)**2  +  eps * |f|**2        (j: driving joints)
    subject to  J_base^T f = tau_full[base]                 (3 base rows, exact)
                f_z >= 0,   |f_x| <= mu_friction * f_z      (every contact)
                f_z <= fz_max                               (every contact; +inf unless a method bounds it)

with ``tau(f) = tau_full[joints] - J_joints^T f``; a locked toe (gaits A and B) is left out of the objective;
``eps`` (1e-6 relative) makes the minimiser unique. Solvers, in order (``docs/dynamics.md``): the compiled
range-space active set (:func:`range_space_qp`), a no-split certificate (:func:`outside_every_cone`), the full
KKT systems (:func:`batched_kkt`, :func:`batched_qp`), a feasibility LP (scipy HiGHS), proxsuite's dense QP.
A sample with no split inside the cone (ZMP outside the support) is flagged, never forced.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import proxsuite
from scipy.optimize import linprog, nnls

from heubr_gait.compiled.split_qp import split_qp

METHOD_NAME = (
    "minimum sum of squared driving torques (QP: batched active set, proxsuite fallback), f_z >= 0, friction cone"
)
FEASIBILITY_TOL_N = 1e-9
_EPS = 1e-6
NO_BOUND_N = 1e9
"""An upper bound on a normal force this large [N] is no bound (kept finite for the solvers)."""
ROWS_PER_CONTACT = 4
_DUAL_TOL = 1e-9
"""A held inequality whose multiplier is below minus this leaves the working set."""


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


def cone_inequalities(n: int, mu: float) -> np.ndarray:
    """Rows C with ``C f >= 0``: f_z >= 0, mu f_z - f_x >= 0, mu f_z + f_x >= 0 per contact (3n, 2n)."""
    C = np.zeros((3 * n, 2 * n))
    for k in range(n):
        C[3 * k, 2 * k + 1] = 1.0
        C[3 * k + 1, 2 * k] = -1.0
        C[3 * k + 1, 2 * k + 1] = mu
        C[3 * k + 2, 2 * k] = 1.0
        C[3 * k + 2, 2 * k + 1] = mu
    return C


def _inequalities(n: int, mu: float) -> np.ndarray:
    """Rows C with ``C f >= d`` per contact: the cone's three rows, then -f_z >= -fz_max (4n, 2n)."""
    C = np.zeros((ROWS_PER_CONTACT * n, 2 * n))
    cone = cone_inequalities(n, mu)
    for k in range(n):
        r = ROWS_PER_CONTACT * k
        C[r : r + 3] = cone[3 * k : 3 * k + 3]
        C[r + 3, 2 * k + 1] = -1.0
    return C


def inequality_bounds(fz_max: np.ndarray) -> np.ndarray:
    """``d`` of ``C f >= d`` from the normal-force upper bounds ``fz_max`` (..., n) [N] (inf: none)."""
    fz_max = np.minimum(np.asarray(fz_max, dtype=float), NO_BOUND_N)
    d = np.zeros(fz_max.shape + (ROWS_PER_CONTACT,))
    d[..., 3] = -fz_max
    return d.reshape(fz_max.shape[:-1] + (ROWS_PER_CONTACT * fz_max.shape[-1],))


class QPSolver:
    """proxsuite dense QPs ``min 1/2 x^T H x + g^T x, A x = b, C x >= 0``, one per problem size.

    Each solve after the first of its size is warm-started from the previous
    result (consecutive samples are close).
    """

    def __init__(self) -> None:
        self._qps: dict[tuple[int, int, int], proxsuite.proxqp.dense.QP] = {}

    def solve(
        self, H: np.ndarray, g: np.ndarray, A: np.ndarray, b: np.ndarray, C: np.ndarray, d: np.ndarray
    ) -> np.ndarray | None:
        """The minimiser with ``C x >= d``, or None if proxsuite did not report a solution."""
        key = (H.shape[0], A.shape[0], C.shape[0])
        lower, upper = np.asarray(d, dtype=float), np.full(C.shape[0], 1e20)
        qp = self._qps.get(key)
        if qp is None:
            qp = proxsuite.proxqp.dense.QP(*key)
            qp.settings.eps_abs = 1e-11
            qp.settings.eps_rel = 0.0
            qp.settings.max_iter = 2_000
            qp.settings.eps_primal_inf = 1e-12
            qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            qp.init(H, g, A, b, C, lower, upper)
            self._qps[key] = qp
        else:
            qp.update(H, g, A, b, C, lower, upper)
        qp.solve()
        solved = (proxsuite.proxqp.PROXQP_SOLVED, proxsuite.proxqp.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE)
        if qp.results.info.status not in solved:
            return None
        return np.array(qp.results.x, dtype=float)


CONE_CERTIFICATE_TOL = 1e-6
"""A base wrench farther than this (relative to ``1 + |b|``) from every cone combination has no split."""


def _cone_edges(n: int, mu: float) -> np.ndarray:
    """(2n, 2n) the edges ``(mu, 1)`` and ``(-mu, 1)`` of each contact's friction cone, as columns."""
    edges = np.zeros((2 * n, 2 * n))
    for c in range(n):
        edges[2 * c, 2 * c], edges[2 * c, 2 * c + 1] = mu, -mu
        edges[2 * c + 1, 2 * c : 2 * c + 2] = 1.0
    return edges


def outside_every_cone(A: np.ndarray, b: np.ndarray, mu: float) -> np.ndarray:
    """True where no forces inside the friction cones (upper bounds ignored) give ``A f = b``: a certificate.

    ``A`` (..., 3, 2n), ``b`` (..., 3). Each contact's cone ``f_z >= 0, |f_x| <= mu f_z`` is the set of
    nonnegative combinations of its two edges ``(mu, 1)`` and ``(-mu, 1)``, so a split exists only if ``b`` is
    a nonnegative combination of the columns ``A e`` (a nonnegative least-squares problem, scipy's ``nnls``,
    per sample). A residual above :data:`CONE_CERTIFICATE_TOL` proves that no split exists, bounds or not; a
    smaller one proves nothing.
    """
    A, b = np.asarray(A, dtype=float), np.asarray(b, dtype=float)
    G = (A @ _cone_edges(A.shape[-1] // 2, mu)).reshape(-1, A.shape[-2], A.shape[-1])
    rhs = b.reshape(-1, b.shape[-1])
    residual = np.array([nnls(Gk, bk)[1] for Gk, bk in zip(G, rhs, strict=True)])
    return (residual > CONE_CERTIFICATE_TOL * (1.0 + np.linalg.norm(rhs, axis=1))).reshape(b.shape[:-1])


def split_exists(A: np.ndarray, b: np.ndarray, C: np.ndarray, d: np.ndarray, mu: float | None = None) -> bool:
    """True if some forces satisfy ``A f = b`` and ``C f >= d`` (a feasibility LP, scipy's HiGHS).

    With the friction coefficient ``mu`` (``C`` the rows of :func:`_inequalities`), a base wrench outside
    every cone combination is refused first without the LP (:func:`outside_every_cone`: the same answer,
    without the LP).
    """
    if mu is not None and bool(outside_every_cone(A, b, mu)):
        return False
    res = linprog(
        np.zeros(A.shape[1]),
        A_ub=-C,
        b_ub=-np.asarray(d, dtype=float),
        A_eq=A,
        b_eq=b,
        bounds=[(None, None)] * A.shape[1],
        method="highs",
    )
    return bool(res.status == 0)


def split_forces(
    base_jacobian_t: np.ndarray,
    base_rhs: np.ndarray,
    joint_jacobian_t: np.ndarray,
    joint_rhs: np.ndarray,
    mu_friction: float,
    solver: QPSolver | None = None,
    fz_max: np.ndarray | None = None,
    fz_weight: np.ndarray | None = None,
    no_split: bool | None = None,
) -> ForceSplit:
    """Solve the split for one sample.

    Args:
        base_jacobian_t: (3, 2n) the base rows of sum J_c^T.
        base_rhs: (3,) the base rows of M a + h [N, N, N m].
        joint_jacobian_t: (n_driving, 2n) the driving joints' rows of sum J_c^T.
        joint_rhs: (n_driving,) the driving joints' rows of M a + h [N m].
        mu_friction: Coulomb friction coefficient.
        solver: a :class:`QPSolver` to reuse (warm start) across samples; a new one if None.
        fz_max: (n,) upper bounds of the normal forces [N]; None: none.
        fz_weight: (n,) extra relative weights on the normal forces' squares (see :func:`_objective_terms`).
        no_split: what the caller's certificate (:func:`outside_every_cone`) said, if it ran one. True: no
            split exists, the feasibility LP and the QP are skipped and the result is flagged invalid as they
            would have left it; False: the certificate proved nothing, the LP decides without running it
            again; None (default): the certificate, then the LP.
    """
    A, b = base_jacobian_t, base_rhs
    n = A.shape[1] // 2
    d = inequality_bounds(np.full(n, np.inf) if fz_max is None else fz_max)
    C = _inequalities(n, mu_friction)
    weight = None if fz_weight is None else np.asarray(fz_weight, dtype=float)[None]
    H, g = (x[0] for x in _objective_terms(A[None], joint_jacobian_t[None], joint_rhs[None], weight))
    f, kkt_ok = (x[0] for x in _equality_optimum(H[None], g[None], A[None], b[None]))
    if not kkt_ok:
        f = np.linalg.lstsq(A, b, rcond=None)[0]
    used_qp = False
    if not kkt_ok or np.min(C @ f - d) < -FEASIBILITY_TOL_N:
        used_qp = True
        if not no_split and split_exists(A, b, C, d, mu_friction if no_split is None else None):
            x = (solver or QPSolver()).solve(H, g, A, b, C, d)
            if x is not None:
                f = x
        # else: no split inside the cone; keep the equality-constrained optimum (flagged invalid below)
    # Project onto the equality exactly (minimum-norm correction).
    f = f + np.linalg.lstsq(A, b - A @ f, rcond=None)[0]
    valid = bool(np.min(C @ f - d) >= -FEASIBILITY_TOL_N) and bool(np.linalg.norm(A @ f - b) <= 1e-8)
    return ForceSplit(forces=f.reshape(n, 2), valid=valid, used_qp=used_qp)


def _kkt_matrix(H: np.ndarray, A: np.ndarray, extra_rows: int = 0) -> np.ndarray:
    """Batched KKT matrices ``[[H, A^T, .], [A, 0, .], [., ., 0]]`` (K, 2n + m + extra, same) of the split."""
    K, m, n2 = A.shape
    size = n2 + m + extra_rows
    kkt = np.zeros((K, size, size))
    kkt[:, :n2, :n2] = H
    kkt[:, :n2, n2 : n2 + m] = A.transpose(0, 2, 1)
    kkt[:, n2 : n2 + m, :n2] = A
    return kkt


def _equality_optimum(H: np.ndarray, g: np.ndarray, A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Batched minimiser of the objective under the base rows only: (K, 2n) forces, (K,) finite."""
    n2 = A.shape[2]
    rhs = np.concatenate([-g, b], axis=1)
    try:
        f = np.linalg.solve(_kkt_matrix(H, A), rhs[..., None])[..., 0][:, :n2]
    except np.linalg.LinAlgError:
        return np.zeros((A.shape[0], n2)), np.zeros(A.shape[0], dtype=bool)
    return f, np.all(np.isfinite(f), axis=1)


def _first_violated_per_contact(slack: np.ndarray) -> np.ndarray:
    """Starting working set: the first of each contact's inequality rows that ``slack`` violates.

    ``slack`` is ``(k, n_in)`` [N]. Usually the optimal set; saves the first solve and most changes.
    """
    violated = (slack < -FEASIBILITY_TOL_N).reshape(
        slack.shape[0], slack.shape[1] // ROWS_PER_CONTACT, ROWS_PER_CONTACT
    )
    return (violated & (np.cumsum(violated, axis=2) == 1)).reshape(slack.shape)


def _active_set_step(
    todo: np.ndarray,
    x: np.ndarray,
    slack: np.ndarray,
    dual: np.ndarray,
    bad: np.ndarray,
    working: np.ndarray,
    f: np.ndarray,
    ok: np.ndarray,
) -> np.ndarray:
    """One primal-dual active-set step for the samples ``todo`` (shared by both batched solvers).

    ``x``, ``slack`` (inf on working rows) and ``dual`` (inf off them) are the solutions of the samples'
    current working sets, ``bad`` marks failed solves. A sample that is primal and dual feasible is done
    (``f``, ``ok`` set); otherwise its most violated inequality enters ``working``, or, if only a multiplier
    is negative, its most negative one leaves. Returns the samples still to solve.
    """
    rows = np.arange(todo.size)
    worst_primal = slack.argmin(axis=1)
    worst_dual = dual.argmin(axis=1)
    primal_bad = slack[rows, worst_primal] < -FEASIBILITY_TOL_N
    dual_bad = dual[rows, worst_dual] < -_DUAL_TOL
    done = ~primal_bad & ~dual_bad & ~bad
    f[todo[done]] = x[done]
    ok[todo[done]] = True
    add = primal_bad & ~bad
    drop = ~primal_bad & dual_bad & ~bad
    working[todo[add], worst_primal[add]] = True
    working[todo[drop], worst_dual[drop]] = False
    return todo[add | drop]


def batched_qp(
    A: np.ndarray,
    b: np.ndarray,
    Jd: np.ndarray,
    bd: np.ndarray,
    mu_friction: float,
    max_changes: int = 24,
    initial_forces: np.ndarray | None = None,
    fz_max: np.ndarray | None = None,
    fz_weight: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`split_forces`'s QP for K samples at once, by a batched primal-dual active-set method.

    Every sample starts from the equality-constrained optimum (empty working
    set). Each iteration solves, for all unfinished samples together, the KKT
    system with the working set's inequalities held as equalities, then adds
    the most violated inequality or drops the working constraint with the most
    negative multiplier. A sample is finished when its iterate is primal and
    dual feasible: with ``H`` positive definite that is the QP's unique
    optimum. Samples that do not finish in ``max_changes`` changes, or whose
    KKT system is singular, are returned with ``ok = False`` for the caller to
    solve by proxsuite.

    Args: A (K, 3, 2n), b (K, 3), Jd (K, n_driving, 2n), bd (K, n_driving);
        ``initial_forces`` (K, 2n), the equality-constrained optimum if known
        (:func:`batched_kkt`), seeds the working set with the inequalities it violates;
        ``fz_max`` (K, n) upper bounds of the normal forces [N] (None: none).

    Returns:
        (K, 2n) forces and (K,) True where they are the QP optimum and feasible.
    """
    K, m, n2 = A.shape
    f = np.zeros((K, n2))
    ok = np.zeros(K, dtype=bool)
    if K == 0 or n2 < m:
        return f, ok
    n_in = ROWS_PER_CONTACT * (n2 // 2)
    C = _inequalities(n2 // 2, mu_friction)
    d = inequality_bounds(np.full((K, n2 // 2), np.inf) if fz_max is None else fz_max)
    H, g = _objective_terms(A, Jd, bd, fz_weight)
    size = n2 + m + n_in
    kkt = _kkt_matrix(H, A, n_in)
    kkt[:, :n2, n2 + m :] = -C.T
    rhs = np.concatenate([-g, b, np.zeros((K, n_in))], axis=1)
    if initial_forces is None:
        working = np.zeros((K, n_in), dtype=bool)
    else:
        # Start from the inequalities the equality-constrained optimum violates, at most one per contact
        # (usually the optimal set): saves the first solve and most changes.
        working = _first_violated_per_contact(initial_forces @ C.T - d)
    todo = np.arange(K)
    eye_in = np.eye(n_in)
    for _ in range(max_changes + 1):
        if todo.size == 0:
            break
        w = working[todo]
        sys_ = kkt[todo].copy()
        # Working rows: C_j f = d_j; other rows: lambda_j = 0.
        sys_[:, n2 + m :, :n2] = np.where(w[:, :, None], C[None], 0.0)
        sys_[:, n2 + m :, n2 + m :] = np.where(w[:, :, None], 0.0, eye_in[None])
        rhs_k = rhs[todo].copy()
        rhs_k[:, n2 + m :] = np.where(w, d[todo], 0.0)
        try:
            sol = np.linalg.solve(sys_, rhs_k[..., None])[..., 0]
        except np.linalg.LinAlgError:
            sol = np.full((todo.size, size), np.nan)
            for i in range(todo.size):
                try:
                    sol[i] = np.linalg.solve(sys_[i], rhs_k[i])
                except np.linalg.LinAlgError:
                    pass
        singular = ~np.all(np.isfinite(sol), axis=1)
        x, lam = sol[:, :n2], sol[:, n2 + m :]
        slack = np.where(w, np.inf, np.nan_to_num(x, nan=0.0) @ C.T - d[todo])
        dual = np.where(w, np.nan_to_num(lam, nan=0.0), np.inf)
        todo = _active_set_step(todo, x, slack, dual, singular, working, f, ok)
    residual = np.linalg.norm(np.einsum("kij,kj->ki", A, f) - b, axis=1)
    ok &= residual <= 1e-8
    return f, ok


def _objective_terms(
    A: np.ndarray, Jd: np.ndarray, bd: np.ndarray, fz_weight: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Batched ``H`` (K, 2n, 2n) and ``g`` (K, 2n) of the split's objective.

    ``fz_weight`` (K, n), if given, adds ``fz_weight * s * f_z^2`` per contact, with ``s`` the mean diagonal
    of ``Jd^T Jd`` (so the weight is relative to the torques' own scale).
    """
    n2 = A.shape[2]
    Jdt = Jd.transpose(0, 2, 1)
    H = Jdt @ Jd
    scale = np.maximum(1.0, np.trace(H, axis1=1, axis2=2) / n2)
    diag = np.arange(n2)
    H[:, diag, diag] += (_EPS * scale)[:, None]
    if fz_weight is not None:
        z = np.arange(1, n2, 2)
        H[:, z, z] += scale[:, None] * np.asarray(fz_weight, dtype=float)
    return H, -(Jdt @ bd[..., None])[..., 0]


def batched_kkt(
    A: np.ndarray,
    b: np.ndarray,
    Jd: np.ndarray,
    bd: np.ndarray,
    mu_friction: float,
    fz_max: np.ndarray | None = None,
    fz_weight: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Equality-constrained optimum of :func:`split_forces`'s objective for K samples at once.

    Args: A (K, 3, 2n), b (K, 3), Jd (K, n_driving, 2n), bd (K, n_driving); fz_max (K, n) [N] or None.

    Returns:
        (K, 2n) forces and (K,) True where they satisfy every inequality (then
        they are the QP's solution); False marks samples to solve as a QP.
    """
    K, m, n2 = A.shape
    if K == 0 or n2 < m:
        return np.zeros((K, n2)), np.zeros(K, dtype=bool)
    H, g = _objective_terms(A, Jd, bd, fz_weight)
    f, finite = _equality_optimum(H, g, A, b)
    C = _inequalities(n2 // 2, mu_friction)
    d = inequality_bounds(np.full((K, n2 // 2), np.inf) if fz_max is None else fz_max)
    slack = (np.einsum("ij,kj->ki", C, f) - d).min(axis=1)
    residual = np.linalg.norm(np.einsum("kij,kj->ki", A, f) - b, axis=1)
    ok = finite & np.isfinite(slack) & (slack >= -FEASIBILITY_TOL_N) & (residual <= 1e-8)
    return f, ok


def range_space_qp(
    A: np.ndarray,
    b: np.ndarray,
    Jd: np.ndarray,
    bd: np.ndarray,
    mu_friction: float,
    fz_max: np.ndarray | None = None,
    fz_weight: np.ndarray | None = None,
    max_changes: int = 24,
    warm_start: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`split_forces`'s QP for K samples at once: a primal-dual active set in the range space of ``H``.

    One compiled loop per sample (:func:`heubr_gait.compiled.split_qp.split_qp`).

    The objective's Hessian ``H = L L^T`` is factored once per sample. With ``W = L^{-1} [A; C]^T`` a working
    set's KKT system reduces to the small Gram system ``W_R^T W_R nu = r_R`` of its rows ``R`` (the three base
    rows and the inequalities held as equalities). Samples start from the equality-constrained optimum (no
    inequality held; done where it violates none), then hold the inequalities it violates (at most one per
    contact, usually the optimal set), then add the most violated inequality or drop the one with the most
    negative multiplier until primal and dual feasible: with ``H`` positive definite that is the QP's unique
    optimum, the same one :func:`batched_qp` and proxsuite find (tested). The forces are finally projected
    onto the base rows (minimum-norm correction, removing the rounding of the range-space solve) and checked.
    Samples that do not finish in ``max_changes`` changes, or whose factorisation fails, come back with
    ``ok = False`` for the caller to solve otherwise. With ``warm_start`` (default) each sample first tries
    the working set that solved the sample before it (consecutive samples of a motion mostly share it: one
    solve instead of two or three) and starts cold where that guess fails; the optimum is the same (tested;
    a degenerate optimum may end in another accepted set, within the 1e-9 N tolerances).

    Args: A (K, 3, 2n), b (K, 3), Jd (K, n_driving, 2n), bd (K, n_driving); ``fz_max`` (K, n) [N] or None,
        ``fz_weight`` (K, n) or None (:func:`_objective_terms`).

    Returns:
        (K, 2n) forces and (K,) True where they are the QP optimum, feasible to :data:`FEASIBILITY_TOL_N`
        and with ``|A f - b| <= 1e-8``.
    """
    K, m, n2 = A.shape
    if K == 0 or n2 < m:
        return np.zeros((K, n2)), np.zeros(K, dtype=bool)
    n = n2 // 2
    C = _inequalities(n, mu_friction)
    d = inequality_bounds(np.full((K, n), np.inf) if fz_max is None else fz_max)
    weights = np.zeros((K, n)) if fz_weight is None else np.asarray(fz_weight, dtype=float)
    A, b, Jd, bd, C, d, weights = (np.ascontiguousarray(x, dtype=float) for x in (A, b, Jd, bd, C, d, weights))
    return split_qp(  # type: ignore[no-any-return]
        A,
        b,
        Jd,
        bd,
        C,
        d,
        weights,
        float(mu_friction),
        _EPS,
        FEASIBILITY_TOL_N,
        _DUAL_TOL,
        int(max_changes),
        bool(warm_start),
    )
