"""report.md opens with the plain answer; robustness as counts of sets; nothing to compare without the paper's cases."""

from __future__ import annotations

import re

import pytest

import heubr_gait as hg
from heubr_gait.analysis.claims import attach_force_split_verdicts, evaluate_claims
from heubr_gait.analysis.comparison import with_force_split
from heubr_gait.reports.compare import answer_markdown, report_dict, report_markdown

DT = 0.01


@pytest.fixture(scope="module")
def paper_results() -> list[hg.CaseResult]:
    return [hg.run_case(hg.Case(name, gait, params), dt=DT) for name, (gait, params) in hg.PRESETS.items()]


def _report(results: list[hg.CaseResult], robustness_sets: int | None = None) -> dict:
    by_name = {r.case.name: r for r in results}
    claims = evaluate_claims(by_name)
    sharp = evaluate_claims({n: with_force_split(r, "min-torque") for n, r in by_name.items()})
    claims = attach_force_split_verdicts(claims, {"smooth": claims, "min-torque": sharp})
    if robustness_sets:
        claims = [c.with_robustness(robustness_sets, 11 / robustness_sets) for c in claims]
    robustness = {"sets": robustness_sets, "source": "test", "dt_s": DT} if robustness_sets else None
    return report_dict(results, 0.8, claims, robustness)


def _section(text: str, heading: str) -> list[str]:
    body = text.split(f"## {heading}\n", 1)[1].split("\n## ", 1)[0]
    return [line for line in body.splitlines() if line.strip()]


def test_the_report_opens_with_the_answer_before_any_table(paper_results):
    report = _report(paper_results)
    text = report_markdown(report, paper_results)
    assert text.index("## The answer") < text.index("## Cases and stability") < text.index("| case |")
    lines = _section(text, "The answer")
    assert 6 <= len(lines) <= 9, lines  # the robot's verdicts (stable, within limits) first, then the claims
    assert lines[0].startswith("- **What HEUBR_1 can and cannot do in these cases:** 4 of 5 stable (ZMP) and within")
    assert "A_D0.5 **exceeds** `right_ankle_joint` position" in lines[0]


def test_the_answer_states_the_toes_changes_in_percent_as_the_claims_compute_them(paper_results):
    report = _report(paper_results)
    answer = "\n".join(answer_markdown(report))
    c_vs_a = [
        c for c in report["claims"]
        if c["window"] == "double_support" and (c["subject"], c["reference"]) == ("C_D0.5", "A_D0.5")
    ]  # fmt: skip
    assert len(c_vs_a) == 9  # ankle, knee and hip: angle, velocity and torque (the abstract names ankle torques)
    line = next(x for x in answer.splitlines() if "gait C" in x and "gait A" in x)
    for c in c_vs_a:
        assert f"{100 * c['relative_difference']:+.1f} %" in line
    knee = next(c for c in c_vs_a if (c["joint"], c["quantity"]) == ("knee", "torque"))
    assert knee["holds"] is True and knee["relative_difference"] < -0.3  # the toe saves knee torque
    held = sum(c["holds"] is True for c in report["claims"] if c["window"] == "double_support")
    assert f"**{held} of 28 of the paper's comparisons hold** over double support" in answer
    ankle = next(c for c in c_vs_a if (c["joint"], c["quantity"]) == ("ankle", "angle"))
    assert ankle["by_construction"] and "holds by construction: ankle angle" in line
    knee_angle = next(c for c in c_vs_a if (c["joint"], c["quantity"]) == ("knee", "angle"))
    assert knee_angle["size"] == "marginal" and knee_angle["holds"] is False  # -2.8 % is not "much smaller"
    assert "knee angle -2.8 % (marginal, the paper says much smaller)" in line
    assert "`smooth` force split" in answer and "friction coefficient 0.8" in answer
    failed = [c for c in c_vs_a if c["holds"] is not True]
    if failed:
        assert "does not hold" in line


def test_the_answer_names_the_verdicts_that_depend_on_the_force_split(paper_results):
    report = _report(paper_results)
    answer = "\n".join(answer_markdown(report))
    flips = [c for c in report["claims"] if c["window"] == "double_support" and len(
        {str(v["holds"]) for v in c["by_force_distribution"].values()}) > 1]  # fmt: skip
    depends = [x for x in answer.splitlines() if x.startswith("- Depends on the force split: ")]
    assert len(depends) == (1 if flips else 0)  # one line, each verdict in it with its figure under each split
    for c in flips:
        assert f"{c['claim']} (`smooth`: " in depends[0]
    if not flips:
        assert "every verdict is the same" in answer


def test_robustness_is_a_count_of_sets_not_a_percentage(paper_results):
    text = report_markdown(_report(paper_results, robustness_sets=32), paper_results)
    assert "| 11 of 32 sets |" in text
    assert not re.search(r"\d+ % of 32", text)
    assert "in how many of 32 admissible parameter sets" in text


def test_a_run_without_the_papers_cases_says_there_is_nothing_to_compare():
    gait, params = hg.PRESETS["C_D0.5"]
    results = [hg.run_case(hg.Case("mine", gait, params.replace(D=0.45, Tc=1.6)), dt=DT)]
    text = report_markdown(report_dict(results, 0.8), results)
    answer = _section(text, "The answer")
    assert answer[0].startswith("- **What HEUBR_1 can and cannot do in these cases:** 0 of 1 stable")
    assert "Nothing to compare" in answer[1] and "This run's cases: mine." in text
    assert "Headline" not in text and "0 of 0" not in text
    assert "## Cases and stability" in text  # the tables are still there


