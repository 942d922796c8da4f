"""The cheapest feasible cycle of a gait at each walking speed: cost of transport and peak knee torque.

At a speed ``v`` [m/s] the decision variables are the cycle time ``Tc`` [s] (the step ``D = v Tc`` [m]
inside the envelope's D range, ``Tc`` inside its cycle-time range) and the gait's free parameters
(:class:`~heubr_gait.envelope.space.SearchSpace`). Two objectives, under the envelope's limits (every joint
limit, the ZMP margin, friction):

- the least **cost of transport**, ``absolute_work_J / (m g D)`` over one cycle, driving joints only
  (:func:`heubr_gait.dynamics.energy.energy`, as report.json computes it);
- the least **peak knee torque**, ``max |tau|`` of both knees over the cycle [N m] (what sizes a knee actuator).

The search of one speed is :func:`heubr_gait.envelope.cost_search.search_speed` (differential evolution with
a penalty, a bounded polish, the 1 ms confirmation). :func:`cost_frontier` walks the speeds upwards, each
warm-started from its neighbour's optima; the first speed with no confirmed point ends the frontier (its
binding limit recorded; before the first point a few of the slowest speeds may be missed). :func:`cot_verdict`
compares the gaits speed by speed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from heubr_gait.envelope.cost_search import (
    QUICK_COST_SETTINGS,
    CostPoint,
    CostSettings,
    SpeedResult,
    search_speed,
)
from heubr_gait.envelope.space import SearchSettings, search_box
from heubr_gait.exceptions import InvalidParameter, TooMuchWork
from heubr_gait.gaits import PAPER_COMPARISON, check_gait
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.io.jsonio import FINITE
from heubr_gait.limits import Limits
from heubr_gait.robots import as_robot, robot

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

__all__ = [
    "D_RANGE_M",
    "MAX_EVALUATIONS",
    "MAX_SPEEDS",
    "QUICK_COST_SETTINGS",
    "SPEED_STEP_MPS",
    "TC_RANGE_S",
    "CostFrontier",
    "CostPoint",
    "CostSettings",
    "SpeedResult",
    "cost_frontier",
    "cost_task",
    "cot_verdict",
    "speed_bound_mps",
]

SPEED_STEP_MPS = 0.1
"""The step of the default speeds [m/s]: 0.1, 0.2, ... up to the top speed."""
D_RANGE_M = (0.05, 1.5)
"""The step lengths searched [m] (the envelope's D range; scaled by the leg ratio on another robot)."""
TC_RANGE_S = (0.6, 3.0)
"""The cycle times searched [s] (the envelope's default cycle-time range; scaled by the square root of the
leg ratio on another robot)."""
MAX_SPEEDS = 100
"""The most speeds one frontier takes."""
LEADING_MISSES = 2
"""Before a gait's first point, this many of the slowest speeds may have none without ending the frontier
(a gait may not walk the shortest steps the slowest speeds leave)."""
MAX_EVALUATIONS = 2_000_000
"""The most coarse evaluations one frontier may take in the worst case (every speed's most, as the
envelope bounds its sweep); more is refused before anything runs."""


@dataclass(frozen=True)
class CostFrontier:
    """The cost-of-transport frontier of one gait.

    Attributes:
        gait: ``"A"``, ``"B"`` or ``"C"``; robot: the robot's name.
        speeds: the speeds asked for [m/s], ascending.
        results: the search of each speed walked, in order (the last one may have no point: the end; up
            to :data:`LEADING_MISSES` slowest ones may have none before the first point).
        D_range_m, Tc_range_s: the step lengths [m] and cycle times [s] searched.
        settings: the search settings.
    """

    gait: str
    robot: str
    speeds: tuple[float, ...]
    results: tuple[SpeedResult, ...]
    D_range_m: tuple[float, float]
    Tc_range_s: tuple[float, float]
    settings: CostSettings

    @property
    def cot_frontier(self) -> tuple[CostPoint, ...]:
        """The least-cost-of-transport point of each speed that has one, by speed."""
        return tuple(r.cot_point for r in self.results if r.cot_point is not None)

    @property
    def knee_frontier(self) -> tuple[CostPoint, ...]:
        """The least-peak-knee-torque point of each speed that has one, by speed."""
        return tuple(r.knee_point for r in self.results if r.knee_point is not None)

    @property
    def end(self) -> SpeedResult | None:
        """The speed that ended the frontier (no confirmed point), or None (every speed asked has one)."""
        last = self.results[-1] if self.results else None
        return last if last is not None and last.cot_point is None else None

    @property
    def evaluations(self) -> int:
        """Coarse evaluations over every speed."""
        return sum(r.evaluations for r in self.results)

    def cot_at(self, speed_mps: float) -> float | None:
        """The least cost of transport at ``speed_mps``, or None (no point there)."""
        for p in self.cot_frontier:
            if math.isclose(p.speed_mps, speed_mps, rel_tol=0.0, abs_tol=1e-9):
                return p.cot
        return None

    def to_dict(self) -> dict[str, Any]:
        """One gait's part of envelope.json: ``cot_frontier``, ``knee_frontier``, where and why it ends."""
        end = self.end
        return {
            "cot_frontier": [p.to_dict() for p in self.cot_frontier],
            "knee_frontier": [p.to_dict() for p in self.knee_frontier],
            "cot_end": None if end is None else {"speed_mps": end.speed_mps, "binding": end.binding},
            "cot_search": {
                "gait": self.gait,
                "robot": self.robot,
                "speeds_mps": list(self.speeds),
                "D_range_m": list(self.D_range_m),
                "Tc_range_s": list(self.Tc_range_s),
                "evaluations": self.evaluations,
                "confirmations": sum(r.confirmations for r in self.results),
                "settings": self.settings.to_dict(),
                "speeds": [r.to_dict() for r in self.results],
            },
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> CostFrontier:
        """Inverse of :meth:`to_dict` (from its ``cot_search``)."""
        s = d["cot_search"]
        raw = dict(s["settings"])
        search = dict(raw.pop("search"))
        for key in ("H_range", "mu_range", "beta_range"):
            search[key] = tuple(search[key])
        return cls(
            s["gait"],
            s["robot"],
            tuple(s["speeds_mps"]),
            tuple(SpeedResult.from_dict(r) for r in s["speeds"]),
            (s["D_range_m"][0], s["D_range_m"][1]),
            (s["Tc_range_s"][0], s["Tc_range_s"][1]),
            CostSettings(search=SearchSettings(**search), **raw),
        )


def search_ranges(
    robot: Robot, settings: CostSettings
) -> tuple[tuple[float, float], tuple[float, float], CostSettings]:
    """The D range [m], the cycle-time range [s] and the settings (H range [m]) scaled to ``robot``'s leg.

    By :func:`heubr_gait.envelope.space.search_box`; HEUBR_1's are the unscaled ones.
    """
    box = search_box(robot, D_RANGE_M, TC_RANGE_S, settings.search)
    return (box.D[0], box.D[1]), (box.Tc[0], box.Tc[1]), dataclasses.replace(settings, search=box.settings)


def speed_bound_mps(D_range_m: tuple[float, float], Tc_range_s: tuple[float, float]) -> tuple[float, float]:
    """The least and greatest speeds [m/s] at which some step of ``D_range_m`` fits a cycle time of ``Tc_range_s``."""
    return D_range_m[0] / Tc_range_s[1], D_range_m[1] / Tc_range_s[0]


def _check_speed(field: str, v: object, bounds: tuple[float, float]) -> float:
    lo, hi = bounds
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and lo <= v <= hi
    if not ok:
        bound = f"a speed must be a number in [{lo:.4g}, {hi:.4g}] m/s (the step range over the cycle-time range)"
        raise InvalidParameter(field, v, bound, fix="give positive speeds within it")
    return float(v)  # type: ignore[arg-type]


def frontier_speeds(
    speeds: Sequence[float] | None, top_speed_mps: float | None, bounds: tuple[float, float]
) -> tuple[float, ...]:
    """The speeds to walk [m/s], ascending.

    ``speeds`` checked, or 0.1, 0.2, ... up to ``top_speed_mps`` (default: the greatest speed of ``bounds``).
    """
    if speeds is None:
        top = bounds[1] if top_speed_mps is None else _check_speed("top_speed_mps", top_speed_mps, bounds)
        n = math.floor(top / SPEED_STEP_MPS + 1e-9)
        speeds = [round(k * SPEED_STEP_MPS, 10) for k in range(1, n + 1) if k * SPEED_STEP_MPS >= bounds[0]]
    elif isinstance(speeds, (str, bytes)) or not isinstance(speeds, Sequence):
        raise InvalidParameter("speeds", speeds, "must be a list of speeds [m/s]")
    out = sorted({_check_speed("speeds", v, bounds) for v in speeds})
    if not out:
        raise InvalidParameter("speeds", list(speeds), "must hold at least one speed [m/s]")
    if len(out) > MAX_SPEEDS:
        raise TooMuchWork("speeds", len(out), f"at most {MAX_SPEEDS} speeds", fix="give fewer speeds")
    return tuple(out)


def cost_frontier(
    gait: str,
    robot: Robot | None = None,
    limits: Limits | None = None,
    speeds: Sequence[float] | None = None,
    top_speed_mps: float | None = None,
    settings: CostSettings | None = None,
    warm: Sequence[GaitParameters] = (),
    progress: Callable[[str], None] | None = None,
) -> CostFrontier:
    """The least cost of transport and the least peak knee torque of ``gait`` at each speed (module docstring).

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        robot: the :class:`~heubr_gait.robots.Robot` (HEUBR_1 if None).
        limits: the limits (None: the robot's URDF limits, as the envelope).
        speeds: the speeds [m/s]; None: every :data:`SPEED_STEP_MPS` up to ``top_speed_mps``.
        top_speed_mps: the greatest default speed [m/s] (None: the greatest the D and Tc ranges allow).
        settings: the search's, as for HEUBR_1 (None: :class:`CostSettings`' defaults); their H range, the
            D range and the Tc range are scaled here to the robot's leg (:func:`search_ranges`), so settings
            already scaled by :func:`~heubr_gait.envelope.space.search_box` must not be passed.
        warm: cycles to start the first speed from (e.g. frontier points).
        progress: called with one line of text per speed, or None.

    Raises:
        InvalidParameter: an unknown gait, a speed outside the ranges' bounds, a robot that is not a Robot.
        TooMuchWork: more than :data:`MAX_SPEEDS` speeds, or a worst case above :data:`MAX_EVALUATIONS`.
    """
    gait = check_gait(gait)
    robot = as_robot(robot)
    if settings is not None and not isinstance(settings, CostSettings):
        raise InvalidParameter("settings", settings, "must be a CostSettings")
    D_range, Tc_range, cs = search_ranges(robot, settings or CostSettings())
    walk = frontier_speeds(speeds, top_speed_mps, speed_bound_mps(D_range, Tc_range))
    if limits is not None and not isinstance(limits, Limits):
        raise InvalidParameter("limits", limits, "must be a Limits (heubr_gait.limits)")
    limits = limits if limits is not None else robot.limits
    worst = len(walk) * cs.max_evaluations
    if worst > MAX_EVALUATIONS:
        raise TooMuchWork("settings", f"{worst} evaluations at worst", f"at most {MAX_EVALUATIONS}",
                          fix="give fewer speeds or a smaller population or fewer generations")  # fmt: skip
    start = list(warm)
    for k, p in enumerate(start):
        if not isinstance(p, GaitParameters):
            raise InvalidParameter(f"warm[{k}]", p, "must be a GaitParameters")
    results = _walk(gait, walk, limits, cs, robot, (D_range, Tc_range), start, progress)
    if cs.repair_generations > 0:
        results = _repaired(gait, results, limits, cs, robot, (D_range, Tc_range), progress)
    return CostFrontier(gait, robot.name, walk, tuple(results), D_range, Tc_range, cs)


def _walk(
    gait: str,
    walk: tuple[float, ...],
    limits: Limits,
    cs: CostSettings,
    robot: Robot,
    ranges: tuple[tuple[float, float], tuple[float, float]],
    start: list[GaitParameters],
    progress: Callable[[str], None] | None,
) -> list[SpeedResult]:
    """The speeds upwards, each from the previous one's optima; a miss after a point ends the walk.

    A speed where nothing is confirmed is searched once more (:meth:`CostSettings.retry`). Before the
    first point, up to :data:`LEADING_MISSES` of the slowest speeds may be missed (recorded) first.
    """
    results: list[SpeedResult] = []
    for v in walk:
        r = search_speed(robot, gait, v, _tc_range(v, *ranges), limits, cs, start)
        if r.cot_point is None and r.binding != "D range" and cs.retry_factor > 0:
            again = search_speed(robot, gait, v, _tc_range(v, *ranges), limits, cs.retry(), start)
            r = dataclasses.replace(again, evaluations=r.evaluations + again.evaluations,
                                    confirmations=r.confirmations + again.confirmations)  # fmt: skip
        results.append(r)
        _report(progress, gait, r)
        if r.cot_point is None or r.knee_point is None:
            if any(x.cot_point is not None for x in results) or len(results) > LEADING_MISSES:
                break
            continue
        start = [r.cot_point.params, r.knee_point.params]
    return results


def _tc_range(v: float, D_range: tuple[float, float], Tc_range: tuple[float, float]) -> tuple[float, float]:
    """The cycle times [s] at speed ``v`` [m/s] whose step ``v Tc`` is in ``D_range``."""
    return max(Tc_range[0], D_range[0] / v), min(Tc_range[1], D_range[1] / v)


def _report(progress: Callable[[str], None] | None, gait: str, r: SpeedResult, what: str = "") -> None:
    if progress is not None:
        found = f"CoT {r.cot_point.cot:.4f}" if r.cot_point else f"no point ({r.binding})"
        progress(f"gait {gait} at {r.speed_mps:g} m/s{what}: {found}")


def _repaired(
    gait: str,
    results: list[SpeedResult],
    limits: Limits,
    cs: CostSettings,
    robot: Robot,
    ranges: tuple[tuple[float, float], tuple[float, float]],
    progress: Callable[[str], None] | None,
) -> list[SpeedResult]:
    """The repair pass: each speed with a point, from the second fastest down, searched again.

    From the faster neighbour's optima and its own; the better point of each metric is kept (:func:`merged`).
    """
    out = list(results)
    found = [k for k, r in enumerate(out) if r.cot_point is not None and r.knee_point is not None]
    for k in reversed(found[:-1]):
        up, own = out[k + 1], out[k]
        assert up.cot_point and up.knee_point and own.cot_point and own.knee_point
        warm = [up.cot_point.params, up.knee_point.params, own.cot_point.params, own.knee_point.params]
        v = own.speed_mps
        again = search_speed(robot, gait, v, _tc_range(v, *ranges), limits, cs.repair(), warm)
        out[k] = merged(own, again)
        _report(progress, gait, out[k], " (repair)")
    return out


def merged(a: SpeedResult, b: SpeedResult) -> SpeedResult:
    """Two searches of one speed as one: the better confirmed point of each metric, the work summed."""
    cots = [p for p in (a.cot_point, b.cot_point) if p is not None]
    knees = [p for p in (a.knee_point, b.knee_point) if p is not None]
    cot = min(cots, key=lambda p: p.cot) if cots else None
    knee = min(knees, key=lambda p: p.peak_knee_torque_nm) if knees else None
    binding = None if cot is not None else b.binding
    work = (a.evaluations + b.evaluations, a.confirmations + b.confirmations)
    return SpeedResult(a.speed_mps, cot, knee, binding, *work)


def _pct(c: float | None, ref: float | None) -> float | None:
    return None if c is None or ref is None else 100.0 * (c - ref) / ref


def cot_verdict(frontiers: Mapping[str, CostFrontier] | Sequence[CostFrontier]) -> dict[str, Any]:
    """The verdict's ``"cot"``: per speed each gait's least cost of transport, the cheapest, C against A and B.

    C against X in % is ``100 (C - X) / X`` (negative: C is cheaper; None where a gait has no point).
    """
    if isinstance(frontiers, Mapping):
        by_gait = {check_gait(g): f for g, f in frontiers.items()}
    else:
        by_gait = {check_gait(f.gait): f for f in frontiers}
    for g, f in by_gait.items():
        if not isinstance(f, CostFrontier):
            raise InvalidParameter(f"frontiers[{g}]", f, "must be a CostFrontier")
    speeds = sorted({round(p.speed_mps, 9) for f in by_gait.values() for p in f.cot_frontier})
    rows: list[dict[str, Any]] = []
    s = PAPER_COMPARISON.subject  # the paper's comparison: C against A and B (whichever were searched)
    versus = {f"{s}_vs_{ref}_pct": ref for ref in PAPER_COMPARISON.references}
    cheapest_at: dict[str, list[float]] = {g: [] for g in sorted(by_gait)}
    for v in speeds:
        cots = {g: by_gait[g].cot_at(v) for g in sorted(by_gait)}
        have = {g: c for g, c in cots.items() if c is not None}
        cheapest = min(have, key=lambda g: (have[g], g))
        cheapest_at[cheapest].append(v)
        row: dict[str, Any] = {"speed_mps": v, "cot": cots, "cheapest": cheapest}
        for key, ref in versus.items():
            row[key] = _pct(cots.get(s), cots.get(ref))
        rows.append(row)
    return {
        "definition": "cost of transport = absolute work of the driving joints over one cycle / (m g D); "
        f"{s}_vs_X_pct = 100 ({s} - X) / X, negative: {s} is cheaper",
        "speeds_mps": speeds,
        "per_speed": rows,
        "cheapest_at": cheapest_at,
        **{key: [r[key] for r in rows] for key in versus},
        f"{s}_cheapest_anywhere": bool(cheapest_at.get(s)),
    }


COST_RECORD: dict[str, Any] = {
    "cot_frontier": [{str: object}],
    "knee_frontier": [{str: object}],
    "cot_end": (None, {str: object}),
    "cot_search": {
        "gait": str,
        "robot": str,
        "speeds_mps": [FINITE],
        "D_range_m": [FINITE],
        "Tc_range_s": [FINITE],
        "settings": {str: object},
        "speeds": [{str: object}],
    },
}
"""What a cached cost-of-transport frontier (:meth:`CostFrontier.to_dict`) must hold to be read back."""


def top_speed_of(entries: Sequence[Mapping[str, Any]]) -> float | None:
    """The greatest ``max_D_m / Tc`` [m/s] of a frontier's entries (their ``to_dict`` records), None if none holds."""
    speeds = [e["max_D_m"] / e["Tc"] for e in entries if e.get("max_D_m") is not None]
    return max(speeds) if speeds else None


def cost_task(
    robot_name: str, gait: str, entries: Sequence[Mapping[str, Any]], limits: Limits, settings: CostSettings
) -> list[dict[str, Any]]:
    """The sweep's cost unit: ``gait``'s cost frontier up to the top speed of its frontier ``entries``.

    Returns one record (:meth:`CostFrontier.to_dict`) in a list (the unit cache's form); an empty list
    when the frontier has no feasible entry (no speed to search).
    """
    top = top_speed_of(entries)
    if top is None or top < SPEED_STEP_MPS:
        return []
    return [cost_frontier(gait, robot(robot_name), limits, None, top, settings).to_dict()]


def cost_from_record(record: Mapping[str, Any]) -> CostFrontier | None:
    """A cached cost unit's record read back, or None if it does not make a :class:`CostFrontier`."""
    try:
        return CostFrontier.from_dict(record)
    except (KeyError, TypeError, ValueError, IndexError, InvalidParameter):
        return None
