"""The compiled kernels (heubr_gait.compiled) against independent computations: proxsuite's QP solver and the
QP's optimality conditions for the force split, scipy's PPoly for the piecewise cubics."""

from __future__ import annotations

import numpy as np
import proxsuite
import pytest
from scipy.interpolate import PPoly

from heubr_gait.force_distributions.base import ForceDistribution, Stretch
from heubr_gait.force_split import (
    FEASIBILITY_TOL_N,
    _inequalities,
    _objective_terms,
    inequality_bounds,
    range_space_qp,
)
from heubr_gait.splines import BatchTraj


class _Bounded(ForceDistribution):
    """A force distribution with given bounds and weights (the split's whole chain: kernel, then fallbacks)."""

    name = "test-bounded"

    def __init__(self, bounds, weights):
        self.bounds, self.weights = bounds, weights

    @property
    def description(self) -> str:
        return "test"

    def normal_force_bounds(self, stretch):
        return self.bounds

    def normal_force_weights(self, stretch):
        return self.weights


def _proxsuite(H, g, A, b, C, d):
    """proxsuite's dense QP, cold-started, ``C x >= d``."""
    qp = proxsuite.proxqp.dense.QP(H.shape[0], A.shape[0], C.shape[0])
    qp.settings.eps_abs = 1e-10
    qp.settings.eps_rel = 0.0
    qp.settings.max_iter = 100_000
    qp.init(H, g, A, b, C, d, np.full(C.shape[0], 1e20))
    qp.solve()
    assert qp.results.info.status == proxsuite.proxqp.PROXQP_SOLVED
    return np.array(qp.results.x)


def _random_split_problems(rng: np.random.Generator, K: int, n: int, mu: float, bounded: bool, weighted: bool):
    """K random feasible splits of n contacts: the base rows' right side is made by forces inside the cone."""
    A = rng.normal(size=(K, 3, 2 * n))
    Jd = rng.normal(size=(K, 8, 2 * n))
    bd = rng.normal(scale=20.0, size=(K, 8))
    fz = rng.uniform(10.0, 200.0, size=(K, n))
    fx = rng.uniform(-0.9, 0.9, size=(K, n)) * mu * fz
    f_feasible = np.stack([fx, fz], axis=-1).reshape(K, 2 * n)
    b = np.einsum("kij,kj->ki", A, f_feasible)
    fz_max = np.where(rng.random((K, n)) < 0.5, fz * rng.uniform(1.0, 1.5, size=(K, n)), np.inf) if bounded else None
    weights = rng.uniform(0.0, 5.0, size=(K, n)) if weighted else None
    return A, b, Jd, bd, fz_max, weights


@pytest.mark.parametrize("n", [2, 3, 4])  # up to 8 unknowns: 8 driving joints make H well conditioned
@pytest.mark.parametrize("bounded,weighted", [(False, False), (True, False), (True, True)])
def test_the_compiled_split_is_the_optimum_proxsuite_finds(n, bounded, weighted):
    rng = np.random.default_rng(100 * n + 10 * bounded + weighted)
    mu = 0.8
    A, b, Jd, bd, fz_max, weights = _random_split_problems(rng, 60, n, mu, bounded, weighted)
    f, ok = range_space_qp(A, b, Jd, bd, mu, fz_max, weights)
    # random problems are harder than a cycle's (see the next test): a working set can become dependent or
    # the active set can cycle; those samples come back not ok and go to the fallbacks (checked below), and
    # each one the kernel accepts must be the optimum (it checks the optimality conditions before accepting)
    assert ok.sum() >= 15  # enough accepted ones for the comparisons below to mean something
    stretch = Stretch(A, b, Jd, bd, mu, np.full((60, n), np.inf), np.full((60, n), np.inf), 500.0)
    f_all, ok_all = _Bounded(fz_max, weights).split(stretch)
    assert ok_all.all()  # every problem is feasible by construction: the fallbacks solve the rest
    np.testing.assert_array_equal(f_all[ok], f[ok])
    C = _inequalities(n, mu)
    d = inequality_bounds(np.full((60, n), np.inf) if fz_max is None else fz_max)
    H, g = _objective_terms(A, Jd, bd, weights)
    active_somewhere = 0
    for k in np.flatnonzero(ok):
        # feasible: base rows exact, every inequality held
        assert np.linalg.norm(A[k] @ f[k] - b[k]) <= 1e-8
        assert np.min(C @ f[k] - d[k]) >= -FEASIBILITY_TOL_N
        ref = _proxsuite(H[k], g[k], A[k], b[k], C, d[k])
        scale = 1.0 + np.abs(ref).max()
        assert np.abs(f[k] - ref).max() <= 1e-6 * scale
        # optimal: no feasible point of proxsuite's does better than ours
        cost = 0.5 * f[k] @ H[k] @ f[k] + g[k] @ f[k]
        cost_ref = 0.5 * ref @ H[k] @ ref + g[k] @ ref
        assert cost <= cost_ref + 1e-7 * (1.0 + abs(cost_ref))
        active_somewhere += int(np.min(C @ f[k] - d[k]) < 1e-6)
    assert active_somewhere > 5  # the test exercises the inequalities, not only the equality optimum


