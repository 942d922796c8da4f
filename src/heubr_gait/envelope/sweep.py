"""The frontier sweep: every gait's frontier and the sensitivity runs, scheduled and cached.

The units of work are one gait's frontier (:func:`heubr_gait.envelope.frontier.gait_frontier`)
and one (gait, scaled limit) sensitivity run (:func:`heubr_gait.envelope.sensitivity.sensitivity_frontier`),
which starts from that gait's frontier. Each is deterministic (its results depend on its inputs
only), so local processes (``jobs``) and a Dask cluster (``scheduler``) give identical results. A
gait's sensitivity runs are submitted as soon as its frontier is done. Each unit is cached in
``cache_dir/<kind>-<sha256>.json``; the key hashes every input, the robot's URDF and the source of
every module of the package but the report writers (:func:`code_version`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from heubr_gait.analysis.limits import Limits, is_tighter, limit_names
from heubr_gait.envelope.archive import ArchivedPoint, archive_fingerprint, load_archive
from heubr_gait.envelope.continuation import gait_frontier
from heubr_gait.envelope.frontier import BracketSettings, FrontierEntry, FrontierSearch, GaitFrontier
from heubr_gait.envelope.maximise import OptimumSettings
from heubr_gait.envelope.sensitivity import DEFAULT_SCALES, sensitivity_frontier, sensitivity_tcs
from heubr_gait.envelope.space import FREE_PARAMETERS, REFERENCE_TC, SearchSettings, SearchSpace
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.io.jsonio import FINITE, POSITIVE, Opt, conforms, dumps_strict, loads_strict
from heubr_gait.planning.gait_params import check_gait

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


POINT_RECORD: dict[str, Any] = {
    "D": POSITIVE,
    "Tc": POSITIVE,
    "feasible": bool,
    "params": (None, {str: (None, str, FINITE)}),
    "peak_load": (None, FINITE),
    "binding": (None, str),
    "usage": {str: FINITE},
    "min_zmp_margin_m": (None, FINITE),
    "evaluations": int,
    "confirmations": int,
    "u": (None, [FINITE]),
    "detail": Opt(str),
    "violated": Opt([str]),
}
"""What a cached point (:meth:`~heubr_gait.envelope.point.PointResult.to_dict`) must hold to be used."""
ENTRY_RECORD: dict[str, Any] = {
    "Tc": POSITIVE,
    "max_D_m": (None, FINITE),
    "binding": (None, str),
    "at_search_bound": bool,
    "point": (None, POINT_RECORD),
    "beyond": (None, POINT_RECORD),
    "searches": [POINT_RECORD],
    "probes_D_m": [FINITE],
    "refined": bool,
    "reused": str,
    "reason": Opt(str),
    "origin": Opt(str),
    "restarts": Opt({str: [(None, FINITE)]}),
    "active": Opt([str]),
    "slices": Opt([{"D_m": FINITE, "holds": bool}]),
    "history": Opt([{"stage": str, "seeds": [int], "max_D_m": (None, FINITE)}]),
    "gap": Opt(str),
    "n_evaluations": Opt(int),
}
"""What a cached frontier entry (:meth:`~heubr_gait.envelope.frontier.FrontierEntry.to_dict`) must hold."""


class CacheReader:
    """Reads cache entries as untrusted input.

    An entry that is unreadable, not strict JSON or not of the
    expected structure counts as missing (it is recomputed and overwritten); the first such entry of a
    run prints one warning line on stderr, the others none.
    """

    def __init__(self) -> None:
        self.warned = False

    def read(self, path: Path, key: str, schema: Any, size: int | None = None) -> Any | None:
        """``data[key]`` of the cache file ``path`` if it is a list of values matching ``schema``, else None.

        With ``size`` given, the list must hold ``size`` values.
        """
        if not path.is_file():
            return None
        try:
            data = loads_strict(path.read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError):
            data = None
        value: Any = data.get(key) if isinstance(data, dict) else None
        if conforms(value, [schema]) and (size is None or len(value) == size):
            return value
        if not self.warned:
            self.warned = True
            print(f"warning: ignoring a damaged cache entry {str(path)!r}; recomputing it", file=sys.stderr)
        return None


class SchedulerUnavailable(Exception):
    """The Dask scheduler cannot be reached."""


@dataclass(frozen=True)
class FrontierPlan:
    """What one frontier sweep computes (validated; every field enters the cache keys).

    Attributes:
        Tc: the frontier's cycle times [s] (at least one).
        gaits: the gaits.
        sensitivity_limits: the limits scaled (:func:`heubr_gait.analysis.limits.limit_names`); empty: none.
        scales: the scales of each (finite, > 0, not 1).
        sensitivity_all_tc: re-run the sensitivity at every frontier cycle time (default: the
            reference one and the top speed's neighbourhood, :func:`sensitivity_tcs`).
        reference_Tc: the cycle time [s] of the longest-step comparison.
    """

    Tc: tuple[float, ...]
    gaits: tuple[str, ...] = ("A", "B", "C")
    sensitivity_limits: tuple[str, ...] = ()
    scales: tuple[float, ...] = DEFAULT_SCALES
    sensitivity_all_tc: bool = False
    reference_Tc: float = REFERENCE_TC

    def __post_init__(self) -> None:
        import math

        if len(self.Tc) == 0:
            raise InvalidParameter("Tc", [], "the frontier needs at least one cycle time Tc [s]", fix="give --Tc")
        for x in self.Tc:
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not (math.isfinite(x) and x > 0):
                raise InvalidParameter("Tc", x, "every Tc must be a finite number > 0 s")
        if len(set(self.Tc)) != len(self.Tc):
            raise InvalidParameter("Tc", list(self.Tc), "Tc values must be distinct")
        if not self.gaits:
            raise InvalidParameter("gaits", [], "at least one of ['A', 'B', 'C']")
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


def code_version() -> str:
    """SHA-256 of the package's source (but the report writers and the CLI) and of HEUBR_1's URDF."""
    from heubr_gait.robots.model import default_urdf_path

    h = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel.startswith("cli/") or rel == "envelope/report.py":
            continue
        h.update(rel.encode())
        h.update(path.read_bytes())
    h.update(default_urdf_path().read_bytes())
    return h.hexdigest()


def robot_fingerprint(robot_name: str) -> str:
    """SHA-256 of the robot's name and planar URDF (a unit of another robot is another unit)."""
    from heubr_gait.robots import robot

    return hashlib.sha256(robot_name.encode() + b"\0" + robot(robot_name).urdf_path().read_bytes()).hexdigest()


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
        from heubr_gait.robots import robot as robot_named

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
            "verdict": self.verdict(),
            "monotonicity_failures": sum(len(v) for v in self.monotonicity_failures().values()),
            "uncertain_entries": sum(len(f.uncertain(self.bracket.resolution_m)) for f in self.gaits.values()),
            "sensitivity_Tc": self.sensitivity_tc,
            "sensitivity": [self._sensitivity_record(s) for s in self.sensitivity],
        }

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
    if "C" not in gaits:
        return out
    for other in ("A", "B"):
        if other not in gaits:
            continue
        c, o = gaits["C"], gaits[other]
        dc, do = c.max_D_at(reference_Tc), o.max_D_at(reference_Tc)
        tc, to = c.top_speed(), o.top_speed()
        sc, so = (tc.speed_mps if tc else None), (to.speed_mps if to else None)
        ec, eo = c.at(reference_Tc), o.at(reference_Tc)
        out[f"C_vs_{other}"] = {
            "max_D_at_Tc2_m": {"C": dc, other: do},
            "step_gain_m": None if dc is None or do is None else dc - do,
            "step_gain_pct": None if dc is None or not do else 100.0 * (dc / do - 1.0),
            "max_speed_mps": {"C": sc, other: so},
            "max_speed_at": {
                "C": {"D": tc.max_D_m, "Tc": tc.Tc} if tc else None,
                other: {"D": to.max_D_m, "Tc": to.Tc} if to else None,
            },
            "speed_gain_mps": None if sc is None or so is None else sc - so,
            "speed_gain_pct": None if sc is None or not so else 100.0 * (sc / so - 1.0),
            "binding_at_Tc2": {"C": ec.binding if ec else None, other: eo.binding if eo else None},
            "binding_at_top_speed": {"C": tc.binding if tc else None, other: to.binding if to else None},
        }
    return out


