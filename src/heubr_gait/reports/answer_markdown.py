"""report.md's plain answer: what the driven toe changes against gaits A and B, what does not hold, the counts.

From report.json's claims and cases (``docs/outputs.md``); :func:`answer_markdown` opens report.md, and
:func:`by_construction_words` is the one wording of the claims whose verdict follows from the setup, which
report.md's tables and headline use too.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from heubr_gait.analysis.cases import step_words
from heubr_gait.analysis.claims import (
    MUCH_THRESHOLD,
    SAME_TOLERANCE,
    TIE_TOLERANCE,
    Claim,
    depends_on_force_split,
    headline,
    moved_joints,
)
from heubr_gait.reports.verdicts_markdown import capability_lines, case_named


def verdict_words(holds: object) -> str:
    """A claim's ``holds`` in report.md's words: holds, **does not hold**, ambiguous or not applicable."""
    if holds is None:
        return "not applicable"
    return {True: "holds", False: "**does not hold**"}.get(holds, "ambiguous")  # type: ignore[call-overload]


def by_construction_words(head: Mapping[str, Any]) -> str:
    """``"2 by construction, 1 of them holding"``: a window's claims whose verdict follows from the setup.

    From a :func:`~heubr_gait.analysis.claims.headline` record (``"none by construction"`` when it counts none);
    report.md's answer, its tables' footers and its headline all say it so.
    """
    if not head["by_construction"]:
        return "none by construction"
    return f"{head['by_construction']} by construction, {head['holds_by_construction']} of them holding"


NOTHING_TO_COMPARE = (
    "Nothing to compare: the paper's comparisons are between its cases, found by name (A_D0.3, A_D0.5, "
    "B_D0.5, C_D0.5; a run without `--cases` has all four)."
)
_KIND_WORDS = {"rear_knee": "rear knee", "rear_ankle": "rear ankle"}
_QUANTITY_WORDS = {
    "angle": "angle",
    "velocity": "angular velocity",
    "torque": "torque",
    "support_area": "support area",
    "support_width": "support width",
}


def sets_holding(robustness: dict[str, Any]) -> int:
    """How many of the admissible parameter sets a claim holds in (its robustness as a count)."""
    return round(robustness["holds_fraction"] * robustness["sets"])


def _what(claim: dict[str, Any]) -> str:
    """A claim's compared figure in a few words, e.g. ``"knee torque"``, ``"rear ankle torque RMS"``."""
    if claim["quantity"] in ("support_area", "support_width"):
        return _QUANTITY_WORDS[claim["quantity"]]
    kind = _KIND_WORDS.get(claim["joint"], claim["joint"])
    word = _QUANTITY_WORDS.get(claim["quantity"])
    rms = " RMS" if claim.get("statistic") == "rms" else ""
    return f"{kind} {word}{rms}" if word else claim["claim"]


def _why_not(claim: dict[str, Any]) -> str:
    """Why a comparison does not hold, in a word or two: wrong way, a tie, or marginal where the paper says much."""
    rel, size = claim["relative_difference"] or 0.0, claim.get("size")
    if size == "tie":
        return "a tie"
    if (rel < 0) != (claim["expected"] == "smaller"):
        return "larger" if rel > 0 else "smaller"
    return f"{size}, the paper says much {claim['expected']}"


def _figure(c: dict[str, Any], why: bool = False) -> str:
    rel = 100 * (c["relative_difference"] or 0.0)
    note = _why_not(c) if why else c.get("size") or ""
    return f"{_what(c)} {rel:+.1f} % ({note})"


def _figures(claims: Sequence[dict[str, Any]], why: bool = False) -> str:
    """``"knee torque -41.2 % (much), ankle angle -20.2 % (much)"``: the claims' figures, the largest change first."""
    ranked = sorted(claims, key=lambda c: -abs(c["relative_difference"] or 0.0))
    return ", ".join(_figure(c, why) for c in ranked)


def _pair_line(claims: Sequence[dict[str, Any]], title: str, extra: str = "") -> str:
    """One line of the answer: the peak claims between two cases, held on merit, by construction, not held."""
    peaks = [c for c in claims if c["quantity"] in ("angle", "velocity", "torque") and c.get("applicable", True)]
    held = [c for c in peaks if c["holds"] is True and not c.get("by_construction")]
    built = [c for c in peaks if c["holds"] is True and c.get("by_construction")]
    failed = [c for c in peaks if c["holds"] is not True]
    parts = []
    if held:
        parts.append(f"holds: {_figures(held)}")
    for c in built:
        parts.append(f"holds by construction: {_figure(c)}, {c['by_construction'].split(':')[0]}")
    if failed:
        parts.append(f"does not hold (the paper says {failed[0]['expected']}): {_figures(failed, why=True)}")
    return f"- **{title}:** " + "; ".join(parts) + extra + "."


