#!/usr/bin/env python3
"""The verdicts with and without the search's 0.1 rad floor on the rear foot's pitch at Th.

Give the parameter-set file drawn without the floor
(``scripts/sample_parameter_sets.py --pitch-floor 0 --out nofloor.json``); the committed file is the one
with it. For each sample: the claims at its B/C preset (rounded to 4 decimals, as the presets are) and in
how many of its sets each claim holds (at ``ROBUSTNESS_DT_S``). Prints a Markdown table; rows where the
preset's verdict moves, or the count by 5 sets or more, are in bold.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from heubr_gait.analysis.cases import PAPER_CASES
from heubr_gait.analysis.claims import attach_robustness, evaluate_claims
from heubr_gait.analysis.comparison import Case, run_case
from heubr_gait.cli.helptext import more_in_docs
from heubr_gait.planning.gait_params import PRESETS
from heubr_gait.robots import robot
from heubr_gait.studies.parameter_sets import DEFAULT_PATH, PAPER_STATED_BC, ParameterSets, load_parameter_sets
from heubr_gait.studies.robustness import ROBUSTNESS_DT_S, claims_over_sets


def _claims(sets: ParameterSets) -> list[dict[str, Any]]:
    rob = robot("heubr1")
    preset = {k: round(v, 4) for k, v in sets.preset_bc.items()}
    results = {}
    for name in PAPER_CASES:
        gait, params = PRESETS[name]
        params = params if gait == "A" else params.replace(**preset)
        results[name] = run_case(Case(name, gait, params), dt=1e-3, robot=rob)
    claims = attach_robustness(evaluate_claims(results), claims_over_sets(sets, ROBUSTNESS_DT_S, robot=rob))
    return [c.to_dict() for c in claims]


def _count(claim: dict[str, Any]) -> int:
    rob = claim["robustness"]
    return round(rob["holds_fraction"] * rob["sets"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, epilog=more_in_docs("gaits.md"), formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("without", type=Path, help="the parameter-set file drawn with --pitch-floor 0")
    args = parser.parse_args(argv)
    samples = {"with": load_parameter_sets(DEFAULT_PATH), "without": load_parameter_sets(args.without)}
    for label, sets in samples.items():
        pitch = [math.pi / 2 - PAPER_STATED_BC["alpha"] - v["psi1"] for v in sets.sets["BC"]]
        preset_pitch = math.pi / 2 - PAPER_STATED_BC["alpha"] - sets.preset_bc["psi1"]
        print(
            f"{label} the floor: rear-foot pitch at Th {min(pitch):.3f}-{max(pitch):.3f} rad in the sample, "
            f"{preset_pitch:.4f} rad at the preset\n"
        )
    floor, free = (_claims(s) for s in samples.values())
    n_with, n_without = samples["with"].n_sets, samples["without"].n_sets
    print("| claim | window | preset, floor | preset, no floor | sets, floor | sets, no floor |")
    print("|---|---|---|---|---|---|")
    for a, b in zip(floor, free, strict=True):
        if a["robustness"] is None or b["robustness"] is None:  # a claim not applicable in its window
            continue
        moved = a["holds"] != b["holds"] or abs(_count(a) - _count(b)) >= 5
        text = f"**{a['claim']}**" if moved else a["claim"]
        print(
            f"| {text} | {a['window']} {a.get('statistic', '')} | {a['holds']} | {b['holds']} "
            f"| {_count(a)}/{n_with} | {_count(b)}/{n_without} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
