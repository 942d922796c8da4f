"""The paper's event order for gaits B and C is a validated restriction; the old order needs an explicit option."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from heubr_gait.cli.compare import main as compare_main
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.planning.contacts import event_times
from heubr_gait.planning.gait_params import PRESETS, GaitParameters


@pytest.mark.parametrize("name", ["B_D0.5", "C_D0.5"])
def test_the_presets_follow_the_papers_event_order(name: str) -> None:
    gait, p = PRESETS[name]
    ev = event_times(gait, p)
    # heel strike <= rear heel off < front foot flat <= Th, as section II and Table I read
    assert ev["heel_strike"] == 0.0 <= ev["heel_off"] < ev["foot_flat"] <= p.th
    assert ev["foot_flat"] == p.th  # Table I: the front foot is flat at Th
    assert p.event_order == "paper" and p.is_paper_order
    if gait == "C":
        assert ev["ball_to_tip"] == ev["foot_flat"]


@pytest.mark.parametrize(("heel_off", "foot_flat"), [(0.5, 0.5), (0.8, 0.6), (0.99, 0.2)])
def test_the_reversed_order_is_refused_naming_both_fields(heel_off: float, foot_flat: float) -> None:
    with pytest.raises(InvalidParameter) as info:
        GaitParameters(heel_off_fraction=heel_off, foot_flat_fraction=foot_flat)
    assert info.value.field == "heel_off_fraction"
    assert "foot_flat_fraction" in str(info.value) and "event_order = 'legacy'" in str(info.value)


def test_the_legacy_order_is_accepted_only_when_asked_for() -> None:
    p = GaitParameters(heel_off_fraction=0.7, foot_flat_fraction=0.5, event_order="legacy")
    assert p.t_foot_flat < p.t_heel_off and p.t_ball_to_tip == p.th
    with pytest.raises(InvalidParameter) as info:
        GaitParameters(event_order="reversed")
    assert info.value.field == "event_order" and "legacy" in info.value.bound


def test_a_case_file_with_the_reversed_order_exits_2_naming_the_fields(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cases = tmp_path / "cases.toml"
    cases.write_text('[C_old]\ngait = "C"\nfoot_flat_fraction = 0.5\nheel_off_fraction = 0.7\n')
    code = compare_main(["--out", str(tmp_path / "o"), "--cases", str(cases), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "case C_old" in err[0] and "heel_off_fraction" in err[0] and "foot_flat_fraction" in err[0]
    assert not (tmp_path / "o" / "report.json").exists()


def test_a_legacy_case_is_flagged_in_the_report(tmp_path: Path) -> None:
    cases = tmp_path / "cases.toml"
    cases.write_text('[C_old]\ngait = "C"\nfoot_flat_fraction = 0.5\nheel_off_fraction = 0.7\nevent_order = "legacy"\n')
    out = tmp_path / "o"
    args = ["--out", str(out), "--cases", str(cases), "--quiet", "--no-figures", "--no-animation", "--dt", "0.01"]
    assert compare_main(args) == 0
    case = json.loads((out / "report.json").read_text())["cases"][0]
    assert case["event_order"] == "legacy" and case["paper_event_order"] is False
    assert "legacy (not the paper's)" in (out / "report.md").read_text()


def test_gait_c_in_the_papers_order_has_the_front_foot_flat_exactly_at_th() -> None:
    from heubr_gait.planning.cycle import plan_cycle

    early = PRESETS["C_D0.5"][1].replace(foot_flat_fraction=0.8, heel_off_fraction=0.5, psi1=0.8)
    with pytest.raises(InvalidParameter) as info:
        plan_cycle("C", early)
    assert info.value.field == "foot_flat_fraction" and "Table I" in info.value.bound
    # gait B may have its front foot flat before Th (Table I only asks it flat at Th)
    assert plan_cycle("B", early, dt=0.01).n_samples == 200
