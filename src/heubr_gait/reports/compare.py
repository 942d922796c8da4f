"""The files other programs read (``docs/outputs.md``): time series, report.json, report.md.

Writers build the whole content in memory and write each file atomically
(:func:`heubr_gait.io.files.write_atomic`, re-exported here), so a failed run
never leaves a file that looks complete.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from heubr_gait.analysis.claims import (
    MUCH_THRESHOLD,
    TIE_TOLERANCE,
    Claim,
    depends_on_force_split,
    evaluate_claims,
    headline,
    moved_joints,
)
from heubr_gait.analysis.comparison import CaseResult
from heubr_gait.dynamics.force_split import METHOD_NAME
from heubr_gait.io.files import write_atomic
from heubr_gait.io.jsonio import dumps_strict
from heubr_gait.planning.contacts import modes_at
from heubr_gait.reports.answer_markdown import (
    NOTHING_TO_COMPARE,
    answer_markdown,
    as_claim,
    by_construction_words,
    sets_holding,
    verdict_words,
)
from heubr_gait.reports.verdicts_markdown import (
    case_named,
    exceeded_summary,
    limits_heading,
    limits_lines,
    verdict_lines,
)
from heubr_gait.robots import robot as robot_named
from heubr_gait.robots.params import CONTACT_NAMES, JOINT_NAMES
from heubr_gait.studies.case_records import case_record
from heubr_gait.studies.verdicts import StepSearch

BASE = ("base_x", "base_z", "base_pitch")


def timeseries_columns() -> list[str]:
    """Column names of ``timeseries.csv`` in order."""
    cols = ["t", "phase", *BASE, *(f"q_{j}" for j in JOINT_NAMES)]
    cols += [f"v_{n}" for n in (*BASE, *JOINT_NAMES)]
    cols += [f"a_{n}" for n in (*BASE, *JOINT_NAMES)]
    cols += [f"tau_{j}" for j in JOINT_NAMES]
    cols += [f"f_{c}_{ax}" for c in CONTACT_NAMES for ax in ("x", "z")]
    cols += ["zmp_x", "support_min_x", "support_max_x", "com_x", "com_z", "cop_x", "zmp_margin", "split_valid"]
    cols += ["mode_left", "mode_right"]
    return cols


CSV_MODE_NAMES = {"flat": "flat", "heel": "heel", "ball": "ball_tip", "tip": "tip", "swing": "swing"}
"""The contact modes of :mod:`heubr_gait.planning.contacts` as the CSV names them (``ball``: toe flat, foot
rolling about the ball, so ball and tip are down)."""


def timeseries_text(result: CaseResult) -> str:
    """The CSV of one case as text (one row per sample)."""
    cyc, dyn = result.cycle, result.dynamics
    n = len(cyc.t)
    numeric = np.column_stack(
        [
            cyc.q,
            cyc.v,
            cyc.a,
            dyn.tau,
            dyn.contact_forces.reshape(n, 12),
            dyn.zmp_x,
            dyn.support_min_x,
            dyn.support_max_x,
            dyn.com,
            dyn.cop_x,
            dyn.margin_m,
        ]
    )
    modes = modes_at(cyc.gait, cyc.params, cyc.t)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(timeseries_columns())
    for k in range(n):
        row = [repr(float(cyc.t[k])), str(cyc.phase[k])]
        row += [repr(float(x)) for x in numeric[k]]
        row.append("1" if dyn.valid[k] else "0")
        row += [CSV_MODE_NAMES[str(modes["left"][k])], CSV_MODE_NAMES[str(modes["right"][k])]]
        writer.writerow(row)
    return buf.getvalue()


def report_dict(
    results: Sequence[CaseResult],
    friction: float,
    claims: Sequence[Claim] | None = None,
    robustness: dict[str, Any] | None = None,
    searches: Mapping[str, StepSearch] | None = None,
) -> dict[str, Any]:
    """report.json as a dict.

    Args:
        results: the analysed cases.
        friction: the friction coefficient of the force split.
        claims: the claims (default: :func:`heubr_gait.analysis.claims.evaluate_claims` of ``results``,
            without robustness).
        robustness: how the robustness was measured (``None``: not measured).
        searches: the envelope's search at the step of the failing cases, by case name (:func:`case_record`).
    """
    if claims is None:
        claims = evaluate_claims({r.case.name: r for r in results})
    return {
        "model": (results[0].robot if results else robot_named()).report_model(),
        "force_distribution": results[0].dynamics.method if results else METHOD_NAME,
        "force_split": results[0].dynamics.force_distribution if results else None,
        "friction_coefficient": friction,
        "cases": [case_record(r, searches) for r in results],
        "headline": headline(claims),
        "robustness": robustness,
        "claims": [c.to_dict() for c in claims],
    }


def _energy_markdown(report: dict[str, Any]) -> list[str]:
    """Energy per case and the comparisons of energy between the paper's cases (C against A and B)."""
    out = ["## Energy and torque continuity (driving joints, one cycle)\n"]
    out.append("| case | positive work [J] | absolute work [J] | cost of transport | largest torque step [N m] |")
    out.append("|---|---|---|---|---|")
    by_name = {c["name"]: c for c in report["cases"]}
    for c in report["cases"]:
        e = c["energy"]
        out.append(
            f"| {c['name']} | {e['positive_work_J']:.2f} | {e['absolute_work_J']:.2f} | {e['cost_of_transport']:.3f} | "
            f"{c['max_torque_step_nm']:.2f} |"
        )
    roles = (("C_D0.5", "A_D0.5"), ("C_D0.5", "B_D0.5"), ("B_D0.5", "A_D0.5"))
    pairs = [
        (a, b)
        for a, b in ((case_named(report, x), case_named(report, y)) for x, y in roles)
        if a in by_name and b in by_name
    ]
    for a, b in pairs:
        ca, cb = by_name[a]["energy"]["cost_of_transport"], by_name[b]["energy"]["cost_of_transport"]
        out.append(f"- cost of transport {a} {ca:.3f} vs {b} {cb:.3f} ({100 * (ca / cb - 1):+.1f} %)")
    out.append("")
    return out


