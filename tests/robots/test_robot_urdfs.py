"""The committed planar URDFs of every reduced robot (Talos, G1, ...): generator drift, and what urdfdom, Pinocchio,
MuJoCo and yourdfpy read from them."""

from __future__ import annotations

import io
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from heubr_gait.robots import robot
from heubr_gait.robots.model import packaged_urdf_path
from heubr_gait.robots.params import CONTACT_NAMES, JOINT_NAMES, LINK_NAMES
from heubr_gait.robots.urdf import robot_urdf_text, urdf_differences, urdf_text
from support.cli_runs import run_script
from support.robots import NAMED, REDUCED_NAMES, urdf_mass_kg


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_committed_urdf_is_the_generator_output(name):
    path = packaged_urdf_path(f"{name}_sagittal.urdf")
    assert robot(name).urdf_path() == path
    differences = urdf_differences(robot_urdf_text(name), path.read_text())
    assert differences == [], f"{path.name} drifted: run scripts/make_urdf.py --robot {name}: {differences[:5]}"


def test_heubr1_urdf_is_still_written_by_its_own_generator():
    assert robot_urdf_text("heubr1") == urdf_text()
    assert urdf_differences(urdf_text(), packaged_urdf_path("heubr1_sagittal.urdf").read_text()) == []


def test_a_urdf_equals_itself_with_its_numbers_changed_in_the_last_bits():
    text = robot_urdf_text("talos")
    assert "5.146099853939408" in text
    assert urdf_differences(text, text.replace("5.146099853939408", "5.146099853939412")) == []  # 8e-16
    assert urdf_differences(text, text.replace('rpy="0 0 0"', 'rpy="0 0 1e-320"', 1)) == []


def test_a_comment_inside_the_robot_is_compared_and_the_header_before_it_is_not():
    inner = '<robot name="r"><!-- {} --><link name="x"/></robot>'
    expected = ["/robot[@name='r']/comment: text 'b' instead of 'a'"]
    assert urdf_differences(inner.format("a"), inner.format("b")) == expected
    assert urdf_differences("<!-- a -->" + inner.format("c"), "<!-- b -->" + inner.format("c")) == []


@pytest.mark.parametrize(
    ("old", "new", "where"),
    [
        ("5.146099853939408", "5.146099853949408", "@ixx"),  # 2e-12
        ('<mass value="63.64635199999998"/>', '<mass value="63.64635199999998 1"/>', "@value"),
        ('name="left_hip_joint"', 'name="left_hip_Joint"', "left_hip"),
        ('ixy="0"', 'ixy="0" ixz2="0"', "attributes"),
        ("<collision>", "<collision><box/>", "child elements"),
        ('type="revolute"', 'type="continuous"', "@type"),
    ],
)
def test_a_urdf_differs_from_itself_with_a_number_off_by_1e_12_or_a_name_attribute_or_element_changed(
    old, new, where
):
    text = robot_urdf_text("talos")
    assert old in text
    differences = urdf_differences(text, text.replace(old, new, 1))
    assert len(differences) >= 1 and where in differences[0], differences


