"""Every named robot's cases: scaled ones clipped to the paper's restrictions (and saying so), searched ones
committed for every robot with the search's outcome (within every limit, or the binding limit)."""

from __future__ import annotations

import json
import math

import pytest

import heubr_gait as hg
from heubr_gait.analysis.cases import RESTRICTION_EDGE_RAD, SCALED_ORIGIN, restriction_clips, scaled_paper_cases
from heubr_gait.analysis.comparison import check_case_result
from heubr_gait.gaits import PRESETS, UNUSED_FIELDS
from heubr_gait.robots import limits_from_urdf, robot_names
from heubr_gait.robots.params import HEUBR1
from heubr_gait.studies.parameter_sets import BC_FIELDS, BCSearch, _merit, check_set
from heubr_gait.studies.robot_sets import (
    A_FIELDS,
    A_H_RANGE,
    load_robot_sets,
    robot_paper_cases,
    robot_sets_path,
    search_robot,
)

SEARCHED = [n for n in robot_names() if n != "heubr1"]
STEEP_HEELS = {"alexander": 0.1567, "human": 0.0405}
"""The robots whose shifted varphi1 leaves ``varphi1 < 0``: its value [rad] (4 decimals) as the planner refused it."""


@pytest.mark.parametrize("name", robot_names())
def test_every_robots_scaled_cases_are_admissible_and_only_steep_heels_are_clipped(name):
    r = hg.robot(name)
    cases = scaled_paper_cases(r)
    clips = restriction_clips(r, PRESETS["B_D0.5"][1])
    if name not in STEEP_HEELS:
        assert clips == ()
        assert {c.origin for c in cases} == {"the paper's preset" if name == "heubr1" else SCALED_ORIGIN}
        return
    # the shift that keeps HEUBR_1's foot pitch, computed here from the two heel bars
    shifted = PRESETS["B_D0.5"][1].varphi1 + r.params.alpha - HEUBR1.alpha
    assert shifted > 0.0 and round(shifted, 4) == STEEP_HEELS[name]
    (clip,) = clips
    assert (clip.field, clip.shifted, clip.value) == ("varphi1", shifted, -RESTRICTION_EDGE_RAD)
    assert clip.field in UNUSED_FIELDS["A"]  # gait A does not use the clipped angle
    words = (
        f"varphi1 clipped to the restriction alpha - pi/2 = {r.params.alpha - math.pi / 2:.4f} < varphi1 < 0 rad: "
        f"{shifted:.4f} -> -0.0100 rad (moved {-RESTRICTION_EDGE_RAD - shifted:+.4f} rad; gait A does not use it)"
    )
    for c in cases:
        assert c.params.varphi1 == -RESTRICTION_EDGE_RAD
        assert c.origin == f"{SCALED_ORIGIN}; {words}"
    # the other angles keep HEUBR_1's foot pitch exactly: their distance to the ball bar is HEUBR_1's
    c = cases[3].params
    assert c.psi1 + r.params.alpha_ball == pytest.approx(PRESETS["C_D0.5"][1].psi1 + HEUBR1.alpha, abs=1e-15)
    assert c.phi1 + r.params.alpha_ball == pytest.approx(PRESETS["C_D0.5"][1].phi1 + HEUBR1.alpha, abs=1e-15)


@pytest.mark.parametrize("name", SEARCHED)
def test_every_robot_but_heubr1_has_committed_searched_sets_with_their_outcome(name):
    data = json.loads(robot_sets_path(name).read_text())
    assert data["robot"] == name and set(data["values"]) == set(data["outcome"]) == {"A_D0.3", "A_D0.5", "BC"}
    assert set(data["values"]["BC"]) == set(BC_FIELDS)
    r = hg.robot(name)
    k = r.params.leg_length / HEUBR1.leg_length
    for role in ("A_D0.3", "A_D0.5"):
        a = data["values"][role]
        assert set(a) == set(A_FIELDS) and A_H_RANGE[0] * k <= a["H"] <= A_H_RANGE[1] * k
    for key, outcome in data["outcome"].items():
        gaits = "BC" if key == "BC" else "A"
        assert set(outcome["binding"]) == set(gaits)
        if outcome["within_limits"]:
            assert all(b is None for b in outcome["binding"].values())
            continue
        assert data["stats"][key]["feasible_coarse"] == data["stats"][key]["rejected_at_1ms"]
        for g in gaits:  # a limit's name (the candidate was planned), the most used one, over 1
            (top, usage), *_ = outcome["worst"][g]
            assert outcome["binding"][g] == top and usage > 1.0, (key, g)


@pytest.mark.parametrize("name", SEARCHED)
def test_every_searched_case_is_within_every_limit_exactly_when_its_file_says_so(name):
    r = hg.robot(name)
    sets = load_robot_sets(name)
    limits = limits_from_urdf(robot=r)  # the search's: every URDF limit, ZMP margin >= 10 mm
    for case in robot_paper_cases(r)[0]:
        outcome = sets.outcome[sets.key(case.paper_case)]
        check = check_case_result(hg.run_case(case, dt=1e-3, robot=r), limits)
        assert check.feasible == outcome["within_limits"], (name, case.name, check.worst())
        if not check.feasible:  # the least-violating candidate's recorded usages, re-verified within 1e-6
            assert check.binding == outcome["binding"][case.gait]
            recorded = outcome["worst"][case.gait]
            assert [n for n, _ in check.worst()] == [n for n, _ in recorded], (name, case.name)
            assert [u for _, u in check.worst()] == pytest.approx([u for _, u in recorded], rel=1e-6)
            words = f"found for {case.name}, the least-violating candidate (binding at 1 ms: {check.binding})"
            assert words in case.origin


def _objective(r: hg.Robot, values: dict, key: str) -> float:
    """The search's merit [m, or a penalty] of the committed or re-searched ``values`` of search ``key`` at 1 ms."""
    cases = {c.paper_case: c for c in scaled_paper_cases(r)}
    gaits = "BC" if key == "BC" else "A"
    base = cases["B_D0.5" if key == "BC" else key].params
    return _merit(check_set(r, base.replace(**values), gaits, limits_from_urdf(robot=r), 1e-3))


@pytest.mark.slow
def test_searching_romeo_again_finds_no_set_within_its_limits_and_a_candidate_as_good_as_the_committed_one():
    # the claim "no set within every limit" re-verified by a second search; its result compared by its objective
    # (within 1e-6 relative), not bit for bit: the last digits of a search differ between CPUs
    r = hg.robot("romeo")
    committed = json.loads(robot_sets_path("romeo").read_text())
    again = search_robot(r, BCSearch(**committed["search"]))
    for key in ("A_D0.3", "A_D0.5", "BC"):
        assert again["outcome"][key]["within_limits"] is committed["outcome"][key]["within_limits"] is False
        assert again["outcome"][key]["binding"] == committed["outcome"][key]["binding"]
        mine, theirs = _objective(r, again["values"][key], key), _objective(r, committed["values"][key], key)
        assert mine == pytest.approx(theirs, rel=1e-6), key
