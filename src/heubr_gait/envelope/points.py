"""The verdict at given points: every ``(gait, D, Tc)`` of a fixed grid, by the frontier's point search.

``heubr-envelope --D VALUES``: each ``(gait, Tc)`` row searches its step lengths in order with
:func:`heubr_gait.envelope.point.search_feasible`, each search warm-started as the frontier's bracket
does (:class:`heubr_gait.envelope.frontier.FrontierSearch`): from the nearest feasible step of the
row, its hip positions kept in metres, and twice the generations until the row has a feasible
step. The rows run through the frontier's runner (local processes or Dask) and are cached in
``cache_dir/row-<sha256>.json``; a row's results depend on its inputs only. A cached row is used only with
its seal (:mod:`heubr_gait.envelope.trust`) and when its longest feasible point holds when run again.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from heubr_gait.envelope.frontier import FrontierSearch
from heubr_gait.envelope.point import PointResult, search_feasible
from heubr_gait.envelope.space import FREE_PARAMETERS, REFERENCE_TC, SearchSettings, same_hip_positions
from heubr_gait.envelope.trust import recheck_row
from heubr_gait.envelope.units import (
    CACHE_SCHEMA,
    POINT_RECORD,
    RunOptions,
    UnitCache,
    UnitRunner,
    package_version,
    robot_fingerprint,
)
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import PAPER_COMPARISON, check_gait, gait_letters
from heubr_gait.limits import Limits

DEFAULT_D: tuple[float, ...] = tuple(round(0.2 + 0.05 * i, 10) for i in range(13))
"""Default step lengths [m]: 0.20, 0.25, ..., 0.80."""
DEFAULT_TC: tuple[float, ...] = (0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
"""Default cycle times [s]."""
QUICK_D: tuple[float, ...] = (0.2, 0.4, 0.6, 0.8)
"""``--quick``'s step lengths [m]."""
QUICK_TC: tuple[float, ...] = (1.0, 2.0, 3.0)
"""``--quick``'s cycle times [s]."""


@dataclass(frozen=True)
class Grid:
    """The points: step lengths ``D`` [m] and cycle times ``Tc`` [s] (validated, sorted) and the gaits."""

    D: tuple[float, ...]
    Tc: tuple[float, ...]
    gaits: tuple[str, ...] = field(default_factory=gait_letters)

    def __post_init__(self) -> None:
        for name, values, unit in (("D", self.D, "m"), ("Tc", self.Tc, "s")):
            if len(values) == 0:
                raise InvalidParameter(name, list(values), f"the grid needs at least one {name} value [{unit}]")
            for x in values:
                if isinstance(x, bool) or not isinstance(x, (int, float)) or not (math.isfinite(x) and x > 0):
                    raise InvalidParameter(name, x, f"every {name} must be a finite number > 0 {unit}")
            if len(set(values)) != len(values):
                raise InvalidParameter(name, list(values), f"{name} values must be distinct")
        if not self.gaits:
            raise InvalidParameter("gaits", [], f"at least one of {list(gait_letters())}")
        for g in self.gaits:
            check_gait(g)
        object.__setattr__(self, "D", tuple(sorted(float(x) for x in self.D)))
        object.__setattr__(self, "Tc", tuple(sorted(float(x) for x in self.Tc)))

    @property
    def rows(self) -> list[tuple[str, float]]:
        """The units of work: one ``(gait, Tc)`` per row."""
        return [(g, tc) for g in self.gaits for tc in self.Tc]

    @property
    def n_points(self) -> int:
        """Number of (gait, D, Tc) points."""
        return len(self.gaits) * len(self.D) * len(self.Tc)


