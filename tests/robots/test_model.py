"""The URDF, its generator, and what other tools read from it."""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import heubr_gait
from heubr_gait import CONTACT_NAMES, HEUBR1, JOINT_NAMES, ModelLoadError, load
from heubr_gait.robots.paper_coords import (
    bar_angles_zero,
    configuration_from_paper,
    eq1_matrices,
    joint_angles_from_bar_angles,
    paper_from_configuration,
    paper_from_velocity,
    velocity_from_paper,
)
from heubr_gait.robots.urdf import urdf_differences, urdf_text
from support.paths import ROOT

URDF = ROOT / "robots" / "heubr1_sagittal.urdf"
BODY_LINKS = ("trunk",) + tuple(f"{s}_{p}" for s in ("left", "right") for p in ("thigh", "shank", "foot", "toe"))


def random_joint_angles(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-1.0, 1.0, 8)


def test_committed_urdf_is_the_generator_output():
    differences = urdf_differences(urdf_text(), heubr_gait.default_urdf_path().read_text())
    assert differences == [], f"heubr1_sagittal.urdf drifted: run scripts/make_urdf.py: {differences[:5]}"


def test_pinocchio_total_mass_is_27_kg():
    robot = load()
    assert pin.computeTotalMass(robot.model) == pytest.approx(27.0, abs=1e-12)
    assert HEUBR1.total_mass == pytest.approx(27.0, abs=1e-12)


def test_planar_base_has_eleven_coordinates_and_fixed_base_eight():
    robot = load()
    assert (robot.model.nq, robot.model.nv) == (11, 11)
    assert list(robot.model.names)[2:] == list(JOINT_NAMES)
    fixed = load(fixed_base=True)
    assert (fixed.model.nq, fixed.model.nv) == (8, 8)
    assert len(robot.visual_model.geometryObjects) > 0


def test_contact_frames_sit_on_the_sole_in_the_zero_configuration():
    robot = load()
    model, data = robot.model, robot.data
    pin.framesForwardKinematics(model, data, np.zeros(11))
    h, c = HEUBR1.ankle_height, HEUBR1.half_sole
    sole_z = -HEUBR1.leg_length - h
    expected_x = {"heel": -c, "ball": c, "tip": c + HEUBR1.l_toe}
    for name in CONTACT_NAMES:
        p = data.oMf[model.getFrameId(name)].translation
        assert p[0] == pytest.approx(expected_x[name.split("_")[1]], abs=1e-15)
        assert p[2] == pytest.approx(sole_z, abs=1e-15)
    assert c == pytest.approx(0.2 * math.cos(0.4636), abs=1e-15)
    assert 2 * c + HEUBR1.l_toe == pytest.approx(0.4078, abs=1e-4)


def test_base_coordinates_are_world_x_z_and_pitch_of_the_trunk():
    robot = load()
    model, data = robot.model, robot.data
    q = np.zeros(11)
    q[:3] = (0.3, 0.9, 0.2)
    pin.framesForwardKinematics(model, data, q)
    trunk = data.oMf[model.getFrameId("trunk")]
    assert np.allclose(trunk.translation, [0.3, 0.0, 0.9], atol=1e-15)
    assert np.allclose(trunk.rotation, pin.utils.rotate("y", 0.2), atol=1e-15)


@pytest.mark.parametrize(
    ("path_text", "content", "fragment"),
    [
        ("missing.urdf", None, "file not found"),
        ("broken.urdf", "<robot name='x'><link name='a'>", "not well-formed XML"),
        ("other.urdf", "<robot name='x'><link name='a'/></robot>", "not a HEUBR_1 model"),
        ("html.urdf", "<html/>", "needs <robot>"),
    ],
)
def test_load_names_the_path_and_the_problem(tmp_path, path_text, content, fragment):
    path = tmp_path / path_text
    if content is not None:
        path.write_text(content)
    with pytest.raises(ModelLoadError) as info:
        load(path)
    message = str(info.value)
    assert str(path) in message and fragment in message
    assert "\n" not in message


def test_load_rejects_a_directory(tmp_path):
    with pytest.raises(ModelLoadError, match="not a regular file"):
        load(tmp_path)


def test_eq1_joint_angles_vanish_in_the_zero_configuration():
    assert np.allclose(joint_angles_from_bar_angles(bar_angles_zero()), 0.0, atol=1e-15)
    Q, Q_offset = eq1_matrices()
    assert Q.shape == (8, 9) and Q_offset.shape == (8,)
    # every row joins two neighbouring bars: one +1, one -1
    assert np.all(np.sort(Q, axis=1)[:, [0, -1]] == [-1.0, 1.0])
    assert np.all(np.abs(Q).sum(axis=1) == 2.0)


def test_paper_coordinates_round_trip():
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = rng.uniform(-1.0, 1.0, 11)
        assert np.allclose(configuration_from_paper(paper_from_configuration(q)), q, atol=1e-13)
        v = rng.normal(size=11)
        assert np.allclose(velocity_from_paper(paper_from_velocity(v)), v, atol=1e-13)


