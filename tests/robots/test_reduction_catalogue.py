"""Every named reduced biped (automatic reduction) has the dynamics of its 3D model with the other joints locked.

The reference is Pinocchio's buildReducedModel of the 3D URDF, its planar base moved to the trunk frame
(the hip point, the walking axes), its coordinates mapped to the planar ones with the joints' signs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from heubr_gait.robots import robot
from heubr_gait.robots.automatic import reduce_urdf
from heubr_gait.robots.reduction import example_robot_data_dir
from heubr_gait.robots.spec import LegSpec, RobotSpec
from support.artefacts import assert_same_urdf
from support.paths import ROOT
from support.reduction_reference import worst_errors
from support.robots import REDUCED_NAMES, urdf_mass_kg, urdf_mass_sum


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_each_named_reduction_equals_its_3d_model_with_the_other_joints_locked(name):
    worst = worst_errors(robot(name).reduce())
    assert max(worst.values()) < 1e-9, worst


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_each_named_robot_weighs_the_sum_of_its_urdf_masses(name):
    sag = robot(name).reduce()
    xml_sum = urdf_mass_sum(sag.source_urdf)
    assert xml_sum == pytest.approx(urdf_mass_kg(name), abs=1e-9)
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


def test_every_reduced_robots_committed_urdf_is_the_automatic_reduction_of_its_file():
    for name in REDUCED_NAMES:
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
