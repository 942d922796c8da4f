"""The toe split of a robot without a toe of its own (Talos, G1) is a parameter: ball point, toe mass rule and
toe limits; bad values are refused with one line and nothing written."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from heubr_gait.exceptions import InvalidParameter, ModelLoadError, ReductionError
from heubr_gait.robots import robot
from heubr_gait.robots.model import planar_root_joint
from heubr_gait.robots.params import JOINT_NAMES
from heubr_gait.robots.toe import DEFAULT_BALL_FRACTION, HEUBR1_TOE_LENGTH_FRACTION, ToeSplit
from heubr_gait.robots.urdf import urdf_differences
from support.cli_runs import run_script, script_refusal
from support.paths import ROOT
from support.robots import NAMED, REDUCED_NAMES


def _foot_mass_3d(name: str) -> float:
    """The 3D foot's mass: what foot + toe of the default split weigh together."""
    links = robot(name).reduce().links
    return links["left_foot"].mass + links["left_toe"].mass


@pytest.mark.parametrize(
    ("name", "toe"),
    [
        ("g1", ToeSplit(ball_fraction=0.75)),
        ("g1", ToeSplit(ball_fraction=0.8, toe_mass_fraction=0.1)),
        ("talos", ToeSplit(ball_fraction=0.95)),
    ],
)
def test_the_ball_point_and_the_toe_mass_follow_the_split(name, toe):
    default, custom = robot(name).reduce(), robot(name, toe).reduce()
    heel_x, _ = default.contacts["left_heel"]
    sole = default.contacts["left_ball"][0] + default.contacts["left_tip"][0] - heel_x
    ball_x, _ = custom.contacts["left_ball"]
    tip_x, _ = custom.contacts["left_tip"]
    assert custom.contacts["left_heel"] == default.contacts["left_heel"]  # the heel does not move
    assert (ball_x - heel_x) / sole == pytest.approx(toe.ball_fraction, abs=1e-12)
    assert ball_x + tip_x - heel_x == pytest.approx(sole, abs=1e-12)  # nor does the front of the sole
    foot, toe_link = custom.links["left_foot"], custom.links["left_toe"]
    expected_share = 1.0 - toe.ball_fraction if toe.toe_mass_fraction is None else toe.toe_mass_fraction
    assert toe_link.mass == pytest.approx(expected_share * _foot_mass_3d(name), rel=1e-12)
    assert foot.mass + toe_link.mass == pytest.approx(_foot_mass_3d(name), abs=1e-12)
    assert custom.total_mass == pytest.approx(default.total_mass, abs=1e-9)
    # the toe link's COM is the middle of its rod
    assert toe_link.com[0] == pytest.approx(0.5 * tip_x, abs=1e-12)


def test_the_default_split_is_heubr1s_ratio_and_the_committed_urdf():
    assert DEFAULT_BALL_FRACTION == 1.0 - HEUBR1_TOE_LENGTH_FRACTION
    assert HEUBR1_TOE_LENGTH_FRACTION == pytest.approx(0.05 / (2 * 0.17889 + 0.05), rel=1e-3)
    for name in REDUCED_NAMES:
        assert robot(name, robot(name).committed_toe) is robot(name)
        assert robot(name).has_committed_urdf
        assert urdf_differences(robot(name).urdf_text(), robot(name).urdf_path().read_text()) == []


def test_the_toe_limits_are_parameters_and_default_to_the_ankles():
    ankle = robot("g1").joint_limits["left_ankle_joint"]
    r = robot("g1", ToeSplit(toe_range_rad=0.8, toe_velocity_radps=9.0, toe_effort_nm=12.5))
    for side in ("left", "right"):
        lim = r.joint_limits[f"{side}_toe_joint"]
        assert (lim.lower_rad, lim.upper_rad, lim.velocity_radps, lim.effort_nm) == (-0.8, 0.8, 9.0, 12.5)
    lim = robot("g1", ToeSplit(ball_fraction=0.8)).joint_limits["left_toe_joint"]
    assert (lim.velocity_radps, lim.effort_nm) == (ankle.velocity_radps, 0.5 * ankle.effort_nm)


