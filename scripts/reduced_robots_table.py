#!/usr/bin/env python3
"""Print the robot catalogue's tables: every biped of example-robot-data, reduced or refused (and why).

The first table has one row per biped file: reduced (its named robot) or refused (the reduction's message), its
mass (the sum of the file's masses), where each joint kind's limits come from (the URDF's or assumed), and, with
``--outcomes``, what ``heubr-compare-gaits --robot NAME --no-robustness --no-animation`` says of its four cases
(stable, within every limit, the limit that binds, what the envelope's search finds at the step of a failing
case; a run per robot, about a minute in all). The second table gives each reduced robot's pitch joints and
signs, sole (heel, front from the ankle, depth below it) and where it comes from, and the toe's mass;
``--outcomes`` adds the per-case table and the searched cases against the scaled ones (the same runs with the
robot's committed file ignored: least ZMP margins, cases within every limit, comparisons held).
Run: ``python scripts/reduced_robots_table.py [--outcomes]``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from heubr_gait.cli.compare import main as compare_main
from heubr_gait.cli.helptext import more_in_docs
from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.robots import robot
from heubr_gait.robots.automatic import reduce_urdf
from heubr_gait.robots.reduction import example_robot_data_dir

NAMED = {
    "talos": "talos_data/robots/talos_reduced_box.urdf",
    "g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    "romeo": "romeo_description/urdf/romeo.urdf",
    "alexander": "alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf",
    "simple_humanoid": "simple_humanoid_description/urdf/simple_humanoid.urdf",
    "human": "human_description/robots/human.urdf",
}
OTHERS = (
    "icub_description/robots/icub_reduced.urdf",
    "icub_description/robots/icub.urdf",
    "bolt_description/robots/bolt.urdf",
    "cassie_description/robots/cassie.sdf",
    "alex_description/urdf/alex_nub_hands.urdf",
)
KINDS = ("hip", "knee", "ankle", "toe")


def file_mass(path: Path) -> float:
    """The sum of every ``<link><inertial><mass value>`` of a URDF (or ``<mass>`` text of an SDF) [kg]."""
    root = ET.parse(path).getroot()
    total = 0.0
    for link in root.iter("link"):
        for mass in link.findall("inertial/mass"):
            total += float(mass.get("value") if mass.get("value") is not None else (mass.text or "0"))
    return total


def limits_words(name: str) -> str:
    """Where each joint kind's limits come from: ``hip, knee, ankle URDF; toe assumed``."""
    source = robot(name).limits_source
    by_kind = {k: {source[f"{side}_{k}_joint"] for side in ("left", "right")} for k in KINDS}
    groups: dict[str, list[str]] = {}
    for kind, sources in by_kind.items():
        groups.setdefault("/".join(sorted(sources)).replace("urdf", "URDF"), []).append(kind)
    return "; ".join(f"{', '.join(kinds)} {src}" for src, kinds in groups.items())


def outcomes(folder: Path, scaled: bool = False) -> dict[str, dict[str, Any]]:
    """Each reduced robot's report.json from ``heubr-compare-gaits --robot NAME --no-robustness --no-animation``.

    ``scaled``: the same run on the robot's scaled cases instead of its searched ones (its committed file
    ignored, as for a robot without one).
    """
    from heubr_gait.studies import robot_sets

    out = {}
    loader = robot_sets.load_robot_sets
    try:
        if scaled:
            robot_sets.load_robot_sets = lambda name, path=None: None
        for name in NAMED:
            target = folder / ("scaled" if scaled else "searched") / name
            argv = ["--out", str(target), "-q", "--no-robustness", "--no-animation", "--no-figures", "--robot", name]
            if compare_main(argv) != 0:
                raise SystemExit(f"compare-gaits --robot {name} failed")
            out[name] = json.loads((target / "report.json").read_text())
    finally:
        robot_sets.load_robot_sets = loader
    return out


def _short(limit: str | None) -> str:
    """``right_ankle_joint position`` as ``right ankle position``."""
    return "-" if limit is None else limit.replace("_joint", "").replace("_", " ")


def _summary(report: dict[str, Any]) -> str:
    """The robot's cases in one cell: how many are stable, within every limit, and what binds in the others."""
    cases = report["cases"]
    stable = sum(c["stable"] for c in cases)
    within = sum(c["within_limits"] for c in cases)
    failing = [f"{c['name']}: {_short(c['binding'])}" for c in cases if c["binding"]]
    found = [c["name"] for c in cases if c["at_step"] and c["at_step"]["feasible"]]
    text = f"{stable} of 4 stable, {within} of 4 within every limit"
    if failing:
        text += "; binding: " + ", ".join(failing)
        text += "; envelope at the step finds one for " + (", ".join(found) if found else "none")
    return text


