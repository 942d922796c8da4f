"""``compare_robots`` at a reduced setting (G1, a one-Tc frontier), checked against compare_gaits and envelope."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from heubr_gait.cli.envelope import main as envelope_main
from heubr_gait.cli.robots import main

ROOT = Path(__file__).resolve().parents[1]
# HEUBR_1's Tc = 2 s, scaled to G1 (k = 0.6366): 1.5958 s
REDUCED = ["--robots", "g1", "--envelope-Tc", "2", "--gaits", "A,C", "--no-cache", "--jobs", "2"]


@pytest.fixture(scope="module")
def g1(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare_robots")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "compare_robots.py"), *REDUCED, "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    report_dir = tmp_path_factory.mktemp("compare_gaits_g1")
    gaits = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "compare_gaits.py"), "--robot", "g1", "--no-figures",
         "--no-animation", "--quiet", "--out", str(report_dir)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert gaits.returncode == 0, gaits.stderr
    return (
        out,
        json.loads((out / "robots.json").read_text()),
        json.loads((report_dir / "report.json").read_text()),
        proc.stderr,
    )


@pytest.mark.slow
def test_writes_the_three_files_with_progress_lines(g1):
    out, data, _, stderr = g1
    assert {p.name for p in out.iterdir()} >= {"robots.json", "robots.md", "robots.png"}
    assert (out / "robots.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (
        "g1 C_D0.32: " in stderr
        and "g1: envelope, the frontier of 2 gaits at 1 cycle times" in stderr
        and "done in" in stderr
    )
    assert [r["name"] for r in data["robots"]] == ["g1"]
    md = (out / "robots.md").read_text()
    assert "| G1 | 0.637 | C_D0.32 |" in md and "![robots](robots.png)" in md


@pytest.mark.slow
def test_the_case_numbers_are_compare_gaits_report_numbers(g1):
    _, data, report, _ = g1
    assert report["model"]["robot"] == "g1"
    cases = {c["name"]: c for c in data["robots"][0]["cases"]}
    # named from G1's own steps, each standing for the paper's case (its role)
    assert list(cases) == [c["name"] for c in report["cases"]] == ["A_D0.19", "A_D0.32", "B_D0.32", "C_D0.32"]
    assert [c["role"] for c in report["cases"]] == ["A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5"]
    for rc in report["cases"]:
        c = cases[rc["name"]]
        torque, angle = rc["peak_abs"]["torque"], rc["peak_abs"]["angle"]
        assert c["peak_knee_torque_nm"] == max(torque["left_knee_joint"], torque["right_knee_joint"])
        assert c["peak_ankle_angle_rad"] == max(angle["left_ankle_joint"], angle["right_ankle_joint"])
        assert c["cost_of_transport"] == rc["energy"]["cost_of_transport"]
        assert c["stable"] == rc["stable"] and c["min_zmp_margin_m"] == rc["min_zmp_margin_m"]
        assert c["D_m"] == rc["params"]["D"]
        # the cost of transport is the work over m g D, G1's mass being the 3D URDF's (docs/robots.md)
        m_g_d = 33.34114202 * 9.81 * c["D_m"]
        assert c["cost_of_transport"] == pytest.approx(rc["energy"]["absolute_work_J"] / m_g_d)
    assert 0.0 < cases["C_D0.32"]["peak_knee_torque_nm"] < 200.0
    vs = data["robots"][0]["C_D0.5_vs"]["A_D0.5"]  # keyed by the paper's cases
    a, c = cases["A_D0.32"], cases["C_D0.32"]
    assert vs["knee_torque_pct"] == pytest.approx(100 * (c["peak_knee_torque_nm"] / a["peak_knee_torque_nm"] - 1))


@pytest.mark.slow
def test_the_envelope_is_the_frontier_of_the_envelope_command_for_the_same_robot_and_cycle_time(g1, tmp_path):
    _, data, _, _ = g1
    env = data["robots"][0]["envelope"]
    k = data["robots"][0]["scale_k"]
    tc = round(2 * math.sqrt(k), 4)
    assert env["method"] == "frontier" and env["frontier_Tc"] == [tc] and env["reference_Tc_s"] == tc
    argv = ["--robot", "g1", "--quick", "--Tc", str(tc), "--sensitivity", "none"]
    assert envelope_main([*argv, "--gaits", "A,C", "--no-cache", "--quiet", "--jobs", "2", "--out", str(tmp_path)]) == 0
    direct = json.loads((tmp_path / "envelope.json").read_text())
    assert env["limits"] == direct["limits"]
    assert env["bracket"] == direct["search"]["bracket"] and env["verdict"] == direct["verdict"]
    for g in ("A", "C"):
        mine, theirs = env["gaits"][g], direct["gaits"][g]
        assert mine["max_speed_mps"] == theirs["max_speed_mps"] and mine["max_D_m"] == theirs["max_D_m"]
        assert mine["binding"] == theirs["max_speed_binding"] and mine["binding_counts"] == theirs["binding_counts"]
        assert mine["n_feasible"] == theirs["n_feasible"] and mine["n_points"] == len(theirs["points"])
        assert mine["max_D_m"] is not None  # the frontier finds a feasible step for both gaits on G1
        assert mine["max_speed_mps"] == pytest.approx(mine["max_D_m"] / tc)
        assert mine["frontier"] == [
            {k: e[k] for k in ("Tc", "max_D_m", "speed_mps", "binding")} for e in theirs["frontier"]
        ]
    assert env["limits"]["joints"]["left_knee_joint"]["effort"] == 139.0  # g1_29dof_rev_1_0.urdf's left_knee_joint


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--robots", "g1,atlas"], "robot = 'atlas' is out of bounds: must be one of heubr1, talos, g1"),
        (["--robots", "g1,g1"], "a robot is named twice"),
        (["--envelope-Tc", "2,-1"], "every Tc must be a finite number > 0 s"),
        (["--gaits", "A,X"], "gaits are a comma list of A, B, C"),
        (["--robots", "g1", "--dt", "5"], "dt = 5.0 is out of bounds: 0 < dt < Tc = 1.5957"),
        (["--robots", "g1", "--dt", "1e-9"], "1.6e+09 samples per cycle > 100000"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    try:
        code = main([*argv, "--out", str(out)])
    except SystemExit as e:  # argparse's own errors (one line too: OneLineParser)
        code = e.code
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and needle in err
    assert not out.exists()