@pytest.mark.slow
def test_make_urdf_refuses_an_unknown_robot_in_one_line(tmp_path):
    out = tmp_path / "x.urdf"
    result = run_script("make_urdf.py", ["--robot", "asimo", "--out", str(out)])
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and ", ".join(NAMED) in result.stderr
    assert not out.exists()


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_urdfdom_check_urdf_accepts_the_file(name):
    exe = Path(sys.executable).parent / "check_urdf"
    exe_path = str(exe) if exe.exists() else shutil.which("check_urdf")
    assert exe_path, "check_urdf comes with the cmeel-urdfdom wheel, a Pinocchio dependency"
    result = subprocess.run([exe_path, str(robot(name).urdf_path())], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert "Successfully Parsed XML" in result.stdout


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_pinocchio_loads_it_with_the_heubr1_names_and_the_3d_mass(name):
    wrapper = robot(name).load()
    model = wrapper.model
    assert (model.nq, model.nv) == (11, 11)
    assert list(model.names)[2:] == list(JOINT_NAMES)
    assert abs(pin.computeTotalMass(model) - urdf_mass_kg(name)) < 1e-9
    for contact in CONTACT_NAMES:
        assert model.existFrame(contact)
    # the zero configuration: every sole point on one line, the legs straight below the hip point
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.zeros(11))
    z = [data.oMf[model.getFrameId(c)].translation[2] for c in CONTACT_NAMES]
    assert np.ptp(z) < 1e-15


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_mujoco_reads_the_same_masses_as_pinocchio(name):
    path = robot(name).urdf_path()
    mj = mujoco.MjModel.from_xml_path(str(path))
    model = robot(name).load().model
    for link in LINK_NAMES:
        joint = (
            "root_joint"
            if link == "trunk"
            else link.replace("thigh", "hip").replace("shank", "knee").replace("foot", "ankle") + "_joint"
        )
        inertia = model.inertias[model.getJointId(joint)]
        assert mj.body(link).mass[0] == pytest.approx(inertia.mass, abs=1e-12)
        assert np.allclose(mj.body(link).ipos, inertia.lever, atol=1e-12)
    assert abs(mj.body_mass.sum() - urdf_mass_kg(name)) < 1e-9
    assert [mj.joint(i).name for i in range(mj.njnt)] == list(JOINT_NAMES)
    for i, jname in enumerate(JOINT_NAMES):
        lim = robot(name).joint_limits[jname]
        assert np.array_equal(mj.jnt_range[i], [lim.lower_rad, lim.upper_rad])


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_yourdfpy_forward_kinematics_matches_pinocchio(name):
    urdf = yourdfpy.URDF.load(str(robot(name).urdf_path()), build_scene_graph=True, load_meshes=False)
    wrapper = robot(name).load(fixed_base=True)
    model, data = wrapper.model, wrapper.data
    qj = np.random.default_rng(5).uniform(-1.0, 1.0, 8)
    urdf.update_cfg(dict(zip(JOINT_NAMES, qj, strict=True)))
    pin.framesForwardKinematics(model, data, qj)
    for contact in CONTACT_NAMES:
        assert np.allclose(
            urdf.get_transform(contact, "trunk")[:3, 3], data.oMf[model.getFrameId(contact)].translation, atol=1e-12
        )


def _numbers(xml_text: str) -> dict[tuple[str, ...], list[tuple[float, ...]]]:
    root = ET.fromstring(xml_text)
    out: dict[tuple[str, ...], list[tuple[float, ...]]] = {}
    for kind in ("link", "joint"):
        for element in root.findall(kind):
            for sub in element.iter():
                for key, value in sub.attrib.items():
                    try:
                        numbers = tuple(float(x) for x in value.split())
                    except ValueError:
                        continue
                    out.setdefault((kind, element.get("name") or "", sub.tag, key), []).append(numbers)
    return out


@pytest.mark.parametrize("name", NAMED)
def test_yourdfpy_round_trips_every_number_but_drops_the_mujoco_element(name):
    """Why we do not write through yourdfpy's object model (docs/robots.md): it keeps every number, bit for bit,
    but drops the <mujoco> compiler element, without which MuJoCo fuses the massless contact bodies away."""
    text = robot_urdf_text(name)
    written = yourdfpy.URDF.load(
        io.BytesIO(text.encode()), build_scene_graph=False, load_meshes=False
    ).write_xml_string()
    written = written.decode() if isinstance(written, bytes) else written
    ours, theirs = _numbers(text), _numbers(written)
    added = {k for k in theirs if k not in ours}
    assert {(k[0], k[2], k[3]) for k in added} == {("joint", "axis", "xyz")}  # a default axis on the fixed joints
    assert all(k[1].endswith("_fixed") for k in added)
    assert {k: sorted(v) for k, v in ours.items()} == {k: sorted(theirs[k]) for k in ours}
    assert "<mujoco>" in text and "<mujoco" not in written
    without = re.sub(r"  <mujoco>.*?</mujoco>\n", "", text, flags=re.S)
    assert mujoco.MjModel.from_xml_string(text).nbody == 16  # world, 9 links, 6 contacts
    assert mujoco.MjModel.from_xml_string(without).nbody == 9  # contacts fused into their parents, trunk into world