WINDOW_TITLES = {
    "double_support": "over double support [0, Td) (the headline)",
    "cycle": "over the whole cycle [0, Tc) (the rear leg swings after Td: its claims are not applicable here)",
    "rear_stance": "over the rear leg's stance (the samples with the rear foot on the ground)",
    "divergence": "where B and C differ (window divergence: from the rear heel-off to the rear lift-off)",
}
"""report.md's label of each claim window."""
SIZE_RULE = (
    f"Size of a difference: **tie** at most {100 * TIE_TOLERANCE:g} %, **marginal** below {100 * MUCH_THRESHOLD:g} %, "
    f"**much** from {100 * MUCH_THRESHOLD:g} %; a claim the paper states as *much* smaller or larger holds only at "
    "size much. *By construction*: the verdict follows from the setup, not from the gaits (the reason is given)."
)


_FIGURE_WORDS = {
    "smoothness": "4 roughness measures",
    "same_angles": "peak per joint",
    "stability": "least ZMP margin",
    "support_area": "x-t area",
    "support_width": "mean width",
    "step": "envelope",
    "speed": "envelope",
}


def _claim_row(c: dict[str, Any]) -> str:
    rel = c["relative_difference"]
    diff = "" if rel is None else f"{100 * rel:+.1f} %"
    moved = moved_joints(c) if c["quantity"] == "same_angles" else []
    if moved:
        keeps = ", ".join(f"`{j}` {c['measures'][j]['subject']:.3f} rad where {c['reference']} keeps 0" for j in moved)
        diff += f" over the joints both move; {keeps}"
    rob = c["robustness"]
    robust = "" if not rob else f"{sets_holding(rob)} of {rob['sets']} sets"
    versus = c["subject"] + (f" vs {c['reference']}" if c["reference"] else "")
    by = c.get("by_force_distribution") or {}
    splits = ", ".join(f"{m}: {verdict_words(v['holds'])}" for m, v in by.items())
    if depends_on_force_split(c):
        splits = f"**depends** ({splits})"
    size = c.get("size") or ""
    if c.get("expected_size") == "much" and size:
        size += " (paper: much)"
    built = c.get("by_construction") or ""
    figure = _FIGURE_WORDS.get(c["quantity"], c.get("statistic", "peak"))
    cells = (c["claim"], versus, figure, diff, size, verdict_words(c["holds"]), built, robust, splits, c["evidence"])
    return "| " + " | ".join(str(x).replace("|", "\\|") for x in cells) + " |"


