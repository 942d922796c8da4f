"""Energy, torque steps and contact modes in report.json and the CSVs, recomputed from the CSVs."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from heubr_gait.cli.compare import main as compare_main
from heubr_gait.robots.params import HEUBR1, JOINT_NAMES
from support.default_run import default_run_folder

MODES = {"flat", "heel", "ball_tip", "tip", "swing"}


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory):
    out = default_run_folder(tmp_path_factory)  # one run for this module and the other reading it
    report = json.loads((out / "report.json").read_text())
    series = {}
    for case in report["cases"]:
        with open(out / case["timeseries"], newline="") as f:
            rows = list(csv.DictReader(f))
        series[case["name"]] = rows
    return report, series


def _col(rows: list[dict], name: str) -> np.ndarray:
    return np.array([float(r[name]) for r in rows])


def test_energy_fields_equal_the_work_recomputed_from_the_csv(run):
    report, series = run
    for case in report["cases"]:
        rows = series[case["name"]]
        t = _col(rows, "t")
        dt = t[1] - t[0]
        drive = [j for j in JOINT_NAMES if j not in case["locked_joints"]]
        power = np.column_stack([_col(rows, f"tau_{j}") * _col(rows, f"v_{j}") for j in drive])
        positive, absolute = np.clip(power, 0, None).sum() * dt, np.abs(power).sum() * dt
        e = case["energy"]
        assert e["positive_work_J"] == pytest.approx(positive, rel=1e-9)
        assert e["absolute_work_J"] == pytest.approx(absolute, rel=1e-9)
        assert e["cost_of_transport"] == pytest.approx(absolute / (HEUBR1.total_mass * 9.81 * case["params"]["D"]))
        assert 0 < e["positive_work_J"] < e["absolute_work_J"]
        # the largest step within the CSV; the report's figure also covers the seam to the next cycle
        tau = np.column_stack([_col(rows, f"tau_{j}") for j in drive])
        assert np.abs(np.diff(tau, axis=0)).max() <= case["max_torque_step_nm"] + 1e-12
        assert case["max_torque_step_nm"] < 1.0  # the default (smooth) split
        assert case["force_distribution"] == "smooth"


def test_the_report_names_the_force_split_and_states_every_verdict_under_both(run):
    report, _ = run
    assert report["force_split"] == "smooth" and "contact transitions" in report["force_distribution"]
    for c in report["claims"]:
        assert set(c["by_force_distribution"]) == {"min-torque", "smooth"}
        assert c["by_force_distribution"]["smooth"]["holds"] == c["holds"]


def test_contact_modes_follow_the_contact_columns(run):
    _, series = run
    for name, rows in series.items():
        for r in rows[::7]:
            assert r["mode_left"] in MODES and r["mode_right"] in MODES
            for side in ("left", "right"):
                mode = r[f"mode_{side}"]
                loaded = {p: float(r[f"f_{side}_{p}_z"]) > 1e-9 for p in ("heel", "ball", "tip")}
                allowed = {"flat": {"heel", "ball", "tip"}, "heel": {"heel"}, "ball_tip": {"ball", "tip"},
                           "tip": {"tip"}, "swing": set()}[mode]  # fmt: skip
                assert {p for p, on in loaded.items() if on} <= allowed, (name, r["t"], side, mode)
        modes_c = {(r["mode_left"], r["mode_right"]) for r in rows}
        if name.startswith("C"):
            assert ("heel", "ball_tip") in modes_c and ("flat", "tip") in modes_c
        if name.startswith("A"):
            assert modes_c == {("flat", "flat"), ("flat", "swing")}


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--force-split", "sharp"], "force-split"),
        (["--force-split", "min-torque", "--transition-s", "0.2"], "transition"),
        (["--force-split", "smooth", "--transition-s", "0"], "transition"),
    ],
)
def test_a_bad_force_split_exits_2_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], args, fragment):
    try:
        code = compare_main(["--out", str(tmp_path / "o"), "--quiet", *args])
    except SystemExit as e:  # argparse's own refusals exit from inside the parser
        code = e.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and fragment in err[0]
    assert not (tmp_path / "o" / "report.json").exists()


@pytest.mark.parametrize("module", ["simulate", "envelope"])
def test_the_other_tools_refuse_an_unknown_force_split_with_one_line(tmp_path, capsys, module):
    import importlib

    main = importlib.import_module(f"heubr_gait.cli.{module}").main
    try:
        code = main(["--out", str(tmp_path / "o"), "--force-split", "sharp"])
    except SystemExit as e:
        code = e.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "force-split" in err[0]
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").glob("*.json"))


def test_simulate_refuses_a_transition_time_with_the_min_torque_split(tmp_path, capsys):
    from heubr_gait.cli.simulate import main

    code = main(["--out", str(tmp_path / "o"), "--force-split", "min-torque", "--transition-s", "0.3"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "transition" in err[0]
    assert not (tmp_path / "o" / "simulation.json").exists()
