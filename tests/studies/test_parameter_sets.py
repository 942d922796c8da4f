"""The committed admissible parameter sets: reproducible within a tolerance, inside the paper's restrictions,
and feasible."""

from __future__ import annotations

import json
import math

import pytest

from heubr_gait.analysis.comparison import Case, check_case_result, run_case
from heubr_gait.gaits import PRESETS
from heubr_gait.robots import load_limits, robot
from heubr_gait.studies.parameter_sets import (
    BC_FIELDS,
    DEFAULT_PATH,
    PAPER_STATED_BC,
    BCSearch,
    draw_parameter_sets,
    dumps,
    load_parameter_sets,
)
from support.artefacts import assert_same_json

SETS = load_parameter_sets()
DATA = json.loads(DEFAULT_PATH.read_text())


def test_the_b_and_c_presets_are_the_searchs_best_set_rounded() -> None:
    for name in ("B_D0.5", "C_D0.5"):
        _, p = PRESETS[name]
        for field in BC_FIELDS:
            assert getattr(p, field) == round(SETS.preset_bc[field], 4), (name, field)
        for field, value in PAPER_STATED_BC.items():
            assert getattr(p, field) == value
        assert p.foot_flat_fraction == 1.0 and p.Th is None and p.event_order == "paper"


@pytest.mark.parametrize("name", ["B_D0.5", "C_D0.5"])
def test_the_rounded_presets_are_within_every_limit_at_1_ms(name: str) -> None:
    gait, params = PRESETS[name]
    check = check_case_result(run_case(Case(name, gait, params)), load_limits())
    assert check.feasible, check.worst()
    assert check.min_zmp_margin_m >= 0.01


def test_there_are_at_least_30_sets_per_gait_all_admissible() -> None:
    assert len(SETS.sets["BC"]) >= 30 and len(SETS.sets["A"]) >= 30
    a = PAPER_STATED_BC["alpha"]
    min_pitch = DATA["search"]["min_rear_pitch_at_Th"]
    for values in SETS.sets["BC"]:
        p = PRESETS["C_D0.5"][1].replace(**values)  # validated on construction (restrictions, event order)
        assert p.heel_off_fraction < p.foot_flat_fraction == 1.0
        assert math.pi / 2 - a - p.psi1 >= min_pitch  # C's toe joint bends by Th
    for values in SETS.sets["A"]:
        td = PRESETS["A_D0.5"][1].Td
        assert 0.3 * td <= values["Th"] <= 0.7 * td and 0.02 <= values["clearance"] <= 0.08
    # the sets differ from each other (the sample is spread out, not one point repeated)
    assert len({tuple(sorted(v.items())) for v in SETS.sets["BC"]}) == len(SETS.sets["BC"])


@pytest.mark.parametrize("i", [0, 7, 15, 31])
def test_sampled_bc_sets_are_feasible_for_both_gaits_at_1_ms(i: int) -> None:
    values = SETS.sets["BC"][i]
    for gait in "BC":
        params = PRESETS[f"{gait}_D0.5"][1].replace(**values)
        check = check_case_result(run_case(Case(gait, gait, params)), load_limits())
        assert check.feasible, (gait, i, check.worst())


@pytest.mark.slow
def test_every_committed_bc_set_is_within_every_limit_for_both_gaits_at_1_ms() -> None:
    # what the file claims of its whole sample, re-verified by planning each set again (not by searching again)
    limits = load_limits()
    for i, values in enumerate(SETS.sets["BC"]):
        for gait in "BC":
            check = check_case_result(run_case(Case(gait, gait, PRESETS[f"{gait}_D0.5"][1].replace(**values))), limits)
            assert check.feasible and check.min_zmp_margin_m >= 0.01, (gait, i, check.worst())


@pytest.mark.slow
def test_rerunning_the_search_agrees_with_the_committed_file_by_numbers_within_1e_9() -> None:
    # the same seeds and settings give the same presets and the same sample (about 3 minutes), up to the last
    # digits a search's arithmetic may differ in between CPUs
    fresh = json.loads(dumps(draw_parameter_sets(BCSearch(**DATA["search"]), robot("heubr1"))))
    assert_same_json(DATA, fresh, "parameter_sets.json against a fresh draw", "scripts/sample_parameter_sets.py")
