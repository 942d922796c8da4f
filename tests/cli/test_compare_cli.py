"""scripts/compare_gaits.py end to end: files, CSV columns, report numbers recomputed from the CSV, bad input."""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from heubr_gait.cli.compare import main
from heubr_gait.io.files import manifest_name
from heubr_gait.robots.params import CONTACT_NAMES, JOINT_NAMES
from support.cli_runs import run_script, script_refusal

SMALL_CASES = """
["A_D0.3"]
gait = "A"
D = 0.3
H = 1.0
x_h1 = 0.0
x_h3 = 0.0

["C_short"]
gait = "C"
"""
REQUIRED_COLUMNS = (
    ["t", "phase", "base_x", "base_z", "base_pitch"]
    + [f"q_{j}" for j in JOINT_NAMES]
    + [f"v_{n}" for n in ("base_x", "base_z", "base_pitch", *JOINT_NAMES)]
    + [f"a_{n}" for n in ("base_x", "base_z", "base_pitch", *JOINT_NAMES)]
    + [f"tau_{j}" for j in JOINT_NAMES]
    + [f"f_{c}_{ax}" for c in CONTACT_NAMES for ax in ("x", "z")]
    + ["zmp_x", "support_min_x", "support_max_x", "com_x", "com_z"]
)
FIGURES = {
    "fig4_support_area.png",
    "fig6_zmp.png",
    "fig7_stick_figures.png",
    "fig8_angular_velocities.png",
    "fig9_torques.png",
    "joint_angles.png",
}


def compare_gaits(*args: str) -> subprocess.CompletedProcess:
    return run_script("compare_gaits.py", list(args), timeout=300)


def read_csv(path: Path) -> tuple[list[str], dict[str, np.ndarray], list[str]]:
    with path.open() as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    phase = [r[header.index("phase")] for r in body]
    text = ("phase", "mode_left", "mode_right")
    cols = {h: np.array([float(r[i]) for r in body]) for i, h in enumerate(header) if h not in text}
    return header, cols, phase


