"""The longest step at one cycle time, with the step ``D`` a decision variable (the top speed: ``Tc`` one too).

:func:`maximise_step` searches ``x = (d, [t], u)`` in the unit box: ``D = lo + d (hi - lo)``, ``Tc`` fixed or
``Tc = lo + t (hi - lo)`` (the top-speed search), ``u`` the gait's free parameters at that ``(D, Tc)``
(:class:`~heubr_gait.envelope.space.SearchSpace`). It maximises ``D`` (or ``D / Tc``) subject to every limit,
each limit's usage from :func:`~heubr_gait.envelope.evaluation.evaluate_batch` at ``search_dt`` against the
limits tightened by ``safety`` (continuous in the parameters: a joint's peak position, velocity and torque
over its range or limit, the least ZMP margin; friction counts samples):

1. differential evolution (``scipy.optimize.differential_evolution``, vectorized: one batch per generation)
   on the penalised objective ``-D + penalty_m * V`` (``V`` the summed violations, :func:`violation`), its
   first population the warm starts, normal perturbations of the best of them and a scrambled Sobol sample;
2. the best distinct candidates that hold every tightened limit polished by SLSQP
   (``scipy.optimize.minimize``: maximise ``D`` subject to ``usage <= 1`` for every limit; the constraints'
   Jacobian by forward differences, one batch per Jacobian; a bounded number of iterations).

Every candidate evaluated is kept; the result lists those that hold, best first (the confirmation at 1 ms
is :func:`heubr_gait.envelope.entry.certify`'s).
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution, minimize
from scipy.stats import qmc

from heubr_gait.envelope.evaluation import Evaluation, evaluate_batch
from heubr_gait.envelope.space import SearchSettings, SearchSpace, same_hip_positions, tightened
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.limits import Limits

UNPLANNED_VIOLATION = 20.0
"""The violation of a candidate that cannot be planned, plus its shortfall in cm (worse than any planned one)."""
NEAR_SPREAD = 0.05
"""Normal perturbations of the best warm start, this standard deviation in the unit box, fill part of the
first population."""
FD_STEP = 1e-3
"""Forward-difference step of the polish's constraint Jacobian, in the unit box."""


@dataclass(frozen=True)
class OptimumSettings:
    """How hard one maximisation searches (every field enters the cache key).

    Attributes:
        population: members of the differential-evolution population.
        generations: generations of differential evolution.
        penalty_m: the penalty per unit of summed violation [m] (a usage of 1.01 costs 1 % of it).
        polish: the best distinct holding candidates polished by SLSQP.
        polish_iterations: SLSQP iterations at most, per polish.
    """

    population: int = 40
    generations: int = 40
    penalty_m: float = 2.0
    polish: int = 2
    polish_iterations: int = 20

    def __post_init__(self) -> None:
        if self.population < 5:
            raise InvalidParameter("population", self.population, "must be >= 5 (differential evolution)")
        for name in ("generations", "polish", "polish_iterations"):
            if getattr(self, name) < 0:
                raise InvalidParameter(name, getattr(self, name), "must be >= 0")
        if not (math.isfinite(self.penalty_m) and self.penalty_m > 0):
            raise InvalidParameter("penalty_m", self.penalty_m, "must be a finite number > 0 m")

    def evaluations(self, dim: int) -> int:
        """An upper bound of the coarse evaluations of one maximisation with ``dim`` decision variables."""
        return self.population * (self.generations + 1) + self.polish * self.polish_iterations * (dim + 3)


def violation(ev: Evaluation) -> float:
    """The summed violation of every limit (``usage - 1`` where above 1), or :data:`UNPLANNED_VIOLATION` + cm."""
    if ev.check is None:
        return UNPLANNED_VIOLATION + max(ev.merit - 100.0, 0.0)
    return float(sum(max(0.0, u - 1.0) for u in ev.check.usage.values()))


@dataclass(frozen=True)
class Candidate:
    """One evaluated decision vector: its step [m], cycle time [s], box point, evaluation and violation."""

    x: tuple[float, ...]
    D: float
    Tc: float
    u: tuple[float, ...]
    evaluation: Evaluation
    violation: float

    @property
    def holds(self) -> bool:
        """Every tightened limit holds at ``search_dt``."""
        return self.violation == 0.0 and self.evaluation.check is not None

    @property
    def speed_mps(self) -> float:
        """``D / Tc`` [m/s]."""
        return self.D / self.Tc