@pytest.mark.parametrize("case", ["A_D0.5", "B_D0.5", "C_D0.5"])
def test_the_compiled_split_solves_a_cycle_without_the_fallbacks(case):
    """Every sample of the paper's cycles (2 to 6 points on the ground), the optimum checked by the cycle tests."""
    import heubr_gait as hg
    from heubr_gait.dynamics import sample_terms
    from heubr_gait.gait_params import PRESETS
    from heubr_gait.params import JOINT_NAMES

    gait, params = PRESETS[case]
    cycle = hg.plan_cycle(gait, params)
    driving = np.array([3 + i for i, j in enumerate(JOINT_NAMES) if j not in cycle.locked_joints])
    terms = sample_terms(hg.model.shared(), cycle.q, cycle.v, cycle.a)
    contacts = np.asarray(cycle.contacts)
    counts = contacts.sum(axis=1)
    solved = 0
    for nc in np.unique(counts):
        ks = np.flatnonzero(counts == nc)
        on = np.nonzero(contacts[ks])[1].reshape(len(ks), nc)
        Jt = terms.jacobians[ks[:, None], on].reshape(len(ks), 2 * nc, -1).transpose(0, 2, 1)
        f, ok = range_space_qp(Jt[:, :3], terms.tau_full[ks, :3], Jt[:, driving], terms.tau_full[ks][:, driving], 0.8)
        solved += int(ok.sum())
    assert solved >= 0.99 * len(counts)


@pytest.mark.parametrize("case", ["A_D0.5", "B_D0.5", "C_D0.5"])
def test_the_warm_started_split_ends_at_the_cold_started_optimum_along_a_cycle(case):
    """Each sample started from the previous sample's working set: the same optimum as from the cold start."""
    import heubr_gait as hg
    from heubr_gait.dynamics import sample_terms
    from heubr_gait.gait_params import PRESETS
    from heubr_gait.params import JOINT_NAMES

    gait, params = PRESETS[case]
    cycle = hg.plan_cycle(gait, params)
    driving = np.array([3 + i for i, j in enumerate(JOINT_NAMES) if j not in cycle.locked_joints])
    terms = sample_terms(hg.model.shared(), cycle.q, cycle.v, cycle.a)
    contacts = np.asarray(cycle.contacts)
    counts = contacts.sum(axis=1)
    for nc in np.unique(counts):
        ks = np.flatnonzero(counts == nc)
        on = np.nonzero(contacts[ks])[1].reshape(len(ks), nc)
        Jt = terms.jacobians[ks[:, None], on].reshape(len(ks), 2 * nc, -1).transpose(0, 2, 1)
        args = (Jt[:, :3], terms.tau_full[ks, :3], Jt[:, driving], terms.tau_full[ks][:, driving], 0.8)
        f_warm, ok_warm = range_space_qp(*args, warm_start=True)
        f_cold, ok_cold = range_space_qp(*args, warm_start=False)
        np.testing.assert_array_equal(ok_warm, ok_cold)
        assert ok_warm.mean() >= 0.99
        # the same working set gives the same numbers; a degenerate optimum may end in another accepted set,
        # which differs by the tolerances (1e-9 N) only
        assert np.abs(f_warm - f_cold).max() <= 1e-7


@pytest.mark.parametrize("n", [2, 3, 4])
def test_a_wrong_warm_start_falls_back_to_the_cold_start(n):
    """Unrelated random problems in a row: each guess is another problem's set, mostly wrong; the results are
    still each problem's optimum (the cold start's), and the same samples are accepted."""
    rng = np.random.default_rng(40 + n)
    A, b, Jd, bd, fz_max, weights = _random_split_problems(rng, 80, n, 0.8, True, False)
    f_warm, ok_warm = range_space_qp(A, b, Jd, bd, 0.8, fz_max, weights, warm_start=True)
    f_cold, ok_cold = range_space_qp(A, b, Jd, bd, 0.8, fz_max, weights, warm_start=False)
    assert ok_cold.sum() >= 20
    both = ok_warm & ok_cold
    assert both.sum() >= 0.9 * ok_cold.sum()
    assert np.abs(f_warm[both] - f_cold[both]).max() <= 1e-6 * (1.0 + np.abs(f_cold[both]).max())
    C = _inequalities(n, 0.8)
    d = inequality_bounds(fz_max)
    for k in np.flatnonzero(ok_warm):  # whatever the start, an accepted split is feasible and exact
        assert np.linalg.norm(A[k] @ f_warm[k] - b[k]) <= 1e-8
        assert np.min(C @ f_warm[k] - d[k]) >= -FEASIBILITY_TOL_N