def _b_vs_c_line(report: dict[str, Any], extra: str) -> str | None:
    """The answer's line on C against B: double support (ties by construction named) and where they differ."""
    ds = _between(report, "C_D0.5", "B_D0.5", "double_support")
    div = _between(report, "C_D0.5", "B_D0.5", "divergence")
    if not ds:
        return None
    parts = []
    same = next((c for c in ds if c["quantity"] == "same_angles"), None)
    if same is not None:
        rel = abs(100 * (same["relative_difference"] or 0.0))
        toe = bool(moved_joints(same)) and abs(rel) <= 100 * SAME_TOLERANCE
        if same["holds"] is True:
            parts.append(f"joint angles the same (within {rel:.1f} %)")
        elif toe:
            parts.append(f"hip, knee and ankle angles within {rel:.1f} %, but C's toe bends where B's is locked")
        else:
            parts.append(f"joint angles differ by {rel:.1f} %")
    for c in (c for c in ds if c["quantity"] in ("velocity", "torque")):
        note = c["size"] + (" by construction: both peaks before the rear heel-off" if c.get("by_construction") else "")
        parts.append(f"over double support {_what(c)} {100 * c['relative_difference']:+.1f} % ({note})")
    rear = [c for c in div if c["quantity"] in ("velocity", "torque")]
    if rear:
        held = [c for c in rear if c["holds"] is True]
        failed = [c for c in rear if c["holds"] is not True]
        words = [f"{_figures(held)} hold" if held else "", f"{_figures(failed, why=True)} do not" if failed else ""]
        parts.append(f"where they differ (rear heel-off to lift-off): {', '.join(w for w in words if w)}")
    smooth = next((c for c in div or ds if c["quantity"] == "smoothness"), None)
    if smooth is not None:
        parts.append(f"a smoother rear ankle velocity: {verdict_words(smooth['holds']).replace('*', '')}")
    return "- **Against a heel-off gait without the toe's drive (gait B):** " + "; ".join(parts) + extra + "."


def _support_line(report: dict[str, Any]) -> str | None:
    """The answer's line on Fig. 4's support areas (C inside B inside A)."""
    areas = [c for c in report["claims"] if c["quantity"] == "support_area" and c["window"] == "double_support"]
    widths = [c for c in report["claims"] if c["quantity"] == "support_width"]
    if not areas:
        return None
    parts = [
        f"{c['subject'][0]}'s inside {c['reference'][0]}'s: {c['relative_difference'] * 100:+.1f} % "
        f"({verdict_words(c['holds']).replace('*', '')})"
        for c in areas
    ]
    parts += [
        f"where B and C differ C's mean support width {c['relative_difference'] * 100:+.1f} % "
        f"({verdict_words(c['holds']).replace('*', '')})"
        for c in widths
    ]
    return "- **Fig. 4's support areas (double-support x-t area):** " + "; ".join(parts) + "."


def _between(report: dict[str, Any], subject: str, reference: str, window: str) -> list[dict[str, Any]]:
    """The claims of ``window`` between the cases standing for the paper's ``subject`` and ``reference``."""
    subject, reference = case_named(report, subject), case_named(report, reference)
    return [
        c for c in report["claims"] if c["window"] == window and c["subject"] == subject and c["reference"] == reference
    ]


def _cost_of_transport_change(report: dict[str, Any], subject: str, reference: str) -> str:
    """The change of cost of transport between the cases standing for the paper's ``subject`` and ``reference``."""
    subject, reference = case_named(report, subject), case_named(report, reference)
    by_name = {c["name"]: c for c in report["cases"]}
    if subject not in by_name or reference not in by_name:
        return ""
    s, r = (by_name[n]["energy"]["cost_of_transport"] for n in (subject, reference))
    return f"; cost of transport {100 * (s / r - 1):+.1f} %"


