"""The frontier sweep: every gait's frontier and the sensitivity runs, scheduled and cached.

The units of work are one gait's frontier (:func:`heubr_gait.envelope.continuation.gait_frontier`)
and one (gait, scaled limit) sensitivity run (:func:`heubr_gait.envelope.sensitivity.sensitivity_frontier`),
which starts from that gait's frontier. Each is deterministic (its results depend on its inputs
only), so local processes (``jobs``) and a Dask cluster (``scheduler``) give identical results. A
gait's sensitivity runs are submitted as soon as its frontier is done. Each unit is cached in
``cache_dir/<kind>-<sha256>.json``; the key hashes every input, the robot's URDF and the source of
every module of the package but the report writers (:func:`code_version`). A cached unit is used only with its
seal; a cached frontier only when every entry's point holds when run again, a cached sensitivity run when the
points that decide its answers do (:mod:`heubr_gait.envelope.trust`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from heubr_gait.envelope.archive import ArchivedPoint, archive_fingerprint, load_archive
from heubr_gait.envelope.continuation import gait_frontier
from heubr_gait.envelope.cost import COST_RECORD, CostFrontier, CostSettings, cost_from_record, cost_task, cot_verdict
from heubr_gait.envelope.frontier import BracketSettings, FrontierEntry, FrontierSearch, GaitFrontier
from heubr_gait.envelope.maximise import OptimumSettings
from heubr_gait.envelope.sensitivity import DEFAULT_SCALES, sensitivity_frontier, sensitivity_tcs
from heubr_gait.envelope.space import FREE_PARAMETERS, REFERENCE_TC, SearchSettings, SearchSpace
from heubr_gait.envelope.trust import deciding, recheck_frontier
from heubr_gait.envelope.units import (
    RunOptions,
    Unit,
    UnitCache,
    UnitRunner,
)
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import PAPER_COMPARISON, check_gait, gait_letters
from heubr_gait.limits import Limits, is_tighter, limit_names, scaled_limits
from heubr_gait.robots import robot as robot_named

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

DEFAULT_FRONTIER_TC: tuple[float, ...] = (0.6, 0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
"""The frontier's default cycle times [s] (HEUBR_1; times sqrt(k) for another robot)."""
QUICK_FRONTIER_TC: tuple[float, ...] = (0.6, 1.0, 2.0, 3.0)
"""``--quick``'s cycle times [s]."""
QUICK_BRACKET = BracketSettings(
    optimum=OptimumSettings(16, 12, polish=1, polish_iterations=10),
    slice=OptimumSettings(12, 8, polish=0),
    again=OptimumSettings(12, 6, polish=1, polish_iterations=8),
    restarts=0,
    sweeps=1,
)
"""``--quick``'s frontier settings: a lighter search, no restarts, one continuation sweep."""


