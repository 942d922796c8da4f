"""The robot spec TOML file (good and hostile), hg.robot(urdf=..., spec=...), and --urdf / --robot-spec on the
command-line tools, end to end with a URDF copied to a temporary folder."""

from __future__ import annotations

import json
import pickle
import shutil
from pathlib import Path

import pytest

import heubr_gait as hg
from heubr_gait.exceptions import InvalidParameter, ModelLoadError, ReductionError
from heubr_gait.robots import robot
from heubr_gait.robots.reduction import example_robot_data_dir
from heubr_gait.robots.spec import MAX_SPEC_BYTES, read_spec
from heubr_gait.robots.toe import ToeSplit
from support.cli_runs import run_script, script_refusal
from support.paths import ROOT
from support.urdf_texts import tiny_biped

ERD = example_robot_data_dir()

GOOD = """
name = "tiny"
forward = "+x"
up = "+z"

[left]
hip = "l_hip"
knee = "l_knee"
ankle = "l_ankle_pitch"
foot = "l_foot"

[right]
hip = "r_hip"
knee = "r_knee"
ankle = "r_ankle_pitch"

[sole]
heel_x_m = -0.06
length_m = 0.22
z_m = -0.08

[toe]
ball_fraction = 0.85
toe_effort_nm = 40.0
"""


def _file(tmp_path: Path, text: str, name: str = "spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_good_spec_gives_every_field(tmp_path):
    spec = read_spec(_file(tmp_path, GOOD))
    assert (spec.name, spec.forward, spec.up) == ("tiny", "+x", "+z")
    assert spec.legs["left"].knee == "l_knee" and spec.legs["left"].foot == "l_foot"
    assert spec.legs["right"].foot is None
    assert (spec.heel_x_m, spec.length_m, spec.z_m, spec.front_x_m) == (-0.06, 0.22, -0.08, None)
    assert spec.toe == ToeSplit(ball_fraction=0.85, toe_effort_nm=40.0)


def test_a_spec_applies_its_names_sole_and_toe_split(tmp_path):
    urdf = _file(tmp_path, tiny_biped(), "tiny.urdf")
    r = robot(urdf=urdf, spec=_file(tmp_path, GOOD))
    sag = r.reduce()
    assert r.name == "tiny" and r.urdf_file == "tiny_sagittal.urdf" and not r.has_committed_urdf
    assert sag.contacts["left_heel"] == pytest.approx((-0.06, -0.08), abs=1e-15)
    assert sag.contacts["left_ball"][0] + sag.contacts["left_tip"][0] == pytest.approx(0.16, abs=1e-15)
    assert sag.toe == ToeSplit(ball_fraction=0.85, toe_effort_nm=40.0)
    assert r.joint_limits["left_toe_joint"].effort_nm == 40.0
    assert sag.sole_source == "spec"


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("nme = 'x'", "nme = 'x' is out of bounds: is not a field of a robot spec"),
        ("name = 5", "name = 5 is out of bounds: must be 1 to 40 of a-z"),
        ("name = '../evil'", "name = '../evil' is out of bounds"),
        ("forward = '+q'", "forward = '+q' is out of bounds: must be one of +x, -x"),
        ("forward = '+x'\nup = '-x'", "up = '-x' is out of bounds: must be another axis than forward"),
        ("left = 3", "left = 3 is out of bounds: must be a table"),
        ("[left]\nhip = 7", "left.hip = 7 is out of bounds: must be a URDF name"),
        ("[left]\nhip = '" + "h" * 300 + "'", "left.hip = 'hhh"),
        ("[left]\nshin = 'x'", "left.shin = 'x' is out of bounds: is not a field"),
        ("[sole]\nlength_m = -0.1", "sole.length_m = -0.1 is out of bounds: must be in (0, 2] m"),
        ("[sole]\nlength_m = 0", "sole.length_m = 0.0 is out of bounds"),
        ("[sole]\nz_m = nan", "sole.z_m = nan is out of bounds"),
        ("[sole]\nheel_x_m = true", "sole.heel_x_m = True is out of bounds"),
        ("[sole]\nheel_x_m = 1e9", "sole.heel_x_m = 1000000000.0 is out of bounds: must be in [-2, 2] m"),
        ("[sole]\nlength_m = 0.2\nfront_x_m = 0.1", "sole.front_x_m = 0.1 is out of bounds: is given with"),
        ("[sole]\nheel_x_m = 0.1\nfront_x_m = 0.0", "must be ahead of sole.heel_x_m"),
        ("[toe]\nball_fraction = 2", "toe.ball_fraction = 2 is out of bounds: must be in (0, 1)"),
        ("[toe]\nlength = 2", "toe.length = 2 is out of bounds: is not a field"),
    ],
)
def test_a_hostile_spec_is_refused_in_one_line_naming_the_field(tmp_path, text, fragment):
    with pytest.raises(InvalidParameter) as caught:
        read_spec(_file(tmp_path, text))
    message = str(caught.value)
    assert "\n" not in message and message.startswith("robot spec spec.toml: ")
    assert fragment in message, message


