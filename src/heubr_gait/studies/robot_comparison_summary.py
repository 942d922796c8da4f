"""robots.json's record of one robot from its units' results: its frontier, CoT and what the toe buys.

:func:`robot_entry` assembles it (:func:`heubr_gait.studies.robot_comparison.compare_robots` calls it): the
cases as they ran, each gait's frontier (:func:`gait_summary`, :func:`envelope_summary`), each gait's CoT
frontier (:func:`cot_summary`), C against A and B in % (:func:`toe_buys`) and the failed parts.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from heubr_gait.envelope import FrontierEntry, GaitFrontier
from heubr_gait.envelope.cost import CostFrontier, cot_verdict
from heubr_gait.envelope.sweep import verdict_of
from heubr_gait.gaits import PAPER_COMPARISON
from heubr_gait.gaits import gait as gait_named
from heubr_gait.studies.robot_comparison_settings import (
    GRAVITY,
    ComparisonSettings,
    cot_speeds,
    envelope_plan,
    pct,
    robot_identity,
)

_VS = f"{PAPER_COMPARISON.subject}_vs"
"""robots.json's key of the paper's comparison (C against A and B)."""


def gait_summary(entries: list[dict[str, Any]], gait: str, reference_Tc: float) -> dict[str, Any]:
    """One gait's frontier in the numbers robots.json keeps (the binding limit: at the top speed).

    ``frontier``: per cycle time its step, speed, binding limit and the confirmed point's parameters.
    """
    f = GaitFrontier(gait, tuple(FrontierEntry.from_dict(gait, d) for d in entries))
    top = f.top_speed()
    counts: dict[str, int] = {}
    for e in f.entries:
        counts[e.binding or "?"] = counts.get(e.binding or "?", 0) + 1
    at_ref = f.at(reference_Tc)
    points = [p for e in f.entries for p in e.searches]

    def record(e: Any) -> dict[str, Any]:
        p = e.point if e.max_D_m is not None else None
        return {"Tc": e.Tc, "max_D_m": e.max_D_m, "speed_mps": e.speed_mps, "binding": e.binding,
                "params": None if p is None else p.params_dict(),
                "min_zmp_margin_m": None if p is None else p.min_zmp_margin_m}  # fmt: skip

    return {
        "n_feasible": sum(p.feasible for p in points),
        "n_points": len(points),
        "max_D_m": f.max_D(),
        "max_D_at_reference_Tc_m": f.max_D_at(reference_Tc),
        "max_speed_mps": top.speed_mps if top else None,
        "max_speed_point": {"D": top.max_D_m, "Tc": top.Tc} if top else None,
        "binding_counts": dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))),
        "binding": top.binding if top else (f.entries[0].binding if f.entries else None),
        "binding_at_reference_Tc": at_ref.binding if at_ref is not None else None,
        "frontier": [record(e) for e in f.entries],
    }


def envelope_summary(name: str, settings: ComparisonSettings, entries: dict[str, list[dict[str, Any]]]) -> dict:
    """One robot's frontier over the gaits that ran, with the envelope's verdict (C against A and B)."""
    plan, search = envelope_plan(name, settings)
    frontiers = {g: GaitFrontier(g, tuple(FrontierEntry.from_dict(g, d) for d in e)) for g, e in entries.items()}
    return {
        "method": "frontier",
        "frontier_Tc": list(plan.Tc),
        "reference_Tc_s": plan.reference_Tc,
        "H_range_m": list(search.settings.H_range),
        "bracket": dataclasses.asdict(search.bracket),
        "limits": search.limits.to_dict(),
        "gaits": {g: gait_summary(e, g, plan.reference_Tc) for g, e in entries.items()},
        "verdict": verdict_of(frontiers, plan.reference_Tc),
    }


def cot_summary(name: str, settings: ComparisonSettings, dicts: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """One robot's CoT frontiers: per gait the least cost over the speeds and at the common speed; the verdict."""
    speeds, common = cot_speeds(name, settings)
    frontiers = {g: CostFrontier.from_dict(d) for g, d in dicts.items()}
    gaits = {}
    for g, f in frontiers.items():
        points = f.cot_frontier
        least = min(points, key=lambda p: p.cot) if points else None
        end = f.end
        gaits[g] = {
            "least_cot": least.cot if least else None,
            "least_cot_speed_mps": least.speed_mps if least else None,
            "cot_at_common_speed": f.cot_at(common),
            "cot_end": None if end is None else {"speed_mps": end.speed_mps, "binding": end.binding},
            "evaluations": f.evaluations,
            "points": [{k: v for k, v in p.to_dict().items() if k != "z"} for p in points],  # fmt: skip
        }
    leg = robot_identity(name)["leg_length_m"]
    return {
        "definition": "cost of transport = absolute work of the driving joints over one cycle / (m g D), the "
        "least confirmed at 1 ms at each speed (heubr_gait.envelope.cost)",
        "speeds_mps": list(speeds),
        "common_speed_mps": common,
        "froude_number": common**2 / (GRAVITY * leg),
        "gaits": gaits,
        "verdict": cot_verdict(frontiers) if frontiers else None,
    }


def toe_buys(entry: dict[str, Any]) -> dict[str, dict[str, float | None]]:
    """C against A and B in % (``100 (C / X - 1)``): the cases' knee torque and ankle angle, the CoT, the frontier."""
    env_gaits = (entry.get("envelope") or {}).get("gaits", {})
    cot_gaits = (entry.get("cot") or {}).get("gaits", {})
    s = PAPER_COMPARISON.subject
    cases = entry.get(f"{gait_named(s).default_preset}_vs") or {}

    def get(d: dict[str, Any], g: str, key: str) -> float | None:
        return d.get(g, {}).get(key)

    out = {}
    for other in PAPER_COMPARISON.references:
        case = cases.get(gait_named(other).default_preset, {})
        out[other] = {
            "knee_torque_pct": case.get("knee_torque_pct"),
            "ankle_angle_pct": case.get("ankle_angle_pct"),
            "least_cot_pct": pct(get(cot_gaits, s, "least_cot"), get(cot_gaits, other, "least_cot")),
            "cot_at_common_speed_pct": pct(
                get(cot_gaits, s, "cot_at_common_speed"), get(cot_gaits, other, "cot_at_common_speed")
            ),
            "longest_step_pct": pct(get(env_gaits, s, "max_D_m"), get(env_gaits, other, "max_D_m")),
            "top_speed_pct": pct(get(env_gaits, s, "max_speed_mps"), get(env_gaits, other, "max_speed_mps")),
        }
    return out


def robot_entry(
    name: str, settings: ComparisonSettings, results: dict[tuple[str, str, str | None], tuple[bool, Any]]
) -> dict[str, Any]:
    """One robot's record of robots.json from its units' results; ``failures``: each failed part and why."""
    entry = robot_identity(name)
    failures = []
    ok, value = results[("cases", name, None)]
    entry |= value if ok else {"cases": [], f"{gait_named(PAPER_COMPARISON.subject).default_preset}_vs": None}
    if not ok:
        failures.append({"part": "cases", "gait": None, "error": value})
    parts: dict[str, dict[str, Any]] = {"frontier": {}, "cot": {}}
    for kind in parts:
        for g in settings.gaits:
            ok, value = results[(kind, name, g)]
            if ok:
                parts[kind][g] = value
            else:
                failures.append({"part": kind, "gait": g, "error": value})
    entry["envelope"] = envelope_summary(name, settings, parts["frontier"])
    entry["cot"] = cot_summary(name, settings, parts["cot"])
    entry[_VS] = toe_buys(entry)
    entry["failures"] = failures
    return entry