def _key(kind: str, payload: dict[str, Any], version: str, robot_name: str) -> str:
    text = json.dumps(
        {"kind": kind, **payload, "code": version, "robot": robot_fingerprint(robot_name)}, sort_keys=True, default=str
    )
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class RunOptions:
    """How a sweep runs (none of it changes a result).

    Attributes:
        jobs: local worker processes (default the machine's cores); 1 runs in this process.
        scheduler: address of a Dask distributed scheduler; if given the units run there.
        cache_dir: folder of the cache (None: no cache).
        on_unit: called with a short label when a unit is done (progress).
    """

    jobs: int | None = None
    scheduler: str | None = None
    cache_dir: Any = None
    on_unit: Callable[[str], None] | None = None


@dataclass(frozen=True)
class _Unit:
    """One unit of work: its kind, what it computes, the task and its arguments, its cache payload."""

    kind: str
    what: Any
    task: Callable[..., list[dict[str, Any]]]
    args: tuple[Any, ...]
    payload: dict[str, Any]

    @property
    def label(self) -> str:
        if self.kind == "frontier":
            return f"frontier {self.what}"
        return f"sensitivity {self.what[0]} {self.what[1]} x {self.what[2]:g}"


class UnitCache:
    """The units' cache, ``cache_dir/<kind>-<sha256>.json`` (None: no cache), read as untrusted input."""

    def __init__(self, cache_dir: Any, robot_name: str) -> None:
        self.dir = Path(cache_dir) if cache_dir is not None else None
        self.version = code_version() if self.dir is not None else ""
        self.robot_name = robot_name
        self.reader = CacheReader()

    def lookup(self, kind: str, payload: dict[str, Any]) -> tuple[Path | None, list[dict[str, Any]] | None]:
        """The unit's cache file and its entries (None: not cached, or damaged)."""
        if self.dir is None:
            return None, None
        path = self.dir / f"{kind}-{_key(kind, payload, self.version, self.robot_name)}.json"
        return path, self.reader.read(path, "entries", ENTRY_RECORD)

    @staticmethod
    def store(path: Path | None, entries: list[dict[str, Any]]) -> None:
        """Write a unit's entries to its cache file (atomically; None: no cache)."""
        from heubr_gait.io.files import write_atomic

        if path is not None:
            write_atomic(path, dumps_strict({"entries": entries}) + "\n")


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
        self.pending: dict[Any, tuple[_Unit, Path | None]] = {}
        s = search
        self.common = {"limits": s.limits.fingerprint(), "settings": s.settings.to_dict(),
                       "bracket": dataclasses.asdict(s.bracket)}  # fmt: skip

    def frontier_unit(self, g: str) -> _Unit:
        p = self.plan
        payload = {"gait": g, "Tc": list(p.Tc), "reference_Tc": p.reference_Tc, **self.common,
                   "archive": archive_fingerprint(self.archive)}  # fmt: skip
        return _Unit("frontier", g, _frontier_task, (self.search, g, p.Tc, p.reference_Tc, self.archive), payload)

    def sensitivity_units(self, g: str) -> list[_Unit]:
        p, base = self.plan, self.base[g]
        tcs = sensitivity_tcs([FrontierEntry.from_dict(g, d) for d in base], p.reference_Tc, p.sensitivity_all_tc)
        self.stc[g] = tcs
        return [
            _Unit(
                "sensitivity",
                (g, name, scale),
                _sensitivity_task,
                (self.search, g, base, tcs, name, scale),
                {"gait": g, "base": base, "Tc": tcs, "limit": name, "scale": scale, **self.common},
            )  # fmt: skip
            for name, scale in p.variants
        ]

    def offer(self, unit: _Unit, runner: UnitRunner) -> bool:
        """Take the unit from the cache (True) or submit it (False)."""
        path, hit = self.cache.lookup(unit.kind, unit.payload)
        if hit is not None:
            self.record(unit, hit)
            return True
        self.pending[runner.submit(unit.task, unit.args)] = (unit, path)
        return False

    def record(self, unit: _Unit, entries: list[dict[str, Any]]) -> None:
        if unit.kind == "frontier":
            self.base[unit.what] = entries
        else:
            self.sens[unit.what] = entries

    def say(self, label: str) -> None:
        if self.options.on_unit is not None:
            self.options.on_unit(label)

    def run(self, runner: UnitRunner) -> None:
        """Every unit: the frontiers, each gait's sensitivity as soon as its frontier is known."""
        cached = [g for g in self.plan.gaits if self.offer(self.frontier_unit(g), runner)]
        for g in cached:
            for unit in self.sensitivity_units(g):
                self.offer(unit, runner)
            self.say(f"frontier {g} (cache)")
        while self.pending:
            fut, result = runner.next_done(list(self.pending))
            unit, path = self.pending.pop(fut)
            self.cache.store(path, result)
            self.record(unit, result)
            if unit.kind == "frontier":
                for sensitivity in self.sensitivity_units(unit.what):
                    self.offer(sensitivity, runner)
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
        return FrontierEnvelope(p, s.limits, s.settings, s.bracket, gaits, runs, s.robot_name, stc)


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


