"""The compiled kernels (heubr_gait.compiled) against independent computations: proxsuite's QP solver and the
QP's optimality conditions for the force split, scipy's PPoly for the piecewise cubics."""

from __future__ import annotations

import numpy as np
import proxsuite
import pytest
from scipy.interpolate import PPoly

from heubr_gait.dynamics.distributions.base import ForceDistribution, Stretch
from heubr_gait.dynamics.force_split import (
    FEASIBILITY_TOL_N,
    _inequalities,
    _objective_terms,
    inequality_bounds,
    range_space_qp,
)
from heubr_gait.planning.splines import BatchTraj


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


def _cycle_stretches(case: str):
    """The split's QPs of a preset's 1 kHz cycle, one tuple ``(A, b, Jd, bd, mu)`` per number of points on the
    ground (the numpy gathers, independent of the compiled ones), and the cycle's sample count."""
    import heubr_gait as hg
    from heubr_gait.dynamics.inverse import sample_terms
    from heubr_gait.planning.gait_params import PRESETS
    from heubr_gait.robots.params import JOINT_NAMES

    gait, params = PRESETS[case]
    cycle = hg.plan_cycle(gait, params)
    driving = np.array([3 + i for i, j in enumerate(JOINT_NAMES) if j not in cycle.locked_joints])
    terms = sample_terms(hg.robots.model.shared(), cycle.q, cycle.v, cycle.a)
    contacts = np.asarray(cycle.contacts)
    counts = contacts.sum(axis=1)
    out = []
    for nc in np.unique(counts):
        ks = np.flatnonzero(counts == nc)
        on = np.nonzero(contacts[ks])[1].reshape(len(ks), nc)
        Jt = terms.jacobians[ks[:, None], on].reshape(len(ks), 2 * nc, -1).transpose(0, 2, 1)
        out.append((Jt[:, :3], terms.tau_full[ks, :3], Jt[:, driving], terms.tau_full[ks][:, driving], 0.8))
    return out, len(counts)


@pytest.mark.parametrize("case", ["A_D0.5", "B_D0.5", "C_D0.5"])
def test_the_compiled_split_solves_a_cycle_without_the_fallbacks(case):
    """Every sample of the paper's cycles (2 to 6 points on the ground), the optimum checked by the cycle tests."""
    stretches, n = _cycle_stretches(case)
    solved = sum(int(range_space_qp(*args)[1].sum()) for args in stretches)
    assert solved >= 0.99 * n


@pytest.mark.parametrize("case", ["A_D0.5", "B_D0.5", "C_D0.5"])
def test_the_warm_started_split_ends_at_the_cold_started_optimum_along_a_cycle(case):
    """Each sample started from the previous sample's working set: the same optimum as from the cold start."""
    stretches, _ = _cycle_stretches(case)
    for args in stretches:
        f_warm, ok_warm = range_space_qp(*args, warm_start=True)
        f_cold, ok_cold = range_space_qp(*args, warm_start=False)
        np.testing.assert_array_equal(ok_warm, ok_cold)
        assert ok_warm.mean() >= 0.99
        # the same working set gives the same numbers; a degenerate optimum may end in another accepted set,
        # which differs by the tolerances (1e-9 N) only
        assert np.abs(f_warm - f_cold).max() <= 1e-7


def test_the_positive_definite_solve_equals_numpys_and_refuses_an_indefinite_matrix():
    from heubr_gait.compiled.linalg import spd_solve

    rng = np.random.default_rng(3)
    for n in (1, 3, 7):
        M = rng.normal(size=(n, n))
        G = M @ M.T + 0.1 * np.eye(n)
        r = rng.normal(size=n)
        ref = np.linalg.solve(G, r)
        work, x = np.tril(G).copy(), r.copy()  # the lower triangle is all it reads
        assert spd_solve(work, x, n)
        np.testing.assert_allclose(x, ref, rtol=1e-10, atol=1e-12)
    indefinite = np.diag([1.0, -1.0, 2.0])
    assert not spd_solve(indefinite.copy(), np.ones(3), 3)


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
    from heubr_gait.dynamics.force_split import outside_every_cone, split_exists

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
    from heubr_gait.planning.contacts import _on_intervals, contact_timing, event_times
    from heubr_gait.planning.gait_params import PRESETS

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


