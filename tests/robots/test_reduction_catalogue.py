"""Every named reduced biped (automatic reduction) has the dynamics of its 3D model with the other joints locked.

The reference is Pinocchio's buildReducedModel of the 3D URDF, its planar base moved to the trunk frame
(the hip point, the walking axes), its coordinates mapped to the planar ones with the joints' signs.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from heubr_gait.robots import robot
from heubr_gait.robots.automatic import reduce_urdf
from heubr_gait.robots.model import planar_root_joint
from heubr_gait.robots.params import JOINT_NAMES
from heubr_gait.robots.reduction import SagittalModel, example_robot_data_dir, load_3d
from heubr_gait.robots.spec import LegSpec, RobotSpec
from heubr_gait.robots.urdf import sagittal_urdf_text
from support.artefacts import assert_same_urdf
from support.paths import ROOT

NAMED = ("talos", "g1", "romeo", "alexander", "simple_humanoid", "human")
MASS_KG = {
    "talos": 90.272192,
    "g1": 33.34114202,
    "romeo": 40.52937,
    "alexander": 49.08069742972,
    "simple_humanoid": 130.8,
    "human": 74.712,
}
SAGITTAL = tuple(j for j in JOINT_NAMES if not j.endswith("_toe_joint"))


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def reference_3d(sag: SagittalModel) -> tuple[pin.Model, np.ndarray]:
    """The 3D model, planar base at the trunk frame, non-sagittal joints locked; and S with v_ref = S v_planar."""
    model = load_3d(sag.source_urdf, planar_root_joint())
    rot = np.array(sag.root_rotation)  # rows: the walking axes in the root frame
    shift = pin.SE3(rot.T, rot.T @ np.array([sag.hip_point[0], 0.0, sag.hip_point[1]]))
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
    s = np.zeros((9, 9))
    s[:3, :3] = np.eye(3)
    for k, planar in enumerate(SAGITTAL):
        s[reduced.idx_vs[reduced.getJointId(sag.source_joints[planar])], 3 + k] = sag.joint_signs.get(planar, 1)
    return reduced, s


def planar_without_toes(sag: SagittalModel) -> pin.Model:
    model = pin.buildModelFromXML(sagittal_urdf_text(sag), planar_root_joint())
    toes = [model.getJointId(j) for j in JOINT_NAMES if j.endswith("_toe_joint")]
    return pin.buildReducedModel(model, toes, pin.neutral(model))


def worst_errors(sag: SagittalModel, samples: int = 12) -> dict[str, float]:
    ref, s = reference_3d(sag)
    planar = planar_without_toes(sag)
    assert list(planar.names)[2:] == list(SAGITTAL)
    d_ref, d_pl = ref.createData(), planar.createData()
    rng = np.random.default_rng(7)
    worst = {"M": 0.0, "h": 0.0, "g": 0.0, "com": 0.0}
    for _ in range(samples):
        q = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(-0.5, 0.5, 1), rng.uniform(-1.0, 1.0, 6)])
        v = rng.uniform(-3, 3, 9)
        q_ref, v_ref = s @ q, s @ v  # the base is the same; each joint's angle times its sign
        m_ref = pin.crba(ref, d_ref, q_ref).copy()
        m_pl = pin.crba(planar, d_pl, q).copy()
        m_ref, m_pl = np.triu(m_ref) + np.triu(m_ref, 1).T, np.triu(m_pl) + np.triu(m_pl, 1).T
        worst["M"] = max(worst["M"], _rel(m_pl, s.T @ m_ref @ s))
        h_ref = s.T @ pin.nonLinearEffects(ref, d_ref, q_ref, v_ref)
        worst["h"] = max(worst["h"], _rel(pin.nonLinearEffects(planar, d_pl, q, v), h_ref))
        g_ref = s.T @ pin.computeGeneralizedGravity(ref, d_ref, q_ref)
        worst["g"] = max(worst["g"], _rel(pin.computeGeneralizedGravity(planar, d_pl, q), g_ref))
        worst["com"] = max(
            worst["com"], _rel(pin.centerOfMass(planar, d_pl, q)[[0, 2]], pin.centerOfMass(ref, d_ref, q_ref)[[0, 2]])
        )
    assert abs(pin.computeTotalMass(planar) - pin.computeTotalMass(ref)) < 1e-9
    return worst


@pytest.mark.parametrize("name", NAMED)
def test_each_named_reduction_equals_its_3d_model_with_the_other_joints_locked(name):
    worst = worst_errors(robot(name).reduce())
    assert max(worst.values()) < 1e-9, worst


@pytest.mark.parametrize("name", NAMED)
def test_each_named_robot_weighs_the_sum_of_its_urdf_masses(name):
    sag = robot(name).reduce()
    root = ET.parse(sag.source_urdf).getroot()
    xml_sum = sum(
        float(link.find("inertial/mass").get("value"))
        for link in root.findall("link")
        if link.find("inertial") is not None
    )
    assert xml_sum == pytest.approx(MASS_KG[name], abs=1e-9)
    assert abs(sag.total_mass - xml_sum) < 1e-9
    assert abs(robot(name).total_mass - xml_sum) < 1e-9  # read back from the committed planar URDF


def test_the_human_model_is_turned_upright_and_its_minus_y_joints_negated():
    sag = robot("human").reduce()
    # human.urdf: y up, z to the right, x forward; hip_Z and ankle_Z turn about +z (= -y of the walking frame)
    assert np.array_equal(np.array(sag.root_rotation), np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]]))
    assert sag.source_joints["left_hip_joint"] == "left_hip_Z"
    assert sag.source_joints["left_knee_joint"] == "left_knee_Z"
    assert sag.joint_signs == {f"{s}_{k}_joint": -1 for s in ("left", "right") for k in ("hip", "ankle")}
    # the URDF's hip_Z range [-1.047196667, 3.14159] about +z is [-3.14159, 1.047196667] about +y;
    # the knee (about -z of the root, +y walking) keeps its own [0, 3.14159]: flexion positive as HEUBR_1's
    hip = sag.joint_limits["left_hip_joint"]
    assert (hip.lower_rad, hip.upper_rad) == (-3.14159, 1.047196667)
    assert (hip.velocity_radps, hip.effort_nm) == (12.0, 185.0)
    knee = sag.joint_limits["left_knee_joint"]
    assert (knee.lower_rad, knee.upper_rad) == (0.0, 3.14159)


def test_talos_and_g1_committed_urdfs_are_the_automatic_reduction_of_their_files():
    for name in ("talos", "g1"):
        committed = (ROOT / "robots" / f"{name}_sagittal.urdf").read_text()
        assert_same_urdf(committed, robot(name).urdf_text(), f"{name}_sagittal.urdf against its reduction")


def _icub_with_its_right_shank_inertia_mirrored(tmp_path: Path) -> Path:
    """icub_reduced.urdf with r_lower_leg's zero inertia tensor replaced by l_lower_leg's mirrored in y."""
    source = example_robot_data_dir() / "icub_description/robots/icub_reduced.urdf"
    text = source.read_text()
    zero = '<inertia ixx="1.10961e-18" ixy="5.42101e-20" ixz="-5.42101e-20" iyy="0" iyz="8.47033e-22" izz="0" />'
    assert text.count(zero) == 1
    mirrored = (
        '<inertia ixx="0.00099895" ixy="-0.000185699" ixz="6.3147e-05" iyy="0.00445054" iyz="-7.86e-07" '
        'izz="0.00420766" />'
    )
    path = tmp_path / "icub_fixed.urdf"
    path.write_text(text.replace(zero, mirrored))
    return path


def test_icub_with_x_backward_and_minus_y_axes_reduces_exactly_once_its_shank_has_inertia(tmp_path):
    spec = RobotSpec(
        name="icub",
        legs={"left": LegSpec(foot="l_sole"), "right": LegSpec(foot="r_sole")},
        heel_x_m=-0.048,
        front_x_m=0.109,
        z_m=0.0,
    )
    sag = reduce_urdf(_icub_with_its_right_shank_inertia_mirrored(tmp_path), spec)
    # iCub's root frame has x backward: forward is -x, left is -y
    assert np.array_equal(np.array(sag.root_rotation), np.array([[-1, 0, 0], [0, -1, 0], [0, 0, 1]]))
    assert sag.source_joints["left_hip_joint"] == "l_hip_pitch"  # the left leg is l_*, at -y of the root
    # hip and knee pitch turn about +y of the root (-y walking): negated; the ankle pitch about -y root (+y walking)
    assert sag.joint_signs == {f"{s}_{k}_joint": -1 for s in ("left", "right") for k in ("hip", "knee")}
    knee = sag.joint_limits["left_knee_joint"]  # URDF l_knee [-2.18166, 0.401426]: flexion positive once negated
    assert (knee.lower_rad, knee.upper_rad) == (-0.401426, 2.18166)
    # Its axes are up to 7.3e-6 rad off the lateral axis (pi/2 written 1.5708), which the planar model cannot
    # represent: exact to 1e-8 instead of 1e-16 (measured 7e-9)
    assert 7e-6 < sag.axis_deviation_rad < 8e-6
    worst = worst_errors(sag, samples=6)
    assert max(worst.values()) < 2e-8, worst
    assert max(worst.values()) > 1e-10  # the deviation shows: not rounding