@dataclass(frozen=True)
class FrontierPlan:
    """What one frontier sweep computes (validated; every field enters the cache keys).

    Attributes:
        Tc: the frontier's cycle times [s] (at least one).
        gaits: the gaits.
        sensitivity_limits: the limits scaled (:func:`heubr_gait.limits.limit_names`); empty: none.
        scales: the scales of each (finite, > 0, not 1).
        sensitivity_all_tc: re-run the sensitivity at every frontier cycle time (default: the
            reference one and the top speed's neighbourhood, :func:`sensitivity_tcs`).
        reference_Tc: the cycle time [s] of the longest-step comparison.
        cost: the search of each gait's cost-of-transport frontier (:mod:`heubr_gait.envelope.cost`), run
            up to the gait's top speed once its frontier is known; None: none.
    """

    Tc: tuple[float, ...]
    gaits: tuple[str, ...] = field(default_factory=gait_letters)
    sensitivity_limits: tuple[str, ...] = ()
    scales: tuple[float, ...] = DEFAULT_SCALES
    sensitivity_all_tc: bool = False
    reference_Tc: float = REFERENCE_TC
    cost: CostSettings | None = None

    def __post_init__(self) -> None:
        if len(self.Tc) == 0:
            raise InvalidParameter("Tc", [], "the frontier needs at least one cycle time Tc [s]", fix="give --Tc")
        for x in self.Tc:
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not (math.isfinite(x) and x > 0):
                raise InvalidParameter("Tc", x, "every Tc must be a finite number > 0 s")
        if len(set(self.Tc)) != len(self.Tc):
            raise InvalidParameter("Tc", list(self.Tc), "Tc values must be distinct")
        if not self.gaits:
            raise InvalidParameter("gaits", [], f"at least one of {list(gait_letters())}")
        for g in self.gaits:
            check_gait(g)
        for name in self.sensitivity_limits:
            if name not in limit_names():
                raise InvalidParameter("--sensitivity", name, f"must be among {list(limit_names())}")
        for s in self.scales:
            if isinstance(s, bool) or not isinstance(s, (int, float)) or not (math.isfinite(s) and s > 0):
                raise InvalidParameter("--scales", s, "every scale must be a finite number > 0")
            if s == 1:
                raise InvalidParameter("--scales", s, "a scale of 1 changes nothing; give scales != 1")
        if self.cost is not None and not isinstance(self.cost, CostSettings):
            raise InvalidParameter("cost", self.cost, "must be a CostSettings or None (no cost-of-transport frontier)")
        object.__setattr__(self, "Tc", tuple(sorted(float(x) for x in self.Tc)))

    @property
    def variants(self) -> list[tuple[str, float]]:
        """Every (limit, scale) of the sensitivity."""
        return [(name, float(s)) for name in self.sensitivity_limits for s in self.scales]


def assumed_limits(robot: Robot) -> tuple[str, ...]:
    """The limits we assumed for ``robot``.

    Every limit for HEUBR_1; the toe's, the ZMP margin and friction for a robot whose other limits come from
    its URDF (``Robot.limits_source``).
    """
    if robot.name == "heubr1":
        return limit_names()
    return limit_names(("toe",))


def _frontier_task(
    search: FrontierSearch, gait: str, Tcs: Sequence[float], reference_Tc: float, archive: Sequence[ArchivedPoint]
) -> list[dict[str, Any]]:
    return [e.to_dict() for e in gait_frontier(search, gait, Tcs, reference_Tc, archive=archive)]


def _sensitivity_task(
    search: FrontierSearch, gait: str, base: list[dict[str, Any]], Tcs: Sequence[float], limit: str, scale: float
) -> list[dict[str, Any]]:
    entries = [FrontierEntry.from_dict(gait, d) for d in base]
    return [e.to_dict() for e in sensitivity_frontier(search, gait, entries, Tcs, limit, scale)]


@dataclass(frozen=True)
class SensitivityRun:
    """The frontier with one limit scaled: per gait its entries at the sensitivity's cycle times."""

    limit: str
    scale: float
    gaits: dict[str, GaitFrontier]

    @property
    def tighter(self) -> bool:
        """The scaled limit is stricter than the base one."""
        return is_tighter(self.limit, self.scale)


