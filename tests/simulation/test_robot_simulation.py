"""``simulate --robot``: the MuJoCo model from the robot's planar URDF, its own limits, the scaled paper cases."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from heubr_gait.cli.simulate import main
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import PRESETS
from heubr_gait.robots import robot
from heubr_gait.robots.model import load
from heubr_gait.simulation.mujoco import SimulationSettings, build_mujoco_model, simulate_case
from support.robots import NAMED

COARSE = ["--cycles", "1", "--sim-step", "0.002", "--replay-step", "0.001", "--no-animation", "--no-figures"]


def _source_effort(name: str, planar_joint: str) -> float:
    sag = robot(name).reduce()
    root = ET.parse(sag.source_urdf).getroot()
    joint = next(j for j in root.findall("joint") if j.get("name") == sag.source_joints[planar_joint])
    return float(joint.find("limit").get("effort"))


def test_the_mujoco_model_is_the_robots_urdf_with_its_own_efforts():
    mj = build_mujoco_model("C", robot=robot("talos"))
    assert float(mj.body_mass.sum()) == pytest.approx(90.272192, abs=1e-9)  # the 3D URDF's masses, summed
    for joint in ("left_knee_joint", "right_ankle_joint", "left_hip_joint"):
        motor = mj.actuator(f"{joint}_motor")
        assert tuple(motor.ctrlrange) == (-_source_effort("talos", joint), _source_effort("talos", joint))
    lo, hi = mj.jnt_range[mj.joint("left_knee_joint").id]
    assert (lo, hi) == (0.0, pytest.approx(2.618))  # leg_left_4_joint's range in the 3D URDF
    heubr1 = build_mujoco_model("C")
    assert float(heubr1.body_mass.sum()) == pytest.approx(robot("heubr1").total_mass, abs=1e-9)
    assert tuple(heubr1.actuator("left_knee_joint_motor").ctrlrange) == (-150.0, 150.0)


def test_a_bare_pinocchio_wrapper_is_refused():
    with pytest.raises(InvalidParameter, match="must be a heubr_gait.robots.Robot"):
        simulate_case("A_D0.3", *PRESETS["A_D0.3"], SimulationSettings(cycles=1), robot=load())


def test_an_unknown_robot_exits_2_listing_the_known_ones_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["--robot", "asimo", "--out", str(out), *COARSE]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("heubr-simulate: error: ")
    assert "'asimo'" in err and ", ".join(NAMED) in err
    assert not out.exists()


@pytest.mark.slow
def test_talos_runs_its_paper_cases_as_compare_gaits_does_end_to_end(tmp_path):
    assert main(["--robot", "talos", "--out", str(tmp_path), "--quiet", *COARSE]) == 0
    report = json.loads((tmp_path / "simulation.json").read_text())
    assert report["model"]["robot"] == "talos" and report["model"]["urdf"] == "robots/talos_sagittal.urdf"
    assert report["model"]["limits_source"]["left_knee_joint"] == "urdf"
    assert report["model"]["limits_source"]["left_toe_joint"] == "assumed"
    assert "Talos" in (tmp_path / "simulation.md").read_text().splitlines()[0]
    k = 0.705  # Talos' hip-to-ankle leg length [m] over HEUBR_1's 1 m (docs/robots.md)
    by_name = {c["name"]: c for c in report["cases"]}
    assert list(by_name) == ["A_D0.21", "A_D0.35", "B_D0.35", "C_D0.35"]  # named from Talos' own steps
    # compare-gaits' cases: the committed searched sets (A_D0.3's hip 0.564 m, where the scaled case has 0.705 m)
    from heubr_gait.studies.robot_sets import load_robot_sets

    searched_H = load_robot_sets("talos").fields_for("A_D0.3")["H"]
    assert abs(searched_H - 0.705) > 0.1 and by_name["A_D0.21"]["params"]["H"] == searched_H
    for case, name in zip(by_name.values(), ("A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5"), strict=True):
        paper = PRESETS[name][1]
        assert case["params"]["D"] == pytest.approx(paper.D * k, rel=1e-6)
        assert case["params"]["Tc"] == pytest.approx(paper.Tc * math.sqrt(k), rel=1e-6)
        assert case["replay"]["max_abs_joint_error_rad"] < 1e-2  # the plan's torques replay the plan
        mj = case["mujoco"]
        assert mj["cycles_requested"] == 1 and np.isfinite(mj["rms_joint_error_rad"])
    # A_D0.3 (the shortest step) walks its cycle; the toe's gains scaled to Talos' lighter toe
    assert not by_name["A_D0.21"]["mujoco"]["fell"]
    gains = by_name["C_D0.35"]["mujoco"]["pd_gains"]
    assert gains["toe_gain_scale_applied"] == pytest.approx(0.05 * _rod_inertia("talos") / _rod_inertia("heubr1"))
    assert gains["toe_gain_scale_applied"] < 0.01  # Talos' toe is about 5 times lighter in rotation


def _rod_inertia(name: str) -> float:
    """The toe as a thin rod on the sole from the ball to the tip, about the ball: m l^2 / 3 [kg m^2]."""
    import pinocchio as pin

    r = robot(name)
    model = r.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    ball, tip = (data.oMf[model.getFrameId(f"left_{p}")].translation for p in ("ball", "tip"))
    length = float(np.linalg.norm(tip - ball))
    return model.inertias[model.getJointId("left_toe_joint")].mass * length**2 / 3