class UnitRunner:
    """Submit units to local processes, this process (``jobs == 1``) or a Dask cluster, and collect them."""

    def __init__(self, jobs: int | None, scheduler: str | None) -> None:
        self.client: Any = None
        self.pool: Any = None
        self.inline: dict[int, Any] = {}
        self.n_inline = 0
        if scheduler is not None:
            from distributed import Client

            try:
                self.client = Client(scheduler, timeout="10s")
            except (OSError, TimeoutError, ValueError) as e:
                raise SchedulerUnavailable(f"cannot connect to the Dask scheduler at {scheduler!r} ({e})") from e
        else:
            n = jobs or os.cpu_count() or 1
            if n > 1:
                from concurrent.futures import ProcessPoolExecutor

                self.pool = ProcessPoolExecutor(max_workers=n)

    def submit(self, fn: Callable[..., Any], args: tuple[Any, ...]) -> Any:
        """Start ``fn(*args)``; a future, or a key of the inline results when ``jobs == 1``."""
        if self.client is not None:
            return self.client.submit(fn, *args, pure=False)
        if self.pool is not None:
            return self.pool.submit(fn, *args)
        key = self.n_inline  # a new key for every unit (results are popped when collected)
        self.n_inline += 1
        self.inline[key] = fn(*args)
        return key

    def next_done(self, futures: list[Any]) -> tuple[Any, Any]:
        """The earliest submitted of ``futures`` that is done, and its result (waits for one)."""
        if self.client is not None:
            from distributed import wait

            done = wait(futures, return_when="FIRST_COMPLETED").done
        elif self.pool is not None:
            from concurrent.futures import FIRST_COMPLETED
            from concurrent.futures import wait as cwait

            done = cwait(futures, return_when=FIRST_COMPLETED).done
        else:
            key = futures[0]
            return key, self.inline.pop(key)
        # a deterministic choice among the done ones: the earliest submitted
        fut = next(f for f in futures if f in done)
        return fut, fut.result()

    def close(self) -> None:
        """Close the Dask client or shut the process pool down."""
        if self.client is not None:
            self.client.close()
        if self.pool is not None:
            self.pool.shutdown()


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
