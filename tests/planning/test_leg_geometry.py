"""The planner's leg is the URDF's: each segment's joint origin (x, z), not only its length.

The loaded contact points of a planned cycle, put through Pinocchio's forward kinematics of the planned q, lie
on the floor to 1e-9 m for every robot (from compare-gaits' timeseries.csv and from the API over a few
cycles), for a hand-built robot whose knee sits well off its hip's vertical too; the planner's own forward
kinematics (its contact points) equal Pinocchio's frames; a straight leg's joint angle offsets are exactly 0.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import heubr_gait as hg
from heubr_gait.analysis.cases import scaled_paper_cases
from heubr_gait.cli.compare import main as compare_main
from heubr_gait.planning.cycle import contact_points_in_world, plan_cycle, plan_state
from heubr_gait.robots.params import CONTACT_NAMES, HEUBR1, JOINT_NAMES, RobotParameters
from support.robots import NAMED, with_slow_marks

FLOOR_M = 1e-9
_ON_GROUND = {"flat": ("heel", "ball", "tip"), "heel": ("heel",), "ball_tip": ("ball", "tip"), "tip": ("tip",)}
KNEE_BACK_M = 0.03
"""The hand-built robot's knee: this far behind its hip [m], 3.4 degrees off the vertical (G1's is 2.3 um)."""
ANKLE_FORWARD_M = 0.02
"""And its ankle this far ahead of its knee [m]."""


def _floor_heights_from_csv(path: Path, r: hg.Robot) -> tuple[float, float]:
    """The largest |z| [m] of the contact frames on the ground (by the modes) and of those loaded (f_z > 0).

    Pinocchio's forward kinematics of each row's q as written in the file.
    """
    model, data = r.model, r.data
    names = ["base_x", "base_z", "base_pitch"] + [f"q_{j}" for j in JOINT_NAMES]
    fids = {c: model.getFrameId(c) for c in CONTACT_NAMES}
    on_ground = loaded = 0.0
    n_loaded = 0
    with path.open() as f:
        for row in csv.DictReader(f):
            pin.framesForwardKinematics(model, data, np.array([float(row[n]) for n in names]))
            for side in ("left", "right"):
                for point in _ON_GROUND.get(row[f"mode_{side}"], ()):
                    z = abs(float(data.oMf[fids[f"{side}_{point}"]].translation[2]))
                    on_ground = max(on_ground, z)
                    if float(row[f"f_{side}_{point}_z"]) > 0.0:
                        loaded, n_loaded = max(loaded, z), n_loaded + 1
    assert n_loaded > 0
    return on_ground, loaded


@pytest.mark.parametrize("name", with_slow_marks())
def test_compare_gaits_loaded_contacts_lie_on_the_floor_to_1e9_m(name, tmp_path):
    out = tmp_path / name
    argv = ["--out", str(out), "-q", "--no-animation", "--no-figures", "--no-robustness", "--dt", "0.004"]
    assert compare_main([*argv, "--robot", name]) == 0
    csvs = sorted(out.glob("*/timeseries.csv"))
    assert len(csvs) == 4
    for path in csvs:
        on_ground, loaded = _floor_heights_from_csv(path, hg.robot(name))
        assert loaded <= on_ground < FLOOR_M, (name, path.parent.name, on_ground)


def _worst_floor_height(r: hg.Robot, cycle: hg.PlannedCycle, every: int = 1) -> float:
    """The largest |z| [m] of Pinocchio's contact frames that the planned cycle puts on the ground."""
    model, data = r.model, r.data
    fids = [model.getFrameId(c) for c in CONTACT_NAMES]
    worst = 0.0
    for k in range(0, cycle.n_samples, every):
        pin.framesForwardKinematics(model, data, cycle.q[k])
        z = np.array([data.oMf[f].translation[2] for f in fids])
        worst = max(worst, float(np.abs(z[cycle.contacts[k]]).max()))
    return worst


