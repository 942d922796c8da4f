"""MuJoCo walk of the plan: feedforward plus a small joint PD, contacts found by the engine.

Measured with the defaults (kp 200 N m/rad, kd 8 N m s/rad, step 0.5 ms, 3 cycles):
A_D0.3 3 cycles, feedforward share 0.973, RMS joint error 0.0018 rad; B_D0.5 3, 0.922, 0.0068;
C_D0.5 3, 0.967, 0.0052. A_D0.5 falls (t = 3.25 s): its plan takes the ankle to -1.17 rad,
beyond the URDF's assumed +-1.0 rad limit (hit at t = 0.41 s); with the limits off it walks
3 cycles with share 0.941.
"""

from __future__ import annotations

import dataclasses
import json

import mujoco
import numpy as np
import pytest

from heubr_gait.cli.simulate import EXIT_BAD_INPUT, EXIT_OK, main
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import PRESETS
from heubr_gait.planning.cycle import plan_state
from heubr_gait.robots import robot as robot_named
from heubr_gait.simulation.mujoco import SimulationSettings, build_mujoco_model, simulate_case

SETTINGS = SimulationSettings()
WALKING = ["A_D0.3", "B_D0.5", "C_D0.5"]
TRACKING_CLOSELY = ["A_D0.3", "B_D0.5", "C_D0.5"]


@pytest.fixture(scope="module")
def robot():
    return robot_named("heubr1")


@pytest.fixture(scope="module")
def runs(robot):
    return {name: simulate_case(name, *PRESETS[name], SETTINGS, robot=robot) for name in PRESETS}


def test_the_gains_are_the_documented_small_ones():
    assert (SETTINGS.kp, SETTINGS.kd, SETTINGS.cycles, SETTINGS.timestep_s) == (200.0, 8.0, 3, 5e-4)


def test_mujoco_model_has_the_planar_base_first_and_matches_pinocchio_kinematics(robot):
    import pinocchio as pin

    mj = build_mujoco_model("C")
    assert [mj.joint(i).name for i in range(3)] == ["base_x", "base_z", "base_pitch"]
    assert mj.nq == 11 and mj.nu == 8
    assert mj.body_mass.sum() == pytest.approx(27.0, abs=1e-9)
    data = mujoco.MjData(mj)
    q, _, _ = plan_state("C", PRESETS["C_D0.5"][1], 0.42)
    data.qpos[:] = q
    mujoco.mj_kinematics(mj, data)
    pin.framesForwardKinematics(robot.model, robot.data, q)
    for name in ("left_heel", "right_tip", "right_ball"):
        pos = robot.data.oMf[robot.model.getFrameId(name)].translation
        assert np.allclose(data.body(name).xpos[[0, 2]], pos[[0, 2]], atol=1e-9)
    # gaits A and B lock the toes by an equality constraint and drive 6 joints
    assert build_mujoco_model("B").nu == 6 and build_mujoco_model("B").neq == 2


@pytest.mark.slow
@pytest.mark.parametrize("name", WALKING)
def test_case_walks_three_cycles_without_falling_with_feedforward_doing_most_of_the_work(runs, name):
    r = runs[name]
    assert not r.fell
    assert r.cycles_walked >= 3
    assert r.feedforward_share >= 0.8
    assert r.rms_joint_error_rad < 0.02
    assert not r.limit_hits and not r.saturated


@pytest.mark.slow
@pytest.mark.parametrize("name", TRACKING_CLOSELY)
def test_the_walking_cases_track_the_plan_closely(runs, name):
    r = runs[name]
    assert r.max_base_drift_m < 0.05
    assert not r.limit_hits and not r.saturated
    # the engine's ground reaction follows the plan's: RMS vertical error < 5 % of the weight
    assert r.rms_vertical_force_error_n < 0.05 * 27.0 * 9.81
    assert r.rms_cop_minus_zmp_m < 0.03


@pytest.mark.slow
def test_a_d05_falls_on_the_assumed_ankle_limit_and_walks_without_it(runs, robot):
    r = runs["A_D0.5"]
    assert r.fell and r.cycles_walked < 3
    assert "right_ankle_joint" in r.limit_hits and r.limit_hits["right_ankle_joint"] < 0.5
    free = simulate_case(
        "A_D0.5", *PRESETS["A_D0.5"], dataclasses.replace(SETTINGS, enforce_joint_limits=False), robot=robot
    )
    assert not free.fell and free.cycles_walked >= 3
    assert free.feedforward_share >= 0.8
    assert free.rms_joint_error_rad < 0.02


def test_pure_feedforward_falls_within_the_first_cycle(robot):
    r = simulate_case("A_D0.3", *PRESETS["A_D0.3"], dataclasses.replace(SETTINGS, kp=0.0, kd=0.0), robot=robot)
    assert r.fell and r.fall_time_s < 2.0
    assert r.feedforward_share == 1.0


@pytest.mark.parametrize("field,value", [("cycles", 0), ("kp", -1.0), ("timestep_s", 0.01), ("friction", 0.0)])
def test_settings_reject_bad_values(field, value):
    with pytest.raises(InvalidParameter, match=field):
        SimulationSettings(**{field: value})


@pytest.mark.slow
def test_cli_writes_json_md_figures_and_reports_what_it_measured(tmp_path):
    cases = tmp_path / "cases.toml"
    cases.write_text('["A_D0.3"]\ngait = "A"\nD = 0.3\nH = 1.0\nx_h1 = 0.0\nx_h3 = 0.0\n')
    out = tmp_path / "out"
    code = main(["--out", str(out), "--cases", str(cases), "--cycles", "1", "--no-animation", "--quiet"])
    assert code == EXIT_OK
    report = json.loads((out / "simulation.json").read_text())
    (case,) = report["cases"]
    assert case["name"] == "A_D0.3"
    assert case["replay"]["max_abs_joint_error_rad"] < 1e-4 and case["replay"]["horizon_s"] == 2.0
    m = case["mujoco"]
    assert m["cycles"] == 1 and m["fell"] is False
    assert m["pd_gains"]["kp"] == 200.0 and m["pd_gains"]["kd"] == 8.0
    assert 0.8 <= m["feedforward_share"] <= 1.0
    assert {"rms_joint_error_rad", "max_base_drift_m", "verdict", "slips", "joint_limit_hits"} <= set(m)
    assert (out / "figures" / "A_D0.3_mujoco.png").stat().st_size > 10_000
    md = (out / "simulation.md").read_text()
    assert "A_D0.3" in md and "feedforward share" in md.lower()
    assert not list(out.glob(".heubr_gait-stage.*"))


def test_cli_rejects_bad_arguments_with_exit_2(tmp_path, capsys):
    assert main(["--out", str(tmp_path), "--cases", str(tmp_path / "missing.toml"), "--quiet"]) == EXIT_BAD_INPUT
    assert "simulate: error:" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["--cycles", "0"])
    assert e.value.code == 2


@pytest.mark.slow
def test_side_by_side_page_is_offline_and_holds_the_planned_and_simulated_robots(runs, robot, tmp_path):
    from heubr_gait.reports.animation import find_remote_fetches
    from heubr_gait.reports.simulation import write_side_by_side_html

    path = write_side_by_side_html(robot, tmp_path / "simulation.html", [runs["C_D0.5"]], fps=10.0)
    html = path.read_text()
    assert find_remote_fetches(html) == []
    assert len(html) > 500_000  # the JS bundle is inlined