def test_a_custom_split_has_no_urdf_until_written_and_then_loads_everywhere(tmp_path):
    r = robot("g1", ToeSplit(ball_fraction=0.8, toe_effort_nm=20.0))
    with pytest.raises(ModelLoadError, match="with_urdf_in"):
        r.urdf_path()
    written = r.with_urdf_in(tmp_path)
    path = written.urdf_path()
    assert path == tmp_path / "g1_sagittal.urdf"
    model = written.model
    assert abs(pin.computeTotalMass(model) - robot("g1").total_mass) < 1e-9
    toe_inertia = model.inertias[model.getJointId("left_toe_joint")]
    assert toe_inertia.mass == pytest.approx(r.params.m_toe, abs=1e-15)
    assert model.effortLimit[model.joints[model.getJointId("left_toe_joint")].idx_v] == 20.0
    mj = mujoco.MjModel.from_xml_path(str(path))
    assert abs(mj.body_mass.sum() - robot("g1").total_mass) < 1e-9
    assert mj.body("left_toe").mass[0] == pytest.approx(toe_inertia.mass, abs=1e-12)
    assert written.report_model()["toe"]["ball_fraction"] == 0.8
    assert written.report_model()["urdf"] == "g1_sagittal.urdf"


def test_the_split_moves_only_mass_between_foot_and_toe_at_toe_angle_zero(tmp_path):
    # Independent of the 3D model: two splits of one robot must have the same mass matrix, gravity and COM
    # wherever both toes are at 0 (foot + toe is one rigid body there), and differ once a toe turns.
    a = pin.buildModelFromXML(robot("g1").urdf_text(), planar_root_joint())
    b = pin.buildModelFromXML(robot("g1", ToeSplit(ball_fraction=0.76)).urdf_text(), planar_root_joint())
    da, db = a.createData(), b.createData()
    rng = np.random.default_rng(3)
    toes = [3 + JOINT_NAMES.index(j) for j in JOINT_NAMES if j.endswith("_toe_joint")]
    for _ in range(10):
        q = rng.uniform(-0.8, 0.8, 11)
        q[toes] = 0.0
        gravity_a, gravity_b = pin.computeGeneralizedGravity(a, da, q), pin.computeGeneralizedGravity(b, db, q)
        rows = [i for i in range(11) if i not in toes]  # the toe rows are the toes' own torques
        assert np.allclose(gravity_a[rows], gravity_b[rows], rtol=1e-10, atol=1e-10)
        assert np.allclose(pin.centerOfMass(a, da, q), pin.centerOfMass(b, db, q), atol=1e-12)
    q[toes] = 0.5
    assert not np.allclose(pin.centerOfMass(a, da, q), pin.centerOfMass(b, db, q), atol=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"ball_fraction": 0.0}, "ball_fraction = 0.0"),
        ({"ball_fraction": 1.0}, "ball_fraction = 1.0"),
        ({"ball_fraction": float("nan")}, "ball_fraction = nan"),
        ({"toe_mass_fraction": 1.0}, "toe_mass_fraction = 1.0"),
        ({"toe_mass_fraction": -0.1}, "toe_mass_fraction = -0.1"),
        ({"toe_range_rad": 0.0}, "toe_range_rad"),
        ({"toe_velocity_radps": -1.0}, "toe_velocity_radps"),
        ({"toe_effort_nm": float("inf")}, "toe_effort_nm"),
    ],
)
def test_a_toe_split_out_of_range_is_refused_on_construction(kwargs, fragment):
    with pytest.raises(InvalidParameter, match=fragment.replace("(", r"\(")):
        ToeSplit(**kwargs)