class StepProblem:
    """The decision box of one gait: ``x = (d, [t], u)``, ``D`` in ``D_range`` [m], ``Tc`` in ``Tc_range`` [s].

    With ``Tc_range`` of zero width ``Tc`` is fixed and ``x = (d, u)``; else ``t`` is the second coordinate
    and the objective is the speed ``D / Tc``. Evaluations are cached by ``x``.
    """

    def __init__(
        self,
        gait: str,
        D_range: tuple[float, float],
        Tc_range: tuple[float, float],
        limits: Limits,
        settings: SearchSettings,
        robot: Any,
    ) -> None:
        self.gait, self.settings, self.robot = gait, settings, robot
        self.D_range, self.Tc_range = (float(D_range[0]), float(D_range[1])), (float(Tc_range[0]), float(Tc_range[1]))
        self.speed = self.Tc_range[1] > self.Tc_range[0]
        self.strict = tightened(limits, settings.safety, settings.margin_safety_m)
        self.n_u = SearchSpace(gait, 1.0, self.Tc_range[0], settings, robot).dim
        self.head = 2 if self.speed else 1
        self.dim = self.head + self.n_u
        self.seen: dict[bytes, Candidate] = {}

    def where(self, x: Sequence[float]) -> tuple[float, float]:
        """``(D [m], Tc [s])`` of decision vector ``x``."""
        (d_lo, d_hi), (t_lo, t_hi) = self.D_range, self.Tc_range
        D = d_lo + float(x[0]) * (d_hi - d_lo)
        Tc = t_lo + float(x[1]) * (t_hi - t_lo) if self.speed else t_lo
        return round(D, 9), round(Tc, 9)

    def space(self, D: float, Tc: float) -> SearchSpace:
        """The gait's free parameters at ``(D, Tc)``."""
        return SearchSpace(self.gait, D, Tc, self.settings, self.robot)

    def params(self, x: Sequence[float]) -> GaitParameters:
        """The gait parameters of decision vector ``x``."""
        D, Tc = self.where(x)
        return self.space(D, Tc).params(np.asarray(x[self.head :]))

    def vector(self, D: float, Tc: float, u: Sequence[float]) -> np.ndarray | None:
        """The decision vector of box point ``u`` at ``(D, Tc)``; None outside the box."""
        (d_lo, d_hi), (t_lo, t_hi) = self.D_range, self.Tc_range
        if not d_lo - 1e-9 <= D <= d_hi + 1e-9 or len(u) != self.n_u:
            return None
        head = [(D - d_lo) / (d_hi - d_lo) if d_hi > d_lo else 0.0]
        if self.speed:
            if not t_lo - 1e-9 <= Tc <= t_hi + 1e-9:
                return None
            head.append((Tc - t_lo) / (t_hi - t_lo))
        return np.clip(np.array(head + [float(v) for v in u]), 0.0, 1.0)

    def evaluate(self, X: np.ndarray) -> list[Candidate]:
        """Every row of ``X`` evaluated (one batch for the new ones), in order."""
        X = np.clip(np.atleast_2d(np.asarray(X, float)), 0.0, 1.0)
        keys = [np.round(x, 12).tobytes() for x in X]
        new = {k: x for k, x in zip(keys, X, strict=True) if k not in self.seen}
        if new:
            where = [self.where(x) for x in new.values()]
            params = [self.space(D, Tc).params(x[self.head :]) for (D, Tc), x in zip(where, new.values(), strict=True)]
            s = self.settings
            evs = evaluate_batch(self.gait, params, self.strict, s.search_dt, self.robot, s.force_split)
            for (k, x), (D, Tc), ev in zip(new.items(), where, evs, strict=True):
                u = tuple(map(float, x[self.head :]))
                self.seen[k] = Candidate(tuple(map(float, x)), D, Tc, u, ev, violation(ev))
        return [self.seen[k] for k in keys]

    def goal(self, c: Candidate) -> float:
        """What is maximised: ``D`` [m], or ``D / Tc`` [m/s] times the mid cycle time (a length, like ``D``)."""
        if not self.speed:
            return c.D
        return c.speed_mps * 0.5 * (self.Tc_range[0] + self.Tc_range[1])

    def holding(self) -> list[Candidate]:
        """The evaluated candidates that hold every tightened limit, best first."""
        return sorted((c for c in self.seen.values() if c.holds), key=lambda c: (-self.goal(c), c.x))

    def best_failing(self) -> Candidate | None:
        """The evaluated candidate of least violation among those that fail (ties: the longer step)."""
        bad = [c for c in self.seen.values() if not c.holds]
        return min(bad, key=lambda c: (c.violation, -c.D, c.x)) if bad else None


