"""One frontier entry: the longest step of one gait at one cycle time, searched and certified at 1 ms.

:func:`search_entry` maximises ``D`` (:func:`heubr_gait.envelope.maximise.maximise_step`, warm-started from the
given starts) and then searches fixed steps above the best (:func:`~heubr_gait.envelope.maximise.search_slice`:
a ladder ``ladder_m`` above it and the shortest of the starts' steps above it), maximising again from any slice
that holds (``ladder_rounds`` times at most). :func:`certify` turns the holding candidates into the entry's verdict:
each candidate's step rounded down to the resolution (its hip positions kept in metres) and confirmed by
:func:`heubr_gait.analysis.comparison.run_case` at ``confirm_dt`` against the limits as stated, longest first;
then the step one resolution longer is searched by :func:`heubr_gait.envelope.point.search_feasible` (warm-started
from the confirmed point): if it holds the entry climbs to it, else it is the entry's ``beyond`` and its binding
limit the entry's.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from heubr_gait.envelope.evaluation import evaluate
from heubr_gait.envelope.maximise import (
    Candidate,
    OptimumSettings,
    StepProblem,
    maximise_step,
    search_slice,
    seed_of,
)
from heubr_gait.envelope.point import PointResult, result_of, search_feasible
from heubr_gait.envelope.space import SearchSettings, SearchSpace, same_hip_positions
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.limits import Limits
from heubr_gait.robots import robot

RESOLUTION_M = 0.01
"""The frontier's resolution in D [m]: a frontier point is on this lattice, the step one resolution longer is not
found feasible."""
D_SEARCH_RANGE_M = (0.05, 1.5)
"""The range of D searched [m] (HEUBR_1; scaled by the leg ratio for another robot)."""
LADDER_M: tuple[float, ...] = (0.05, 0.15)
"""Fixed steps searched above the best holding step [m] (HEUBR_1; scaled by the leg ratio)."""
ACTIVE_USAGE = 0.95
"""A limit is active at a frontier point when its usage there (1 ms, the limits as stated) is at least this."""
SEARCH_BOUND = "search bound"

Start = tuple[float, float, Sequence[float]]
"""A warm start: ``(D [m], Tc [s], box point u)``."""


@dataclass(frozen=True)
class BracketSettings:
    """The frontier's settings: resolution, D range, the effort of each part (every field enters the cache key).

    Attributes:
        resolution_m: the lattice of frontier points [m] (1 cm).
        D_range_m: the smallest and largest D searched [m].
        optimum: the maximisation of D (differential evolution, SLSQP polish).
        slice: each fixed-step search above the best (differential evolution on the violation).
        again: the maximisation from slices that hold, and the continuation's re-searches.
        ladder_m: the fixed steps above the best holding step [m].
        ladder_rounds: ladder rounds at most (each after a slice held).
        n_confirm: holding candidates confirmed at 1 ms at most, per search.
        max_climbs: searches one resolution beyond that may hold (the entry climbs) before it stops.
        restarts: independent searches of every entry with other seeds, in the first pass.
        sweeps: continuation sweeps along Tc at most, after the first pass.
        gap_ratio: neighbouring entries whose steps differ by more than this fraction under the same binding
            limit are searched again from both neighbours.
        top_speed: search the top speed with Tc a decision variable (:mod:`heubr_gait.envelope.frontier`).
        seed: the base seed of every search.
    """

    resolution_m: float = RESOLUTION_M
    D_range_m: tuple[float, float] = D_SEARCH_RANGE_M
    optimum: OptimumSettings = OptimumSettings(24, 20, polish=1, polish_iterations=15)  # noqa: RUF009 - frozen
    slice: OptimumSettings = OptimumSettings(16, 12, polish=0)  # noqa: RUF009 - frozen
    again: OptimumSettings = OptimumSettings(16, 10, polish=1, polish_iterations=10)  # noqa: RUF009 - frozen
    ladder_m: tuple[float, ...] = LADDER_M
    ladder_rounds: int = 1
    n_confirm: int = 3
    max_climbs: int = 8
    restarts: int = 2
    sweeps: int = 2
    gap_ratio: float = 0.3
    top_speed: bool = True
    seed: int = 20261218

    def __post_init__(self) -> None:
        lo, hi = self.D_range_m
        if not 0 < lo < hi:
            raise InvalidParameter("D_range_m", self.D_range_m, "0 < lower < upper [m]")
        for name in ("ladder_rounds", "n_confirm", "max_climbs", "restarts", "sweeps"):
            if getattr(self, name) < 0:
                raise InvalidParameter(name, getattr(self, name), "must be >= 0")
        if self.n_confirm < 1:
            raise InvalidParameter("n_confirm", self.n_confirm, "must be >= 1")
        if not 0 < self.gap_ratio < 1:
            raise InvalidParameter("gap_ratio", self.gap_ratio, "0 < gap_ratio < 1")

    def scaled(self, k: float) -> BracketSettings:
        """The lengths times the leg ratio ``k`` (the resolution stays 1 cm)."""
        lo, hi = self.D_range_m
        return dataclasses.replace(
            self, D_range_m=(round(lo * k, 4), round(hi * k, 4)), ladder_m=tuple(round(x * k, 4) for x in self.ladder_m)
        )

    def seed_evaluations(self, dim: int = 12) -> int:
        """An upper bound of the coarse evaluations of one seed's entry search (maximisations and slices)."""
        slices = len(self.ladder_m) + 1
        return self.optimum.evaluations(dim) + self.ladder_rounds * (
            slices * self.slice.evaluations(dim) + self.again.evaluations(dim)
        )

    def entry_evaluations(self, point_evaluations: int, sensitivity: bool = False, dim: int = 12) -> int:
        """An upper bound of the coarse evaluations of one entry.

        ``point_evaluations``: the bound of one point search (the searches one resolution beyond). A frontier
        entry: the first pass's seeds, the sweeps, the gap rule's two seeds, each certified; a sensitivity
        entry: one seed, certified.
        """
        certify = (self.max_climbs + 1) * point_evaluations
        if sensitivity:
            return self.seed_evaluations(dim) + certify
        calls = [1 + self.restarts] + [1] * self.sweeps + [2]
        return sum(n * self.seed_evaluations(dim) + certify for n in calls)


