"""The grid sweep of issue 6: a verdict at every (gait, D, Tc) of a fixed grid.

Kept for ``scripts/envelope.py --D VALUES`` (the verdict at given step lengths) and for
``compare_robots``' quick envelope (:mod:`heubr_gait.analysis.robot_comparison`). The frontier
(:mod:`heubr_gait.envelope.frontier`) is what the envelope reports by default: a grid caps the
answer at its top value. Search at one point: multi-start local search (gait defaults, the
previous D's best, a scrambled-Sobol sample; Nelder-Mead from the best starts), the best
candidates confirmed at 1 ms by ``run_case``; rows ``(gait, Tc)`` in parallel, cached; one repair
pass re-searches infeasible points from their feasible grid neighbours.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from heubr_gait.analysis.limits import Limits
from heubr_gait.envelope.evaluation import Evaluation, evaluate
from heubr_gait.envelope.point import PointResult, _distinct, point_seed
from heubr_gait.envelope.space import FREE_PARAMETERS, REFERENCE_TC, SearchSettings, SearchSpace, tightened
from heubr_gait.envelope.sweep import POINT_RECORD, CacheReader, SchedulerUnavailable, code_version, robot_fingerprint
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.io.jsonio import dumps_strict
from heubr_gait.planning.gait_params import check_gait


def search_point(
    gait: str,
    D: float,
    Tc: float,
    limits: Limits,
    settings: SearchSettings = SearchSettings(),  # noqa: B008 - frozen, immutable
    warm: Sequence[Sequence[float]] = (),
    robot: Any = None,
) -> PointResult:
    """Search the gait's free parameters at ``(D, Tc)`` and confirm the best at ``confirm_dt``.

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        D: step length [m]; Tc: cycle time [s].
        limits: the limits every gait must respect.
        settings: search effort and safety factors.
        warm: box points to start from as well (e.g. the neighbour's best).
        robot: the :class:`~heubr_gait.robots.Robot` (HEUBR_1 if None).
    """
    from heubr_gait.robots import robot as robot_named

    robot = robot or robot_named()
    space = SearchSpace(gait, D, Tc, settings, robot)
    strict = tightened(limits, settings.safety, settings.margin_safety_m)
    seen: dict[bytes, tuple[np.ndarray, Evaluation]] = {}

    def coarse(u: np.ndarray) -> float:
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        key = np.round(u, 12).tobytes()
        if key not in seen:
            seen[key] = (u, evaluate(gait, space.params(u), strict, settings.search_dt, robot, settings.force_split))
        return seen[key][1].merit

    starts = [np.asarray(w, float) for w in warm if len(w) == space.dim] + [space.default_point()]
    if settings.n_sobol:
        sobol = qmc.Sobol(space.dim, scramble=True, seed=point_seed(gait, D, Tc, settings.seed))
        starts += list(sobol.random(settings.n_sobol))
    ranked = sorted(starts, key=coarse)
    for u0 in ranked[: settings.n_refine]:
        if settings.local_method == "Powell":
            options: dict[str, Any] = {"maxfev": settings.maxfev, "xtol": 1e-3, "ftol": 1e-4}
        else:
            options = {"maxfev": settings.maxfev, "xatol": 1e-3, "fatol": 1e-4, "initial_simplex": _simplex(u0)}
        minimize(coarse, u0, method=settings.local_method, bounds=[(0.0, 1.0)] * space.dim, options=options)
    candidates = sorted(seen.values(), key=lambda item: item[1].merit)
    n_coarse = len(seen)
    planned = [c for c in candidates if c[1].check is not None]
    if not planned:
        best_u, best = candidates[0]
        return PointResult(
            gait,
            space.D,
            space.Tc,
            False,
            space.params(best_u),
            math.nan,
            best.binding,
            {},
            math.nan,
            n_coarse,
            0,
            tuple(map(float, best_u)),
            best.detail,
        )
    first: tuple[np.ndarray, Evaluation] | None = None
    n_confirm = 0
    for u, _ in _distinct(planned, settings.n_confirm):
        n_confirm += 1
        ev = evaluate(gait, space.params(u), limits, settings.confirm_dt, robot, settings.force_split)
        first = first or (u, ev)
        if ev.check is not None and ev.check.feasible:
            return _result(gait, space, u, ev, True, n_coarse, n_confirm)
    assert first is not None
    return _result(gait, space, first[0], first[1], False, n_coarse, n_confirm)


def _result(
    gait: str, space: SearchSpace, u: np.ndarray, ev: Evaluation, feasible: bool, n: int, n_confirm: int
) -> PointResult:
    check = ev.check
    usage = dict(check.worst(4)) if check is not None else {}
    return PointResult(
        gait,
        space.D,
        space.Tc,
        feasible,
        space.params(u),
        check.peak_load if check is not None else math.nan,
        None if feasible else ev.binding,
        usage,
        check.min_zmp_margin_m if check is not None else math.nan,
        n,
        n_confirm,
        tuple(map(float, u)),
        ev.detail,
    )


def _simplex(u0: np.ndarray, step: float = 0.08) -> np.ndarray:
    """A Nelder-Mead start simplex around ``u0`` that stays in the unit box."""
    n = len(u0)
    simplex = np.tile(u0, (n + 1, 1))
    for i in range(n):
        simplex[i + 1, i] = u0[i] + step if u0[i] + step <= 1.0 else u0[i] - step
    return simplex


def sweep_row(
    gait: str,
    Tc: float,
    Ds: Sequence[float],
    limits: Limits,
    settings: SearchSettings = SearchSettings(),  # noqa: B008
    on_point: Callable[[PointResult], None] | None = None,
    robot_name: str = "heubr1",
) -> list[PointResult]:
    """Every ``D`` of one ``(gait, Tc)`` row, in order, each warm-started from the previous one's best.

    A row is the unit of parallel work and of caching: its results depend on
    its inputs only, so any scheduler gives the same numbers. ``robot_name``: the
    robot (:func:`heubr_gait.robots.robot`), built here, in the worker, from its name.
    """
    from heubr_gait.robots import robot as robot_named

    robot = robot_named(robot_name)
    out: list[PointResult] = []
    for D in Ds:
        warm = [out[-1].u] if out and out[-1].u is not None and out[-1].params is not None else []
        point = search_point(gait, D, Tc, limits, settings, warm=warm, robot=robot)
        out.append(point)
        if on_point is not None:
            on_point(point)
    return out


# ---------------------------------------------------------------- the sweep
DEFAULT_D: tuple[float, ...] = tuple(round(0.2 + 0.05 * i, 10) for i in range(13))
"""Default step lengths [m]: 0.20, 0.25, ..., 0.80."""
DEFAULT_TC: tuple[float, ...] = (0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
"""Default cycle times [s]."""
QUICK_D: tuple[float, ...] = (0.2, 0.4, 0.6, 0.8)
QUICK_TC: tuple[float, ...] = (1.0, 2.0, 3.0)


def _robot_title(name: str) -> str:
    from heubr_gait.robots import robot

    return robot(name).title


@dataclass(frozen=True)
class Grid:
    """The sweep's grid: step lengths ``D`` [m] and cycle times ``Tc`` [s], validated."""

    D: tuple[float, ...]
    Tc: tuple[float, ...]
    gaits: tuple[str, ...] = ("A", "B", "C")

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
            raise InvalidParameter("gaits", [], "at least one of ['A', 'B', 'C']")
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


def row_key(
    gait: str,
    Tc: float,
    Ds: Sequence[float],
    limits: Limits,
    settings: SearchSettings,
    version: str,
    robot_name: str = "heubr1",
) -> str:
    """Cache key of one row: a hash of every input (the robot's name and URDF too) and of the code version."""
    import hashlib
    import json

    text = json.dumps(
        {
            "robot": robot_fingerprint(robot_name),
            "gait": gait,
            "Tc": Tc,
            "D": list(Ds),
            "limits": limits.fingerprint(),
            "settings": settings.to_dict(),
            "code": version,
        },
        sort_keys=True,
    )
    return hashlib.sha256(text.encode()).hexdigest()


def _row_task(
    gait: str, Tc: float, Ds: Sequence[float], limits: Limits, settings: SearchSettings, robot_name: str = "heubr1"
) -> list[dict]:
    """A row as JSON-ready dicts (what workers send back and the cache stores); the robot travels by name."""
    return [p.to_dict() for p in sweep_row(gait, Tc, Ds, limits, settings, robot_name=robot_name)]


@dataclass(frozen=True)
class Envelope:
    """Results of a sweep: every point of every gait, and what follows from them.

    ``robot``: the robot's name; ``reference_Tc``: the cycle time [s] at which the longest
    step is compared (the paper's 2 s, scaled by ``sqrt(k)`` for another robot).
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
        """Largest feasible D [m] at cycle time ``Tc`` (default :attr:`reference_Tc`; None: none feasible,
        or Tc not in the grid)."""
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
        """How many infeasible points each limit binds."""
        out: dict[str, int] = {}
        for p in self.points[gait]:
            if not p.feasible:
                key = p.binding or "?"
                out[key] = out.get(key, 0) + 1
        return dict(sorted(out.items(), key=lambda kv: (-kv[1], kv[0])))

    def verdict(self) -> dict[str, Any]:
        """Gait C against A and B: step at Tc = 2 s and top speed, as numbers (None where undefined)."""
        out: dict[str, Any] = {}
        for other in ("A", "B"):
            if "C" not in self.points or other not in self.points:
                continue
            dc, do = self.max_D_at("C"), self.max_D_at(other)
            sc, so = self.max_speed("C"), self.max_speed(other)
            out[f"C_vs_{other}"] = {
                "max_D_at_Tc2_m": {"C": dc, other: do},
                "step_gain_m": None if dc is None or do is None else dc - do,
                "step_gain_pct": None if dc is None or not do else 100.0 * (dc / do - 1.0),
                "max_speed_mps": {"C": sc.speed_mps if sc else None, other: so.speed_mps if so else None},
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
                "method": "multi-start local search: gait defaults, the neighbour's best (warm start) and a "
                "scrambled Sobol sample ranked by a merit at search_dt with tightened limits; Nelder-Mead "
                "(scipy.optimize.minimize) refines the best; candidates confirmed by run_case at confirm_dt; "
                "one repair pass re-searches infeasible points from their feasible grid neighbours",
                "verdict_dt": self.settings.confirm_dt,
            },
            "gaits": gaits,
            "verdict": self.verdict(),
        }


def run_envelope(
    grid: Grid,
    limits: Limits,
    settings: SearchSettings = SearchSettings(),  # noqa: B008
    jobs: int | None = None,
    scheduler: str | None = None,
    cache_dir: Any = None,
    on_row: Callable[[int], None] | None = None,
    robot_name: str = "heubr1",
    reference_Tc: float = REFERENCE_TC,
) -> Envelope:
    """Sweep every row of ``grid``, in parallel, with a per-row cache.

    Args:
        grid: the points.
        limits: the limits every gait must respect.
        settings: search effort.
        jobs: local worker processes (default: the machine's cores); 1 runs in this process.
        scheduler: address of a Dask distributed scheduler; if given the rows run there.
        cache_dir: folder of the per-row cache (None: no cache).
        on_row: called with the number of points of each finished row (progress).
        robot_name: the robot (:func:`heubr_gait.robots.robot`); workers get the name and build it.
        reference_Tc: cycle time [s] of the longest-step comparison (:attr:`Envelope.reference_Tc`).

    Raises:
        SchedulerUnavailable: the scheduler cannot be reached.
    """
    import os
    from pathlib import Path

    from heubr_gait.io.files import write_atomic

    version = code_version()
    rows = grid.rows
    results: dict[tuple[str, float], list[dict]] = {}
    cache = Path(cache_dir) if cache_dir is not None else None
    todo = []
    reader = CacheReader()
    for gait, tc in rows:
        key = row_key(gait, tc, grid.D, limits, settings, version, robot_name)
        path = cache / f"row-{key}.json" if cache else None
        hit = reader.read(path, "points", POINT_RECORD, size=len(grid.D)) if path is not None else None
        if hit is not None:
            results[(gait, tc)] = hit
            if on_row:
                on_row(len(grid.D))
            continue
        todo.append((gait, tc, path))

    def store(gait: str, tc: float, path: Any, points: list[dict]) -> None:
        results[(gait, tc)] = points
        if path is not None:
            write_atomic(path, dumps_strict({"gait": gait, "Tc": tc, "points": points}) + "\n")
        if on_row:
            on_row(len(points))

    if todo and scheduler is not None:
        _run_dask(scheduler, todo, grid, limits, settings, store, robot_name)
    elif todo:
        n_jobs = jobs or os.cpu_count() or 1
        if n_jobs == 1 or len(todo) == 1:
            for gait, tc, path in todo:
                store(gait, tc, path, _row_task(gait, tc, grid.D, limits, settings, robot_name))
        else:
            from concurrent.futures import ProcessPoolExecutor, as_completed

            with ProcessPoolExecutor(max_workers=min(n_jobs, len(todo))) as pool:
                futures = {
                    pool.submit(_row_task, g, tc, grid.D, limits, settings, robot_name): (g, tc, p) for g, tc, p in todo
                }
                for fut in as_completed(futures):
                    g, tc, p = futures[fut]
                    store(g, tc, p, fut.result())
    points = {
        g: sorted((PointResult.from_dict(g, d) for tc in grid.Tc for d in results[(g, tc)]), key=lambda p: (p.D, p.Tc))
        for g in grid.gaits
    }
    points = repair_holes(
        points, grid, limits, settings, version, jobs=jobs, cache_dir=cache, robot_name=robot_name, reader=reader
    )
    return Envelope(grid, limits, settings, points, robot_name, reference_Tc)


def _grid_neighbours(grid: Grid, D: float, Tc: float) -> list[tuple[float, float]]:
    """The grid points next to ``(D, Tc)`` along D and along Tc."""
    iD = min(range(len(grid.D)), key=lambda i: abs(grid.D[i] - D))
    iT = min(range(len(grid.Tc)), key=lambda i: abs(grid.Tc[i] - Tc))
    out = []
    for dj, dk in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        j, k = iD + dj, iT + dk
        if 0 <= j < len(grid.D) and 0 <= k < len(grid.Tc):
            out.append((grid.D[j], grid.Tc[k]))
    return out


def _repair_task(
    gait: str,
    D: float,
    Tc: float,
    warm: list[list[float]],
    limits: Limits,
    settings: SearchSettings,
    robot_name: str = "heubr1",
) -> dict[str, Any]:
    from heubr_gait.robots import robot

    return search_point(gait, D, Tc, limits, settings, warm=warm, robot=robot(robot_name)).to_dict()


def repair_holes(
    points: dict[str, list[PointResult]],
    grid: Grid,
    limits: Limits,
    settings: SearchSettings,
    version: str,
    jobs: int | None = None,
    cache_dir: Any = None,
    robot_name: str = "heubr1",
    reader: CacheReader | None = None,
) -> dict[str, list[PointResult]]:
    """One second pass over the infeasible points that have a feasible neighbour on the grid.

    ``reader``: the run's cache reader (it warns once per run about damaged entries).

    The row sweep warm-starts only along D; a point can be missed although its
    neighbour in Tc (or the next D) is feasible with parameters that would do.
    Each such point is searched again with every feasible neighbour's parameters
    as extra starts (same search, same 1 ms confirmation); a point that becomes
    feasible replaces the first verdict, the others keep it. Deterministic (its
    inputs are the rows' results), so local and Dask sweeps stay identical; it
    runs on the local cores and is cached in ``cache_dir`` like the rows.
    """
    import hashlib
    import json
    import os
    from pathlib import Path

    from heubr_gait.io.files import write_atomic

    tasks: list[tuple[str, float, float, list[list[float]]]] = []
    for g, pts in points.items():
        by = {(round(p.D, 9), round(p.Tc, 9)): p for p in pts}
        for p in pts:
            if p.feasible:
                continue
            warm = []
            for nD, nT in _grid_neighbours(grid, p.D, p.Tc):
                n = by.get((round(nD, 9), round(nT, 9)))
                if n is not None and n.feasible and n.u is not None:
                    warm.append(list(n.u))
            if warm:
                tasks.append((g, p.D, p.Tc, warm))
    if not tasks:
        return points
    key = hashlib.sha256(
        json.dumps(
            {
                "tasks": tasks,
                "limits": limits.fingerprint(),
                "settings": settings.to_dict(),
                "code": version,
                "robot": robot_fingerprint(robot_name),
            },
            sort_keys=True,
        ).encode()
    ).hexdigest()
    path = Path(cache_dir) / f"repair-{key}.json" if cache_dir is not None else None
    repaired: list[dict[str, Any]] | None = None
    if path is not None:
        repaired = (reader or CacheReader()).read(path, "points", POINT_RECORD, size=len(tasks))
    if repaired is None:
        n_jobs = jobs or os.cpu_count() or 1
        if n_jobs == 1:
            repaired = [_repair_task(g, D, Tc, w, limits, settings, robot_name) for g, D, Tc, w in tasks]
        else:
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(max_workers=min(n_jobs, len(tasks))) as pool:
                futures = [
                    pool.submit(_repair_task, g, D, Tc, w, limits, settings, robot_name) for g, D, Tc, w in tasks
                ]
                repaired = [f.result() for f in futures]
        if path is not None:
            write_atomic(path, dumps_strict({"points": repaired}) + "\n")
    out = {g: list(pts) for g, pts in points.items()}
    for (g, D, Tc, _), record in zip(tasks, repaired, strict=True):
        if not record["feasible"]:
            continue
        index = next(i for i, p in enumerate(out[g]) if abs(p.D - D) < 1e-9 and abs(p.Tc - Tc) < 1e-9)
        out[g][index] = PointResult.from_dict(g, record)
    return out


def _run_dask(
    address: str,
    todo: list,
    grid: Grid,
    limits: Limits,
    settings: SearchSettings,
    store: Callable,
    robot_name: str = "heubr1",
) -> None:
    from distributed import Client, as_completed

    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as e:
        raise SchedulerUnavailable(f"cannot connect to the Dask scheduler at {address!r} ({e})") from e
    try:
        futures = {
            client.submit(
                _row_task, g, tc, grid.D, limits, settings, robot_name, pure=False, key=f"envelope-row-{g}-{tc}-{i}"
            ): (
                g,
                tc,
                p,
            )
            for i, (g, tc, p) in enumerate(todo)
        }
        for fut in as_completed(list(futures)):
            g, tc, p = futures[fut]
            store(g, tc, p, fut.result())
    finally:
        client.close()