def test_a_spec_that_is_not_toml_or_too_large_or_binary_is_refused(tmp_path):
    with pytest.raises(ModelLoadError, match="not TOML"):
        read_spec(_file(tmp_path, "name = "))
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * MAX_SPEC_BYTES)
    with pytest.raises(ModelLoadError, match=f"more than the bound {MAX_SPEC_BYTES}"):
        read_spec(big)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00name")
    with pytest.raises(ModelLoadError, match="not UTF-8"):
        read_spec(binary)
    with pytest.raises(ModelLoadError, match="file not found"):
        read_spec(tmp_path / "missing.toml")
    with pytest.raises(ModelLoadError, match="is not a regular file; name a robot spec .toml file"):
        read_spec(tmp_path)  # a folder


def test_a_spec_naming_a_joint_the_urdf_lacks_or_of_the_other_leg_is_refused(tmp_path):
    urdf = _file(tmp_path, tiny_biped(), "tiny.urdf")
    missing = _file(tmp_path, "[left]\nhip = 'l_hip'\nknee = 'l_kneee'\nankle = 'l_ankle_pitch'", "a.toml")
    with pytest.raises(ReductionError, match=r"left.knee = 'l_kneee': is not a moving joint of the URDF"):
        robot(urdf=urdf, spec=missing)
    swapped = _file(tmp_path, "[left]\nhip = 'r_hip'\nknee = 'r_knee'\nankle = 'r_ankle_pitch'", "b.toml")
    with pytest.raises(ReductionError, match=r"is the right one .* swap \[left\] and \[right\]"):
        robot(urdf=urdf, spec=swapped)
    some = _file(tmp_path, "[left]\nhip = 'l_hip'", "c.toml")
    with pytest.raises(ReductionError, match="names some of hip, knee, ankle but not all three"):
        robot(urdf=urdf, spec=some)
    with pytest.raises(InvalidParameter, match="is the name of a robot of the package"):
        robot(urdf=urdf, spec=_file(tmp_path, "name = 'talos'", "d.toml"))
    with pytest.raises(InvalidParameter, match="spec = .* applies to a robot of urdf=PATH only"):
        robot("talos", spec=missing)


def test_a_robot_of_a_urdf_loads_from_a_private_folder_and_pickles_field_by_field(tmp_path):
    r = hg.robot(urdf=_file(tmp_path, tiny_biped(), "tiny.urdf"))
    assert r.name == "tiny_biped" and r.report_model()["reduced_from"] == "tiny.urdf"
    assert r.model.nq == 11  # its planar URDF, written into the process's private folder
    assert r.urdf_path().name == "tiny_biped_sagittal.urdf" and tmp_path not in r.urdf_path().parents
    back = pickle.loads(pickle.dumps(r))
    assert back == r and back is not r and back.urdf_text() == r.urdf_text()
    placed = r.with_urdf_in(tmp_path)
    assert placed.urdf_path() == tmp_path / "tiny_biped_sagittal.urdf"
    assert pickle.loads(pickle.dumps(placed)) == placed
    romeo = robot("romeo")
    assert pickle.loads(pickle.dumps(romeo)) is romeo  # a named robot travels by its name