def test_a_rule_giving_the_toe_or_the_foot_no_positive_mass_is_refused():
    split = ToeSplit()
    assert split.toe_mass(2.0) == pytest.approx(2.0 * HEUBR1_TOE_LENGTH_FRACTION)
    with pytest.raises(InvalidParameter, match="toe mass"):
        split.toe_mass(0.0)  # a massless foot gives a massless toe
    with pytest.raises(InvalidParameter, match="toe mass"):
        split.toe_mass(-1.0)


def test_a_split_leaving_an_unphysical_foot_and_a_split_for_heubr1_are_refused():
    with pytest.raises(ReductionError, match="triangle inequality"):
        robot("talos", ToeSplit(ball_fraction=0.5))
    with pytest.raises(InvalidParameter, match="heubr1"):
        robot("heubr1", ToeSplit(ball_fraction=0.8))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("argv", "fragments"),
    [
        (["--robot", "g1", "--ball-fraction", "1.0"], ("--ball-fraction = 1.0", "(0, 1)")),
        (["--robot", "g1", "--ball-fraction", "-0.2"], ("--ball-fraction = -0.2", "(0, 1)")),
        (["--robot", "talos", "--toe-mass-fraction", "1.3"], ("--toe-mass-fraction = 1.3", "positive mass")),
        (["--robot", "talos", "--toe-mass-fraction", "0"], ("--toe-mass-fraction = 0.0", "positive mass")),
        (["--robot", "talos", "--ball-fraction", "0.5"], ("triangle inequality", "--ball-fraction")),
        (["--robot", "g1", "--toe-effort", "-5"], ("--toe-effort = -5.0",)),
        (["--robot", "g1", "--toe-range", "nan"], ("--toe-range", "finite")),
        (["--ball-fraction", "0.8"], ("heubr1",)),
        (["--robot", "asimo", "--ball-fraction", "0.8"], (", ".join(NAMED),)),
    ],
)
def test_compare_gaits_refuses_a_bad_toe_split_with_one_line_and_writes_nothing(tmp_path, argv, fragments):
    out = tmp_path / "out"
    result = run_script("compare_gaits.py", ["--out", str(out), "--quiet", *argv])
    script_refusal(result, 2, *fragments)
    assert not out.exists() or not any(out.iterdir())
    assert sorted(p.name for p in tmp_path.iterdir()) in ([], ["out"])


@pytest.mark.slow
def test_make_urdf_refuses_to_overwrite_the_committed_urdf_with_a_custom_split(tmp_path):
    committed = (ROOT / "robots" / "g1_sagittal.urdf").read_bytes()
    result = run_script("make_urdf.py", ["--robot", "g1", "--ball-fraction", "0.8"])
    assert result.returncode == 2 and "--out" in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert (ROOT / "robots" / "g1_sagittal.urdf").read_bytes() == committed
    result = run_script("make_urdf.py", ["--robot", "g1", "--ball-fraction", "0.8", "--out", str(tmp_path / "g.urdf")])
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "g.urdf").read_text() == robot("g1", ToeSplit(ball_fraction=0.8)).urdf_text()


@pytest.mark.slow
def test_compare_gaits_with_a_toe_split_writes_its_urdf_beside_the_report(tmp_path):
    out = tmp_path / "out"
    argv = ["--out", str(out), "--quiet", "--no-figures", "--no-animation", "--robot", "g1"]
    result = run_script("compare_gaits.py", [*argv, "--ball-fraction", "0.8", "--toe-velocity", "7.5"])
    assert result.returncode == 0, result.stderr
    report = json.loads((out / "report.json").read_text())
    model = report["model"]
    assert model["robot"] == "g1" and model["urdf"] == "g1_sagittal.urdf"
    assert model["toe"]["ball_fraction"] == 0.8 and model["toe"]["toe_velocity_radps"] == 7.5
    expected = robot("g1", ToeSplit(ball_fraction=0.8, toe_velocity_radps=7.5)).urdf_text()
    assert (out / "g1_sagittal.urdf").read_text() == expected
    assert not [p for p in out.iterdir() if p.name.startswith(".heubr_gait-stage.")]  # no stage left