@dataclass(frozen=True)
class FrontierEnvelope:
    """Results of a frontier sweep: each gait's frontier, the sensitivity runs, the verdicts."""

    plan: FrontierPlan
    limits: Limits
    settings: SearchSettings
    bracket: BracketSettings
    gaits: dict[str, GaitFrontier]
    sensitivity: tuple[SensitivityRun, ...] = ()
    robot: str = "heubr1"
    sensitivity_tc: dict[str, list[float]] = field(default_factory=dict)
    cost: dict[str, CostFrontier] = field(default_factory=dict)

    @property
    def reference_Tc(self) -> float:
        """The cycle time of the longest-step comparison [s]."""
        return self.plan.reference_Tc

    def monotonicity_failures(self) -> dict[str, list[dict[str, float]]]:
        """Per gait the search failures of its frontier (a feasible D with an infeasible shorter one)."""
        return {g: f.monotonicity_failures() for g, f in self.gaits.items()}

    def verdict(self, gaits: dict[str, GaitFrontier] | None = None) -> dict[str, Any]:
        """Gait C against A and B: the longest step at the reference Tc and the top speed (None where undefined)."""
        return verdict_of(gaits or self.gaits, self.reference_Tc)

    def to_dict(self) -> dict[str, Any]:
        """envelope.json as a dict (deterministic: no timings)."""
        r = robot_named(self.robot)
        gaits: dict[str, Any] = {}
        for g, f in self.gaits.items():
            top = f.top_speed()
            points = [s.to_dict() for e in f.entries for s in e.searches]
            counts: dict[str, int] = {}
            for e in f.entries:
                counts[e.binding or "?"] = counts.get(e.binding or "?", 0) + 1
            space = SearchSpace(g, 0.5, self.reference_Tc, self.settings, r)
            gaits[g] = {
                "free_parameters": list(FREE_PARAMETERS[g]),
                "parameter_bounds": {k: list(v) for k, v in space.bounds().items()},
                "frontier": [e.to_dict() for e in f.entries],
                "max_D_m": f.max_D(),
                "max_D_at_Tc2_m": f.max_D_at(self.reference_Tc),
                "max_speed_mps": top.speed_mps if top else None,
                "max_speed_at": {"D": top.max_D_m, "Tc": top.Tc} if top else None,
                "max_speed_point": {"D": top.max_D_m, "Tc": top.Tc} if top else None,
                "max_speed_binding": top.binding if top else None,
                "binding_counts": dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))),
                "n_feasible": sum(p["feasible"] for p in points),
                "monotonicity_failures": f.monotonicity_failures(),
                "uncertain_entries": f.uncertain(self.bracket.resolution_m),
                "gaps": f.gaps(),
                "improved_by_continuation": [e.Tc for e in f.entries if _improved(e)],
                "evaluations": sum(e.evaluations for e in f.entries),
                "points": points,
            }
            if self.plan.cost is not None:
                gaits[g].update(self._cost_record(g))
        verdict = self.verdict()
        if self.plan.cost is not None:
            verdict["cot"] = cot_verdict(self.cost)
        return {
            "robot": self.robot,
            "reference_Tc_s": self.reference_Tc,
            "limits": self.limits.to_dict(),
            "frontier_Tc": list(self.plan.Tc),
            "search": {
                **self.settings.to_dict(),
                "bracket": dataclasses.asdict(self.bracket),
                "method": "per Tc, D maximised as a decision variable with the free parameters: "
                "scipy.optimize.differential_evolution (vectorized, batched evaluation) on D minus a penalty of "
                "the limits' violations at search_dt with tightened limits, SLSQP polish of the best holding "
                "candidates, fixed-D slices above the best; the longest holding candidates rounded down to the "
                "resolution and confirmed by run_case at confirm_dt against the limits as stated; the step one "
                "resolution longer searched by search_feasible (beyond); restarts with other seeds; continuation "
                "sweeps along Tc from both neighbours; the gap rule; the top speed with Tc a decision variable; "
                "the archived points as warm starts and confirmed candidates",
                "verdict_dt": self.settings.confirm_dt,
            },
            "gaits": gaits,
            "verdict": verdict,
            "monotonicity_failures": sum(len(v) for v in self.monotonicity_failures().values()),
            "uncertain_entries": sum(len(f.uncertain(self.bracket.resolution_m)) for f in self.gaits.values()),
            "sensitivity_Tc": self.sensitivity_tc,
            "sensitivity": [self._sensitivity_record(s) for s in self.sensitivity],
        }

    def _cost_record(self, g: str) -> dict[str, Any]:
        """``cot_frontier`` and the rest of gait ``g``'s cost frontier; empty lists when it has none."""
        if g in self.cost:
            return self.cost[g].to_dict()
        end = {"speed_mps": None, "binding": "no feasible frontier entry: no speed to search"}
        return {"cot_frontier": [], "knee_frontier": [], "cot_end": end}

    def _sensitivity_record(self, s: SensitivityRun) -> dict[str, Any]:
        ref = self.reference_Tc

        def top(f: GaitFrontier) -> float | None:
            e = f.top_speed()
            return e.speed_mps if e else None

        return {
            "limit": s.limit,
            "scale": s.scale,
            "tighter": s.tighter,
            "max_D_m": {g: f.max_D() for g, f in s.gaits.items()},
            "max_D_at_Tc2_m": {g: f.max_D_at(ref) for g, f in s.gaits.items()},
            "max_speed_mps": {g: top(f) for g, f in s.gaits.items()},
            "binding_at_Tc2": {g: _binding_at(f, ref) for g, f in s.gaits.items()},
            "re_searched": {g: sum(1 for e in f.entries if not e.reused) for g, f in s.gaits.items()},
            "verdict": verdict_of(s.gaits, ref),
            "frontier": {
                g: [{**e.to_dict(), "re_searched": not e.reused, "reason": e.reused or e.reason} for e in f.entries]
                for g, f in s.gaits.items()
            },
        }


