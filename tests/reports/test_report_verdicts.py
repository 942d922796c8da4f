"""Reports that say what a robot can and cannot do: case names from the real step, where each joint's limits come
from, two verdicts per case (stable, within limits) with what is exceeded, and the search at a failing step."""

from __future__ import annotations

import json

import pytest

import heubr_gait as hg
from heubr_gait.analysis.cases import case_name, paper_cases, scaled_paper_cases, step_words
from heubr_gait.analysis.claims import evaluate_claims
from heubr_gait.cli.compare import main as compare_main
from heubr_gait.reports.verdicts_markdown import limits_heading
from heubr_gait.studies.verdicts import exceeded_limits, search_at_step

DT = 0.004


def test_a_scaled_case_is_named_from_its_own_step_and_stands_for_the_papers_case():
    assert (step_words(0.3183028762151243), step_words(0.5), step_words(0.3), step_words(1.0)) == (
        "0.32",
        "0.5",
        "0.3",
        "1",
    )
    assert case_name("A", 0.318) == "A_D0.32"
    for name, expected in (
        ("heubr1", ["A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5"]),
        ("talos", ["A_D0.21", "A_D0.35", "B_D0.35", "C_D0.35"]),
        ("g1", ["A_D0.19", "A_D0.32", "B_D0.32", "C_D0.32"]),
    ):
        cases = scaled_paper_cases(hg.robot(name))
        assert [c.name for c in cases] == expected
        assert [c.paper_case for c in cases] == ["A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5"]
        for c in cases:  # the name says the real step, to 2 decimals
            assert abs(float(c.name.split("_D")[1]) - c.params.D) <= 0.005
    assert [c.name for c in paper_cases()] == [c.paper_case for c in paper_cases()]


@pytest.fixture(scope="module")
def g1_results() -> list[hg.CaseResult]:
    r = hg.robot("g1")
    return [hg.run_case(c, dt=DT, robot=r) for c in scaled_paper_cases(r, {"dt": DT})]


def test_the_claims_of_scaled_cases_name_them_by_their_own_names_and_steps(g1_results):
    claims = evaluate_claims({r.case.name: r for r in g1_results})
    names = {r.case.name for r in g1_results}
    assert len(claims) == 66  # every claim of the paper's four cases, window by window
    assert all(c.subject in names and (c.reference is None or c.reference in names) for c in claims)
    texts = {c.claim for c in claims}
    assert "gait A at D = 0.32 m needs a much larger torque at the knee than at D = 0.19 m" in texts
    assert "gait C needs a much smaller torque at the knee than gait A at D = 0.32 m" in texts
    assert not any("D0.5" in c.subject or "D = 0.5 m" in c.claim for c in claims)
    # the same claims as by the paper's names: only the names differ
    renamed = [hg.Case(r.case.role, r.case.gait, r.case.params) for r in g1_results]
    by_role = evaluate_claims({c.name: hg.CaseResult(c, r.cycle, r.dynamics, r.robot) for c, r in
                               zip(renamed, g1_results, strict=True)})  # fmt: skip
    assert [(c.holds, c.relative_difference) for c in claims] == [(c.holds, c.relative_difference) for c in by_role]


def test_g1s_b_and_c_exceed_its_ankle_effort_and_say_so_with_the_urdf_as_source(g1_results):
    by = {r.case.name: r for r in g1_results}
    limit = hg.robot("g1").joint_limits["right_ankle_joint"].effort_nm
    assert limit == 35.0
    for name, low, high in (("B_D0.32", 38.0, 38.8), ("C_D0.32", 35.2, 36.0)):
        r = by[name]
        assert r.dynamics.stable
        exceeded = exceeded_limits(r)
        assert [(v["joint"], v["quantity"], v["source"]) for v in exceeded] == [("right_ankle_joint", "effort", "urdf")]
        value = float(abs(r.dynamics.tau[:, 6]).max())  # right ankle: the 7th joint
        assert exceeded[0]["value"] == value and low < value < high and exceeded[0]["limit"] == limit
    assert exceeded_limits(by["A_D0.19"]) == []
    assert not by["A_D0.32"].dynamics.stable


def test_the_limits_heading_says_per_joint_where_the_limits_come_from():
    g1 = hg.robot("g1")
    heading = limits_heading(g1.limits_source)
    assert heading == (
        "### Joint limits (hip, knee and ankle: from the robot's URDF; toe: our assumptions, docs/robots.md; "
        "locked toes: position only)"
    )
    assert "our assumptions, docs/model.md" in limits_heading(hg.robot("heubr1").limits_source)
    odd = {**g1.limits_source, "left_knee_joint": "assumed"}
    assert "`right_knee_joint`" in limits_heading(odd) and "`left_knee_joint`" in limits_heading(odd)