# ---------------------------------------------------------------- the planner's reach and ground check
def _perturbed_candidates(name: str, count: int, seed: int) -> tuple[str, list]:
    """The preset and ``count`` random draws around it (the ranges of test_planning's property test, D and H
    widened): many have a leg that cannot reach, some a foot point below the ground."""
    import math

    from heubr_gait.exceptions import InvalidParameter
    from heubr_gait.planning.gait_params import PRESETS
    from heubr_gait.robots.params import HEUBR1

    gait, base = PRESETS[name]
    rng = np.random.default_rng(seed)
    a = HEUBR1.alpha
    out = [base, base.replace(psi1=1.09, phi1=-0.4, heel_off_fraction=0.3)]  # B: the rear ball dips
    while len(out) < count:
        D = base.D * rng.uniform(0.5, 1.6)
        psi1 = rng.uniform(0.2, math.pi / 2 - a - 1e-3)
        try:
            out.append(
                base.replace(
                    D=D,
                    H=base.H * rng.uniform(0.85, 1.15),
                    x_h1=rng.uniform(-0.5, 0.5) * D,
                    x_h3=rng.uniform(-0.5, 0.5) * D,
                    beta=rng.uniform(0.15, 0.85),
                    psi1=psi1,
                    phi1=rng.uniform(-a + 1e-3, psi1 - 1e-3),
                    varphi1=rng.uniform(a - math.pi / 2 + 1e-3, -1e-3),
                    gamma=rng.uniform(-math.pi + 1e-3, -math.pi / 2 - 1e-3),
                    clearance=rng.uniform(0.005, 0.1),
                    heel_off_fraction=rng.uniform(0.0, 0.99 * base.foot_flat_fraction),
                    dt=0.01,
                )
            )
        except InvalidParameter:
            continue
    return gait, out


def _check_instants(candidates: list, shuffle_seed: int | None = None) -> np.ndarray:
    """The instants the planner checks at dt = 10 ms: the samples, then the 2001-instant grid over [0, Tc];
    with ``shuffle_seed``, each row in a random order (the kernel's piece cursor must not rely on order)."""
    from heubr_gait.planning.cycle import _CHECK_SAMPLES, _sample_times

    n = min(len(_sample_times(p, 0.01)) for p in candidates)
    s = np.stack(
        [np.concatenate([_sample_times(p, 0.01)[:n], np.linspace(0.0, p.Tc, _CHECK_SAMPLES)]) for p in candidates]
    )
    if shuffle_seed is not None:
        s = np.random.default_rng(shuffle_seed).permuted(s, axis=1)
    return s


def _same_error(a, b) -> bool:
    """Same type, message and attributes (compared by repr: exact for floats, and NaN equals NaN)."""
    return type(a) is type(b) and (a is None or (str(a) == str(b) and repr(vars(a)) == repr(vars(b))))


@pytest.mark.parametrize("shuffle", [None, 7])
def test_the_compiled_check_gives_the_errors_of_failures_on_positions(shuffle):
    """planning_check.failures against the numpy reference's failures(s, positions(s)) on the presets of A, B,
    C and random draws around them: the same error (type, message, every attribute) or None for every
    candidate."""
    from collections import Counter

    from heubr_gait.planning import check as planning_check
    from heubr_gait.robots.params import HEUBR1
    from support.reference_planner import ReferencePlan

    kinds: Counter = Counter()
    for k, name in enumerate(["A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5"]):
        gait, candidates = _perturbed_candidates(name, 48, seed=k)
        plan = ReferencePlan(gait, candidates, HEUBR1)
        s = _check_instants(candidates, shuffle)
        expected = plan.failures(s, plan.positions(s))
        got = planning_check.failures(plan, s)
        for i, (e, g) in enumerate(zip(expected, got, strict=True)):
            assert _same_error(e, g), (name, i, e, g)
        kinds.update((type(e).__name__, getattr(e, "leg", None)) for e in expected)
    # every branch is exercised: both legs unreachable, a foot below the ground, and good candidates
    assert kinds[("UnreachableStance", "left")] >= 10 and kinds[("UnreachableStance", "right")] >= 5
    assert kinds[("GroundPenetration", None)] >= 2 and kinds[("NoneType", None)] >= 20


