"""The frontier of one gait: the longest feasible step at each cycle time, found by bracketing.

For one gait and one cycle time ``Tc``, :func:`frontier_entry` finds the longest step ``D`` that
:func:`heubr_gait.envelope.point.search_feasible` can make feasible, to ``resolution`` (1 cm), without a fixed
grid of ``D``: from a start (the neighbouring frontier point's ``D``) it extends ``D`` by a doubling step until
the search finds no feasible cycle (or goes down the same way when the start is infeasible), then bisects the
bracket until it is one resolution wide, each search warm-started from the nearest feasible step so far and the
neighbouring frontier point. The entry's **binding limit** is what stops the search one resolution beyond the
frontier point: the most violated limit of its best candidate, or ``"search bound"`` (``at_search_bound``).

:func:`gait_frontier` walks the cycle times outward from the reference cycle time (the paper's 2 s), each entry
warm-started from the previous one, then refines the top speed ``D / Tc`` in ``Tc`` (geometric midpoints around
the best entry, ``refine_rounds`` times). A feasible ``D`` with an infeasible shorter ``D`` at the same ``Tc``
(among the bracket's searches and a probe ``probe_m`` below the frontier point) is a search failure, reported
per entry. The method in full: ``docs/envelope.md``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from heubr_gait.analysis.limits import Limits
from heubr_gait.envelope.point import PointResult, search_feasible
from heubr_gait.envelope.space import SearchSettings, same_hip_positions

RESOLUTION_M = 0.01
"""The frontier's resolution in D [m]: the step 1 cm longer than a frontier point is infeasible."""
D_SEARCH_RANGE_M = (0.05, 1.5)
"""The range of D the bracket may search [m] (HEUBR_1; scaled by the leg ratio for another robot)."""
FIRST_STEP_M = 0.04
"""The first step of the extension (or of the way down) [m]; it doubles until the bracket closes."""
PROBE_M = 0.10
"""A monotonicity probe this far below the frontier point [m] (0: no probe)."""
REPAIR_DROP_M = 0.05
"""The repair pass searches an entry again from a neighbouring cycle time whose frontier is this much longer [m]."""
SEARCH_BOUND = "search bound"


