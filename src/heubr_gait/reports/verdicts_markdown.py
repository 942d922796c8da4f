"""report.md's lines on what the robot can and cannot do: each case's two verdicts and the limits it exceeds.

From report.json's records (``docs/outputs.md``): per case ``stable``, ``within_limits``, ``exceeded``,
``binding`` and ``at_step`` (the envelope's search at the case's step when the case fails a verdict), and
the model's ``limits_source`` (each joint's limits from the robot's URDF or assumed).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.gaits import in_words
from heubr_gait.robots import robot
from heubr_gait.robots.params import JOINT_KINDS, SIDES

_SOURCE_WORDS = {"urdf": "URDF", "assumed": "assumed"}


def _source(v: dict[str, Any]) -> str:
    """Where an exceeded limit comes from, in a word (``"URDF"``, ``"assumed"``)."""
    source = str(v.get("source"))
    return _SOURCE_WORDS.get(source, source)


def case_named(report: dict[str, Any], role: str) -> str:
    """The name of the case standing for the paper's case ``role`` (its ``role`` field), else ``role`` itself."""
    return next((c["name"] for c in report["cases"] if c.get("role", c["name"]) == role), role)


def _joints_words(joints: list[str]) -> str:
    """``"hip, knee and ankle"`` when both sides of each kind are listed, else the joint names."""
    kinds = [k for k in JOINT_KINDS if all(f"{s}_{k}_joint" in joints for s in SIDES)]
    if 2 * len(kinds) != len(joints):
        return ", ".join(f"`{j}`" for j in joints)
    return in_words(kinds)


def limits_heading(limits_source: Mapping[str, str]) -> str:
    """The heading of report.md's joint limits, saying per joint where its limits come from."""
    by_source: dict[str, list[str]] = {}
    for joint, source in limits_source.items():
        by_source.setdefault(source, []).append(joint)
    if set(by_source) <= {"assumed"}:
        return "### Joint limits (our assumptions, docs/model.md; locked toes: position only)"
    parts = []
    if "urdf" in by_source:
        parts.append(f"{_joints_words(by_source['urdf'])}: from the robot's URDF")
    if "assumed" in by_source:
        parts.append(f"{_joints_words(by_source['assumed'])}: our assumptions, docs/robots.md")
    return f"### Joint limits ({'; '.join(parts)}; locked toes: position only)"


def _exceeded_words(v: dict[str, Any], mixed: bool) -> str:
    """One exceeded limit in words (``"`right_ankle_joint` effort reaches 38.373 N m, beyond its limit ..."``)."""
    if v["quantity"] == "friction":
        return (
            f"friction: {v['value']} samples with the ZMP in the support have no force split inside the friction "
            f"cone (mu = {v['friction_coefficient']:g})"
        )
    tag = f" ({_source(v)})" if mixed and v.get("source") else ""
    return (
        f"`{v['joint']}` {v['quantity']} reaches {v['value']:.3f} {v['unit']}, beyond its limit "
        f"{v['limit']:.3f} {v['unit']}{tag}"
    )


def _exceeded_short(v: dict[str, Any], mixed: bool) -> str:
    """One exceeded limit in a few words (``"`right_ankle_joint` effort 38.4 N m (limit 35 N m, URDF)"``)."""
    if v["quantity"] == "friction":
        return f"friction ({v['value']} samples without a force split in the cone, mu = {v['friction_coefficient']:g})"
    source = f", {_source(v)}" if mixed and v.get("source") else ""
    return f"`{v['joint']}` {v['quantity']} {v['value']:.3g} {v['unit']} (limit {v['limit']:.3g} {v['unit']}{source})"


def exceeded_summary(report: dict[str, Any]) -> str:
    """``"1 of 4 within every limit (B_D0.32: `right_ankle_joint` effort; ...)"``, for the headline counts."""
    cases = report["cases"]
    if not cases or "within_limits" not in cases[0]:
        return ""
    bad = [c for c in cases if not c["within_limits"]]
    text = f"{len(cases) - len(bad)} of {len(cases)} within every limit"
    if bad:
        what = [
            f"{c['name']}: " + ", ".join(sorted({f"`{v['joint']}` {v['quantity']}" if v["joint"] else "friction"
                                                for v in c["exceeded"]}))
            for c in bad
        ]  # fmt: skip
        text += f" ({'; '.join(what)})"
    return text