def test_a_run_with_gait_a_only_says_the_toes_effect_is_not_measured(paper_results):
    results = paper_results[:2]  # A_D0.3 and A_D0.5
    answer = "\n".join(answer_markdown(_report(results)))
    assert "not measured: it needs the cases A_D0.5 and C_D0.5" in answer
    assert "Gait A at D = 0.5 m against 0.3 m" in answer


def test_the_answer_states_the_envelopes_step_and_speed_verdicts_when_given(paper_results):
    from heubr_gait.analysis.claims import envelope_claims

    gaits = {
        "A": {"max_D_at_Tc2_m": 0.62, "max_speed_mps": 0.87},
        "B": {"max_D_at_Tc2_m": 0.86, "max_speed_mps": 0.61},
        "C": {"max_D_at_Tc2_m": 0.87, "max_speed_mps": 0.62},
    }
    by_name = {r.case.name: r for r in paper_results}
    claims = evaluate_claims(by_name) + envelope_claims(gaits, "test")
    answer = "\n".join(answer_markdown(report_dict(paper_results, 0.8, claims)))
    assert "- Gait C realises a larger walking step than gait A (Tc = 2 s): holds (+40.3 %)." in answer
    assert "- Gait C realises a quicker walking speed than gait A: does not hold (-28.7 %)." in answer
    whole = [c for c in claims if c.window == "cycle" and c.quantity not in ("step", "speed") and c.applicable]
    assert len(whole) == 23  # the envelope's claims are stated on their own, not counted with the 23
    assert f"; {sum(c.holds is True for c in whole)} of 23 over the whole cycle" in answer


BY_CONSTRUCTION = re.compile(r"(\d+) by construction, (\d+) of them holding")


def test_the_answer_the_footer_and_the_headline_count_the_claims_by_construction_alike(paper_results):
    report = _report(paper_results)
    text = report_markdown(report, paper_results)
    ds = [c for c in report["claims"] if c["window"] == "double_support" and c["applicable"]]
    built = [c for c in ds if c["by_construction"]]
    expected = (str(len(built)), str(sum(c["holds"] is True for c in built)))
    assert expected == ("2", "1")  # C vs A's ankle angle holds, B vs C's rear ankle torque (a tie) does not
    answer = "\n".join(_section(text, "The answer"))
    footer = next(x for x in text.splitlines() if x.startswith("19 of 28 comparisons hold over double support"))
    final = next(x for x in text.splitlines() if x.startswith("**Headline:"))
    for where in (answer, footer, final):
        assert BY_CONSTRUCTION.findall(where) == [expected], where
    assert "of them by construction" not in text  # the one wording, never the held-only count on its own


def test_a_same_angles_size_follows_the_thresholds_of_its_difference_the_toe_named_beside_it(paper_results):
    from heubr_gait.analysis.claims import size_class

    report = _report(paper_results)
    with_difference = [c for c in report["claims"] if c["relative_difference"] is not None]
    assert all(c["size"] == size_class(c["relative_difference"]) for c in with_difference)
    same = {c["window"]: c for c in report["claims"] if c["quantity"] == "same_angles"}
    # -1.2 % over double support (a hip), -0.2 % over the cycle (a knee): the toe C bends fails the claim by itself
    assert same["double_support"]["relative_difference"] == pytest.approx(-0.012, abs=0.002)
    assert same["cycle"]["relative_difference"] == pytest.approx(-0.002, abs=0.001)
    assert (same["double_support"]["size"], same["cycle"]["size"]) == ("marginal", "tie")
    assert all(c["holds"] is False for c in same.values())
    text = report_markdown(report, paper_results)
    row = next(x for x in text.splitlines() if x.startswith("| the angle of every joint") and "cycle [0.000" in x)
    cells = [x.strip() for x in row.split(" | ")]
    assert cells[3].startswith("-0.2 % over the joints both move; `right_toe_joint` 0.28"), cells[3]
    assert cells[3].endswith(" rad where B_D0.5 keeps 0"), cells[3]
    assert cells[4] == "tie"


def _model_line(text: str) -> str:
    return next(x for x in text.splitlines() if x.startswith("Model: "))


def test_the_model_line_names_the_force_split_the_run_used_and_describes_that_one(paper_results):
    from heubr_gait.analysis.comparison import with_force_split

    smooth = report_markdown(_report(paper_results), paper_results)
    line = _model_line(smooth)
    assert "Force split `smooth`: contact transitions over 0.2 s" in line, line
    assert "with the `smooth` force split" in smooth
    sharp_results = [with_force_split(r, "min-torque") for r in paper_results]
    sharp = report_markdown(report_dict(sharp_results, 0.8), sharp_results)
    line = _model_line(sharp)
    assert "Force split `min-torque`: minimum sum of squared driving torques" in line, line
    assert "contact transitions" not in line and "with the `min-torque` force split" in sharp


def test_a_b_vs_c_peak_before_the_divergence_is_a_tie_by_construction_only_where_the_peaks_tie(paper_results):
    import dataclasses

    from heubr_gait.analysis import claims

    by_name = {r.case.name: r for r in paper_results}
    c, b = by_name["C_D0.5"], by_name["B_D0.5"]
    same = claims._peak_claim(c, b, "torque", "rear_ankle", "smaller", "double_support", "rear ankle torque")
    assert same.size == "tie" and "tie by construction" in same.by_construction
    # the same motion with 5 % more torque (as a split that reads the contact timing may give): no tie, no reason
    louder = dataclasses.replace(c, dynamics=dataclasses.replace(c.dynamics, tau=1.05 * c.dynamics.tau))
    other = claims._peak_claim(louder, b, "torque", "rear_ankle", "smaller", "double_support", "rear ankle torque")
    assert other.relative_difference == pytest.approx(0.05 + 1.05 * same.relative_difference, abs=1e-9)
    assert other.size == "marginal" and other.by_construction is None
