"""The claims of report.json, recomputed from the time series the same run wrote (both windows)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from heubr_gait.analysis.claims import (
    MUCH_THRESHOLD,
    SAME_TOLERANCE,
    TIE_TOLERANCE,
    Claim,
    attach_robustness,
    headline_count,
)
from heubr_gait.cli.compare import main as compare_main
from support.default_run import report_and_series

KINDS = ("hip", "knee", "ankle")


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, dict[str, dict[str, np.ndarray]]]:
    out = tmp_path_factory.mktemp("claims")
    assert compare_main(["--out", str(out), "--no-figures", "--no-animation", "--quiet"]) == 0
    return report_and_series(out)


def _mask(cols: dict[str, np.ndarray], window: str) -> np.ndarray:
    if window == "rear_stance":
        return cols["mode_right"] != "swing"
    return cols["phase"] == "DS" if window == "double_support" else np.ones(cols["t"].shape, bool)


def _joints(kind: str) -> list[str]:
    return [f"right_{kind[5:]}_joint"] if kind.startswith("rear_") else [f"left_{kind}_joint", f"right_{kind}_joint"]


def _column(quantity: str, joint: str) -> str:
    return {"angle": "q_", "velocity": "v_", "torque": "tau_"}[quantity] + joint


def _peak(cols: dict[str, np.ndarray], quantity: str, kind: str, window: str) -> float:
    m = _mask(cols, window)
    return max(float(np.abs(cols[_column(quantity, j)][m]).max()) for j in _joints(kind))


@pytest.mark.slow
def test_every_peak_claim_equals_the_peaks_of_the_csvs_in_its_window(run) -> None:
    report, series = run
    checked = 0
    for c in report["claims"]:
        if c["quantity"] not in ("angle", "velocity", "torque") or c["window"] not in ("double_support", "cycle"):
            continue
        if not c["applicable"]:  # a rear-leg claim over the whole cycle: its swing would count
            assert c["joint"].startswith("rear_") and c["window"] == "cycle" and c["holds"] is None
            continue
        s = _peak(series[c["subject"]], c["quantity"], c["joint"], c["window"])
        r = _peak(series[c["reference"]], c["quantity"], c["joint"], c["window"])
        rel = (s - r) / r
        assert c["relative_difference"] == pytest.approx(rel, rel=1e-12, abs=1e-15)
        much = c["expected_size"] != "much" or abs(rel) >= MUCH_THRESHOLD
        assert c["holds"] is bool(
            (rel < -TIE_TOLERANCE if c["expected"] == "smaller" else rel > TIE_TOLERANCE) and much
        )
        checked += 1
    # A vs A and C vs A (ankle, knee, hip x angle, velocity, torque) in both windows; B vs C's two rear-leg peaks
    # over double support (over the whole cycle they are not applicable)
    assert checked == 2 * (9 + 9) + 2


@pytest.mark.slow
def test_smoothness_measures_equal_those_of_the_csvs(run) -> None:
    report, series = run
    claims = [c for c in report["claims"] if c["quantity"] == "smoothness" and c["window"] != "divergence"]
    assert {c["window"] for c in claims} == {"double_support", "cycle", "rear_stance"}
    for c in claims:
        if c["window"] == "cycle":  # the rear ankle swings after Td: not a rear-leg window
            assert c["applicable"] is False and c["holds"] is None and c["measures"] is None
            continue
        measured = {}
        for role in ("subject", "reference"):
            cols = series[c[role]]
            m = _mask(cols, c["window"])
            v, a, t = cols["v_right_ankle_joint"][m], cols["a_right_ankle_joint"][m], cols["t"]
            dt = t[1] - t[0]
            measured[role] = {
                "total_variation": np.abs(np.diff(v)).sum(),
                "peak_acceleration": np.abs(a).max(),
                "largest_step": np.abs(np.diff(v)).max(),
                "integrated_squared_jerk": np.sum((np.diff(a) / dt) ** 2) * dt,
            }
        smaller = []
        for name, entry in c["measures"].items():
            assert entry["subject"] == pytest.approx(measured["subject"][name], rel=1e-9)
            assert entry["reference"] == pytest.approx(measured["reference"][name], rel=1e-9)
            rel = (measured["subject"][name] - measured["reference"][name]) / measured["reference"][name]
            smaller.append(rel < -TIE_TOLERANCE)
        expected = True if all(smaller) else (False if not any(smaller) else "ambiguous")
        assert c["holds"] == expected
        assert len(c["measures"]) == 4


@pytest.mark.slow
def test_stability_claims_follow_the_margin_and_split_columns(run) -> None:
    report, series = run
    claims = [c for c in report["claims"] if c["quantity"] == "stability"]
    assert len(claims) == 8
    for c in claims:
        cols = series[c["subject"]]
        m = _mask(cols, c["window"])
        stable = bool(np.all(cols["zmp_margin"][m] >= 0) and np.all(cols["split_valid"][m] == 1))
        assert c["holds"] is stable
        assert f"{1000 * cols['zmp_margin'][m].min():.1f} mm" in c["evidence"]


@pytest.mark.slow
def test_same_angles_claim_uses_every_hip_knee_and_ankle_and_fails_on_the_toe_c_bends(run) -> None:
    report, series = run
    for c in (c for c in report["claims"] if c["quantity"] == "same_angles" and c["window"] != "divergence"):
        cs, bs = series[c["subject"]], series[c["reference"]]
        m = _mask(cs, c["window"])
        rels = []
        for side in ("left", "right"):
            for kind in KINDS:
                col = f"q_{side}_{kind}_joint"
                pc, pb = np.abs(cs[col][m]).max(), np.abs(bs[col][m]).max()
                rels.append((pc - pb) / pb)
        worst = max(rels, key=abs)
        assert c["relative_difference"] == pytest.approx(worst, rel=1e-12)
        toe = np.abs(cs["q_right_toe_joint"][m]).max()  # B keeps its toe locked at 0: C's bend is not "the same"
        assert np.abs(bs["q_right_toe_joint"][m]).max() == 0.0 and toe > 0.28
        assert max(abs(r) for r in rels) <= SAME_TOLERANCE and c["holds"] is False


@pytest.mark.slow
def test_claims_are_structured_and_the_headline_counts_double_support(run) -> None:
    report, _ = run
    keys = {"claim", "holds", "evidence", "subject", "reference", "joint", "quantity", "expected", "window",
            "relative_difference", "robustness", "measures", "by_force_distribution", "statistic", "size",
            "expected_size", "by_construction", "applicable"}  # fmt: skip
    for c in report["claims"]:
        assert set(c) == keys
        assert c["window"] in ("double_support", "cycle", "rear_stance", "divergence")
        assert c["holds"] in (True, False, "ambiguous") if c["applicable"] else c["holds"] is None
    ds = [c for c in report["claims"] if c["window"] == "double_support"]
    cycle = [c for c in report["claims"] if c["window"] == "cycle"]
    assert len(ds) == len(cycle) == 28 and sum(c["applicable"] for c in cycle) == 23
    assert {k: report["headline"][k] for k in ("window", "holds", "claims")} == {
        "window": "double_support",
        "holds": sum(c["holds"] is True for c in ds),
        "claims": 28,
    }


@pytest.mark.slow
def test_every_claim_of_the_paper_cases_carries_its_robustness(run) -> None:
    report, _ = run
    assert report["robustness"]["sets"] >= 30
    for c in report["claims"]:
        rob = c["robustness"]
        if not c["applicable"]:
            assert rob is None
            continue
        assert rob["sets"] == report["robustness"]["sets"]
        assert 0.0 <= rob["holds_fraction"] <= 1.0
        # a fraction of N sets is a multiple of 1/N
        assert rob["holds_fraction"] * rob["sets"] == pytest.approx(round(rob["holds_fraction"] * rob["sets"]))


@pytest.mark.slow
def test_rear_foot_and_hip_velocity_records_match_the_csv(run) -> None:
    report, series = run
    for case in report["cases"]:
        cols = series[case["name"]]
        k = int(np.argmin(cols["v_base_x"]))
        assert case["hip_least_forward_velocity"] == {"v_mps": cols["v_base_x"][k], "t_s": cols["t"][k]}
        th = case["rear_foot_at_knots"]["Th"]
        i = int(round(th["t_s"] / (cols["t"][1] - cols["t"][0])))
        assert th["toe_joint_rad"] == pytest.approx(cols["q_right_toe_joint"][i], abs=1e-9)
        pitch = sum(cols[f"q_right_{j}_joint"][i] for j in KINDS)
        assert th["foot_pitch_rad"] == pytest.approx(pitch, abs=1e-9)
    c = next(x for x in report["cases"] if x["name"] == "C_D0.5")
    b = next(x for x in report["cases"] if x["name"] == "B_D0.5")
    # C's toe really acts: bent by at least 0.1 rad at Th (the roll about the ball), then driven while foot
    # and toe turn about the tip, with mechanical work done by the toe actuator; B's stays locked
    c_th, c_td = c["rear_foot_at_knots"]["Th"]["toe_joint_rad"], c["rear_foot_at_knots"]["Td"]["toe_joint_rad"]
    assert c_th <= -0.1 + 1e-9 and c_td != c_th
    ds = series["C_D0.5"]["phase"] == "DS"
    toe = series["C_D0.5"]["q_right_toe_joint"][ds]
    assert toe.max() - toe.min() > 0.1
    power = series["C_D0.5"]["tau_right_toe_joint"][ds] * series["C_D0.5"]["v_right_toe_joint"][ds]
    assert np.abs(power).sum() * 1e-3 > 0.05  # [J]
    assert b["rear_foot_at_knots"]["Th"]["toe_joint_rad"] == 0.0 == b["rear_foot_at_knots"]["Td"]["toe_joint_rad"]


def _claim(holds: object, window: str = "cycle", subject: str = "C") -> Claim:
    return Claim("c", holds, "e", subject, "A", "knee", "torque", "smaller", window, -0.1)  # type: ignore[arg-type]


def test_robustness_is_the_fraction_of_sets_in_which_the_same_claim_holds() -> None:
    claims = [_claim(True), _claim(False, subject="B")]
    c_outcomes, b_outcomes = (True, False, "ambiguous", True), (True, True, True, False)
    per_set = [[_claim(c), _claim(b, subject="B")] for c, b in zip(c_outcomes, b_outcomes, strict=True)]
    out = attach_robustness(claims, per_set)
    assert out[0].robustness == {"sets": 4, "holds_fraction": 0.5}  # ambiguous does not count as holding
    assert out[1].robustness == {"sets": 4, "holds_fraction": 0.75}
    assert headline_count(out, "cycle") == (1, 2)


def test_a_report_from_a_case_file_has_no_robustness(tmp_path: Path) -> None:
    cases = tmp_path / "cases.toml"
    cases.write_text('[B_D0.5]\ngait = "B"\ndt = 0.01\n')
    assert compare_main(["--out", str(tmp_path / "o"), "--cases", str(cases), "--no-figures", "--no-animation",
                         "--quiet", "--dt", "0.01"]) == 0  # fmt: skip
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert report["robustness"] is None
    assert {c["quantity"] for c in report["claims"]} == {"stability"}


def _envelope(tmp_path: Path, gaits: object) -> Path:
    path = tmp_path / "envelope.json"
    path.write_text(json.dumps({"gaits": gaits}))
    return path


def test_an_envelope_result_adds_the_step_and_speed_claims(tmp_path: Path) -> None:
    gaits = {
        "A": {"max_D_at_Tc2_m": 0.60, "max_speed_mps": 0.50},
        "B": {"max_D_at_Tc2_m": 0.80, "max_speed_mps": 0.40},
        "C": {"max_D_at_Tc2_m": 0.75, "max_speed_mps": 0.45},
    }
    out = tmp_path / "o"
    args = ["--out", str(out), "--no-figures", "--no-animation", "--no-robustness", "--quiet", "--dt", "0.01"]
    assert compare_main([*args, "--envelope", str(_envelope(tmp_path, gaits))]) == 0
    report = json.loads((out / "report.json").read_text())
    got = {(c["quantity"], c["reference"]): c for c in report["claims"] if c["quantity"] in ("step", "speed")}
    assert got[("step", "gait A")]["relative_difference"] == pytest.approx(0.75 / 0.60 - 1)
    assert got[("step", "gait A")]["holds"] is True and got[("step", "gait B")]["holds"] is False
    assert got[("speed", "gait A")]["holds"] is False and got[("speed", "gait B")]["holds"] is True
    assert "--envelope" not in (out / "report.md").read_text()  # the pointer is only there without a result


@pytest.mark.parametrize(
    "content",
    ["not json", "[1, 2]", '{"gaits": {"A": {}}}', '{"gaits": {"A": {"max_D_at_Tc2_m": "far"}, "B": {}, "C": {}}}'],
)
def test_a_bad_envelope_file_exits_2_with_one_line_and_no_report(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str
) -> None:
    path = tmp_path / "envelope.json"
    path.write_text(content)
    code = compare_main(["--out", str(tmp_path / "o"), "--envelope", str(path), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "envelope file" in err[0]
    assert not (tmp_path / "o" / "report.json").exists()