def _claims_markdown(report: dict[str, Any]) -> list[str]:
    out = [SIZE_RULE + "\n"] if report["claims"] else []
    for window, title in WINDOW_TITLES.items():
        claims = [c for c in report["claims"] if c["window"] == window]
        if not claims:
            continue
        out.append(f"### The paper's comparisons {title}\n")
        out.append(
            "| claim | subject vs reference | figure | difference | size | verdict | by construction | "
            "holds in admissible sets | verdict by force split | evidence |"
        )
        out.append("|---|---|---|---|---|---|---|---|---|---|")
        out.extend(_claim_row(c) for c in claims)
        head = headline([as_claim(c) for c in claims], window)
        notes = [by_construction_words(head)] if head["by_construction"] else []
        notes += [f"{head['not_applicable']} not applicable"] if head["not_applicable"] else []
        note = f"; {', '.join(notes)}" if notes else ""
        out.append(f"\n{head['holds']} of {head['claims']} comparisons hold {title}{note}.\n")
    if not any(c["quantity"] in ("step", "speed") for c in report["claims"]):
        out.append(
            "The paper's last claim, a *larger walking step and quicker walking speed* under the same joint limits, "
            "is a question for the envelope: run `heubr-envelope --out DIR` and pass "
            "`--envelope DIR/envelope.json` to add it here (method and last results: docs/envelope.md).\n"
        )
    return out


def _table(results: Sequence[CaseResult], quantity: str, unit: str, fmt: str) -> str:
    names = [r.case.name for r in results]
    lines = [f"| joint | {' | '.join(names)} |", "|---" * (len(names) + 1) + "|"]
    for j in JOINT_NAMES:
        cells = []
        for r in results:
            value = format(r.peak_abs[quantity][j], fmt)
            if quantity == "torque" and j in r.dynamics.locked_joints:
                value += " (reaction, locked)"
            cells.append(value)
        lines.append(f"| `{j}` | {' | '.join(cells)} |")
    return f"### Peak |{quantity}| [{unit}] over the whole cycle [0, Tc)\n\n" + "\n".join(lines) + "\n"


def _params_markdown(report: dict[str, Any]) -> list[str]:
    """Each case's parameters, only those its gait uses (``params_used``; report.json keeps them all)."""
    out = ["### Parameters (each case lists only the parameters its gait uses)\n"]
    origins = sorted({c["params_origin"] for c in report["cases"] if c.get("params_origin")})
    if origins:
        out.append(f"From: {'; '.join(origins)}.\n")
    for c in report["cases"]:
        used = c.get("params_used") or list(c["params"])
        values = ", ".join(f"{k} = {c['params'][k]:.4g}" if isinstance(c["params"][k], float) else
                           f"{k} = {c['params'][k]}" for k in used)  # fmt: skip
        out.append(f"- {c['name']} (gait {c['gait']}): {values}")
    out.append("")
    return out


def force_split_words(report: Mapping[str, Any]) -> str:
    """``"Force split `smooth`: contact transitions over 0.2 s ..."``: the split used, by name, then what it does."""
    name = report.get("force_split")
    what = report["force_distribution"]
    return f"Force split `{name}`: {what}" if name else f"Force split: {what}"


