"""The files other programs read (``design/OUTPUTS.md``): time series, report.json, report.md.

Writers build the whole content in memory and write each file atomically
(:func:`heubr_gait.files.write_atomic`, re-exported here), so a failed run
never leaves a file that looks complete.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from heubr_gait.comparison import CaseResult, evaluate_claims
from heubr_gait.files import write_atomic
from heubr_gait.force_split import METHOD_NAME
from heubr_gait.params import CONTACT_NAMES, HEUBR1, JOINT_NAMES
from heubr_gait.urdf import URDF_RELATIVE_PATH

BASE = ("base_x", "base_z", "base_pitch")


def timeseries_columns() -> list[str]:
    """Column names of ``timeseries.csv`` in order."""
    cols = ["t", "phase", *BASE, *(f"q_{j}" for j in JOINT_NAMES)]
    cols += [f"v_{n}" for n in (*BASE, *JOINT_NAMES)]
    cols += [f"a_{n}" for n in (*BASE, *JOINT_NAMES)]
    cols += [f"tau_{j}" for j in JOINT_NAMES]
    cols += [f"f_{c}_{ax}" for c in CONTACT_NAMES for ax in ("x", "z")]
    cols += ["zmp_x", "support_min_x", "support_max_x", "com_x", "com_z", "cop_x", "zmp_margin", "split_valid"]
    return cols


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
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(timeseries_columns())
    for k in range(n):
        row = [repr(float(cyc.t[k])), str(cyc.phase[k])]
        row += [repr(float(x)) for x in numeric[k]]
        row.append("1" if dyn.valid[k] else "0")
        writer.writerow(row)
    return buf.getvalue()


def _params_dict(params: Any) -> dict[str, Any]:
    out = dataclasses.asdict(params)
    if getattr(params, "Th", "missing") is None and hasattr(params, "th"):
        out["Th"] = params.th
    return out


def case_record(result: CaseResult) -> dict[str, Any]:
    """The ``cases[]`` entry of report.json for one case."""
    dyn = result.dynamics
    return {
        "name": result.case.name,
        "gait": result.case.gait,
        "params": _params_dict(result.case.params),
        "stable": dyn.stable,
        "min_zmp_margin_m": dyn.min_margin_m,
        "t_min_zmp_margin_s": dyn.t_min_margin_s,
        "invalid_split_samples": dyn.n_invalid,
        "samples": len(dyn.t),
        "peak_abs": result.peak_abs,
        "locked_joints": list(dyn.locked_joints),
        "driving_joints": list(dyn.driving_joints),
        "max_zmp_disagreement_m": _zmp_disagreement(result),
        "limit_violations": result.limit_violations(),
        "timeseries": f"{result.case.name}/timeseries.csv",
    }


def _zmp_disagreement(result: CaseResult) -> float:
    dyn = result.dynamics
    ok = dyn.valid & np.isfinite(dyn.cop_x)
    return float(np.max(np.abs(dyn.cop_x[ok] - dyn.zmp_x[ok]))) if ok.any() else math.nan


def report_dict(results: Sequence[CaseResult], friction: float) -> dict[str, Any]:
    """report.json as a dict."""
    return {
        "model": {"urdf": str(URDF_RELATIVE_PATH), "total_mass_kg": HEUBR1.total_mass},
        "force_distribution": METHOD_NAME,
        "friction_coefficient": friction,
        "cases": [case_record(r) for r in results],
        "claims": evaluate_claims({r.case.name: r for r in results}),
    }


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
    return f"### Peak |{quantity}| [{unit}]\n\n" + "\n".join(lines) + "\n"


def report_markdown(report: dict[str, Any], results: Sequence[CaseResult], figures: Sequence[str] = ()) -> str:
    """report.md: the tables, the verdicts and the claims."""
    out = ["# Gait comparison (section IV of the paper, reproduced)\n"]
    out.append(
        f"Model: `{report['model']['urdf']}`, total mass {report['model']['total_mass_kg']:.3f} kg. "
        f"Force split: {report['force_distribution']}, friction coefficient {report['friction_coefficient']}.\n"
    )
    out.append("## Cases and stability\n")
    out.append("| case | gait | D [m] | H [m] | Tc [s] | stable | min ZMP margin [m] | at t [s] | invalid splits |")
    out.append("|---|---|---|---|---|---|---|---|---|")
    for c in report["cases"]:
        p = c["params"]
        out.append(
            f"| {c['name']} | {c['gait']} | {p['D']:.3g} | {p['H']:.3g} | {p['Tc']:.3g} | "
            f"{'yes' if c['stable'] else '**no**'} | {c['min_zmp_margin_m']:.4f} | {c['t_min_zmp_margin_s']:.3f} | "
            f"{c['invalid_split_samples']} / {c['samples']} |"
        )
    out.append("")
    out.append("### Joint limits (our assumptions, docs/model.md; locked toes: position only)\n")
    for c in report["cases"]:
        if not c["limit_violations"]:
            out.append(f"- {c['name']}: within every limit.")
        for v in c["limit_violations"]:
            out.append(
                f"- {c['name']}: `{v['joint']}` {v['quantity']} reaches {v['value']:.3f} {v['unit']}, "
                f"beyond its limit {v['limit']:.3f} {v['unit']}."
            )
    out.append("")
    out.append(_table(results, "angle", "rad", ".4f"))
    out.append(_table(results, "velocity", "rad/s", ".4f"))
    out.append(_table(results, "torque", "N m", ".3f"))
    out.append("## The paper's comparisons, with our numbers\n")
    for claim in report["claims"]:
        verdict = "holds" if claim["holds"] else "**does not hold**"
        out.append(f"- {claim['claim']}: {verdict}. {claim['evidence']}.")
    if not report["claims"]:
        out.append("- (the cases given allow none of the paper's comparisons)")
    held = sum(c["holds"] for c in report["claims"])
    out.append(f"\n{held} of {len(report['claims'])} comparisons hold with our model.\n")
    if figures:
        out.append("## Figures\n")
        out.extend(f"![{Path(f).stem}]({f})" for f in figures)
    return "\n".join(out) + "\n"


def write_report(out_dir: Path, results: Sequence[CaseResult], friction: float, figures: Sequence[str] = ()) -> dict:
    """Write report.json and report.md (atomically) and return the report dict."""
    report = report_dict(results, friction)
    write_atomic(out_dir / "report.md", report_markdown(report, results, figures))
    write_atomic(out_dir / "report.json", json.dumps(report, indent=2, allow_nan=True) + "\n")
    return report