@pytest.mark.parametrize("name", NAMED)
def test_planned_cycles_put_pinocchios_contact_frames_on_the_floor_over_several_cycles(name):
    r = hg.robot(name)
    model, data = r.model, r.data
    fids = [model.getFrameId(c) for c in CONTACT_NAMES]
    for case in scaled_paper_cases(r, {"dt": 0.01}):
        cycle = plan_cycle(case.gait, case.params, robot=r)
        assert _worst_floor_height(r, cycle) < FLOOR_M
        # three cycles on (the legs swap every cycle, the feet advance by D): the same points on the floor
        tc = case.params.Tc
        t = np.concatenate([cycle.t + k * tc for k in range(3)])
        q, _, _ = plan_state(case.gait, case.params, t, robot=r)
        on = np.concatenate([cycle.contacts, cycle.contacts[:, [3, 4, 5, 0, 1, 2]], cycle.contacts])
        for i in range(0, len(t), 7):
            pin.framesForwardKinematics(model, data, q[i])
            z = np.array([data.oMf[f].translation[2] for f in fids])
            assert np.abs(z[on[i]]).max() < FLOOR_M, (name, case.name, t[i])


@pytest.mark.parametrize("name", NAMED)
def test_the_planners_forward_kinematics_equal_pinocchios_frames(name):
    """The planner's contact points (its own foot kinematics) against Pinocchio's of the planned q, every point
    and instant, on the ground or not; and Pinocchio's hip-to-ankle vector against the segment vectors."""
    r = hg.robot(name)
    model, data = r.model, r.data
    fids = [model.getFrameId(c) for c in CONTACT_NAMES]
    for case in scaled_paper_cases(r, {"dt": 0.02}):
        cycle = plan_cycle(case.gait, case.params, robot=r)
        ours = contact_points_in_world(case.gait, case.params, cycle.t + 2 * case.params.Tc, robot=r)
        for k in range(cycle.n_samples):
            pin.framesForwardKinematics(model, data, cycle.q[k])
            pts = np.array([data.oMf[f].translation[[0, 2]] for f in fids])
            np.testing.assert_allclose(pts, cycle.contact_positions[k], rtol=0, atol=1e-12)
            shifted = pts + [2 * case.params.D, 0.0]
            np.testing.assert_allclose(ours[k], shifted, rtol=0, atol=1e-12)


def test_a_straight_legs_joint_angle_offsets_are_exactly_zero_and_g1s_are_its_knees_setback():
    straight = [name for name in NAMED if hg.robot(name).params.thigh_vector[0] == 0.0]
    assert set(NAMED) - set(straight) == {"g1"}  # every knee straight below its hip but G1's
    for name in straight:
        offsets = hg.robot(name).params.joint_angle_offsets
        assert offsets == (0.0, 0.0, 0.0)
        assert all(math.copysign(1.0, x) == 1.0 for x in offsets)  # +0, so an angle minus it is that angle
    g1 = hg.robot("g1").params
    x, z = g1.thigh_vector
    assert x == pytest.approx(-2.326e-6, rel=1e-3)  # the knee behind the hip
    hip, knee, ankle = g1.joint_angle_offsets
    assert hip == pytest.approx(math.atan(2.326e-6 / 0.3365957524), rel=1e-3)
    assert (knee, ankle) == (-hip, 0.0)
    assert g1.l_thigh == math.hypot(x, z)


# ---------------------------------------------------------------- a hand-built robot with an offset knee


def _offset_robot(tmp_path: Path) -> hg.Robot:
    """HEUBR_1 with its knee ``KNEE_BACK_M`` behind the hip and its ankle ``ANKLE_FORWARD_M`` ahead of the knee.

    Its planar URDF is HEUBR_1's with the two joint origins moved; its parameters say the same.
    """
    knee = (-KNEE_BACK_M, -math.sqrt(0.5**2 - KNEE_BACK_M**2))
    ankle = (ANKLE_FORWARD_M, -0.48)
    params = dataclasses.replace(
        HEUBR1, knee_origin=knee, ankle_origin=ankle, l_thigh=math.hypot(*knee), l_shank=math.hypot(*ankle)
    )
    text = hg.robot("heubr1").urdf_text()
    for joint, (x, z) in (("knee", knee), ("ankle", ankle)):
        pattern = rf'(<joint name="(left|right)_{joint}_joint".*?<origin xyz=")([^"]*)(")'
        text, n = re.subn(pattern, lambda m, x=x, z=z: f"{m[1]}{x!r} 0 {z!r}{m[4]}", text, flags=re.S)
        assert n == 2
    path = tmp_path / "offset_knee_sagittal.urdf"
    path.write_text(text)
    return dataclasses.replace(hg.robot("heubr1"), params=params).with_urdf(path)