def test_the_compiled_split_refuses_a_load_outside_the_cone():
    rng = np.random.default_rng(7)
    A, b, Jd, bd, _, _ = _random_split_problems(rng, 20, 2, 0.8, False, False)
    # one contact, the ground pulling down: no force inside the cone carries it
    A1 = np.zeros((20, 3, 2))
    A1[:, 0, 0] = 1.0
    A1[:, 1, 1] = 1.0
    A1[:, 2, 1] = 0.3
    b1 = np.tile([0.0, -100.0, -30.0], (20, 1))
    f, ok = range_space_qp(A1, b1, Jd[:, :, :2], bd, 0.8)
    assert not ok.any()
    stretch = Stretch(A, b, Jd, bd, 0.8, np.full((20, 2), np.inf), np.full((20, 2), np.inf), 500.0)
    assert _Bounded(None, None).split(stretch)[1].all()  # the same Jacobians with a load inside the cone


def test_compiled_piecewise_cubics_equal_scipy_ppoly():
    rng = np.random.default_rng(3)
    P, m = 5, 7
    x = np.sort(rng.uniform(0.0, 2.0, size=(P, m + 1)), axis=1)
    x[:, 3] = x[:, 2]  # a piece of zero length, as the planner's pieces can be
    c = rng.normal(size=(P, 4, m))
    s = rng.uniform(-0.3, 2.3, size=(P, 50))  # outside [x_0, x_m] too: the end pieces extend
    s[:, :8] = x[:, :8]  # exactly on breakpoints
    traj = BatchTraj(x, c)
    p, v, a = traj(s)
    for i in range(P):
        pp = PPoly(c[i], x[i])
        np.testing.assert_allclose(p[i], pp(s[i]), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(v[i], pp.derivative(1)(s[i]), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(a[i], pp.derivative(2)(s[i]), rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(traj.position(s), p)


def test_the_cone_certificate_agrees_with_the_feasibility_lp():
    """outside_every_cone proves infeasibility (never claims it for a feasible wrench), checked by HiGHS."""
    from heubr_gait.force_split import outside_every_cone, split_exists

    rng = np.random.default_rng(11)
    mu, n, K = 0.8, 3, 120
    A, b_inside, _, _, _, _ = _random_split_problems(rng, K, n, mu, False, False)
    b_random = rng.normal(scale=300.0, size=(K, 3))
    C = _inequalities(n, mu)
    d = inequality_bounds(np.full(n, np.inf))
    assert not outside_every_cone(A, b_inside, mu).any()
    certified = outside_every_cone(A, b_random, mu)
    lp = np.array([split_exists(A[k], b_random[k], C, d) for k in range(K)])
    assert not (certified & lp).any()  # a certificate is never wrong
    assert (certified == ~lp).mean() > 0.95  # and it decides almost every random wrench the LP decides
    assert certified.sum() > 10


@pytest.mark.parametrize("name", ["A_D0.5", "B_D0.5", "C_D0.5"])
def test_compiled_contact_timing_equals_the_interval_masks(name):
    """contact_timing (compiled, per instant) against the same arithmetic per interval with boolean masks."""
    from heubr_gait.contacts import _on_intervals, contact_timing, event_times
    from heubr_gait.gait_params import PRESETS

    gait, params = PRESETS[name]
    t = np.concatenate([np.arange(0.0, params.Tc, 0.001), list(event_times(gait, params).values())])
    since, until = contact_timing(gait, params, t)
    ref_since, ref_until = np.zeros((len(t), 6)), np.zeros((len(t), 6))
    lo, hi = -params.Tc, 2.0 * params.Tc
    for c, spans in enumerate(_on_intervals(gait, params)):
        for a, b in spans:
            inside = (t >= a) & (t < b)
            ref_since[inside, c] = np.inf if a <= lo + 1e-12 else t[inside] - a
            ref_until[inside, c] = np.inf if b >= hi - 1e-12 else b - t[inside]
    np.testing.assert_array_equal(since, ref_since)
    np.testing.assert_array_equal(until, ref_until)
    assert np.isfinite(since).any() and (since > 0).any() and (until == 0).any()