@dataclass(frozen=True)
class FrontierSearch:
    """What every entry of a sweep searches with (picklable: the robot travels by name).

    Attributes:
        limits: the limits every searched cycle must respect.
        settings: the point search's settings (``search_dt``, ``confirm_dt``, the tightening, the beyond search's
            population and generations).
        bracket: the frontier's settings (:class:`BracketSettings`).
        robot_name: the robot (:func:`heubr_gait.robots.robot`).
    """

    limits: Limits
    settings: SearchSettings
    bracket: BracketSettings = BracketSettings()  # noqa: RUF009 - frozen, immutable
    robot_name: str = "heubr1"

    @property
    def robot(self) -> Any:
        """The :class:`~heubr_gait.robots.Robot` (one instance per name)."""
        return robot(self.robot_name)


@dataclass(frozen=True)
class Searched:
    """What one seed's search of an entry found: holding candidates (best first), slices, evaluations."""

    seed: int
    candidates: tuple[Candidate, ...]
    slices: tuple[tuple[float, bool], ...]
    evaluations: int
    failing: Candidate | None = None

    @property
    def best_D(self) -> float | None:
        """The longest holding step at ``search_dt`` [m] (not yet confirmed)."""
        return self.candidates[0].D if self.candidates else None


def search_entry(
    search: FrontierSearch,
    gait: str,
    Tc: float,
    starts: Sequence[Start],
    seed: int,
    effort: OptimumSettings | None = None,
    D_top: float | None = None,
) -> Searched:
    """Maximise D at ``Tc`` [s] from ``starts``, then the ladder of fixed steps (module docstring).

    ``effort``: the first maximisation's (default ``bracket.optimum``); ``D_top``: the largest D searched [m]
    (default the top of ``bracket.D_range_m``).
    """
    b = search.bracket
    lo, hi = b.D_range_m
    hi = hi if D_top is None else max(lo + b.resolution_m, min(hi, D_top))
    problem = StepProblem(gait, (lo, hi), (Tc, Tc), search.limits, search.settings, search.robot)
    hold = maximise_step(problem, starts, effort or b.optimum, seed_of(gait, Tc, seed, "max"))
    slices: list[tuple[float, bool]] = []
    for k in range(b.ladder_rounds):
        best = hold[0].D if hold else lo
        above = sorted({round(D, 4) for D, _, _ in starts if best + b.resolution_m < D <= hi})[:1]
        targets = sorted({round(best + x, 4) for x in b.ladder_m if best + x <= hi} | set(above))
        warm: list[Start] = [(c.D, c.Tc, c.u) for c in hold[:2]] + list(starts)
        found = []
        for D in targets:
            c = search_slice(problem, D, warm, b.slice, seed_of(gait, Tc, seed, f"slice{k}:{D:.4f}"))
            slices.append((D, c is not None))
            if c is not None:
                found.append(c)
        if not found:
            break
        again = [(c.D, c.Tc, c.u) for c in found] + warm
        hold = maximise_step(problem, again, b.again, seed_of(gait, Tc, seed, f"again{k}"))
    return Searched(seed, tuple(hold[: 2 * b.n_confirm]), tuple(slices), len(problem.seen), problem.best_failing())


def lattice(D: float, resolution: float) -> float:
    """``D`` [m] rounded down to the lattice of ``resolution`` [m]."""
    return round(math.floor(D / resolution + 1e-9) * resolution, 6)