def test_the_search_at_a_failing_step_finds_a_stable_a_for_g1_and_names_the_binding_limit_of_b(g1_results):
    by = {r.case.name: r for r in g1_results}
    a = search_at_step(by["A_D0.32"])
    assert a.feasible and a.binding is None and a.min_zmp_margin_m >= 0.01
    assert (a.D, a.Tc) == (by["A_D0.32"].case.params.D, by["A_D0.32"].case.params.Tc)
    # confirmed independently: the parameters found, run as a case, are stable and within every limit
    found = hg.run_case(hg.Case("found", "A", hg.GaitParameters(**a.params)), robot=hg.robot("g1"))
    assert found.dynamics.stable and exceeded_limits(found) == []
    b = search_at_step(by["B_D0.32"])
    assert not b.feasible and b.binding == "right_ankle_joint position"


@pytest.mark.slow
def test_compare_gaits_reports_both_verdicts_and_the_exceeded_limits_in_json_and_at_the_top(tmp_path, monkeypatch):
    from heubr_gait.studies import robot_sets

    # G1's cases scaled from HEUBR_1's presets (as without its committed searched set), which exceed its limits
    monkeypatch.setattr(robot_sets, "load_robot_sets", lambda name, path=None: None)
    argv = ["--out", str(tmp_path), "-q", "--no-animation", "--no-figures", "--no-robustness", "--robot", "g1"]
    assert compare_main(argv) == 0
    report = json.loads((tmp_path / "report.json").read_text())
    cases = {c["name"]: c for c in report["cases"]}
    assert list(cases) == ["A_D0.19", "A_D0.32", "B_D0.32", "C_D0.32"]
    assert [c["role"] for c in report["cases"]] == ["A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5"]
    for c in report["cases"]:
        assert c["within_limits"] == (not c["exceeded"])
        assert c["exceeded"] == [{**v, "source": "urdf"} for v in c["limit_violations"]]  # no friction shortfall
        assert (c["at_step"] is None) == (c["stable"] and c["within_limits"])
    b = cases["B_D0.32"]
    assert b["stable"] and not b["within_limits"] and b["binding"] == "right_ankle_joint effort"
    assert b["exceeded"][0]["value"] == pytest.approx(38.37, abs=0.05)
    assert b["at_step"]["feasible"] is False and b["at_step"]["binding"] == "right_ankle_joint position"
    assert cases["A_D0.32"]["binding"] == "zmp margin" and cases["A_D0.32"]["at_step"]["feasible"] is True
    claims = report["claims"]
    assert {c["subject"] for c in claims} <= set(cases)
    md = (tmp_path / "report.md").read_text()
    answer = md.split("## The answer\n", 1)[1].split("\n## ", 1)[0].strip().splitlines()
    first = answer[0]
    assert first.startswith("- **What G1 can and cannot do in these cases:** 1 of 4 stable (ZMP) and within every")
    assert "B_D0.32 **exceeds** `right_ankle_joint` effort 38.4 N m (limit 35 N m, URDF)" in first
    assert "C_D0.32 **exceeds** `right_ankle_joint` effort 35.6 N m (limit 35 N m, URDF)" in first
    assert "A_D0.32 **not stable** (least ZMP margin -35." in first
    assert "| B_D0.32 | B | 0.318 | 0.605 | 1.6 | yes | **no** |" in md
    assert "hip, knee and ankle: from the robot's URDF" in md and "our assumptions, docs/model.md" not in md
    assert "The driven toe (gait C) against flat feet (gait A) at D = 0.32 m" in md


def test_too_little_friction_is_an_exceeded_limit_named_friction_and_binds():
    from heubr_gait.reports.compare import report_dict, report_markdown
    from heubr_gait.studies.verdicts import case_verdicts

    gait, params = hg.PRESETS["C_D0.5"]
    results = [hg.run_case(hg.Case("C_D0.5", gait, params), dt=0.01, friction=mu) for mu in (0.3, 0.1)]
    assert case_verdicts(results[0]) == {"within_limits": True, "exceeded": [], "binding": None}
    slippery = case_verdicts(results[1])
    assert results[1].dynamics.min_margin_m > 0.03  # the ZMP stays inside: only the friction cone fails
    short = int((~results[1].dynamics.valid).sum())
    assert short > 10
    assert slippery == {
        "within_limits": False,
        "exceeded": [
            {"joint": None, "quantity": "friction", "value": short, "limit": 0, "unit": "samples",
             "friction_coefficient": 0.1, "source": "run"}
        ],
        "binding": "friction",
    }  # fmt: skip
    text = report_markdown(report_dict(results[1:], 0.1), results[1:])
    assert f"C_D0.5 **not stable** (least ZMP margin 40.3 mm, {short} samples without a valid force split)" in text
    assert f"friction ({short} samples without a force split in the cone, mu = 0.1)" in text


def test_a_case_of_a_case_file_is_not_searched_at_its_step():
    from heubr_gait.studies.verdicts import searches_at_steps

    gait, params = hg.PRESETS["A_D0.5"]  # beyond HEUBR_1's right ankle range: a paper case that fails
    mine = hg.run_case(hg.Case("mine", gait, params), dt=0.01)
    paper = hg.run_case(hg.Case("A_D0.5", gait, params, role="A_D0.5"), dt=0.01)
    assert exceeded_limits(mine) and exceeded_limits(paper)
    found = searches_at_steps([mine, paper])
    assert list(found) == ["A_D0.5"] and found["A_D0.5"].feasible