def _mixed(report: dict[str, Any]) -> bool:
    """Whether some joints' limits come from the URDF and others are assumed (then each line says which)."""
    return len(set((report["model"].get("limits_source") or {}).values())) > 1


def limits_lines(report: dict[str, Any]) -> list[str]:
    """One line per case within every limit, else one per limit it exceeds."""
    out = []
    for c in report["cases"]:
        exceeded = c.get("exceeded", c["limit_violations"])
        if not exceeded:
            out.append(f"- {c['name']}: within every limit.")
        out.extend(f"- {c['name']}: {_exceeded_words(v, _mixed(report))}." for v in exceeded)
    return out


def verdict_lines(report: dict[str, Any]) -> list[str]:
    """report.md's section on each case's two verdicts, the limit that binds and the search at its step."""
    if not report["cases"] or "within_limits" not in report["cases"][0]:
        return []
    out = ["### Stable and within every limit: the two verdicts per case\n"]
    for c in report["cases"]:
        stable = "stable" if c["stable"] else f"**not stable** ({_instability(c)})"
        within = "within every limit" if c["within_limits"] else "**not within its limits**"
        binding = f"; the limit that binds most: `{c['binding']}`" if c.get("binding") else ""
        search = f"; {at_step_words(c)}" if at_step_words(c) else ""
        out.append(f"- {c['name']}: {stable}, {within}{binding}{search}.")
    out.append("")
    return out


def at_step_words(c: dict[str, Any]) -> str:
    """What the envelope's search found at the case's step and cycle time, in a sentence, or ``""``."""
    s = c.get("at_step")
    if not s:
        return ""
    where = (
        f"at D = {s['D']:.3g} m, Tc = {s['Tc']:.3g} s the envelope's search ({s['evaluations']} candidates, ZMP "
        f"margin >= {1000 * s['required_zmp_margin_m']:g} mm)"
    )
    if s["feasible"]:
        return (
            f"{where} finds a gait {s['gait']} that is stable and within every limit (least ZMP margin "
            f"{1000 * s['min_zmp_margin_m']:.1f} mm; its parameters: report.json `at_step`)"
        )
    return f"{where} finds **no gait {s['gait']}** within every limit: `{s['binding']}` binds"


def _at_step_short(c: dict[str, Any]) -> str:
    s = c.get("at_step")
    if not s:
        return ""
    if s["feasible"]:
        return f"; at its step and cycle time the envelope's search finds a gait {s['gait']} within every limit"
    return f"; at its step and cycle time the envelope's search finds **no gait {s['gait']}** (`{s['binding']}` binds)"


def _instability(c: dict[str, Any]) -> str:
    """Why a case is not stable: its least ZMP margin, and its samples without a valid force split if any."""
    invalid = c.get("invalid_split_samples", 0)
    split = f", {invalid} samples without a valid force split" if invalid else ""
    return f"least ZMP margin {1000 * c['min_zmp_margin_m']:.1f} mm{split}"


def _case_words(c: dict[str, Any], mixed: bool) -> str:
    """A failing case in a few words: not stable (by how much), the limits it exceeds, the search at its step."""
    parts = []
    if not c["stable"]:
        parts.append(f"**not stable** ({_instability(c)})")
    exceeded = c.get("exceeded", [])
    if exceeded:
        parts.append("**exceeds** " + ", ".join(_exceeded_short(v, mixed) for v in exceeded))
    return f"{c['name']} " + " and ".join(parts) + _at_step_short(c)


def _title(report: dict[str, Any]) -> str:
    """The robot as the docs write it (``"G1"``), from report.json's model record."""
    name = report["model"].get("robot")
    try:
        return robot(name).title if name else "the robot"
    except HeubrGaitError:
        return str(name)


def capability_lines(report: dict[str, Any]) -> list[str]:
    """The answer's first line: how many cases are stable and within every limit, and what the others fail."""
    if not report["cases"] or "within_limits" not in report["cases"][0]:
        return []
    failing = [c for c in report["cases"] if not (c["stable"] and c["within_limits"])]
    ok = len(report["cases"]) - len(failing)
    line = (
        f"- **What {_title(report)} can and cannot do in these cases:** {ok} of {len(report['cases'])} stable (ZMP) "
        "and within every limit (position, velocity, effort, friction)"
    )
    return [line + "".join(f"; {_case_words(c, _mixed(report))}" for c in failing) + "."]
