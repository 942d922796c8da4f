"""What is not the sagittal toe-joint model is refused in one line that names what is missing; the soles are
read from the feet's geometry as a hand reading of the URDF gives them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from heubr_gait.exceptions import ModelLoadError, ReductionError
from heubr_gait.robots import robot
from heubr_gait.robots.automatic import reduce_urdf
from heubr_gait.robots.reduction import example_robot_data_dir
from heubr_gait.robots.spec import RobotSpec
from support.urdf_texts import KNEE_LIMIT, joint, tiny_biped

ERD = example_robot_data_dir()

def _write(tmp_path: Path, text: str, name: str = "biped.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_small_biped_is_reduced_with_its_box_sole(tmp_path):
    sag = reduce_urdf(_write(tmp_path, tiny_biped()))
    assert sag.name == "tiny_biped"
    assert sag.source_joints["left_knee_joint"] == "l_knee" and sag.joint_signs == {}
    # box centred 0.03 ahead of the ankle, 0.2 long, bottom at -0.06 - 0.01
    assert sag.contacts["left_heel"] == pytest.approx((-0.07, -0.07), abs=1e-15)
    assert sag.contacts["left_ball"][0] + sag.contacts["left_tip"][0] == pytest.approx(0.13, abs=1e-15)
    assert sag.sole_source == "collision"


def test_bolt_is_refused_for_its_point_feet_without_ankle_pitch():
    with pytest.raises(ReductionError) as caught:
        reduce_urdf(ERD / "bolt_description/robots/bolt.urdf")
    message = str(caught.value)
    assert "\n" not in message
    assert message == (
        "cannot reduce bolt.urdf: the leg ending at 'FL_KFE' has 2 pitch joints ('FL_HFE', 'FL_KFE'): no ankle pitch "
        "(a point foot); the toe-joint model needs a hip, knee and ankle pitch on each leg"
    )


def test_cassie_is_refused_for_its_closed_chains():
    with pytest.raises(ReductionError) as caught:
        reduce_urdf(ERD / "cassie_description/robots/cassie.sdf")
    assert str(caught.value) == (
        "cannot reduce cassie.sdf: its legs are closed kinematic chains (SDF: link 'left-hip-roll' is the child of 2 "
        "joints, 'left-roll-op', 'left-roll-joint'); the 9-link model is an open chain of rigid links; reduce a URDF "
        "without loops"
    )


def test_icub_is_refused_for_its_right_lower_leg_without_inertia():
    with pytest.raises(
        ReductionError,
        match=r"icub's right_shank \(3D bodies after the joints r_knee\): its moments "
        r"of inertia .* not a physical body's",
    ):
        reduce_urdf(ERD / "icub_description/robots/icub_reduced.urdf")


def test_a_leg_without_ankle_pitch_is_refused(tmp_path):
    with pytest.raises(ReductionError, match=r"has 2 pitch joints \('l_hip', 'l_knee'\): no ankle pitch"):
        reduce_urdf(_write(tmp_path, tiny_biped(ankle=False)))


def test_a_point_foot_is_refused(tmp_path):
    sphere = '<collision><origin xyz="0 0 -0.05"/><geometry><sphere radius="0.02"/></geometry></collision>'
    with pytest.raises(ReductionError, match=r"the left foot: touches the ground over 0.0000 m \(a point foot"):
        reduce_urdf(_write(tmp_path, tiny_biped(foot=sphere)))


def test_one_leg_is_refused(tmp_path):
    with pytest.raises(ReductionError, match="has one leg reaching the ground"):
        reduce_urdf(_write(tmp_path, tiny_biped(legs=("l",))))


def test_a_coupled_leg_joint_is_refused_as_a_closed_chain(tmp_path):
    text = tiny_biped(knee={"limit": KNEE_LIMIT, "extra": '<mimic joint="l_hip"/>'})
    with pytest.raises(ReductionError, match=r"its left leg has coupled joints \(<mimic>: \['l_hip', 'l_knee'\]\)"):
        reduce_urdf(_write(tmp_path, text))


def test_a_link_with_two_parents_is_refused_as_a_closed_chain(tmp_path):
    loop = joint("l_loop", "pelvis", "l_shank", "0 0.1 -0.5")
    with pytest.raises(ReductionError, match="closed kinematic chains \\(URDF: link 'l_shank' is the child of 2"):
        reduce_urdf(_write(tmp_path, tiny_biped(extra=loop)))


def test_a_knee_without_effort_limit_is_refused(tmp_path):
    text = tiny_biped(knee={"limit": 'lower="0" upper="2.5" effort="0" velocity="5"'})
    with pytest.raises(ReductionError, match=r"joint 'l_knee': its limits .* effort 0 N m\) are missing or empty"):
        reduce_urdf(_write(tmp_path, text))


def test_a_continuous_knee_is_refused(tmp_path):
    with pytest.raises(ReductionError, match=r"joint 'l_knee': is continuous \(no position limits\)"):
        reduce_urdf(_write(tmp_path, tiny_biped(knee={"kind": "continuous"})))


def test_a_knee_about_minus_y_is_kept_negated_with_its_range_mirrored(tmp_path):
    text = tiny_biped(knee={"axis": "0 -1 0", "limit": 'lower="-2.5" upper="0" effort="100" velocity="5"'})
    sag = reduce_urdf(_write(tmp_path, text))
    assert sag.joint_signs == {"left_knee_joint": -1, "right_knee_joint": -1}
    knee = sag.joint_limits["left_knee_joint"]
    assert (knee.lower_rad, knee.upper_rad) == (0.0, 2.5)  # flexion positive, as HEUBR_1's


def test_knees_that_bend_both_ways_equally_need_forward_in_a_spec(tmp_path):
    text = tiny_biped(knee={"limit": 'lower="-2" upper="2" effort="100" velocity="5"'})
    with pytest.raises(ReductionError, match="bends as far both ways .* give 'forward' in a --robot-spec"):
        reduce_urdf(_write(tmp_path, text))
    assert reduce_urdf(_write(tmp_path, text), RobotSpec(forward="+x")).joint_signs == {}


def test_a_foot_without_geometry_needs_its_sole_in_a_spec(tmp_path):
    path = _write(tmp_path, tiny_biped(foot=""))
    with pytest.raises(ReductionError, match=r"the left foot \(l_ankle, l_foot\): has no collision or visual geometry"):
        reduce_urdf(path)
    sag = reduce_urdf(path, RobotSpec(heel_x_m=-0.05, length_m=0.2, z_m=-0.08))
    assert sag.contacts["left_heel"] == pytest.approx((-0.05, -0.08), abs=1e-15) and sag.sole_source == "spec"


def test_a_file_that_is_not_a_urdf_is_refused_in_one_line(tmp_path):
    with pytest.raises(ModelLoadError, match="not well-formed XML"):
        reduce_urdf(_write(tmp_path, "<robot><link"))
    with pytest.raises(ModelLoadError, match=r"root element <html>, not <robot>"):
        reduce_urdf(_write(tmp_path, "<html/>"))
    entities = "".join(f'<!ENTITY e{i} "{f"&e{i - 1};" * 10 if i else "lol"}">' for i in range(10))
    laughs = f'<?xml version="1.0"?><!DOCTYPE r [{entities}]><robot name="x"><link name="&e9;"/></robot>'
    with pytest.raises(ModelLoadError, match="not well-formed XML .*amplification"):
        reduce_urdf(_write(tmp_path, laughs))  # a billion laughs: refused by the parser, nothing expanded
    big = tmp_path / "big.urdf"
    big.write_bytes(b"<robot>" + b" " * (16 * 1024 * 1024) + b"</robot>")
    with pytest.raises(ModelLoadError, match="more than the bound 16777216"):
        reduce_urdf(big)


def test_talos_sole_from_its_collision_box_is_the_hand_reading_of_the_urdf():
    # talos_reduced_box.urdf: leg_left_6_link (at the ankle) has <origin xyz="0 0 -0.1"/> <box size="0.21 0.13 0.02"/>
    sag = reduce_urdf(ERD / "talos_data/robots/talos_reduced_box.urdf")
    assert sag.contacts["left_heel"] == pytest.approx((-0.105, -0.11), abs=1e-12)
    assert sag.contacts["left_ball"][0] + sag.contacts["left_tip"][0] == pytest.approx(0.105, abs=1e-12)
    # the named Talos keeps its sole at the robot's own left_sole_link, 3 mm above the box's bottom
    assert robot("talos").reduce().contacts["left_heel"] == pytest.approx((-0.105, -0.107), abs=1e-12)


def test_g1_sole_from_its_collision_spheres_is_its_named_sole():
    auto = reduce_urdf(ERD / "g1_description/urdf/g1_29dof_rev_1_0.urdf")
    named = robot("g1").reduce()
    for point in ("left_heel", "left_ball", "right_heel", "right_ball", "left_tip"):
        assert auto.contacts[point] == pytest.approx(named.contacts[point], abs=1e-15)


def _obj_vertices(path: Path) -> np.ndarray:
    """The ``v x y z`` lines of a Wavefront OBJ file, read by hand."""
    rows = [line.split()[1:4] for line in path.read_text().splitlines() if line.startswith("v ")]
    return np.array(rows, dtype=float)


def test_alexander_sole_from_its_foot_mesh_is_the_hand_reading_of_the_obj_file():
    # (the mesh loader keeps vertices in single precision: 1e-7 m)
    # alexander_v1.lowerBodyOnly.urdf: LEFT_FOOT is 0.012 m below the ankle pitch (LEFT_ANKLE_X origin), unrotated;
    # its only geometry is the visual mesh Foot.obj at the link's origin, scale 1
    vertices = _obj_vertices(ERD / "alexander_description/meshes/Foot.obj")
    vertices[:, 2] -= 0.012
    low = vertices[vertices[:, 2] <= vertices[:, 2].min() + 0.01]
    sag = robot("alexander").reduce()
    assert sag.sole_source == "visual"
    assert sag.contacts["left_heel"] == pytest.approx((low[:, 0].min(), vertices[:, 2].min()), abs=1e-7)
    assert sag.contacts["left_ball"][0] + sag.contacts["left_tip"][0] == pytest.approx(low[:, 0].max(), abs=1e-7)


def test_romeo_mesh_sole_agrees_with_trimesh_reading_of_the_collada_file():
    trimesh = pytest.importorskip("trimesh")
    mesh = trimesh.load(ERD / "romeo_description/meshes/V1/collision/LAnkleRoll.dae", force="mesh")
    vertices = np.asarray(mesh.vertices)
    # l_ankle is at the ankle pitch, unrotated, its collision mesh at its origin
    low = vertices[vertices[:, 2] <= vertices[:, 2].min() + 0.01]
    sag = robot("romeo").reduce()
    assert sag.contacts["left_heel"] == pytest.approx((low[:, 0].min(), vertices[:, 2].min()), abs=1e-7)
    assert sag.contacts["left_ball"][0] + sag.contacts["left_tip"][0] == pytest.approx(low[:, 0].max(), abs=1e-7)
