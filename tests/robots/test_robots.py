"""The sagittal reduction is exact (Talos and G1, with other toe splits too): the planar model has the dynamics of
the 3D one with the other joints locked (Pinocchio's buildReducedModel), to 1e-9; every reduced robot's mass,
links, limits and sole."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest

from heubr_gait.exceptions import UnknownRobot
from heubr_gait.robots import robot, robot_names
from heubr_gait.robots.catalogue import MEMBERS, REDUCED
from heubr_gait.robots.model import planar_root_joint
from heubr_gait.robots.params import JOINT_NAMES, LINK_NAMES
from heubr_gait.robots.reduction import TOE_FRACTION
from heubr_gait.robots.toe import ToeSplit
from heubr_gait.robots.urdf import sagittal_urdf_text
from support.reduction_reference import planar_without_toes, reference_3d, worst_errors
from support.robots import REDUCED_NAMES, expected, urdf_mass_kg, urdf_mass_sum

SOLE_M = {
    "talos": (0.21, 0.107, 1e-12),  # its spec's sole
    "g1": (0.17, 0.052558, 1e-12),  # its spec's sole
    "romeo": (0.2076, 0.0675, 5e-5),  # from its collision mesh, docs/robots.md's 4 decimals
    "alexander": (0.2108, 0.0840, 5e-5),  # from its visual mesh, docs/robots.md
    "simple_humanoid": (0.24, 0.105, 1e-12),  # its spec's (HRP-2's) sole
    "human": (0.2713, 0.0765, 5e-5),  # from its visual mesh, docs/robots.md
}
"""Robot -> the sole's length heel to tip [m], the ankle's height above it [m], and their tolerance [m]."""
SAGITTAL_NO_TOE = tuple(j for j in JOINT_NAMES if not j.endswith("_toe_joint"))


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
    sag = robot(name, toe).reduce()
    ref, s = reference_3d(sag)
    # same coordinate order and no sign: base (3) then hip, knee, ankle per side, as the robot's own joints
    assert np.array_equal(s, np.eye(9))
    assert (ref.nq, planar_without_toes(sag).nq) == (9, 9)
    worst = worst_errors(sag, samples=20, seed=12)  # also: the planar joints in order, the same total mass
    assert max(worst.values()) < 1e-9, worst


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_total_mass_is_the_sum_of_the_urdf_masses(name):
    mass_kg = urdf_mass_kg(name)
    # The masses summed straight from the XML of the 3D URDF (no Pinocchio), against the reduced model's.
    sag = robot(name).reduce()
    xml_sum = urdf_mass_sum(sag.source_urdf)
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
    for name in REDUCED_NAMES:
        r = robot(name)
        assert {j for j, s in r.limits_source.items() if s == "assumed"} == {"left_toe_joint", "right_toe_joint"}
        toe, ankle = r.joint_limits["left_toe_joint"], r.joint_limits["left_ankle_joint"]
        assert (toe.lower_rad, toe.upper_rad) == (-1.2, 1.2)
        assert toe.effort_nm == 0.5 * ankle.effort_nm
    assert set(robot("heubr1").limits_source.values()) == {"assumed"}


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_toe_is_the_front_of_the_sole_and_the_foot_keeps_the_rest(name):
    sole_m, ankle_height_m, tolerance_m = expected(SOLE_M, name, "SOLE_M: the sole's length and the ankle's height")
    sag = robot(name).reduce()
    heel_x, heel_z = sag.contacts["left_heel"]
    ball_x, ball_z = sag.contacts["left_ball"]
    tip_x, _ = sag.contacts["left_tip"]
    assert ball_x + tip_x - heel_x == pytest.approx(sole_m, abs=tolerance_m)
    assert tip_x == pytest.approx(0.05 / 0.4078 * sole_m, rel=1e-3)  # HEUBR_1's toe over its whole sole
    assert heel_z == ball_z == pytest.approx(-ankle_height_m, abs=tolerance_m)
    foot, toe = sag.links["left_foot"], sag.links["left_toe"]
    share = robot(name).committed_toe.toe_mass_fraction or TOE_FRACTION  # the uniform rule unless its split says
    assert toe.mass / (foot.mass + toe.mass) == pytest.approx(share, abs=1e-15)
    assert foot.iyy > 0 and toe.iyy > 0


def test_every_link_is_there_and_names_are_checked():
    assert robot_names() == ("heubr1", *REDUCED, *MEMBERS)  # the catalogue's modules, HEUBR_1 first
    for name in REDUCED_NAMES:
        assert tuple(robot(name).reduce().links) == LINK_NAMES
    with pytest.raises(UnknownRobot, match=re.escape(", ".join(robot_names()))):
        robot("asimo")