def _improved(e: FrontierEntry) -> bool:
    """The entry's step grew after its first pass (a continuation sweep or the gap rule found a longer one)."""
    first = next((h["max_D_m"] for h in e.history if h["stage"] == "first pass"), None)
    return e.max_D_m is not None and (first is None or e.max_D_m > first + 1e-9)


def _binding_at(f: GaitFrontier, Tc: float) -> str | None:
    e = f.at(Tc)
    return e.binding if e is not None else None


def verdict_of(gaits: dict[str, GaitFrontier], reference_Tc: float) -> dict[str, Any]:
    """C against A and B from frontiers: step at ``reference_Tc`` and top speed, in numbers."""
    out: dict[str, Any] = {}
    for s, other in PAPER_COMPARISON.pairs(gaits):
        c, o = gaits[s], gaits[other]
        dc, do = c.max_D_at(reference_Tc), o.max_D_at(reference_Tc)
        tc, to = c.top_speed(), o.top_speed()
        sc, so = (tc.speed_mps if tc else None), (to.speed_mps if to else None)
        ec, eo = c.at(reference_Tc), o.at(reference_Tc)
        out[f"{s}_vs_{other}"] = {
            "max_D_at_Tc2_m": {s: dc, other: do},
            "step_gain_m": None if dc is None or do is None else dc - do,
            "step_gain_pct": None if dc is None or not do else 100.0 * (dc / do - 1.0),
            "max_speed_mps": {s: sc, other: so},
            "max_speed_at": {
                s: {"D": tc.max_D_m, "Tc": tc.Tc} if tc else None,
                other: {"D": to.max_D_m, "Tc": to.Tc} if to else None,
            },
            "speed_gain_mps": None if sc is None or so is None else sc - so,
            "speed_gain_pct": None if sc is None or not so else 100.0 * (sc / so - 1.0),
            "binding_at_Tc2": {s: ec.binding if ec else None, other: eo.binding if eo else None},
            "binding_at_top_speed": {s: tc.binding if tc else None, other: to.binding if to else None},
        }
    return out