def test_bar_angles_give_the_bar_directions_of_pinocchio_links():
    """Bar i points along (-sin q_i, cos q_i): check against Pinocchio's link frames."""
    robot = load()
    model, data = robot.model, robot.data
    rng = np.random.default_rng(2)
    pairs = {  # bar index: (from frame, to frame)
        2: ("left_ankle_joint", "left_knee_joint"),
        3: ("left_knee_joint", "left_hip_joint"),
        5: ("right_knee_joint", "right_hip_joint"),
        6: ("right_ankle_joint", "right_knee_joint"),
        0: ("left_ball", "left_tip"),
        8: ("right_ball", "right_tip"),
        1: ("left_heel", "left_ankle_joint"),
        7: ("right_ball", "right_ankle_joint"),
    }
    for _ in range(20):
        q = np.concatenate([rng.uniform(-1, 1, 3), random_joint_angles(rng)])
        bars = paper_from_configuration(q)[2:]
        pin.framesForwardKinematics(model, data, q)
        for i, (a, b) in pairs.items():
            d = data.oMf[model.getFrameId(b)].translation - data.oMf[model.getFrameId(a)].translation
            d2 = np.array([d[0], d[2]]) / np.hypot(d[0], d[2])
            assert np.allclose(d2, [-math.sin(bars[i]), math.cos(bars[i])], atol=1e-12), i
        # the trunk's up axis
        up = data.oMf[model.getFrameId("trunk")].rotation[:, 2]
        assert np.allclose([up[0], up[2]], [-math.sin(bars[4]), math.cos(bars[4])], atol=1e-12)


def test_mujoco_reads_the_same_masses_coms_and_inertias():
    mujoco = pytest.importorskip("mujoco")
    mj = mujoco.MjModel.from_xml_path(str(URDF))
    robot = load()
    model = robot.model
    for link in BODY_LINKS:
        body = mj.body(link)
        # Pinocchio: the inertia of the joint whose child body is this link (root_joint carries the trunk)
        joint = (
            "root_joint"
            if link == "trunk"
            else f"{link.replace('thigh', 'hip').replace('shank', 'knee').replace('foot', 'ankle')}_joint"
        )
        inertia = model.inertias[model.getJointId(joint)]
        assert body.mass[0] == pytest.approx(inertia.mass, abs=1e-9)
        assert np.allclose(body.ipos, inertia.lever, atol=1e-9)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, body.iquat)
        rot = rot.reshape(3, 3)
        tensor = rot @ np.diag(body.inertia) @ rot.T
        assert np.allclose(tensor, inertia.inertia, atol=1e-9), link
    assert mj.body_mass.sum() == pytest.approx(27.0, abs=1e-9)
    assert [mj.joint(i).name for i in range(mj.njnt)] == list(JOINT_NAMES)
    for i, name in enumerate(JOINT_NAMES):
        lim = HEUBR1.joint_limits[name]
        assert np.allclose(mj.jnt_range[i], [lim.lower_rad, lim.upper_rad], atol=1e-12)


def test_mujoco_forward_kinematics_matches_pinocchio():
    mujoco = pytest.importorskip("mujoco")
    mj = mujoco.MjModel.from_xml_path(str(URDF))
    md = mujoco.MjData(mj)
    robot = load(fixed_base=True)
    model, data = robot.model, robot.data
    rng = np.random.default_rng(3)
    for _ in range(20):
        qj = random_joint_angles(rng)
        md.qpos[:] = qj
        mujoco.mj_kinematics(mj, md)
        pin.framesForwardKinematics(model, data, qj)
        for name in CONTACT_NAMES:
            assert np.allclose(md.body(name).xpos, data.oMf[model.getFrameId(name)].translation, atol=1e-12)


def test_yourdfpy_forward_kinematics_matches_pinocchio():
    yourdfpy = pytest.importorskip("yourdfpy")
    urdf = yourdfpy.URDF.load(str(URDF), build_scene_graph=True, load_meshes=False)
    robot = load(fixed_base=True)
    model, data = robot.model, robot.data
    rng = np.random.default_rng(4)
    qj = random_joint_angles(rng)
    urdf.update_cfg(dict(zip(JOINT_NAMES, qj, strict=True)))
    pin.framesForwardKinematics(model, data, qj)
    for name in CONTACT_NAMES:
        transform = urdf.get_transform(name, "trunk")
        assert np.allclose(transform[:3, 3], data.oMf[model.getFrameId(name)].translation, atol=1e-12)


def test_pybullet_reads_27_kg_when_installed():
    p = pytest.importorskip("pybullet")
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(URDF), flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
        masses = [
            p.getDynamicsInfo(body, j, physicsClientId=client)[0]
            for j in range(-1, p.getNumJoints(body, physicsClientId=client))
        ]
    finally:
        p.disconnect(client)
    assert sum(masses) == pytest.approx(27.0, abs=1e-9)


def test_urdfdom_check_urdf_accepts_the_file():
    exe = str(Path(sys.executable).parent / "check_urdf")
    if not Path(exe).exists():
        exe = shutil.which("check_urdf") or exe
    if not Path(exe).exists():
        pytest.skip("check_urdf not found (it comes with the cmeel-urdfdom wheel, a Pinocchio dependency)")
    result = subprocess.run([exe, str(URDF)], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert "Successfully Parsed XML" in result.stdout


def test_public_names_are_sorted_and_exported():
    assert heubr_gait.__all__ == sorted(heubr_gait.__all__)
    for name in heubr_gait.__all__:
        assert hasattr(heubr_gait, name)
