"""What an actively driven toe buys each robot of the family, under its own limits (``scripts/compare_robots.py``).

For every robot (:func:`heubr_gait.robots.robot_names`), three parts, each computed on its own:

- **cases**: the paper's four cases for it, compare-gaits' (:func:`heubr_gait.studies.robot_sets.robot_paper_cases`)
  through the comparison's code path (:func:`heubr_gait.analysis.comparison.run_case` and
  :func:`heubr_gait.studies.case_records.case_record`), so every number is the one
  ``compare_gaits --robot NAME`` reports: peak knee torque [N m] and peak ankle angle [rad] over both legs,
  the cost of transport, stability and the least ZMP margin [m];
- **frontier**: per gait the step and speed frontier (:func:`heubr_gait.envelope.run_frontier`, no
  sensitivity, no restarts) under its URDF's limits, its cycle times, H range and bracket scaled by its leg
  (:func:`heubr_gait.envelope.search_box`): longest step [m], top speed [m/s], every entry confirmed at 1 ms;
- **cot**: per gait the cost-of-transport frontier (:func:`heubr_gait.envelope.cost.cost_frontier`) at a few
  Froude-scaled speeds (HEUBR_1's times ``sqrt(k)``): the least cost over them, and the cost at the common
  speed (the paper's cases' 0.25 m/s, scaled).

The units (one robot's cases; one (robot, gait) frontier; one (robot, gait) CoT frontier) run on a process
pool; a unit that fails is recorded as that robot's failure (what failed and why) and the others go on.
:func:`compare_robots` returns the JSON-ready summary (:mod:`heubr_gait.studies.robot_comparison_summary`);
the writers are in :mod:`heubr_gait.reports.robots`.
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from heubr_gait.analysis.comparison import run_case
from heubr_gait.envelope import FrontierPlan, RunOptions, run_frontier
from heubr_gait.envelope.cost import COST_RECORD, cost_from_record, cost_frontier
from heubr_gait.envelope.units import UnitCache
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import PAPER_COMPARISON
from heubr_gait.gaits import gait as gait_named
from heubr_gait.io.files import InsidePath
from heubr_gait.robots import robot
from heubr_gait.studies.case_records import case_record
from heubr_gait.studies.robot_comparison_settings import (
    DEFAULT_JOBS,
    ComparisonSettings,
    cot_speeds,
    envelope_plan,
    pct,
)
from heubr_gait.studies.robot_comparison_summary import robot_entry
from heubr_gait.studies.robot_sets import robot_paper_cases


def _case_summary(record: dict[str, Any]) -> dict[str, Any]:
    """The few numbers of one ``report.json`` case record this comparison shows."""
    peaks = record["peak_abs"]
    return {
        "name": record["name"],
        "role": record["role"],
        "gait": record["gait"],
        "D_m": record["params"]["D"],
        "Tc_s": record["params"]["Tc"],
        "stable": record["stable"],
        "min_zmp_margin_m": record["min_zmp_margin_m"],
        "peak_knee_torque_nm": max(peaks["torque"]["left_knee_joint"], peaks["torque"]["right_knee_joint"]),
        "peak_ankle_angle_rad": max(peaks["angle"]["left_ankle_joint"], peaks["angle"]["right_ankle_joint"]),
        "cost_of_transport": record["energy"]["cost_of_transport"],
        "absolute_work_J": record["energy"]["absolute_work_J"],
        "limit_violations": len(record["limit_violations"]),
    }


def robot_cases(name: str, settings: ComparisonSettings) -> dict[str, Any]:
    """The paper cases of one robot (compare-gaits'), through ``run_case`` and ``case_record`` (report.json's)."""
    r = robot(name)
    cases = []
    for case in robot_paper_cases(r, {"dt": settings.dt})[0]:  # compare-gaits' cases
        result = run_case(case, dt=settings.dt, friction=settings.friction, robot=r, force_split=settings.force_split)
        cases.append(_case_summary(case_record(result)))
    by = {c["role"]: c for c in cases}  # by the paper's case each stands for (their names give their own steps)
    # the paper's comparison: C's D = 0.5 m case against A's and B's (the gaits' default presets)
    s = gait_named(PAPER_COMPARISON.subject).default_preset
    references = [gait_named(g).default_preset for g in PAPER_COMPARISON.references]
    c = by[s]
    versus = {
        other: {
            "knee_torque_pct": pct(c["peak_knee_torque_nm"], by[other]["peak_knee_torque_nm"]),
            "ankle_angle_pct": pct(c["peak_ankle_angle_rad"], by[other]["peak_ankle_angle_rad"]),
            "cost_of_transport_pct": pct(c["cost_of_transport"], by[other]["cost_of_transport"]),
        }
        for other in references
    }
    return {"cases": cases, f"{s}_vs": versus}


# ---------------------------------------------------------------- the units of work (run in the workers)
def frontier_unit(
    name: str, gait: str, settings: ComparisonSettings, cache_dir: Path | InsidePath | None
) -> list[dict[str, Any]]:
    """One (robot, gait) frontier: its entries (``FrontierEntry.to_dict``), cached as the envelope caches it."""
    plan, search = envelope_plan(name, settings)
    one = FrontierPlan(plan.Tc, (gait,), (), reference_Tc=plan.reference_Tc)
    env = run_frontier(one, search, RunOptions(jobs=1, cache_dir=cache_dir))
    return [e.to_dict() for e in env.gaits[gait].entries]


def cot_unit(name: str, gait: str, settings: ComparisonSettings, cache_dir: Path | InsidePath | None) -> dict[str, Any]:
    """One (robot, gait) CoT frontier at the robot's Froude-scaled speeds (``CostFrontier.to_dict``).

    Cached in ``cache_dir/cot-<sha256>.json`` as the envelope caches its units (read as untrusted input).
    """
    r = robot(name)
    speeds, _ = cot_speeds(name, settings)
    limits = r.limits.replace(friction=settings.friction)
    cs = dataclasses.replace(
        settings.cot, search=dataclasses.replace(settings.cot.search, force_split=settings.force_split)
    )
    cache = UnitCache(cache_dir, name)
    payload = {"gait": gait, "speeds": list(speeds), "cost": cs.to_dict(), "limits": limits.fingerprint()}
    path, hit = cache.lookup("cot", payload, COST_RECORD)
    if hit is not None and len(hit) == 1 and cost_from_record(hit[0]) is not None:
        return hit[0]
    record = cost_frontier(gait, r, limits, speeds, None, cs).to_dict()
    cache.store(path, [record])
    return record


UNITS: dict[str, Callable[..., Any]] = {"cases": robot_cases, "frontier": frontier_unit, "cot": cot_unit}


def run_unit(kind: str, args: tuple[Any, ...]) -> tuple[bool, Any, float]:
    """Run one unit: ``(True, result, cpu_s)``, or ``(False, "Type: message", cpu_s)`` if it raised."""
    cpu0 = time.process_time()
    try:
        return True, UNITS[kind](*args), time.process_time() - cpu0
    except Exception as e:  # recorded as the robot's failure (the report names it); the others go on
        return False, f"{type(e).__name__}: {e}", time.process_time() - cpu0


@dataclass(frozen=True)
class Unit:
    """One unit: its kind (``"cases"``, ``"frontier"``, ``"cot"``), robot, gait (None for the cases), arguments."""

    kind: str
    robot: str
    gait: str | None
    args: tuple[Any, ...]

    @property
    def label(self) -> str:
        """``"<robot> <kind> [<gait>]"``."""
        return f"{self.robot} {self.kind}" + (f" {self.gait}" if self.gait else "")


def plan_units(settings: ComparisonSettings, cache_dir: Path | InsidePath | None) -> list[Unit]:
    """Every unit, the longest first (frontiers, then CoT frontiers, then the cases)."""
    units = []
    for name in settings.robots:
        cache = None if cache_dir is None else cache_dir / name
        units += [Unit("frontier", name, g, (name, g, settings, cache)) for g in settings.gaits]
    for name in settings.robots:
        cache = None if cache_dir is None else cache_dir / name
        units += [Unit("cot", name, g, (name, g, settings, cache)) for g in settings.gaits]
    units += [Unit("cases", name, None, (name, settings)) for name in settings.robots]
    return units


def run_units(
    units: Sequence[Unit], jobs: int, on_done: Callable[[Unit, bool, Any], None]
) -> tuple[dict[tuple[str, str, str | None], tuple[bool, Any]], dict[str, float]]:
    """Run ``units`` on ``jobs`` processes (1: in this process); the results by (kind, robot, gait), CPU [s] by kind."""
    results: dict[tuple[str, str, str | None], tuple[bool, Any]] = {}
    cpu = dict.fromkeys(UNITS, 0.0)
    if jobs <= 1:
        for u in units:
            ok, value, c = run_unit(u.kind, u.args)
            results[(u.kind, u.robot, u.gait)] = (ok, value)
            cpu[u.kind] += c
            on_done(u, ok, value)
        return results, cpu

    with ProcessPoolExecutor(max_workers=jobs) as pool:
        pending = {pool.submit(run_unit, u.kind, u.args): u for u in units}
        while pending:
            done = wait(pending, return_when=FIRST_COMPLETED).done
            for fut in [f for f in pending if f in done]:  # in submission order
                u = pending.pop(fut)
                ok, value, c = fut.result()
                results[(u.kind, u.robot, u.gait)] = (ok, value)
                cpu[u.kind] += c
                on_done(u, ok, value)
    return results, cpu


def _done_line(u: Unit, ok: bool, value: Any) -> str:
    if not ok:
        return f"{u.label} FAILED: {value}"
    if u.kind == "cases":
        return f"{u.label}: " + "; ".join(
            f"{c['name']} {'stable' if c['stable'] else 'UNSTABLE'}, knee {c['peak_knee_torque_nm']:.1f} N m, "
            f"ankle {c['peak_ankle_angle_rad']:.3f} rad" for c in value["cases"]
        )  # fmt: skip
    if u.kind == "frontier":
        steps = [e["max_D_m"] for e in value if e["max_D_m"] is not None]
        return f"{u.label}: longest step {max(steps):.2f} m" if steps else f"{u.label}: no feasible step"
    cots = [p["cot"] for p in value["cot_frontier"]]
    return f"{u.label}: least cost of transport {min(cots):.3f}" if cots else f"{u.label}: no feasible cycle"


def compare_robots(
    settings: ComparisonSettings,
    jobs: int | None = None,
    cache_dir: Path | InsidePath | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """``robots.json`` as a dict: per robot its cases, frontier, CoT and what the toe buys (module docstring).

    ``jobs``: worker processes (default :data:`DEFAULT_JOBS`; 1 runs in this process). ``"run"`` holds the
    work's CPU time [s] (this process and the workers; and the units' by part) and the failures' count.
    """
    say = progress or (lambda _message: None)
    units = plan_units(settings, cache_dir)
    n = len(units)
    count = [0]

    def on_done(u: Unit, ok: bool, value: Any) -> None:
        count[0] += 1
        say(f"[{count[0]}/{n}] {_done_line(u, ok, value)}")

    say(f"{n} units ({len(settings.robots)} robots: cases, frontier and CoT of {len(settings.gaits)} gaits) "
        f"on {jobs or DEFAULT_JOBS} processes")  # fmt: skip
    cpu0 = time.process_time()
    results, by_kind = run_units(units, jobs or DEFAULT_JOBS, on_done)
    robots = [robot_entry(name, settings, results) for name in settings.robots]
    own = time.process_time() - cpu0  # with jobs == 1 the units ran here: counted once
    cpu = own if (jobs or DEFAULT_JOBS) <= 1 else own + sum(by_kind.values())
    return {
        "settings": settings.to_dict(),
        "robots": robots,
        "run": {"cpu_s": cpu, "cpu_by_part_s": by_kind, "jobs": jobs or DEFAULT_JOBS, "units": n,
                "failures": sum(len(r["failures"]) for r in robots), "load_average": list(os.getloadavg())},
    }  # fmt: skip


def check_robot_names(names: Sequence[str]) -> tuple[str, ...]:
    """``names`` if each is a known robot, once.

    Raises:
        UnknownRobot: an unknown name (the message lists the known ones).
        InvalidParameter: no name, or one given twice.
    """
    if not names:
        raise InvalidParameter("--robots", "", "at least one robot", fix="e.g. --robots heubr1,talos,g1")
    for n in names:
        robot(n)  # UnknownRobot
    if len(set(names)) != len(names):
        raise InvalidParameter("--robots", ",".join(names), "a robot is named twice", fix="name each once")
    return tuple(names)
