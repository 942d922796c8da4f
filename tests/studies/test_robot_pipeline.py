"""The reduced robots (Talos, G1, ...) through the pipeline: the planner's asymmetric foot, run_case on a Robot,
compare_gaits --robot."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from heubr_gait.analysis.cases import scaled_paper_cases
from heubr_gait.analysis.comparison import run_case
from heubr_gait.gaits import PRESETS
from heubr_gait.planning.cycle import plan_cycle
from heubr_gait.robots import robot
from heubr_gait.robots.params import CONTACT_NAMES, HEUBR1
from support.cli_runs import run_script
from support.paths import ROOT
from support.robots import NAMED, REDUCED_NAMES, urdf_mass_kg


def test_heubr1_with_its_foot_given_explicitly_plans_the_same_to_1e12():
    # The new path (ankle anywhere above the sole) against HEUBR_1's derived triangle.
    foot = {"heel_setback": HEUBR1.half_sole, "ball_reach": HEUBR1.half_sole, "sole_depth": HEUBR1.ankle_height}
    explicit = dataclasses.replace(robot("heubr1"), params=dataclasses.replace(HEUBR1, **foot))
    for name in ("A_D0.3", "B_D0.5", "C_D0.5"):
        gait, params = PRESETS[name]
        a, b = plan_cycle(gait, params), plan_cycle(gait, params, robot=explicit)
        for field in ("q", "v", "a", "contact_positions"):
            assert np.abs(getattr(a, field) - getattr(b, field)).max() <= 1e-12


def test_scaled_cases_of_heubr1_are_the_papers():
    assert [(c.gait, c.params) for c in scaled_paper_cases(robot("heubr1"))] == [
        PRESETS[n] for n in ("A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5")
    ]


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_planned_contact_points_are_pinocchios_frames_of_the_planned_motion(name):
    """The planner's own foot kinematics against Pinocchio's frames of the planned q (G1's knee sits 2.3 um
    behind its hip: the planner's leg has it too)."""
    tolerance_m = 1e-12
    r = robot(name)
    model, data = r.model, r.data
    fids = [model.getFrameId(c) for c in CONTACT_NAMES]
    worst = 0.0
    for case in scaled_paper_cases(r, {"dt": 0.02}):
        cycle = plan_cycle(case.gait, case.params, robot=r)
        for k in range(0, cycle.n_samples, 5):
            pin.framesForwardKinematics(model, data, cycle.q[k])
            pts = np.array([data.oMf[f].translation[[0, 2]] for f in fids])
            worst = max(worst, float(np.abs(pts - cycle.contact_positions[k]).max()))
            on = cycle.contacts[k]
            assert np.all(np.abs(pts[on, 1]) < tolerance_m + 1e-12)  # the points on the ground are on the ground
    assert worst < tolerance_m


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_run_case_on_a_reduced_robot_uses_its_limits_and_mass(name):
    r = robot(name)
    case = scaled_paper_cases(r, {"dt": 0.005})[3]  # C_D0.5 scaled
    result = run_case(case, dt=0.005, robot=r)
    assert result.robot is r
    # the vertical ground force over the cycle averages the weight of the robot's own mass
    fz = result.dynamics.contact_forces[:, :, 1].sum(axis=1)
    assert fz.mean() == pytest.approx(r.total_mass * 9.81, rel=0.02)
    assert r.total_mass == pytest.approx(urdf_mass_kg(name), abs=1e-9)
    violations = result.limit_violations()
    for v in violations:
        lim = r.joint_limits[v["joint"]]
        assert v["limit"] in (lim.lower_rad, lim.upper_rad, lim.velocity_radps, lim.effort_nm)
    assert np.abs(result.dynamics.eom_residual(r)).max() < 1e-6
    # the ZMP two ways: the centre of pressure of the split forces, and the centroidal momentum rate
    dyn = result.dynamics
    assert dyn.valid.any()
    assert np.abs(dyn.cop_x[dyn.valid] - dyn.zmp_x[dyn.valid]).max() < 1e-6
    from heubr_gait.dynamics.inverse import zmp_from_momentum_rate

    for k in range(0, len(dyn.t), 37):
        centroidal = zmp_from_momentum_rate(r.model, r.data, dyn.q[k], dyn.v[k], dyn.a[k])
        assert centroidal == pytest.approx(dyn.zmp_x[k], abs=1e-9)


@pytest.mark.slow
def test_compare_gaits_refuses_an_unknown_robot_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    result = run_script("compare_gaits.py", ["--robot", "asimo", "--out", str(out)])
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and ", ".join(NAMED) in result.stderr
    assert not out.exists()


@pytest.mark.slow
def test_compare_gaits_on_talos_names_the_robot_and_the_limit_sources(tmp_path):
    out = tmp_path / "out"
    result = subprocess.run(
        [
            sys.executable,
            str(ROOT / "scripts" / "compare_gaits.py"),
            "--robot",
            "talos",
            "--out",
            str(out),
            "--dt",
            "0.005",
            "--no-animation",
            "--no-figures",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    report = json.loads((out / "report.json").read_text())
    model = report["model"]
    assert model["robot"] == "talos" and model["urdf"] == "robots/talos_sagittal.urdf"
    assert abs(model["total_mass_kg"] - 90.272192) < 1e-9
    assert model["limits_source"]["left_knee_joint"] == "urdf"
    assert model["limits_source"]["right_toe_joint"] == "assumed"
    assert report["robustness"] is None  # the admissible parameter sets are HEUBR_1's
    leg = robot("talos").params.leg_length
    d = {c["name"]: c for c in report["cases"]}
    assert list(d) == ["A_D0.21", "A_D0.35", "B_D0.35", "C_D0.35"]  # named from Talos' own steps
    assert d["A_D0.21"]["role"] == "A_D0.3"
    assert d["A_D0.21"]["params"]["D"] == pytest.approx(0.3 * leg, rel=1e-12)
