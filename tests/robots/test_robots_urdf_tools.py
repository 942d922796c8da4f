"""Every committed planar URDF is the generator's output, carries one transmission per joint, and parses in
urdfdom's check_urdf and in Drake (strict: a warning is an error) with 8 actuators at the URDF's effort limits."""

from __future__ import annotations

import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from heubr_gait.robots import robot, robot_names
from heubr_gait.robots.params import JOINT_NAMES
from support.artefacts import assert_same_urdf
from support.paths import ROOT

COMMITTED = sorted((ROOT / "robots").glob("*.urdf"))


def test_every_named_robot_has_a_committed_urdf_and_nothing_else_is_committed():
    assert [p.name for p in COMMITTED] == sorted(f"{n}_sagittal.urdf" for n in robot_names())


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: p.name)
def test_the_committed_urdf_is_the_generators_output_and_the_packaged_copy_is_the_same(path):
    name = path.name.removesuffix("_sagittal.urdf")
    fix = f"scripts/make_urdf.py --robot {name} rewrites it"
    assert_same_urdf(path.read_text(), robot(name).urdf_text(), f"{path.name} against its generator", fix)
    assert (ROOT / "src" / "heubr_gait" / "data" / "robots" / path.name).read_bytes() == path.read_bytes()


def check_urdf_executable() -> str:
    """urdfdom's check_urdf: beside the interpreter (the cmeel-urdfdom wheel, a Pinocchio dependency) or on PATH."""
    exe = Path(sys.executable).parent / "check_urdf"
    if exe.exists():
        return str(exe)
    import cmeel

    prefix = Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix" / "bin" / "check_urdf"
    found = str(prefix) if prefix.exists() else shutil.which("check_urdf")
    assert found, "check_urdf ships with pin (cmeel-urdfdom); it must be found"
    return found


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: p.name)
def test_urdfdom_check_urdf_parses_the_committed_urdf(path):
    result = subprocess.run([check_urdf_executable(), str(path)], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert "Successfully Parsed XML" in result.stdout


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: p.name)
def test_each_driven_joint_has_one_simple_effort_transmission(path):
    root = ET.parse(path).getroot()
    transmissions = root.findall("transmission")
    assert [t.find("joint").get("name") for t in transmissions] == list(JOINT_NAMES)
    for t in transmissions:
        assert t.findtext("type") == "transmission_interface/SimpleTransmission"
        assert t.find("joint/hardwareInterface").text == "hardware_interface/EffortJointInterface"
        assert t.find("actuator/hardwareInterface").text == "hardware_interface/EffortJointInterface"
        assert float(t.findtext("actuator/mechanicalReduction")) == 1.0


def _drake():
    if not sys.platform.startswith("linux"):  # drake has wheels for Linux and macOS only
        pytest.importorskip("pydrake")
    import pydrake.multibody.parsing as parsing
    import pydrake.multibody.plant as plant

    return parsing, plant


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: p.name)
def test_drake_parses_the_committed_urdf_strictly_and_sees_8_actuators_at_its_effort_limits(path):
    parsing, plant_module = _drake()
    plant = plant_module.MultibodyPlant(0.0)
    parser = parsing.Parser(plant)
    parser.SetStrictParsing()  # any parser warning becomes an error
    parser.AddModels(str(path))
    plant.Finalize()
    efforts = {
        j.get("name"): float(j.find("limit").get("effort"))
        for j in ET.parse(path).getroot().findall("joint")
        if j.get("type") == "revolute"
    }
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    assert plant.num_actuators() == 8
    assert {a.joint().name(): a.effort_limit() for a in actuators} == efforts
    assert set(efforts) == set(JOINT_NAMES)