def test_a_robot_with_a_knee_off_the_hips_vertical_puts_its_contacts_on_the_floor(tmp_path):
    r = _offset_robot(tmp_path)
    model = r.model
    placement = model.jointPlacements[model.getJointId("left_knee_joint")].translation
    assert (placement[0], placement[2]) == r.params.knee_origin  # the URDF has the offset knee
    hip, knee, ankle = r.params.joint_angle_offsets
    assert hip == pytest.approx(math.asin(KNEE_BACK_M / 0.5), rel=1e-12)
    assert ankle == pytest.approx(math.atan2(ANKLE_FORWARD_M, 0.48), rel=1e-12)
    fids = [model.getFrameId(c) for c in CONTACT_NAMES]
    straight = dataclasses.replace(r, params=dataclasses.replace(r.params, knee_origin=None, ankle_origin=None))
    for preset in ("A_D0.3", "B_D0.5", "C_D0.5"):
        gait, params = hg.PRESETS[preset]
        cycle = plan_cycle(gait, params, dt=0.01, robot=r)
        assert _worst_floor_height(r, cycle) < FLOOR_M
        for k in range(0, cycle.n_samples, 3):
            pin.framesForwardKinematics(model, r.data, cycle.q[k])
            pts = np.array([r.data.oMf[f].translation[[0, 2]] for f in fids])
            np.testing.assert_allclose(pts, cycle.contact_positions[k], rtol=0, atol=1e-12)
        # the same leg taken as straight bars (lengths only) leaves the loaded points centimetres off the floor
        wrong = plan_cycle(gait, params, dt=0.01, robot=straight)
        assert _worst_floor_height(r, wrong) > 0.01
        # the offsets are constants: the joint rates are the straight leg's, the angles shifted by them
        np.testing.assert_allclose(cycle.v, wrong.v, rtol=0, atol=1e-12)
        for col, off in ((3, hip), (4, knee), (5, ankle)):
            np.testing.assert_allclose(cycle.q[:, col], wrong.q[:, col] - off, rtol=0, atol=1e-12)


def test_a_segment_vector_must_match_its_length_and_point_down():
    with pytest.raises(
        hg.InvalidParameter, match=r"l_thigh = 0.5.*must equal the length of knee_origin.*pass l_thigh="
    ):
        RobotParameters(knee_origin=(0.01, -0.5))
    with pytest.raises(hg.InvalidParameter, match=r"ankle_origin.*z must be < 0"):
        RobotParameters(ankle_origin=(0.5, 0.0))
    with pytest.raises(hg.InvalidParameter, match=r"knee_origin.*tuple \(x, z\) of two finite"):
        RobotParameters(knee_origin=(0.0, float("nan")))


def test_the_compiled_joint_state_equals_the_numpy_reference_with_the_offsets(tmp_path):
    """The compiled leg (offsets subtracted in the kernel) against tests/support/reference_planner.py, which turns each
    bar to its link frame by the URDF vector's own angle, for G1 and the hand-built robot."""
    from heubr_gait.planning.batch import _BatchPlan, _evaluate_compiled
    from support.reference_planner import ReferencePlan

    for r in (hg.robot("g1"), _offset_robot(tmp_path)):
        for case in scaled_paper_cases(r, {"dt": 0.01}):
            s = np.linspace(0.0, case.params.Tc, 401)[None]
            ref = ReferencePlan(case.gait, [case.params], r.params).state(s)
            got = _evaluate_compiled(_BatchPlan(case.gait, [case.params], r.params), s)
            for want, have in zip(ref, (got.q, got.v, got.a), strict=True):
                np.testing.assert_allclose(have, want, rtol=1e-10, atol=1e-10)


def test_the_planners_view_of_a_reduction_refuses_a_hip_off_the_trunk_origin_or_a_toe_off_the_ball():
    from heubr_gait.exceptions import ReductionError
    from heubr_gait.robots.catalogue import g1
    from heubr_gait.robots.reduction import planar_parameters

    model = g1.reduce()
    assert planar_parameters(model).knee_origin == (model.joint_origins["left_knee_joint"][0], -0.3365957524222113)
    for joint, moved, needle in (
        ("left_hip_joint", (0.01, 0.064452, 0.0), "left_hip_joint: origin .* in the trunk frame"),
        ("left_toe_joint", (0.09, 0.0, -0.052558), "left_toe_joint: origin .* is not the ball"),
    ):
        bad = dataclasses.replace(model, joint_origins={**model.joint_origins, joint: moved})
        with pytest.raises(ReductionError, match=needle):
            planar_parameters(bad)