def search_row(search: FrontierSearch, gait: str, Tc: float, Ds: Sequence[float]) -> list[PointResult]:
    """Every step length ``Ds`` [m] of one ``(gait, Tc)`` row, in order, warm-started as in the frontier."""
    settings = search.settings
    out: list[PointResult] = []
    for D in Ds:
        ok = [p for p in out if p.feasible and p.u is not None]
        nearest = min(ok, key=lambda p: (abs(p.D - D), -p.D)) if ok else None
        if nearest is not None:
            assert nearest.u is not None
            warm = [list(nearest.u), same_hip_positions(gait, list(nearest.u), nearest.D, D)]
            effort = settings
        else:
            warm = [list(out[-1].u)] if out and out[-1].u is not None else []
            effort = dataclasses.replace(settings, generations=2 * settings.generations)
        out.append(search_feasible(gait, D, Tc, search.limits, effort, warm=warm, robot=search.robot))
    return out


def row_key(search: FrontierSearch, gait: str, Tc: float, Ds: Sequence[float], version: str) -> str:
    """Cache key of one row: a hash of every input (the robot's name and URDF too), the code and the cache format."""
    text = json.dumps(
        {
            "schema": CACHE_SCHEMA,
            "package": package_version(),
            "robot": robot_fingerprint(search.robot_name),
            "gait": gait,
            "Tc": Tc,
            "D": list(Ds),
            "limits": search.limits.fingerprint(),
            "settings": search.settings.to_dict(),
            "code": version,
        },
        sort_keys=True,
    )
    return hashlib.sha256(text.encode()).hexdigest()


def _row_task(search: FrontierSearch, gait: str, Tc: float, Ds: Sequence[float]) -> list[dict[str, Any]]:
    """A row as JSON-ready dicts (what workers send back and the cache stores)."""
    return [p.to_dict() for p in search_row(search, gait, Tc, Ds)]


@dataclass(frozen=True)
class PointsEnvelope:
    """Every searched point of every gait, and what follows from them.

    ``robot``: the robot's name; ``reference_Tc``: the cycle time [s] at which the longest step is
    compared (the paper's 2 s, scaled by ``sqrt(k)`` for another robot).
    """

    grid: Grid
    limits: Limits
    settings: SearchSettings
    points: dict[str, list[PointResult]]
    robot: str = "heubr1"
    reference_Tc: float = REFERENCE_TC

    def feasible(self, gait: str) -> list[PointResult]:
        """The feasible points of a gait."""
        return [p for p in self.points[gait] if p.feasible]

    def max_D_at(self, gait: str, Tc: float | None = None) -> float | None:
        """Largest feasible D [m] at ``Tc`` [s] (default :attr:`reference_Tc`; None: none feasible there)."""
        Tc = self.reference_Tc if Tc is None else Tc
        ds = [p.D for p in self.feasible(gait) if abs(p.Tc - Tc) < 1e-9]
        return max(ds) if ds else None

    def max_speed(self, gait: str) -> PointResult | None:
        """The feasible point with the highest walking speed D / Tc (ties: the longer step)."""
        pts = self.feasible(gait)
        return max(pts, key=lambda p: (round(p.speed_mps, 12), p.D)) if pts else None

    def max_D(self, gait: str) -> float | None:
        """Largest feasible D at any Tc [m]."""
        pts = self.feasible(gait)
        return max(p.D for p in pts) if pts else None

    def binding_counts(self, gait: str) -> dict[str, int]:
        """How many infeasible points each limit binds (most first)."""
        out: dict[str, int] = {}
        for p in self.points[gait]:
            if not p.feasible:
                out[p.binding or "?"] = out.get(p.binding or "?", 0) + 1
        return dict(sorted(out.items(), key=lambda kv: (-kv[1], kv[0])))

    def verdict(self) -> dict[str, Any]:
        """Gait C against A and B: the step at the reference Tc and the top speed (None where undefined)."""
        out: dict[str, Any] = {}
        for s, other in PAPER_COMPARISON.pairs(self.points):
            dc, do = self.max_D_at(s), self.max_D_at(other)
            sc, so = self.max_speed(s), self.max_speed(other)
            out[f"{s}_vs_{other}"] = {
                "max_D_at_Tc2_m": {s: dc, other: do},
                "step_gain_m": None if dc is None or do is None else dc - do,
                "step_gain_pct": None if dc is None or not do else 100.0 * (dc / do - 1.0),
                "max_speed_mps": {s: sc.speed_mps if sc else None, other: so.speed_mps if so else None},
                "speed_gain_mps": None if sc is None or so is None else sc.speed_mps - so.speed_mps,
                "speed_gain_pct": None if sc is None or so is None else 100.0 * (sc.speed_mps / so.speed_mps - 1.0),
            }
        return out

    def to_dict(self) -> dict[str, Any]:
        """envelope.json as a dict (deterministic: no timings)."""
        gaits: dict[str, Any] = {}
        for g, pts in self.points.items():
            best = self.max_speed(g)
            gaits[g] = {
                "free_parameters": list(FREE_PARAMETERS[g]),
                "max_D_at_Tc2_m": self.max_D_at(g),
                "max_D_m": self.max_D(g),
                "max_speed_mps": best.speed_mps if best else None,
                "max_speed_point": {"D": best.D, "Tc": best.Tc} if best else None,
                "n_feasible": len(self.feasible(g)),
                "binding_counts": self.binding_counts(g),
                "points": [p.to_dict() for p in pts],
            }
        return {
            "robot": self.robot,
            "reference_Tc_s": self.reference_Tc,
            "limits": self.limits.to_dict(),
            "grid": {"D": list(self.grid.D), "Tc": list(self.grid.Tc), "gaits": list(self.grid.gaits)},
            "search": {
                **self.settings.to_dict(),
                "method": "per (gait, Tc) row, each D in turn: the frontier's point search (warm starts from the "
                "row's nearest feasible step, then scipy.optimize.differential_evolution on the free parameters at "
                "search_dt with tightened limits); the best candidates confirmed by run_case at confirm_dt against "
                "the limits as stated",
                "verdict_dt": self.settings.confirm_dt,
            },
            "gaits": gaits,
            "verdict": self.verdict(),
        }