@pytest.fixture(scope="module")
def small_run(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("small")
    cases = root / "cases.toml"
    cases.write_text(SMALL_CASES)
    out = root / "out"
    result = compare_gaits("--cases", str(cases), "--out", str(out), "--dt", "0.002")
    assert result.returncode == 0, result.stderr
    assert "C_short" in result.stderr  # progress on stderr
    return out


@pytest.mark.slow
def test_the_run_writes_every_output_file(small_run):
    assert (small_run / "report.json").is_file() and (small_run / "report.md").is_file()
    assert (small_run / "animation.html").stat().st_size > 100_000
    assert {p.name for p in (small_run / "figures").iterdir()} == FIGURES
    for case in ("A_D0.3", "C_short"):
        assert (small_run / case / "timeseries.csv").is_file()
    # nothing hidden but the manifest, which lists every file the run wrote
    assert [p.name for p in small_run.rglob("*") if p.name.startswith(".")] == [manifest_name("heubr-compare-gaits")]
    listed = json.loads((small_run / manifest_name("heubr-compare-gaits")).read_text())["files"]
    assert listed == sorted(p.relative_to(small_run).as_posix() for p in small_run.rglob("*")
                            if p.is_file() and not p.name.startswith("."))  # fmt: skip


@pytest.mark.slow
def test_the_time_series_have_the_documented_columns_and_a_uniform_step(small_run):
    header, cols, phase = read_csv(small_run / "C_short" / "timeseries.csv")
    assert header[: len(REQUIRED_COLUMNS)] == REQUIRED_COLUMNS
    dt = np.diff(cols["t"])
    assert np.allclose(dt, 0.002, atol=1e-12)
    assert cols["t"][0] == 0.0 and cols["t"][-1] < 2.0
    assert set(phase) == {"DS", "SS"}


@pytest.mark.slow
def test_the_report_numbers_equal_those_recomputed_from_the_csv(small_run):
    report = json.loads((small_run / "report.json").read_text())
    assert report["model"]["total_mass_kg"] == pytest.approx(27.0)
    assert report["force_distribution"]
    for case in report["cases"]:
        _, cols, _ = read_csv(small_run / case["name"] / "timeseries.csv")
        for j in JOINT_NAMES:
            assert case["peak_abs"]["angle"][j] == pytest.approx(np.abs(cols[f"q_{j}"]).max(), rel=1e-12)
            assert case["peak_abs"]["velocity"][j] == pytest.approx(np.abs(cols[f"v_{j}"]).max(), rel=1e-12)
            assert case["peak_abs"]["torque"][j] == pytest.approx(np.abs(cols[f"tau_{j}"]).max(), rel=1e-12)
        margin = np.minimum(cols["zmp_x"] - cols["support_min_x"], cols["support_max_x"] - cols["zmp_x"])
        assert case["min_zmp_margin_m"] == pytest.approx(margin.min(), abs=1e-12)
        assert case["stable"] == bool(margin.min() >= 0 and cols["split_valid"].all())
        # the ground reaction carries the weight plus the vertical momentum rate: sum f_z = m (g + com_z'')
        fz = sum(cols[f"f_{c}_z"] for c in CONTACT_NAMES)
        assert fz.mean() == pytest.approx(27.0 * 9.81, rel=0.02)
    assert report["cases"][0]["locked_joints"] == ["left_toe_joint", "right_toe_joint"]
    assert report["cases"][1]["locked_joints"] == []


@pytest.mark.slow
def test_the_markdown_report_states_the_tables_verdicts_and_method(small_run):
    text = (small_run / "report.md").read_text()
    for heading in ("Peak |angle| [rad]", "Peak |velocity| [rad/s]", "Peak |torque| [N m]", "min ZMP margin"):
        assert heading in text
    assert "QP" in text
    assert "(reaction, locked)" in text


@pytest.mark.slow
def test_the_paper_cases_give_every_claim_of_section_iv(tmp_path):
    assert main(["--out", str(tmp_path), "--quiet", "--no-animation", "--no-figures", "--dt", "0.004"]) == 0
    report = json.loads((tmp_path / "report.json").read_text())
    assert [c["name"] for c in report["cases"]] == ["A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5"]
    # 28 comparisons (4 stability, 9 + 9 peaks, 4 B vs C, 2 support areas), each over double support and the
    # whole cycle (5 of them not applicable there), then B vs C over the rear stance (3) and the divergence (7)
    assert len(report["claims"]) == 66
    windows = ["double_support"] * 28 + ["cycle"] * 28 + ["rear_stance"] * 3 + ["divergence"] * 7
    assert [c["window"] for c in report["claims"]] == windows
    for claim in report["claims"]:
        if not claim["applicable"]:
            assert claim["holds"] is None and claim["window"] == "cycle"
            continue
        assert claim["holds"] in (True, False, "ambiguous") and any(ch.isdigit() for ch in claim["evidence"])
    assert all(c["stable"] for c in report["cases"])


@pytest.mark.slow
def test_help_explains_every_option():
    result = compare_gaits("--help")
    assert result.returncode == 0
    for option in ("--out", "--cases", "--dt", "--friction", "--serve", "--quiet", "--no-animation", "--envelope",
                   "--no-robustness", "Exit status"):  # fmt: skip
        assert option in result.stdout


@pytest.mark.slow
@pytest.mark.parametrize(
    ("toml", "code", "fragments"),
    [
        ('["x"]\ngait = "A"\nspeed = 3.0\n', 2, ["case x", "speed", "unknown field"]),
        ('["x"]\ngait = "A"\nbeta = 1.5\n', 2, ["case x", "beta", "1.5", "0 < beta < 1"]),
        ('["x"]\ngait = "Z"\n', 2, ["case x", "gait", "'Z'"]),
        ('["x"]\ngait = "A"\nD = 0.5\nH = 1.2\n', 3, ["case x", "cannot reach", "m"]),
        ('["x"\ngait = "A"\n', 2, ["not valid TOML"]),
    ],
)
def test_bad_input_exits_with_one_line_and_keeps_the_previous_report(tmp_path, toml, code, fragments):
    cases = tmp_path / "bad.toml"
    cases.write_text(toml)
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.json").write_text("{}")  # an earlier run's report: a failed run leaves it as it was
    manifest = out / manifest_name("heubr-compare-gaits")
    manifest.write_text(json.dumps({"command": "heubr-compare-gaits", "files": ["report.json"]}))
    result = compare_gaits("--cases", str(cases), "--out", str(out), "--quiet")
    script_refusal(result, code, *fragments)
    assert (out / "report.json").read_text() == "{}" and not (out / "report.md").exists()
    assert [p for p in out.rglob("*") if p.name.startswith(".")] == [manifest]


@pytest.mark.slow
def test_a_bad_command_line_exits_2():
    result = compare_gaits("--dt", "-1")
    assert result.returncode == 2
    assert "--dt" in result.stderr


def test_limit_violations_name_the_joint_and_match_the_cycle_and_the_urdf_limits():
    from heubr_gait.analysis.comparison import Case, run_case
    from heubr_gait.gaits import PRESETS
    from heubr_gait.robots.params import HEUBR1

    result = run_case(Case("A_D0.5", *PRESETS["A_D0.5"]))
    violations = result.limit_violations()
    ankle = 3 + JOINT_NAMES.index("right_ankle_joint")
    expected_low = float(result.cycle.q[:, ankle].min())
    assert expected_low < HEUBR1.joint_limits["right_ankle_joint"].lower_rad
    found = [v for v in violations if v["joint"] == "right_ankle_joint" and v["quantity"] == "position"]
    assert found and found[0]["value"] == expected_low and found[0]["limit"] == -1.0
    # every reported violation is real, and no joint inside its limits is reported
    for v in violations:
        lim = HEUBR1.joint_limits[v["joint"]]
        bound = {"position": (lim.lower_rad, lim.upper_rad), "velocity": lim.velocity_radps, "effort": lim.effort_nm}
        if v["quantity"] == "position":
            assert not bound["position"][0] <= v["value"] <= bound["position"][1]
        else:
            assert v["value"] > bound[v["quantity"]]
    assert run_case(Case("A_D0.3", *PRESETS["A_D0.3"])).limit_violations() == []