def test_the_compiled_check_reports_a_nan_reach_as_numpy_does():
    """An instant whose positions are NaN: numpy's reference finds a bad reach of NaN length there (taken over any
    number as np.argmax does); the compiled check reports the same instant as a motion that is not finite."""
    from heubr_gait.exceptions import PhaseTooShort, UnreachableStance
    from heubr_gait.planning import check as planning_check
    from heubr_gait.planning.gait_params import PRESETS
    from heubr_gait.robots.params import HEUBR1
    from support.reference_planner import ReferencePlan

    gait, params = PRESETS["C_D0.5"]
    unreachable = params.replace(H=1.2)
    plan = ReferencePlan(gait, [params, unreachable], HEUBR1)
    s = _check_instants([params, unreachable])
    s[:, 300] = np.nan
    expected = plan.failures(s, plan.positions(s))
    got = planning_check.failures(plan, s)
    for e, g in zip(expected, got, strict=True):
        assert isinstance(e, UnreachableStance) and np.isnan(e.time_s) and np.isnan(e.required_m)
        assert isinstance(g, PhaseTooShort) and g.gait == e.gait and np.isnan(g.time_s), (e, g)


@pytest.mark.parametrize("name", ["A_D0.5", "B_D0.5", "C_D0.5"])
def test_the_compiled_checks_positions_equal_the_planners(name):
    """The kernel's hip, ankles and contact heights against the numpy reference's positions: equal to 1e-12 m
    (numba's cos, sin and hypot may differ from numpy's in the last bit on some machines; on this one they
    agree)."""
    from heubr_gait.planning import check as planning_check
    from heubr_gait.robots.params import HEUBR1
    from support.reference_planner import ReferencePlan

    gait, candidates = _perturbed_candidates(name, 24, seed=11)
    plan = ReferencePlan(gait, candidates, HEUBR1)
    for shuffle in (None, 3):
        s = _check_instants(candidates, shuffle)
        want, got = plan.positions(s), planning_check.positions(plan, s)
        for a, b in ((want.hip, got.hip), (want.left, got.left), (want.right, got.right)):
            for x, y in zip(a, b, strict=True):
                assert x.shape == y.shape == s.shape
                np.testing.assert_allclose(y, x, rtol=0, atol=1e-12)
        assert got.points_z.shape == want.points_z.shape == s.shape + (6,)
        np.testing.assert_allclose(got.points_z, want.points_z, rtol=0, atol=1e-12)
        assert np.ptp(got.points_z) > 0.05 and np.ptp(got.hip[0]) > 0.1  # real motion, not constants


def test_contacts_at_equals_the_modes_assigned_one_by_one():
    """The compiled membership of each foot's modes against numpy masks assigned mode by mode."""
    from heubr_gait.planning.contacts import _POINTS_ON_GROUND, contacts_at, foot_modes
    from heubr_gait.planning.gait_params import PRESETS

    rng = np.random.default_rng(11)
    for gait, params in PRESETS.values():
        events = [m.start_s for ms in foot_modes(gait, params).values() for m in ms]
        t = np.concatenate([np.linspace(0.0, params.Tc, 2001), events, rng.uniform(-0.5, params.Tc + 0.5, 300)])
        t = t.reshape(-1, 7) if t.size % 7 == 0 else t  # leading shapes are kept
        ref = np.zeros(t.shape + (6,), dtype=bool)
        for k, intervals in enumerate(foot_modes(gait, params).values()):
            for m in intervals:
                ref[(t >= m.start_s) & (t < m.end_s), 3 * k : 3 * k + 3] = _POINTS_ON_GROUND[m.mode]
        got = contacts_at(gait, params, t)
        assert got.shape == ref.shape
        np.testing.assert_array_equal(got, ref)
        assert got.any() and not got.all()


