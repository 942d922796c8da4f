"""Gaits searched for the reduced robots under their own limits: the committed sets, what compare-gaits does
with them."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import heubr_gait as hg
from heubr_gait.analysis.cases import SCALED_ORIGIN, leg_ratio, scaled_paper_cases
from heubr_gait.analysis.comparison import check_case_result
from heubr_gait.cli.compare import main as compare_main
from heubr_gait.robots import limits_from_urdf
from heubr_gait.robots.toe import ToeSplit
from heubr_gait.studies import robot_sets
from heubr_gait.studies.robot_sets import A_H_RANGE, load_robot_sets, robot_paper_cases
from heubr_gait.studies.verdicts import exceeded_limits
from support.paths import ROOT
from support.robots import NAMED, REDUCED_NAMES

SEARCHED = tuple(n for n in NAMED if load_robot_sets(n) is not None)
"""The robots with a committed searched set (data/robot_sets.json)."""
NOT_WITHIN_LIMITS = {"romeo": 0, "simple_humanoid": 0, "human": 1}
"""The robots whose searched set the search could not bring within every limit: how many of their 4 searched
cases are within every limit at 1 ms (docs/robots.md says so)."""


@pytest.mark.parametrize("name", SEARCHED)
def test_the_searched_cases_keep_the_scaled_step_and_timing_and_share_b_and_cs_values(name):
    r = hg.robot(name)
    searched, origin = robot_paper_cases(r)
    scaled = scaled_paper_cases(r)
    assert origin == "searched"
    assert all(c.origin.startswith(f"searched for {name} under its own limits") for c in searched)
    for s, c in zip(searched, scaled, strict=True):
        assert (s.name, s.role, s.gait) == (c.name, c.role, c.gait)
        for field in ("D", "Tc", "beta", "mu", "alpha", "alpha_ball", "Th", "clearance", "foot_flat_fraction"):
            assert getattr(s.params, field) == getattr(c.params, field), (s.name, field)
    b, c = searched[2].params, searched[3].params
    assert b.H == scaled[2].params.H and b == c.replace(gamma=b.gamma)  # one shared B/C set (gamma: C's own)
    k = leg_ratio(r)
    for a in searched[:2]:
        assert A_H_RANGE[0] * k <= a.params.H <= A_H_RANGE[1] * k
        assert abs(a.params.x_h1) <= a.params.D / 2 and abs(a.params.x_h3) <= a.params.D / 2


@pytest.mark.parametrize("name", [n for n in SEARCHED if n not in NOT_WITHIN_LIMITS])
def test_every_searched_case_is_stable_and_within_every_limit_at_1_ms_and_beats_the_scaled_margin(name):
    r = hg.robot(name)
    limits = limits_from_urdf(robot=r)  # the search's: every URDF limit, ZMP margin >= 10 mm
    margins = {}
    for origin, cases in (("searched", robot_paper_cases(r)[0]), ("scaled", scaled_paper_cases(r))):
        for case in cases:
            result = hg.run_case(case, dt=1e-3, robot=r)
            if origin == "searched":
                check = check_case_result(result, limits)
                assert check.feasible, (case.name, check.worst())
                assert result.dynamics.stable and exceeded_limits(result) == []
            margins[origin, case.paper_case] = result.dynamics.min_margin_m
    # the criterion: the least margin of B and C (and of each A) is larger than the scaled start's
    least = {o: min(margins[o, "B_D0.5"], margins[o, "C_D0.5"]) for o in ("searched", "scaled")}
    assert least["searched"] > least["scaled"] + 0.01
    for role in ("A_D0.3", "A_D0.5"):
        assert margins["searched", role] > margins["scaled", role]


@pytest.mark.parametrize("name", sorted(NOT_WITHIN_LIMITS))
def test_a_robot_the_search_fell_short_on_has_as_many_cases_within_every_limit_as_documented(name):
    assert set(NOT_WITHIN_LIMITS) <= set(SEARCHED)
    r = hg.robot(name)
    within = [check_case_result(hg.run_case(case, dt=1e-3, robot=r), r.limits).feasible
              for case in robot_paper_cases(r)[0]]  # fmt: skip
    assert len(within) == 4 and sum(within) == NOT_WITHIN_LIMITS[name]


def test_a_robot_without_a_committed_set_takes_the_scaled_cases_and_says_so():
    assert load_robot_sets("heubr1") is None
    assert SEARCHED == REDUCED_NAMES  # every reduced robot of the registry has its committed set
    g1 = hg.robot("g1", ToeSplit(ball_fraction=0.8))  # a toe split of its own: not the committed robot
    cases, origin = robot_paper_cases(g1)
    assert origin == "scaled" and {c.origin for c in cases} == {SCALED_ORIGIN}
    assert [c.params for c in cases] == [c.params for c in scaled_paper_cases(g1)]


@pytest.mark.slow
def test_compare_gaits_runs_g1s_searched_cases_and_names_their_origin(tmp_path, monkeypatch):
    argv = ["-q", "--no-animation", "--no-figures", "--no-robustness", "--dt", "0.004", "--robot", "g1"]
    assert compare_main(["--out", str(tmp_path / "searched"), *argv]) == 0
    report = json.loads((tmp_path / "searched" / "report.json").read_text())
    assert all(c["params_origin"].startswith("searched for g1") for c in report["cases"])
    assert all(c["stable"] and c["within_limits"] and c["at_step"] is None for c in report["cases"])
    md = (tmp_path / "searched" / "report.md").read_text()
    assert "From: searched for g1 under its own limits (heubr_gait/data/parameter_sets_g1.json)." in md
    # without a committed set: the scaled cases, said so; G1's scaled B and C exceed its ankle effort
    monkeypatch.setattr(robot_sets, "load_robot_sets", lambda name, path=None: None)
    assert compare_main(["--out", str(tmp_path / "scaled"), *argv]) == 0
    report = json.loads((tmp_path / "scaled" / "report.json").read_text())
    assert {c["params_origin"] for c in report["cases"]} == {SCALED_ORIGIN}
    by = {c["name"]: c for c in report["cases"]}
    assert [v["quantity"] for v in by["B_D0.32"]["exceeded"]] == ["effort"]
    md = (tmp_path / "scaled" / "report.md").read_text()
    assert f"From: {SCALED_ORIGIN}." in md and "B_D0.32 **exceeds** `right_ankle_joint` effort" in md


@pytest.mark.slow
def test_rerunning_g1s_search_agrees_with_its_committed_file_by_numbers_not_text():
    script = ROOT / "scripts" / "sample_parameter_sets.py"
    done = subprocess.run(
        [sys.executable, str(script), "--robot", "g1", "--check", "--quiet"],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "agrees with the committed file (every number within 1e-09 relative)" in done.stderr


@pytest.mark.slow
def test_the_robot_option_of_the_sampling_script_refuses_an_unknown_robot_in_one_line():
    script = ROOT / "scripts" / "sample_parameter_sets.py"
    done = subprocess.run(
        [sys.executable, str(script), "--robot", "nao", "--check"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "nao" in done.stderr