def report_markdown(report: dict[str, Any], results: Sequence[CaseResult], figures: Sequence[str] = ()) -> str:
    """report.md: the plain answer (:func:`answer_markdown`), then the tables, the verdicts and the claims."""
    out = ["# Gait comparison (section IV of the paper, reproduced)\n"]
    out.extend(answer_markdown(report))
    out.append(
        f"Model: `{report['model']['urdf']}`, total mass {report['model']['total_mass_kg']:.3f} kg. "
        f"{force_split_words(report)}; friction coefficient {report['friction_coefficient']}.\n"
    )
    out.append("## Cases and stability\n")
    out.append(
        "| case | gait | D [m] | H [m] | Tc [s] | stable | within limits | min ZMP margin [m] | at t [s] | "
        "invalid splits |"
    )
    out.append("|---|---|---|---|---|---|---|---|---|---|")
    for c in report["cases"]:
        p = c["params"]
        out.append(
            f"| {c['name']} | {c['gait']} | {p['D']:.3g} | {p['H']:.3g} | {p['Tc']:.3g} | "
            f"{'yes' if c['stable'] else '**no**'} | {'yes' if c['within_limits'] else '**no**'} | "
            f"{c['min_zmp_margin_m']:.4f} | {c['t_min_zmp_margin_s']:.3f} | {c['invalid_split_samples']} / "
            f"{c['samples']} |"
        )
    out.append("")
    out.extend(_params_markdown(report))
    out.append(limits_heading(report["model"].get("limits_source") or {}) + "\n")
    out.extend(limits_lines(report))
    out.append("")
    out.extend(verdict_lines(report))
    out.append(_table(results, "angle", "rad", ".4f"))
    out.append(_table(results, "velocity", "rad/s", ".4f"))
    out.append(_table(results, "torque", "N m", ".3f"))
    out.extend(_energy_markdown(report))
    out.append("## Event order, the rear foot at Th and Td, and the hip's forward velocity\n")
    out.append(
        "| case | event order | rear heel at Th [m] | rear toe joint at Th [rad] | rear heel at Td [m] | "
        "rear toe joint at Td [rad] | hip's least forward velocity [m/s] (at t [s]) |"
    )
    out.append("|---|---|---|---|---|---|---|")
    for c in report["cases"]:
        k = c["rear_foot_at_knots"]
        hip = c["hip_least_forward_velocity"]
        order = "paper" if c["paper_event_order"] else "**legacy (not the paper's)**"
        out.append(
            f"| {c['name']} | {order} | {k['Th']['heel_height_m']:.4f} | {k['Th']['toe_joint_rad']:+.4f} | "
            f"{k['Td']['heel_height_m']:.4f} | {k['Td']['toe_joint_rad']:+.4f} | "
            f"{hip['v_mps']:+.4f} ({hip['t_s']:.3f}) |"
        )
    out.append("")
    out.append("## The paper's comparisons, with our numbers\n")
    rob = report.get("robustness")
    if rob:
        out.append(
            f"Robustness: in how many of {rob['sets']} admissible parameter sets at the paper's stated values "
            f"({rob['source']}) the claim holds, evaluated at dt = {rob['dt_s'] * 1000:g} ms.\n"
        )
    out.extend(_claims_markdown(report))
    if not report["claims"]:
        out.append(f"- {NOTHING_TO_COMPARE}\n")
    flips = [c for c in report["claims"] if depends_on_force_split(c)]
    if any(c.get("by_force_distribution") for c in report["claims"]):
        out.append("### Verdicts that depend on the force split\n")
        if not flips:
            out.append("- none: every verdict is the same under every force split.")
        for c in flips:
            parts = ", ".join(
                f"{m}: {verdict_words(v['holds'])} ({100 * v['relative_difference']:+.1f} %)"
                if v["relative_difference"] is not None
                else f"{m}: {verdict_words(v['holds'])}"
                for m, v in c["by_force_distribution"].items()
            )
            out.append(f"- {c['claim']} ({c['window'].replace('_', ' ')}): {parts}")
        out.append("")
    head = report["headline"]
    if head["claims"]:
        limits = exceeded_summary(report)
        out.append(
            f"**Headline: {head['holds']} of {head['claims']} comparisons hold over double support** "
            f"(the phase the paper analyses; {by_construction_words(head)})"
            + (f"; cases {limits}" if limits else "")
            + ".\n"
        )
    if figures:
        out.append("## Figures\n")
        out.extend(f"![{Path(f).stem}]({f})" for f in figures)
    return "\n".join(out) + "\n"


def write_report(
    out_dir: Path,
    results: Sequence[CaseResult],
    friction: float,
    figures: Sequence[str] = (),
    claims: Sequence[Claim] | None = None,
    robustness: dict[str, Any] | None = None,
    searches: Mapping[str, StepSearch] | None = None,
) -> dict:
    """Write report.json and report.md (atomically) and return the report dict (``searches``: :func:`case_record`)."""
    report = report_dict(results, friction, claims, robustness, searches)
    write_atomic(out_dir / "report.md", report_markdown(report, results, figures))
    write_atomic(out_dir / "report.json", dumps_strict(report, indent=2) + "\n")
    return report