class _Sweep:
    """The units of one frontier sweep: submitted, collected, cached; a gait's sensitivity after its frontier."""

    def __init__(
        self, plan: FrontierPlan, search: FrontierSearch, options: RunOptions, archive: Sequence[ArchivedPoint]
    ) -> None:
        self.plan, self.search, self.options, self.archive = plan, search, options, tuple(archive)
        self.cache = UnitCache(options.cache_dir, search.robot_name)
        self.base: dict[str, list[dict[str, Any]]] = {}
        self.sens: dict[tuple[str, str, float], list[dict[str, Any]]] = {}
        self.stc: dict[str, list[float]] = {}
        self.cost: dict[str, list[dict[str, Any]]] = {}
        self.pending: dict[Any, tuple[Unit, Any]] = {}  # the unit and its cache file
        s = search
        self.common = {"limits": s.limits.fingerprint(), "settings": s.settings.to_dict(),
                       "bracket": dataclasses.asdict(s.bracket)}  # fmt: skip

    def frontier_unit(self, g: str) -> Unit:
        p = self.plan
        payload = {"gait": g, "Tc": list(p.Tc), "reference_Tc": p.reference_Tc, **self.common,
                   "archive": archive_fingerprint(self.archive)}  # fmt: skip
        return Unit("frontier", g, _frontier_task, (self.search, g, p.Tc, p.reference_Tc, self.archive), payload)

    def sensitivity_units(self, g: str) -> list[Unit]:
        p, base = self.plan, self.base[g]
        tcs = sensitivity_tcs([FrontierEntry.from_dict(g, d) for d in base], p.reference_Tc, p.sensitivity_all_tc)
        self.stc[g] = tcs
        return [
            Unit(
                "sensitivity",
                (g, name, scale),
                _sensitivity_task,
                (self.search, g, base, tcs, name, scale),
                {"gait": g, "base": base, "Tc": tcs, "limit": name, "scale": scale, **self.common},
            )  # fmt: skip
            for name, scale in p.variants
        ]

    def cost_units(self, g: str) -> list[Unit]:
        """Gait ``g``'s cost-of-transport frontier, up to its frontier's top speed (none without ``plan.cost``)."""
        cs = self.plan.cost
        if cs is None:
            return []
        base, limits = self.base[g], self.search.limits
        payload = {"gait": g, "base": base, "cost": cs.to_dict(), "limits": limits.fingerprint()}
        return [Unit("cost", g, cost_task, (self.search.robot_name, g, base, limits, cs), payload)]

    def after_frontier(self, g: str, runner: UnitRunner) -> None:
        """Offer what starts from gait ``g``'s frontier: its sensitivity runs and its cost frontier."""
        for unit in (*self.sensitivity_units(g), *self.cost_units(g)):
            self.offer(unit, runner)

    def offer(self, unit: Unit, runner: UnitRunner) -> bool:
        """Take the unit from the cache (True) or submit it (False)."""
        path, hit = self.cache.lookup(unit.kind, unit.payload, COST_RECORD if unit.kind == "cost" else None)
        if hit is not None and unit.kind == "cost" and any(cost_from_record(r) is None for r in hit):
            hit = None  # a damaged record: recomputed and overwritten
        if hit is not None and path is not None and unit.kind in ("frontier", "sensitivity"):
            problem = self.recheck(unit, hit)
            if problem is not None:
                self.cache.reader.reject(path, problem)
                hit = None
        if hit is not None:
            self.record(unit, hit)
            return True
        self.pending[runner.submit(unit.task, unit.args)] = (unit, path)
        return False

    def recheck(self, unit: Unit, entries: list[dict[str, Any]]) -> str | None:
        """None if a cached unit's deciding points hold when run again at ``confirm_dt``, else why not.

        A frontier: every entry's point; a sensitivity run: the entries that decide its answers
        (:func:`~heubr_gait.envelope.trust.deciding`), under its scaled limit.
        """
        s = self.search
        if unit.kind == "frontier":
            return recheck_frontier(s.robot, unit.what, entries, s.limits, s.settings)
        gait, name, scale = unit.what
        decide = deciding(entries, self.plan.reference_Tc)
        return recheck_frontier(s.robot, gait, decide, scaled_limits(s.limits, name, scale), s.settings)

    def record(self, unit: Unit, entries: list[dict[str, Any]]) -> None:
        if unit.kind == "frontier":
            self.base[unit.what] = entries
        elif unit.kind == "cost":
            self.cost[unit.what] = entries
        else:
            self.sens[unit.what] = entries

    def say(self, label: str) -> None:
        if self.options.on_unit is not None:
            self.options.on_unit(label)

    def run(self, runner: UnitRunner) -> None:
        """Every unit: the frontiers, each gait's sensitivity as soon as its frontier is known."""
        cached = [g for g in self.plan.gaits if self.offer(self.frontier_unit(g), runner)]
        for g in cached:
            self.after_frontier(g, runner)
            self.say(f"frontier {g} (cache)")
        while self.pending:
            fut, result = runner.next_done(list(self.pending))
            unit, path = self.pending.pop(fut)
            self.cache.store(path, result)
            self.record(unit, result)
            if unit.kind == "frontier":
                self.after_frontier(unit.what, runner)
            self.say(unit.label)

    def envelope(self) -> FrontierEnvelope:
        """The results as a :class:`FrontierEnvelope`."""
        p, s = self.plan, self.search

        def frontier(g: str, entries: list[dict[str, Any]]) -> GaitFrontier:
            return GaitFrontier(g, tuple(FrontierEntry.from_dict(g, d) for d in entries))

        gaits = {g: frontier(g, self.base[g]) for g in p.gaits}
        for g in p.gaits:
            if g not in self.stc:
                self.stc[g] = sensitivity_tcs(list(gaits[g].entries), p.reference_Tc, p.sensitivity_all_tc)
        runs = tuple(
            SensitivityRun(name, scale, {g: frontier(g, self.sens[(g, name, scale)]) for g in p.gaits})
            for name, scale in p.variants
        )
        stc = {g: self.stc[g] for g in p.gaits}  # in the plan's order, whichever frontier finished first
        cost = {g: CostFrontier.from_dict(self.cost[g][0]) for g in p.gaits if self.cost.get(g)}
        return FrontierEnvelope(p, s.limits, s.settings, s.bracket, gaits, runs, s.robot_name, stc, cost)