def seed_of(gait: str, Tc: float, seed: int, what: str = "") -> int:
    """A seed fixed by the inputs of one maximisation."""
    return zlib.crc32(f"{gait}:{Tc:.6f}:{seed}:{what}".encode())


def warm_vectors(problem: StepProblem, starts: Sequence[tuple[float, float, Sequence[float]]]) -> list[np.ndarray]:
    """Decision vectors of warm starts ``(D [m], Tc [s], u)``: each as given, and with its hip positions in metres.

    ``Tc`` of a start is replaced by the problem's when ``Tc`` is fixed (a neighbour's parameters at this
    cycle time); a start whose ``D`` is outside the range is clipped into it.
    """
    out: list[np.ndarray] = []
    lo, hi = problem.D_range
    for D, Tc, u in starts:
        if len(u) != problem.n_u:
            continue
        D_in = min(max(D, lo), hi)
        tc = Tc if problem.speed else problem.Tc_range[0]
        tc = min(max(tc, problem.Tc_range[0]), problem.Tc_range[1])
        for w in (list(u), same_hip_positions(problem.gait, list(u), D, D_in)):
            x = problem.vector(D_in, tc, w)
            if x is not None and not any(np.array_equal(x, y) for y in out):
                out.append(x)
    return out


def maximise_step(
    problem: StepProblem,
    starts: Sequence[tuple[float, float, Sequence[float]]],
    effort: OptimumSettings,
    seed: int,
) -> list[Candidate]:
    """Differential evolution, then SLSQP polish (module docstring); the holding candidates, best first."""
    warm = warm_vectors(problem, starts)
    rng = np.random.default_rng(seed)
    n = effort.population
    keep = warm[: max(1, n // 2)]
    if keep:
        ranked = problem.evaluate(np.array(keep))
        best = min(ranked, key=lambda c: (c.violation, -c.D)).x
        n_near = (n - len(keep)) // 2
        near = np.clip(np.asarray(best) + rng.normal(0.0, NEAR_SPREAD, (n_near, problem.dim)), 0.0, 1.0)
    else:
        near = np.empty((0, problem.dim))
    n_far = n - len(keep) - len(near)
    sobol = qmc.Sobol(problem.dim, scramble=True, seed=rng.integers(2**31))
    far = sobol.random(1 << max(0, math.ceil(math.log2(max(n_far, 1)))))[:n_far]
    init = np.vstack([np.array(keep).reshape(-1, problem.dim), near, far])

    def penalised(X: np.ndarray) -> np.ndarray:
        cands = problem.evaluate(X.T)
        return np.array([-problem.goal(c) + effort.penalty_m * c.violation for c in cands])

    if effort.generations > 0:
        differential_evolution(
            penalised, [(0.0, 1.0)] * problem.dim, init=init, maxiter=effort.generations, vectorized=True,
            updating="deferred", polish=False, tol=0.0, rng=int(rng.integers(2**31)),
        )  # fmt: skip
    else:
        problem.evaluate(init)
    polish(problem, effort)
    return problem.holding()


def polish(problem: StepProblem, effort: OptimumSettings) -> None:
    """SLSQP from the best ``effort.polish`` distinct holding candidates (at least 0.02 apart in the box)."""
    span = problem.D_range[1] - problem.D_range[0]
    polished: list[np.ndarray] = []
    for c in problem.holding():
        if len(polished) == effort.polish:
            break
        x = np.asarray(c.x)
        if all(np.max(np.abs(x - y)) > 0.02 for y in polished):
            polished.append(x)
            _polish(problem, x, effort.polish_iterations, span)


def _polish(problem: StepProblem, x0: np.ndarray, iterations: int, span: float) -> None:
    """SLSQP from ``x0``: maximise the goal subject to ``usage <= 1`` of every tightened limit (evaluated ones kept)."""
    if iterations <= 0:
        return
    base = problem.evaluate(x0[None, :])[0]
    assert base.evaluation.check is not None
    names = sorted(base.evaluation.check.usage)

    def slack(c: Candidate) -> np.ndarray:
        if c.evaluation.check is None:
            return np.full(len(names), -c.violation)
        u = c.evaluation.check.usage
        return np.array([1.0 - u.get(k, 0.0) for k in names])

    def fun(x: np.ndarray) -> float:
        return -problem.goal(problem.evaluate(x[None, :])[0]) / span

    def cons(x: np.ndarray) -> np.ndarray:
        return slack(problem.evaluate(x[None, :])[0])

    def cons_jac(x: np.ndarray) -> np.ndarray:
        h = np.where(x + FD_STEP <= 1.0, FD_STEP, -FD_STEP)
        X = np.vstack([x, x + np.diag(h)])
        cands = problem.evaluate(X)
        f0 = slack(cands[0])
        return np.array([(slack(c) - f0) / hi for c, hi in zip(cands[1:], h, strict=True)]).T

    def fun_jac(x: np.ndarray) -> np.ndarray:
        if not problem.speed:
            g = np.zeros_like(x)
            g[0] = -1.0
            return g
        h = np.where(x + FD_STEP <= 1.0, FD_STEP, -FD_STEP)
        cands = problem.evaluate(np.vstack([x, x + np.diag(h)]))
        f0 = -problem.goal(cands[0]) / span
        return np.array([(-problem.goal(c) / span - f0) / hi for c, hi in zip(cands[1:], h, strict=True)])

    minimize(
        fun, x0, jac=fun_jac, method="SLSQP", bounds=[(0.0, 1.0)] * len(x0),
        constraints=[{"type": "ineq", "fun": cons, "jac": cons_jac}],
        options={"maxiter": iterations, "ftol": 1e-6},
    )  # fmt: skip


class _Holds(Exception):
    """Raised inside a slice's objective to stop it: a candidate holds every tightened limit."""


def search_slice(
    problem: StepProblem,
    D: float,
    starts: Sequence[tuple[float, float, Sequence[float]]],
    effort: OptimumSettings,
    seed: int,
) -> Candidate | None:
    """A candidate holding every tightened limit at the fixed step ``D`` [m] (fixed ``Tc``), or None.

    Differential evolution on the summed violation over ``u`` alone (``D`` fixed: the feasible set of the
    short cycles is made of islands in ``D`` that a search moving ``D`` from a shorter step does not reach),
    from the warm starts moved to ``D`` (their hip positions in metres too) and a Sobol sample, stopped at the
    first candidate that holds.
    """
    head = problem.vector(D, problem.Tc_range[0], [0.5] * problem.n_u)
    if head is None:
        return None
    d = float(head[0])
    warm = [x[problem.head :] for x in warm_vectors(problem, [(D, Tc, u) for _, Tc, u in starts])]
    rng = np.random.default_rng(seed)
    n = effort.population
    keep = warm[: max(1, n // 2)]
    sobol = qmc.Sobol(problem.n_u, scramble=True, seed=rng.integers(2**31))
    far = sobol.random(1 << max(0, math.ceil(math.log2(max(n - len(keep), 1)))))[: n - len(keep)]
    init = np.vstack([np.array(keep).reshape(-1, problem.n_u), far])
    found: list[Candidate] = []

    def objective(U: np.ndarray) -> np.ndarray:
        X = np.hstack([np.full((U.shape[1], 1), d), U.T])
        cands = problem.evaluate(X)
        ok = [c for c in cands if c.holds]
        if ok:
            found.append(ok[0])
            raise _Holds
        return np.array([c.violation for c in cands])

    try:
        objective(init.T)
        if effort.generations > 0:
            differential_evolution(
                objective, [(0.0, 1.0)] * problem.n_u, init=init, maxiter=effort.generations, vectorized=True,
                updating="deferred", polish=False, tol=0.0, rng=int(rng.integers(2**31)),
            )  # fmt: skip
    except _Holds:
        pass
    return found[0] if found else None