def run_points(
    grid: Grid,
    search: FrontierSearch,
    options: RunOptions = RunOptions(),  # noqa: B008 - frozen, immutable
    reference_Tc: float = REFERENCE_TC,
) -> PointsEnvelope:
    """Search every row of ``grid`` (in parallel, cached per row); ``options.on_unit`` gets ``"row G TC"``.

    Raises:
        SchedulerUnavailable: the scheduler cannot be reached.
    """
    cache = UnitCache(options.cache_dir, search.robot_name)
    results: dict[tuple[str, float], list[dict[str, Any]]] = {}
    pending: dict[Any, tuple[str, float, Any]] = {}
    runner = UnitRunner(options.jobs, options.scheduler)
    try:
        for gait, tc in grid.rows:
            path = None
            if cache.dir is not None:
                path = cache.dir / f"row-{row_key(search, gait, tc, grid.D, cache.version)}.json"
                hit = cache.read(path, "points", POINT_RECORD, size=len(grid.D), limits=search.limits.fingerprint())
                if hit is not None:
                    problem = recheck_row(search.robot, gait, tc, list(grid.D), hit, search.limits, search.settings)
                    if problem is None:
                        results[(gait, tc)] = hit
                        continue
                    cache.reader.reject(path, problem)
            pending[runner.submit(_row_task, (search, gait, tc, grid.D))] = (gait, tc, path)
        while pending:
            fut, points = runner.next_done(list(pending))
            gait, tc, path = pending.pop(fut)
            results[(gait, tc)] = points
            cache.store(path, points, field="points")
            if options.on_unit is not None:
                options.on_unit(f"row {gait} {tc:g}")
    finally:
        runner.close()
    points = {
        g: sorted((PointResult.from_dict(g, d) for tc in grid.Tc for d in results[(g, tc)]), key=lambda p: (p.D, p.Tc))
        for g in grid.gaits
    }
    return PointsEnvelope(grid, search.limits, search.settings, points, search.robot_name, reference_Tc)