def first_table(reports: dict[str, dict[str, Any]] | None) -> None:
    """Every biped file: reduced or refused, mass, limits source, and the compare-gaits outcome."""
    data = example_robot_data_dir()
    print("| robot | file | reduced? | mass [kg] | limits from | compare-gaits (searched cases) |")
    print("|---|---|---|---|---|---|")
    for name, source in NAMED.items():
        outcome = _summary(reports[name]) if reports else "(run with --outcomes)"
        mass = robot(name).reduce().total_mass
        print(f"| {name} | `{source}` | yes | {mass:.6g} | {limits_words(name)} | {outcome} |")
    for source in OTHERS:
        try:
            reduce_urdf(data / source)
            verdict = "yes (not named)"
        except HeubrGaitError as e:
            verdict = f"no: {e}"
        print(f"| - | `{source}` | {verdict} | {file_mass(data / source):.6g} | - | - |")


def reduction_table() -> None:
    """Each reduced robot's pitch joints, sole and toe."""
    print(
        "| robot | hip, knee, ankle pitch ((-): about -y, negated) | sole: heel, front, depth [m] | sole from "
        "| toe [kg] |"
    )
    print("|---|---|---|---|---|")
    for name in NAMED:
        sag = robot(name).reduce()
        joints = ", ".join(
            sag.source_joints[f"left_{k}_joint"] + (" (-)" if sag.joint_signs.get(f"left_{k}_joint", 1) < 0 else "")
            for k in ("hip", "knee", "ankle")
        )
        heel_x, heel_z = sag.contacts["left_heel"]
        front = sag.contacts["left_ball"][0] + sag.contacts["left_tip"][0]
        print(
            f"| {name} | {joints} | {heel_x:.4f}, {front:.4f}, {-heel_z:.4f} | {sag.sole_source} | "
            f"{sag.links['left_toe'].mass:.4g} |"
        )


def cases_table(reports: dict[str, dict[str, Any]]) -> None:
    """Per reduced robot and case: both verdicts, the least ZMP margin, the limits exceeded, the search at its step."""
    print(
        "| robot | case | stable (least ZMP margin) | within every limit | exceeded | binding | envelope at its step |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, report in reports.items():
        for c in report["cases"]:
            stable = f"{'yes' if c['stable'] else '**no**'} ({1000 * c['min_zmp_margin_m']:.1f} mm)"
            exceeded = ", ".join(_short(f"{v['joint'] or ''} {v['quantity']}".strip()) for v in c["exceeded"]) or "-"
            s = c["at_step"]
            step = "-" if s is None else ("finds one" if s["feasible"] else f"none ({_short(s['binding'])})")
            within = "yes" if c["within_limits"] else "**no**"
            print(f"| {name} | {c['name']} | {stable} | {within} | {exceeded} | {_short(c['binding'])} | {step} |")


def gaits_table(searched: dict[str, dict[str, Any]], scaled: dict[str, dict[str, Any]]) -> None:
    """Per reduced robot: each case's least ZMP margin, scaled -> searched, and the cases and claims that hold."""
    print("| robot | A_D0.3 | A_D0.5 | B_D0.5 | C_D0.5 | within every limit | comparisons held (DS) |")
    print("|---|---|---|---|---|---|---|")
    for name in NAMED:
        a, b = scaled[name], searched[name]
        cells = []
        for ca, cb in zip(a["cases"], b["cases"], strict=True):
            cells.append(f"{_mm(ca)} -> {_mm(cb)} ({cb['name']})")
        within = " -> ".join(f"{sum(c['within_limits'] for c in r['cases'])} of 4" for r in (a, b))
        held = " -> ".join(f"{r['headline']['holds']} of {r['headline']['claims']}" for r in (a, b))
        print(f"| {name} | {' | '.join(cells)} | {within} | {held} |")


def _mm(case: dict[str, Any]) -> str:
    """A case's least ZMP margin in mm, bold when it is not stable."""
    text = f"{1000 * case['min_zmp_margin_m']:.1f} mm"
    return text if case["stable"] else f"**{text}**"


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, epilog=more_in_docs("robots.md"), formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--outcomes", action="store_true", help="run compare-gaits on every reduced robot")
    args = parser.parse_args()
    reports = scaled = None
    if args.outcomes:
        with tempfile.TemporaryDirectory() as folder:
            reports = outcomes(Path(folder))
            scaled = outcomes(Path(folder), scaled=True)
    first_table(reports)
    print()
    reduction_table()
    if reports and scaled:
        print()
        cases_table(reports)
        print()
        gaits_table(reports, scaled)


if __name__ == "__main__":
    main()