def confirm(
    search: FrontierSearch, gait: str, Tc: float, D: float, u: Sequence[float], params: GaitParameters | None = None
) -> PointResult:
    """Box point ``u`` at ``(D, Tc)`` (or ``params`` as given) run through ``run_case`` at ``confirm_dt``.

    Against the limits as stated; the result's ``params`` are the ones run.
    """
    s = search.settings
    space = SearchSpace(gait, D, Tc, s, search.robot)
    run = params if params is not None else space.params(np.asarray(u))
    ev = evaluate(gait, run.replace(dt=s.confirm_dt), search.limits, s.confirm_dt, search.robot, s.force_split)
    out = result_of(space, np.asarray(u), ev, ev.feasible, 0, 1)
    return dataclasses.replace(out, params=run.replace(dt=s.confirm_dt)) if params is not None else out


def confirmed_best(
    search: FrontierSearch, gait: str, Tc: float, candidates: Sequence[Start], known: Sequence[PointResult] = ()
) -> tuple[PointResult | None, list[PointResult]]:
    """The longest confirmed lattice point among ``candidates`` (rounded down) and ``known`` feasible points.

    Candidates are tried longest first, at most ``n_confirm`` of them that are longer than the best known
    point; a known point (the archive, an earlier search) is confirmed again under these limits. Returns the
    point (None if none holds) and every confirmation run.
    """
    res, n = search.bracket.resolution_m, search.bracket.n_confirm
    runs: list[PointResult] = []
    best: PointResult | None = None
    for p in sorted(known, key=lambda p: -p.D):
        if p.u is None:
            continue
        given = p.params if p.params is not None and abs(p.params.Tc - Tc) < 1e-9 else None
        again = confirm(search, gait, Tc, p.D, p.u, given)
        runs.append(again)
        if again.feasible:
            best = again
            break
    tried: set[float] = set()
    for D, _, u in sorted(candidates, key=lambda c: -c[0]):
        D_l = lattice(D, res)
        if len(tried) == n or (best is not None and D_l <= best.D + 1e-9) or D_l < res:
            break
        if D_l in tried:
            continue
        tried.add(D_l)
        p = confirm(search, gait, Tc, D_l, same_hip_positions(gait, list(u), D, D_l))
        runs.append(p)
        if p.feasible:
            best = p
    return best, runs


@dataclass(frozen=True)
class Certified:
    """An entry's verdict: the confirmed point, the search one resolution beyond, every 1 ms run."""

    point: PointResult | None
    beyond: PointResult | None
    at_search_bound: bool
    runs: tuple[PointResult, ...] = field(default_factory=tuple)

    @property
    def max_D_m(self) -> float | None:
        """The confirmed step [m]."""
        return self.point.D if self.point is not None else None

    @property
    def binding(self) -> str | None:
        """What stops a step one resolution longer (``"search bound"`` at the top of the range)."""
        if self.at_search_bound:
            return SEARCH_BOUND
        return self.beyond.binding if self.beyond is not None else None


def certify(
    search: FrontierSearch,
    gait: str,
    Tc: float,
    point: PointResult | None,
    runs: Sequence[PointResult],
    known_beyond: PointResult | None = None,
    failing: Candidate | None = None,
) -> Certified:
    """The search one resolution beyond the confirmed ``point`` (climbing while it holds), or at the bottom.

    ``known_beyond``: a step known not to hold (the base entry's beyond of a tighter-limit re-search): when the
    point reaches one resolution below it, it is the beyond without a search.
    """
    b, s = search.bracket, search.settings
    res, (lo, hi) = b.resolution_m, b.D_range_m
    done = list(runs)
    if point is None:
        D0 = lattice(lo + res - 1e-9, res) if lo % res else lo
        warm = [list(failing.u)] if failing is not None else []
        bottom = search_feasible(gait, D0, Tc, search.limits, s, warm=warm, robot=search.robot)
        done.append(bottom)
        if not bottom.feasible:
            return Certified(None, bottom, False, tuple(done))
        point = bottom
    for _ in range(b.max_climbs + 1):
        D = round(point.D + res, 6)
        if D > hi + 1e-9:
            return Certified(point, None, True, tuple(done))
        if known_beyond is not None and abs(known_beyond.D - D) < 1e-9:
            return Certified(point, known_beyond, False, tuple(done))
        assert point.u is not None
        warm = [same_hip_positions(gait, list(point.u), point.D, D), list(point.u)]
        beyond = search_feasible(gait, D, Tc, search.limits, s, warm=warm, robot=search.robot)
        done.append(beyond)
        if not beyond.feasible:
            return Certified(point, beyond, False, tuple(done))
        point = beyond
    return Certified(point, None, False, tuple(done))
