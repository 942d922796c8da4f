"""The sagittal reduction of Talos and G1 is exact: the planar model has the dynamics of the 3D one with the
other joints locked (Pinocchio's buildReducedModel), to 1e-9."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from heubr_gait.exceptions import UnknownRobot
from heubr_gait.robots import robot, robot_names
from heubr_gait.robots.model import planar_root_joint
from heubr_gait.robots.params import JOINT_NAMES, LINK_NAMES
from heubr_gait.robots.reduction import TOE_FRACTION, load_3d
from heubr_gait.robots.toe import ToeSplit
from heubr_gait.robots.urdf import sagittal_urdf_text

REDUCED = ("talos", "g1")
SAGITTAL_NO_TOE = tuple(j for j in JOINT_NAMES if not j.endswith("_toe_joint"))


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def _rerooted_3d(name: str) -> tuple[pin.Model, list[str]]:
    """The 3D model with the planar base PX+PZ+RY moved to the hip point, every non-sagittal joint locked at 0."""
    sag = robot(name).reduce()
    model = load_3d(sag.source_urdf, planar_root_joint())
    # Move the root joint's frame from the root body's origin to the hip point: children, inertia and frames
    # of joint 1 are re-expressed in the new frame (nothing moves in the world).
    shift = pin.SE3(np.eye(3), np.array([sag.hip_point[0], 0.0, sag.hip_point[1]]))
    inv = shift.inverse()
    for j in range(2, model.njoints):
        if model.parents[j] == 1:
            model.jointPlacements[j] = inv * model.jointPlacements[j]
    model.inertias[1] = model.inertias[1].se3Action(inv)
    for frame in model.frames:
        if frame.parentJoint == 1:
            frame.placement = inv * frame.placement
    keep = set(sag.source_joints.values())
    lock = [j for j in range(2, model.njoints) if model.names[j] not in keep]
    reduced = pin.buildReducedModel(model, lock, pin.neutral(model))
    order = [sag.source_joints[j] for j in SAGITTAL_NO_TOE]
    return reduced, order


def _planar_no_toe(name: str, toe: ToeSplit | None = None) -> pin.Model:
    sag = robot(name, toe).reduce()
    model = pin.buildModelFromXML(sagittal_urdf_text(sag), planar_root_joint())
    toes = [model.getJointId(j) for j in JOINT_NAMES if j.endswith("_toe_joint")]
    return pin.buildReducedModel(model, toes, pin.neutral(model))


# The default toe split and others: the split moves mass between foot and toe only, so with the toe
# locked at 0 every split must give the 3D model's dynamics.
EXACTNESS_CASES = [
    ("talos", None),
    ("g1", None),
    ("talos", ToeSplit(ball_fraction=0.93)),
    ("talos", ToeSplit(toe_mass_fraction=0.05)),
    ("g1", ToeSplit(ball_fraction=0.75)),
    ("g1", ToeSplit(ball_fraction=0.85, toe_mass_fraction=0.2)),
]


@pytest.mark.parametrize(("name", "toe"), EXACTNESS_CASES)
def test_reduction_equals_the_3d_model_with_the_other_joints_locked(name, toe):
    ref, order = _rerooted_3d(name)
    planar = _planar_no_toe(name, toe)
    assert list(planar.names)[2:] == list(SAGITTAL_NO_TOE)
    assert list(ref.names)[2:] == order  # same coordinate order: base (3) then hip, knee, ankle per side
    assert (ref.nq, planar.nq) == (9, 9)
    d_ref, d_pl = ref.createData(), planar.createData()
    rng = np.random.default_rng(12)
    worst = {"M": 0.0, "h": 0.0, "g": 0.0, "com": 0.0}
    for _ in range(20):
        q = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(-0.5, 0.5, 1), rng.uniform(-1.0, 1.0, 6)])
        v = rng.uniform(-3, 3, 9)
        m_ref = pin.crba(ref, d_ref, q).copy()
        m_pl = pin.crba(planar, d_pl, q).copy()
        m_ref, m_pl = np.triu(m_ref) + np.triu(m_ref, 1).T, np.triu(m_pl) + np.triu(m_pl, 1).T
        worst["M"] = max(worst["M"], _rel(m_pl, m_ref))
        worst["h"] = max(
            worst["h"], _rel(pin.nonLinearEffects(planar, d_pl, q, v), pin.nonLinearEffects(ref, d_ref, q, v))
        )
        worst["g"] = max(
            worst["g"],
            _rel(pin.computeGeneralizedGravity(planar, d_pl, q), pin.computeGeneralizedGravity(ref, d_ref, q)),
        )
        c_ref = pin.centerOfMass(ref, d_ref, q)[[0, 2]]
        c_pl = pin.centerOfMass(planar, d_pl, q)[[0, 2]]
        worst["com"] = max(worst["com"], _rel(c_pl, c_ref))
    assert max(worst.values()) < 1e-9, worst
    assert abs(pin.computeTotalMass(planar) - pin.computeTotalMass(ref)) < 1e-9


@pytest.mark.parametrize(("name", "mass_kg"), [("talos", 90.272192), ("g1", 33.34114202)])
def test_total_mass_is_the_sum_of_the_urdf_masses(name, mass_kg):
    # The masses summed straight from the XML of the 3D URDF (no Pinocchio), against the reduced model's.
    import xml.etree.ElementTree as ET

    sag = robot(name).reduce()
    root = ET.parse(sag.source_urdf).getroot()
    xml_sum = sum(
        float(link.find("inertial/mass").get("value"))
        for link in root.findall("link")
        if link.find("inertial") is not None
    )
    assert xml_sum == pytest.approx(mass_kg, abs=1e-9)
    assert abs(sag.total_mass - xml_sum) < 1e-9
    planar = pin.buildModelFromXML(sagittal_urdf_text(sag), planar_root_joint())
    assert abs(pin.computeTotalMass(planar) - xml_sum) < 1e-9


def test_sagittal_joints_are_found_by_their_axis():
    assert robot("talos").reduce().source_joints == {
        f"{s}_{k}_joint": f"leg_{s}_{n}_joint"
        for s in ("left", "right")
        for k, n in (("hip", 3), ("knee", 4), ("ankle", 5))
    }
    assert robot("g1").reduce().source_joints == {
        f"{s}_{k}_joint": f"{s}_{n}_joint"
        for s in ("left", "right")
        for k, n in (("hip", "hip_pitch"), ("knee", "knee"), ("ankle", "ankle_pitch"))
    }
    # Talos' torso pitch and arm pitch joints turn about +y too, but are not on a leg: locked.
    locked = robot("talos").reduce().locked_joints
    assert "torso_2_joint" in locked and "arm_left_4_joint" in locked and "leg_left_6_joint" in locked


def test_limits_come_from_the_urdf_except_the_toes():
    talos = robot("talos")
    assert talos.joint_limits["left_knee_joint"].upper_rad == 2.618  # leg_left_4_joint in the URDF
    assert talos.joint_limits["left_knee_joint"].effort_nm == 300.0
    assert talos.joint_limits["right_ankle_joint"].lower_rad == -1.309
    assert robot("g1").joint_limits["left_hip_joint"].velocity_radps == 32.0
    for name in REDUCED:
        r = robot(name)
        assert {j for j, s in r.limits_source.items() if s == "assumed"} == {"left_toe_joint", "right_toe_joint"}
        toe, ankle = r.joint_limits["left_toe_joint"], r.joint_limits["left_ankle_joint"]
        assert (toe.lower_rad, toe.upper_rad) == (-1.2, 1.2)
        assert toe.effort_nm == 0.5 * ankle.effort_nm
    assert set(robot("heubr1").limits_source.values()) == {"assumed"}


@pytest.mark.parametrize(("name", "sole_m", "ankle_height_m"), [("talos", 0.21, 0.107), ("g1", 0.17, 0.052558)])
def test_toe_is_the_front_of_the_sole_and_the_foot_keeps_the_rest(name, sole_m, ankle_height_m):
    sag = robot(name).reduce()
    heel_x, heel_z = sag.contacts["left_heel"]
    ball_x, ball_z = sag.contacts["left_ball"]
    tip_x, _ = sag.contacts["left_tip"]
    assert ball_x + tip_x - heel_x == pytest.approx(sole_m, abs=1e-12)
    assert tip_x == pytest.approx(0.05 / 0.4078 * sole_m, rel=1e-3)  # HEUBR_1's toe over its whole sole
    assert heel_z == ball_z == pytest.approx(-ankle_height_m, abs=1e-12)
    foot, toe = sag.links["left_foot"], sag.links["left_toe"]
    assert toe.mass / (foot.mass + toe.mass) == pytest.approx(TOE_FRACTION, abs=1e-15)
    assert foot.iyy > 0 and toe.iyy > 0


def test_every_link_is_there_and_names_are_checked():
    assert robot_names() == ("heubr1", "talos", "g1", "romeo", "alexander", "simple_humanoid", "human")
    for name in REDUCED:
        assert tuple(robot(name).reduce().links) == LINK_NAMES
    with pytest.raises(UnknownRobot, match="heubr1, talos, g1, romeo, alexander, simple_humanoid, human"):
        robot("asimo")