@dataclass(frozen=True)
class FrontierEntry:
    """The frontier of one gait at one cycle time.

    Attributes:
        gait, Tc [s]: where.
        max_D_m: the longest feasible step found [m], confirmed at 1 ms; None if none down to the
            bottom of the search range.
        binding: the limit that stops a step one resolution longer (``"search bound"`` at the top
            of the range; the binding of the bottom search when none is feasible).
        at_search_bound: the search range, not a limit, stopped it.
        point: the search of the frontier point (feasible), or None.
        beyond: the search one resolution beyond (infeasible), or None at the search bound.
        searches: every point searched for this entry, in order (monotonicity probes included).
        probes: the step lengths [m] searched as monotonicity probes.
        refined: a cycle time added by the top-speed refinement.
        reused: (sensitivity) taken from the base frontier without a new search, and why.
        reason: (sensitivity) why the entry was searched again under the scaled limit.
        first_attempt: (repair pass) the entry's first bracket, replaced by a longer step found from a
            neighbouring cycle time: its ``max_D_m``, searched steps, feasibility and evaluations.
        repair_attempts: (repair pass) brackets from a neighbour that found no longer step (same summary).
    """

    gait: str
    Tc: float
    max_D_m: float | None
    binding: str | None
    at_search_bound: bool
    point: PointResult | None
    beyond: PointResult | None
    searches: tuple[PointResult, ...] = ()
    probes: tuple[float, ...] = ()
    refined: bool = False
    reused: str = ""
    reason: str = ""
    first_attempt: dict[str, Any] | None = None
    repair_attempts: tuple[dict[str, Any], ...] = ()

    @property
    def speed_mps(self) -> float | None:
        """``max_D_m / Tc`` [m/s]."""
        return None if self.max_D_m is None else self.max_D_m / self.Tc

    @property
    def evaluations(self) -> int:
        """Coarse evaluations spent on this entry (a replaced first attempt's included)."""
        first = self.first_attempt["evaluations"] if self.first_attempt else 0
        first += sum(a["evaluations"] for a in self.repair_attempts)
        return first + sum(p.evaluations for p in self.searches)

    def repaired_misses(self) -> list[dict[str, float]]:
        """The steps [m] the replaced first attempt found infeasible below the repaired frontier: search misses."""
        if not self.first_attempt or self.max_D_m is None:
            return []
        fa = self.first_attempt
        return [
            {"infeasible_D_m": d, "feasible_D_m": self.max_D_m}
            for d, ok in zip(fa["searched_D_m"], fa["searched_feasible"], strict=True)
            if not ok and d < self.max_D_m - 1e-9
        ]

    def monotonicity_failures(self) -> list[dict[str, float]]:
        """Pairs (a feasible D, an infeasible shorter D) among this entry's searches [m]."""
        feasible = [p.D for p in self.searches if p.feasible]
        out = []
        for p in self.searches:
            if not p.feasible:
                longer = [d for d in feasible if d > p.D + 1e-9]
                if longer:
                    out.append({"infeasible_D_m": p.D, "feasible_D_m": max(longer)})
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (one frontier entry of envelope.json)."""
        p = self.point
        return {
            "Tc": self.Tc,
            "max_D_m": self.max_D_m,
            "speed_mps": self.speed_mps,
            "binding": self.binding,
            "at_search_bound": self.at_search_bound,
            "params": p.params_dict() if p is not None else None,
            "peak_load": p.to_dict()["peak_load"] if p is not None else None,
            "min_zmp_margin_m": p.to_dict()["min_zmp_margin_m"] if p is not None else None,
            "usage": p.usage if p is not None else {},
            "beyond": self.beyond.to_dict() if self.beyond is not None else None,
            "point": p.to_dict() if p is not None else None,
            "searched_D_m": [s.D for s in self.searches],
            "searched_feasible": [s.feasible for s in self.searches],
            "probes_D_m": list(self.probes),
            "monotonicity_failures": self.monotonicity_failures(),
            "evaluations": self.evaluations,
            "refined": self.refined,
            "reused": self.reused,
            "reason": self.reason,
            "first_attempt": self.first_attempt,
            "repair_attempts": list(self.repair_attempts),
            "repaired_misses": self.repaired_misses(),
            "searches": [s.to_dict() for s in self.searches],
        }

    @classmethod
    def from_dict(cls, gait: str, d: dict[str, Any]) -> FrontierEntry:
        """Inverse of :meth:`to_dict`."""

        def pr(x: dict[str, Any] | None) -> PointResult | None:
            return None if x is None else PointResult.from_dict(gait, x)

        return cls(
            gait,
            d["Tc"],
            d["max_D_m"],
            d["binding"],
            d["at_search_bound"],
            pr(d["point"]),
            pr(d["beyond"]),
            tuple(PointResult.from_dict(gait, s) for s in d["searches"]),
            tuple(d["probes_D_m"]),
            d["refined"],
            d["reused"],
            d.get("reason", ""),
            d.get("first_attempt"),
            tuple(d.get("repair_attempts", ())),
        )


@dataclass(frozen=True)
class BracketSettings:
    """The bracket's resolution and range (every field enters the cache key).

    Attributes:
        resolution_m: width of the final bracket [m].
        D_range_m: the smallest and largest D searched [m].
        first_step_m: first extension step [m] (doubling).
        probe_m: a monotonicity probe this far below the frontier point [m] (0: none).
        refine_rounds: top-speed refinement rounds in Tc (gait frontier only).
        repair: run the repair pass after the walk (gait frontier only; :func:`gait_frontier`).
    """

    resolution_m: float = RESOLUTION_M
    D_range_m: tuple[float, float] = D_SEARCH_RANGE_M
    first_step_m: float = FIRST_STEP_M
    probe_m: float = PROBE_M
    refine_rounds: int = 2
    repair: bool = True

    def scaled(self, k: float) -> BracketSettings:
        """The lengths times the leg ratio ``k`` (the resolution stays 1 cm)."""
        lo, hi = self.D_range_m
        return BracketSettings(
            self.resolution_m, (round(lo * k, 4), round(hi * k, 4)), round(self.first_step_m * k, 4),
            round(self.probe_m * k, 4), self.refine_rounds, self.repair,
        )  # fmt: skip

    def max_searches(self) -> int:
        """An upper bound of the point searches of one entry (extension or descent, bisection, probe)."""
        lo, hi = self.D_range_m
        n = max(1.0, (hi - lo) / self.resolution_m)
        span = max(1.0, (hi - lo) / self.first_step_m)
        return 1 + (math.ceil(math.log2(span)) + 1) + math.ceil(math.log2(n)) + (1 if self.probe_m > 0 else 0)


@dataclass(frozen=True)
class FrontierSearch:
    """What every bracket of a sweep searches with (picklable: the robot travels by name).

    Attributes:
        limits: the limits every searched cycle must respect.
        settings: the effort of each point search.
        bracket: the bracket's resolution and range.
        robot_name: the robot (:func:`heubr_gait.robots.robot`).
    """

    limits: Limits
    settings: SearchSettings
    bracket: BracketSettings = BracketSettings()  # noqa: RUF009 - frozen, immutable
    robot_name: str = "heubr1"

    @property
    def robot(self) -> Any:
        """The :class:`~heubr_gait.robots.Robot` (one instance per name)."""
        from heubr_gait.robots import robot

        return robot(self.robot_name)


@dataclass(frozen=True)
class EntryStart:
    """Where one bracket starts and what it already knows.

    Attributes:
        start_D: where the bracket starts [m] (the neighbouring entry's frontier).
        warm: box points to start every search from as well (the neighbour's best).
        neighbour: the neighbouring entry; each search also starts from the parameters of its feasible
            search nearest in D (so a bracket that goes down finds the neighbour's shorter steps).
        known_feasible: a point already known feasible under the limits (sensitivity with a looser
            limit: the base frontier point); the bracket extends from it without searching it again.
        known_infeasible: a step known infeasible under the limits (sensitivity with a tighter limit: the
            base entry's step beyond); the bracket never goes above it and takes it as its infeasible end.
        refined: the entry is a cycle time added by the top-speed refinement.
    """

    start_D: float
    warm: tuple[tuple[float, ...], ...] = ()
    neighbour: FrontierEntry | None = None
    known_feasible: PointResult | None = None
    known_infeasible: PointResult | None = None
    refined: bool = False


@dataclass(frozen=True)
class Bracket:
    """The bracketing state on the lattice ``D = k * resolution``.

    Attributes:
        lo: the longest feasible index found (None: none yet).
        hi: the shortest infeasible index above ``lo`` (None: none yet).
        step: the next extension (or descent) step in lattice units; it doubles.
    """

    lo: int | None
    hi: int | None
    step: int

    @property
    def closed(self) -> bool:
        """Both ends known and one resolution apart (or no feasible end below an infeasible one)."""
        return self.lo is None or self.hi is None or self.hi - self.lo <= 1


class _Lattice:
    """The point searches of one bracket by lattice index ``k`` (``D = k * resolution``), each run once."""

    def __init__(self, search: FrontierSearch, gait: str, Tc: float, start: EntryStart) -> None:
        b = search.bracket
        self.search, self.gait, self.Tc, self.res = search, gait, Tc, b.resolution_m
        self.k_lo = math.ceil(b.D_range_m[0] / self.res - 1e-9)
        self.k_hi = math.floor(b.D_range_m[1] / self.res + 1e-9)
        self.step0 = max(1, round(b.first_step_m / self.res))
        self.warm = [list(w) for w in start.warm]
        n = start.neighbour
        self.from_neighbour = [(p.D, p.u) for p in (n.searches if n else ()) if p.feasible and p.u]
        self.done: dict[int, PointResult] = {}
        self.order: list[PointResult] = []
        if start.known_infeasible is not None:
            k_cap = round(start.known_infeasible.D / self.res)
            if self.k_lo < k_cap <= self.k_hi:
                self.k_hi = k_cap
                self.done[k_cap] = start.known_infeasible

    def first(self, start: EntryStart) -> int:
        """The bracket's first index (a known feasible point is taken as searched)."""
        D = start.known_feasible.D if start.known_feasible is not None else start.start_D
        k0 = min(max(round(D / self.res), self.k_lo), self.k_hi)
        if start.known_feasible is not None:
            self.done[k0] = start.known_feasible
        return k0

    def __call__(self, k: int) -> PointResult:
        """The search at index ``k``, warm-started from the nearest feasible step and the neighbour."""
        if k not in self.done:
            s = self.search
            feasible_ks = [j for j, p in self.done.items() if p.feasible and p.u is not None]
            nearest = sorted(feasible_ks, key=lambda j: (abs(j - k), -j))[:1]
            D = round(k * self.res, 6)
            starts = [self.done[j].u for j in nearest] + self.warm
            if self.from_neighbour:
                starts.append(min(self.from_neighbour, key=lambda du: (abs(du[0] - D), -du[0]))[1])
            # the nearest feasible step's parameters again with its hip positions in metres (not scaled by D)
            starts += [same_hip_positions(self.gait, self.done[j].u, self.done[j].D, D) for j in nearest]  # type: ignore[arg-type]
            # until a feasible step is found in this bracket, search twice as long (nothing to warm-start from)
            effort = s.settings if nearest else dataclasses.replace(s.settings, generations=2 * s.settings.generations)
            p = search_feasible(self.gait, D, self.Tc, s.limits, effort, warm=starts, robot=s.robot)  # type: ignore[arg-type]
            self.done[k] = p
            self.order.append(p)
        return self.done[k]


def _extend(at: _Lattice, k0: int) -> Bracket:
    """From ``k0`` up by a doubling step until a search fails (feasible start), or down until one holds."""
    if at(k0).feasible:
        b = Bracket(k0, None, at.step0)
        while b.hi is None and b.lo is not None and b.lo < at.k_hi:
            k = min(b.lo + b.step, at.k_hi)
            b = Bracket(k, None, 2 * b.step) if at(k).feasible else Bracket(b.lo, k, b.step)
        return b
    b = Bracket(None, k0, at.step0)
    while b.lo is None and b.hi is not None and b.hi > at.k_lo:
        k = max(b.hi - b.step, at.k_lo)
        b = Bracket(k, b.hi, b.step) if at(k).feasible else Bracket(None, k, 2 * b.step)
    return b


def _bisect(at: _Lattice, b: Bracket) -> Bracket:
    """Halve the bracket until it is one resolution wide."""
    while not b.closed:
        assert b.lo is not None and b.hi is not None
        mid = (b.lo + b.hi) // 2
        b = dataclasses.replace(b, lo=mid) if at(mid).feasible else dataclasses.replace(b, hi=mid)
    return b


def _probe(at: _Lattice, b: Bracket) -> tuple[float, ...]:
    """The monotonicity probe ``probe_m`` below the frontier point, searched if new; its D [m]."""
    probe_m = at.search.bracket.probe_m
    if b.lo is None or probe_m <= 0:
        return ()
    kp = b.lo - max(1, round(probe_m / at.res))
    if kp < at.k_lo or kp in at.done:
        return ()
    at(kp)
    return (round(kp * at.res, 6),)


def frontier_entry(search: FrontierSearch, gait: str, Tc: float, start: EntryStart) -> FrontierEntry:
    """The longest feasible step of ``gait`` at ``Tc`` [s] by bracketing (module docstring)."""
    at = _Lattice(search, gait, Tc, start)
    b = _bisect(at, _extend(at, at.first(start)))
    probes = _probe(at, b)
    order, refined = tuple(at.order), start.refined
    if b.lo is None:  # nothing feasible down to the bottom of the range
        assert b.hi is not None
        bottom = at.done[at.k_lo] if at.k_lo in at.done else at.done[b.hi]
        return FrontierEntry(gait, Tc, None, bottom.binding, False, None, bottom, order, probes, refined)
    point = at.done[b.lo]
    if b.hi is None:  # feasible at the top of the range
        return FrontierEntry(gait, Tc, point.D, SEARCH_BOUND, True, point, None, order, probes, refined)
    beyond = at.done[b.hi]
    return FrontierEntry(gait, Tc, point.D, beyond.binding, False, point, beyond, order, probes, refined)


def _summary(e: FrontierEntry) -> dict[str, Any]:
    """A bracket in a few numbers: its frontier [m], the steps it searched [m], which were feasible, its evaluations."""
    return {
        "max_D_m": e.max_D_m,
        "searched_D_m": [p.D for p in e.searches],
        "searched_feasible": [p.feasible for p in e.searches],
        "evaluations": e.evaluations,
    }


def walk_order(Tcs: Sequence[float], reference_Tc: float) -> list[tuple[float, float | None]]:
    """The cycle times in the order the frontier walks them, each with the one it warm-starts from.

    The nearest to ``reference_Tc`` first (no neighbour), then the shorter ones downwards, then the
    longer ones upwards.
    """
    ts = sorted(set(Tcs))
    i0 = min(range(len(ts)), key=lambda i: (abs(ts[i] - reference_Tc), ts[i]))
    out: list[tuple[float, float | None]] = [(ts[i0], None)]
    out += [(ts[i], ts[i + 1]) for i in range(i0 - 1, -1, -1)]
    out += [(ts[i], ts[i - 1]) for i in range(i0 + 1, len(ts))]
    return out


def gait_frontier(
    search: FrontierSearch, gait: str, Tcs: Sequence[float], reference_Tc: float, start_D: float | None = None
) -> list[FrontierEntry]:
    """The frontier of one gait over ``Tcs`` [s] (walked from ``reference_Tc``), then the top-speed refinement.

    ``start_D``: where the first bracket starts [m] (default the gait's default step on the robot).
    Entries sorted by Tc.
    """
    from heubr_gait.envelope.space import SearchSpace

    robot, settings, bracket = search.robot, search.settings, search.bracket
    entries: dict[float, FrontierEntry] = {}
    first = SearchSpace(gait, 1.0, reference_Tc, settings, robot)
    default_D = start_D if start_D is not None else first._defaults.D

    def run(tc: float, neighbour: float | None, refined: bool = False) -> None:
        if neighbour is None:
            point = SearchSpace(gait, default_D, tc, settings, robot).default_point()
            start = EntryStart(default_D, (tuple(point),), refined=refined)
        else:
            n = entries[neighbour]
            d0 = n.max_D_m if n.max_D_m is not None else default_D
            warm = (tuple(n.point.u),) if n.point is not None and n.point.u is not None else ()
            start = EntryStart(d0, warm, n, refined=refined)
        entries[tc] = frontier_entry(search, gait, tc, start)

    for tc, neighbour in walk_order(Tcs, reference_Tc):
        run(tc, neighbour)
    for _ in range(bracket.refine_rounds):
        ts = sorted(entries)
        speeds = [entries[t].speed_mps or 0.0 for t in ts]
        if not any(speeds):
            break
        i = max(range(len(ts)), key=lambda j: (speeds[j], -ts[j]))
        for j in (i - 1, i + 1):
            if 0 <= j < len(ts):
                tc = round(math.sqrt(ts[i] * ts[j]), 3)
                if all(abs(tc - t) > 5e-3 for t in entries):
                    run(tc, ts[i], refined=True)
    if bracket.repair:
        _repair(entries, run, bracket)
    return [entries[t] for t in sorted(entries)]


def _repair(entries: dict[float, FrontierEntry], run: Any, bracket: BracketSettings) -> None:
    """The repair pass: re-bracket an entry much shorter than a neighbour's from that neighbour.

    An entry whose frontier is ``REPAIR_DROP_M`` (times the leg ratio) shorter than a
    neighbouring cycle time's is bracketed again from that neighbour (its step, its parameters); the longer
    result replaces it, the first attempt kept in ``first_attempt`` (its infeasible shorter steps are search
    misses, ``repaired_misses``). Each (entry, neighbour) pair is tried once, best neighbour first.
    """
    drop = REPAIR_DROP_M * bracket.first_step_m / FIRST_STEP_M
    tried: set[tuple[float, float]] = set()
    while True:
        ts = sorted(entries)
        todo: tuple[float, float, float] | None = None  # (gap, entry Tc, neighbour Tc)
        for i, t in enumerate(ts):
            mine = entries[t].max_D_m or 0.0
            for j in (i - 1, i + 1):
                if not 0 <= j < len(ts) or (t, ts[j]) in tried:
                    continue
                n = entries[ts[j]]
                if n.max_D_m is not None and n.point is not None and n.max_D_m - mine > drop + 1e-9:
                    gap = n.max_D_m - mine
                    if todo is None or gap > todo[0] + 1e-12:
                        todo = (gap, t, ts[j])
        if todo is None:
            return
        _, t, tn = todo
        tried.add((t, tn))
        first = entries[t]
        run(t, tn, first.refined)
        again = entries[t]
        if (again.max_D_m or 0.0) > (first.max_D_m or 0.0) + 1e-9:
            entries[t] = dataclasses.replace(again, first_attempt=_summary(first))
        else:  # the first attempt stays; what the repair spent is counted with it
            entries[t] = dataclasses.replace(first, repair_attempts=(*first.repair_attempts, _summary(again)))


@dataclass(frozen=True)
class GaitFrontier:
    """A gait's frontier entries (sorted by Tc) and what follows from them."""

    gait: str
    entries: tuple[FrontierEntry, ...] = field(default_factory=tuple)

    def at(self, Tc: float) -> FrontierEntry | None:
        """The entry at cycle time ``Tc`` [s] (None if there is none)."""
        return next((e for e in self.entries if abs(e.Tc - Tc) < 1e-9), None)

    def max_D_at(self, Tc: float) -> float | None:
        """The longest feasible step at ``Tc`` [m]."""
        e = self.at(Tc)
        return e.max_D_m if e is not None else None

    def max_D(self) -> float | None:
        """The longest feasible step at any Tc [m]."""
        ds = [e.max_D_m for e in self.entries if e.max_D_m is not None]
        return max(ds) if ds else None

    def top_speed(self) -> FrontierEntry | None:
        """The entry of the highest speed (ties: the longer step)."""
        ok = [e for e in self.entries if e.max_D_m is not None]
        return max(ok, key=lambda e: (round(e.speed_mps or 0.0, 12), e.max_D_m)) if ok else None

    def monotonicity_failures(self) -> list[dict[str, float]]:
        """Every entry's monotonicity failures, with its Tc."""
        return [{"Tc": e.Tc, **f} for e in self.entries for f in e.monotonicity_failures()]

    def repaired_misses(self) -> list[dict[str, float]]:
        """Every repaired entry's first-attempt misses (infeasible steps below its repaired frontier), with its Tc."""
        return [{"Tc": e.Tc, **f} for e in self.entries for f in e.repaired_misses()]