def run_frontier(
    plan: FrontierPlan,
    search: FrontierSearch,
    options: RunOptions = RunOptions(),  # noqa: B008 - frozen, immutable
    archive: Sequence[ArchivedPoint] | None = None,
) -> FrontierEnvelope:
    """Every gait's frontier, then its sensitivity runs, in parallel, with a per-unit cache.

    Args:
        plan: cycle times, gaits, sensitivity.
        search: the limits, the search effort, the frontier's settings and the robot (workers get its name).
        options: processes or a Dask scheduler, the cache, the progress callback.
        archive: the archived points (None: the committed archive, :func:`~heubr_gait.envelope.archive.load_archive`).

    Raises:
        SchedulerUnavailable: the scheduler cannot be reached.
    """
    sweep = _Sweep(plan, search, options, load_archive() if archive is None else archive)
    runner = UnitRunner(options.jobs, options.scheduler)
    try:
        sweep.run(runner)
    finally:
        runner.close()
    return sweep.envelope()


ISSUE_SENSITIVITY: tuple[str, ...] = ("toe_joint velocity", "toe_joint effort", "ankle_joint position", "zmp margin")
"""The default sensitivity of HEUBR_1: the toe's velocity and effort, the ankle's range, the ZMP margin.

``--sensitivity all`` scales every assumed limit (:func:`assumed_limits`; ``docs/envelope.md``).
"""


def default_sensitivity(robot: Robot, quick: bool) -> tuple[str, ...]:
    """The limits the sensitivity scales by default.

    :data:`ISSUE_SENSITIVITY` for HEUBR_1 (``--sensitivity all``
    for every assumed limit); for another robot every limit we assumed for it (:func:`assumed_limits`: the toe's,
    the ZMP margin and friction), with ``--quick`` the toe's velocity and effort and the ZMP margin.
    """
    if robot.name == "heubr1":
        return ISSUE_SENSITIVITY
    if not quick:
        return assumed_limits(robot)
    return ("toe_joint velocity", "toe_joint effort", "zmp margin")