@pytest.mark.slow
@pytest.mark.parametrize(
    ("script", "argv", "fragment"),
    [
        ("make_urdf.py", ["--urdf", "bolt.urdf", "--out", "x.urdf"], "no ankle pitch (a point foot)"),
        ("make_urdf.py", ["--urdf", "tiny.urdf"], "--out = None is out of bounds: a robot of --urdf"),
        ("make_urdf.py", ["--robot-spec", "spec.toml"], "--robot-spec = 'spec.toml' is out of bounds: applies to"),
        ("make_urdf.py", ["--urdf", "tiny.urdf", "--robot", "talos", "--out", "x.urdf"], "is another robot than"),
        ("compare_gaits.py", ["--urdf", "bolt.urdf", "--out", "out"], "no ankle pitch (a point foot)"),
        ("compare_gaits.py", ["--urdf", "missing.urdf", "--out", "out"], "file not found"),
        ("simulate.py", ["--urdf", "bolt.urdf", "--out", "out"], "no ankle pitch (a point foot)"),
        ("envelope.py", ["--urdf", "bolt.urdf", "--out", "out"], "no ankle pitch (a point foot)"),
        ("envelope.py", ["--urdf", "tiny.urdf", "--scheduler", "tcp://x:1", "--out", "out"], "--scheduler ="),
    ],
)
def test_a_bad_urdf_option_is_one_line_exit_2_and_nothing_written(tmp_path, script, argv, fragment):
    shutil.copy(ERD / "bolt_description/robots/bolt.urdf", tmp_path / "bolt.urdf")
    _file(tmp_path, tiny_biped(), "tiny.urdf")
    _file(tmp_path, GOOD)
    before = sorted(p.name for p in tmp_path.iterdir())
    result = run_script(script, argv, tmp_path)
    script_refusal(result, 2, fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.slow
def test_make_urdf_writes_the_reduction_of_a_urdf_to_out(tmp_path):
    urdf = _file(tmp_path, tiny_biped(), "tiny.urdf")
    _file(tmp_path, GOOD)
    result = run_script(
        "make_urdf.py", ["--urdf", "tiny.urdf", "--robot-spec", "spec.toml", "--out", "p.urdf", "-q"], tmp_path
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "p.urdf").read_text() == robot(urdf=urdf, spec=tmp_path / "spec.toml").urdf_text()


@pytest.mark.slow
def test_compare_gaits_walks_a_copied_romeo_urdf_and_writes_its_planar_urdf_into_the_output_folder(tmp_path):
    # the copy's meshes (package://example-robot-data/...) are found in the example-robot-data installation
    shutil.copy(ERD / "romeo_description/urdf/romeo.urdf", tmp_path / "my_romeo.urdf")
    result = run_script(
        "compare_gaits.py",
        ["--urdf", "my_romeo.urdf", "--out", "out", "--quiet", "--no-robustness", "--no-animation", "--no-figures"],
        tmp_path,
    )
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["my_romeo.urdf", "out"]
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    model = report["model"]
    assert model["robot"] == "romeo_urdf"  # the URDF's name is a package robot's: renamed
    assert model["urdf"] == "romeo_urdf_sagittal.urdf" and model["reduced_from"] == "my_romeo.urdf"
    planar = (tmp_path / "out" / "romeo_urdf_sagittal.urdf").read_text()
    named = (ROOT / "robots" / "romeo_sagittal.urdf").read_text()
    assert planar == named.replace("romeo_sagittal", "romeo_urdf_sagittal").replace(
        "for the robot romeo:", "for the robot romeo_urdf:"
    ).replace("of romeo.urdf", "of my_romeo.urdf")
    named_report = [c["name"] for c in report["cases"]]
    assert named_report == ["A_D0.18", "A_D0.31", "B_D0.31", "C_D0.31"]  # named from its own steps
    assert model["total_mass_kg"] == pytest.approx(40.52937, abs=1e-9)


@pytest.mark.slow
def test_simulate_walks_a_copied_romeo_urdf_in_mujoco_and_writes_its_planar_urdf_beside_the_report(tmp_path):
    shutil.copy(ERD / "romeo_description/urdf/romeo.urdf", tmp_path / "my_romeo.urdf")
    argv = ["--urdf", "my_romeo.urdf", "--out", "sim", "--quiet", "--cycles", "1", "--no-animation", "--no-figures"]
    result = run_script("simulate.py", argv, tmp_path)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["my_romeo.urdf", "sim"]
    assert (tmp_path / "sim" / "romeo_urdf_sagittal.urdf").read_text() == robot(
        urdf=tmp_path / "my_romeo.urdf"
    ).urdf_text()
    model = json.loads((tmp_path / "sim" / "simulation.json").read_text())["model"]
    assert model["robot"] == "romeo_urdf" and model["reduced_from"] == "my_romeo.urdf"