_MUTATION_SCRIPT = """
import sys
import numpy as np
from heubr_gait.compiled import foot
if sys.argv[1] == "mutated":  # a sign slip in the rotation every foot helper of both kernels uses
    foot.rot_z = lambda c, s, vx, vz: vx * s + vz * c
from heubr_gait.planning import check
from heubr_gait.planning.batch import _evaluate_compiled
from heubr_gait.planning.gait_params import PRESETS
from heubr_gait.robots.params import HEUBR1
from support.reference_planner import ReferencePlan
for name in sorted(PRESETS):
    gait, p = PRESETS[name]
    plan = ReferencePlan(gait, [p], HEUBR1)
    s = np.linspace(0.0, p.Tc, 301)[None]
    ev = plan.evaluate(s)
    q, _, _ = plan.state(s, ev)
    got = _evaluate_compiled(plan, s)
    evaluation = max(np.abs(got.q - q).max(), np.abs(got.points - plan.points(s, ev)).max())
    want, mine = plan.positions(s), check.positions(plan, s)
    checked = max(np.abs(x - y).max() for x, y in zip((*mine.left, *mine.right, mine.points_z),
                                                      (*want.left, *want.right, want.points_z)))
    print(name, evaluation, checked)
"""


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["as shipped", "mutated"])
def test_a_sign_slip_in_the_shared_foot_rotation_is_caught_against_the_numpy_reference_in_both_kernels(variant):
    """The kernels run as Python (numba disabled) with ``compiled.foot.rot_z``'s sign slipped: the plan's
    evaluation and the check's positions then both leave the numpy reference by more than 1 mm in gaits B and
    C, whose feet turn (gait A's stay flat, where the slipped term is 0), while as shipped both stay within
    1e-12 (m, rad) on every gait."""
    import os
    import subprocess
    import sys

    from heubr_gait.planning.gait_params import PRESETS

    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    mode = "mutated" if variant == "mutated" else "shipped"
    run = subprocess.run(
        [sys.executable, "-c", _MUTATION_SCRIPT, mode], env=env, capture_output=True, text=True, check=False
    )
    assert run.returncode == 0, run.stderr[-2000:]
    rows = [line.split() for line in run.stdout.splitlines()]
    assert [r[0] for r in rows] == sorted(PRESETS)  # every preset
    for name, evaluation, checked in rows:
        if variant == "mutated" and not name.startswith("A"):
            assert float(evaluation) > 1e-3 and float(checked) > 1e-3, (name, evaluation, checked)
        else:
            assert float(evaluation) <= 1e-12 and float(checked) <= 1e-12, (name, evaluation, checked)


@pytest.mark.parametrize("name", ["A_D0.5", "B_D0.5", "C_D0.5"])
def test_the_swing_starts_and_hands_over_where_the_numpy_reference_puts_the_foot(name):
    """The swing splines start from the compiled lift-off heel (``stance_heel``) and switch from the tip to
    the heel at mid-swing by the compiled heel-to-tip height (``swing_heel_to_tip_z``): evaluated with numpy,
    the swing's ankle at ``Td`` equals the stance's and the tip's height minus the offset equals the heel's at
    ``t_mid``, to 1e-12 m (1e-11 m/s, 1e-10 m/s^2), on the preset and draws around it."""
    from heubr_gait.robots.params import HEUBR1
    from support.reference_planner import ReferencePlan

    gait, candidates = _perturbed_candidates(name, 16, seed=5)
    plan = ReferencePlan(gait, candidates, HEUBR1)
    td, tm = plan.Td[:, None], plan.t_mid[:, None]
    stance, swing = plan.rear_stance(td), plan.swing(td)
    offset, tip, heel = plan.heel_to_tip_z(tm), plan.swing_tip_z(tm), plan.swing_heel_z(tm)
    for i, tol in enumerate((1e-12, 1e-11, 1e-10)):
        np.testing.assert_allclose(swing.ankle[i], stance.ankle[i], rtol=0, atol=tol)
        np.testing.assert_allclose(tip[i] - offset[i], heel[i], rtol=0, atol=tol)
    assert np.abs(stance.ankle[0]).max() > 0.1  # not zeros
    if gait != "A":  # B's and C's rear feet lift off pitched (A's flat): the rotations count
        assert np.abs(stance.rho[0]).min() > 0.5 and np.abs(plan.heel_to_tip_z(td)[0]).min() > 0.1