def _force_split_lines(report: dict[str, Any], ds: Sequence[dict[str, Any]], split: str) -> list[str]:
    others = sorted({m for c in report["claims"] for m in (c.get("by_force_distribution") or {}) if m != split})
    if not others:
        return []
    flips = [c for c in ds if depends_on_force_split(c)]
    if not flips:
        return [f"- Under the {', '.join(f'`{m}`' for m in others)} force split every verdict is the same."]
    items = []
    for c in flips:
        by = c["by_force_distribution"]
        parts = ", ".join(
            f"`{m}`: {verdict_words(v['holds']).replace('*', '')}"
            + ("" if v["relative_difference"] is None else f" ({100 * v['relative_difference']:+.1f} %)")
            for m, v in by.items()
        )
        items.append(f"{c['claim']} ({parts})")
    return ["- Depends on the force split: " + "; ".join(items) + "."]


def answer_markdown(report: dict[str, Any]) -> list[str]:
    """The plain answer that opens report.md (a few lines).

    First what the robot can and cannot do (each case stable or not, within every limit or which it exceeds,
    and the search at the step of a case that fails); then what the driven toe changes (gait C against A and
    B, in %, with each size), what does not hold and why, Fig. 4's support areas, the headline count (and how
    much of it holds by construction) and the force split.
    """
    out = ["## The answer\n"]
    capability = capability_lines(report)
    out += [*capability, ""] if capability else []
    ds = [c for c in report["claims"] if c["window"] == "double_support"]
    if not ds:
        names = ", ".join(c["name"] for c in report["cases"]) or "none"
        return [*out, f"{NOTHING_TO_COMPARE} This run's cases: {names}.\n"]
    split = report.get("force_split") or report["force_distribution"]
    out.append(
        "Peak values over double support (the phase the paper analyses) unless a line says otherwise, with the "
        f"`{split}` force split and friction coefficient {report['friction_coefficient']}; size: tie <= "
        f"{100 * TIE_TOLERANCE:g} %, marginal < {100 * MUCH_THRESHOLD:g} %, much >= {100 * MUCH_THRESHOLD:g} % "
        "(the paper's *much smaller* needs much):\n"
    )
    c_vs_a, a_vs_a = (
        _between(report, "C_D0.5", "A_D0.5", "double_support"),
        _between(report, "A_D0.5", "A_D0.3", "double_support"),
    )
    if c_vs_a:
        extra = _cost_of_transport_change(report, "C_D0.5", "A_D0.5")
        at = _step_of(report, "A_D0.5")
        out.append(_pair_line(c_vs_a, f"The driven toe (gait C) against flat feet (gait A) at D = {at} m", extra))
    else:
        out.append("- The driven toe's effect against flat feet is not measured: it needs the cases A_D0.5 and C_D0.5.")
    b_line = _b_vs_c_line(report, _cost_of_transport_change(report, "C_D0.5", "B_D0.5"))
    if b_line:
        out.append(b_line)
    if a_vs_a:
        longer, shorter = _step_of(report, "A_D0.5"), _step_of(report, "A_D0.3")
        out.append(_pair_line(a_vs_a, f"Gait A at D = {longer} m against {shorter} m"))
    support = _support_line(report)
    if support:
        out.append(support)
    head = headline([as_claim(c) for c in report["claims"]])
    whole = headline([as_claim(c) for c in report["claims"] if c["quantity"] not in ("step", "speed")], "cycle")
    stable = sum(c["stable"] for c in report["cases"])
    out.append(
        f"- **{head['holds']} of {head['claims']} of the paper's comparisons hold** over double support "
        f"({by_construction_words(head)}; {whole['holds']} of {whole['claims']} over the whole cycle, "
        f"{whole['not_applicable']} not applicable there); {stable} of {len(report['cases'])} cases are ZMP-stable."
    )
    out.extend(_force_split_lines(report, ds, split))
    for c in report["claims"]:
        if c["quantity"] in ("step", "speed"):
            rel = "" if c["relative_difference"] is None else f" ({100 * c['relative_difference']:+.1f} %)"
            out.append(f"- {c['claim'][0].upper()}{c['claim'][1:]}: {verdict_words(c['holds']).replace('*', '')}{rel}.")
    out.append("")
    return out


def _step_of(report: dict[str, Any], role: str) -> str:
    """The step of the case standing for the paper's ``role``, as claims write it (``0.32``)."""
    name = case_named(report, role)
    return next(step_words(c["params"]["D"]) for c in report["cases"] if c["name"] == name)


def as_claim(c: dict[str, Any]) -> Claim:
    """A claims[] entry of report.json as a :class:`Claim` (its fields only)."""
    return Claim(**{k: c[k] for k in Claim.__dataclass_fields__ if k in c})
