"""Hostile files and calls the readers bound before any work (issue 31, classes 3 to 6).

Every reader of a file from outside (URDF, robot spec, limit file, manifest) goes through the one reader
(``heubr_gait.io.reading.read_input_file``): a FIFO, a device, a folder or a symlink loop is refused before it
is read, and nothing blocks; a URDF's links and moving joints are counted and its numbers checked before
Pinocchio builds a model; a deep JSON or TOML is refused before its parser recurses; a library call's samples
are bounded as a batch's; wrong types and another robot's limits or tracks are one line of the package's own
exceptions. Each command-line case exits 2 with exactly one line on stderr and no traceback.
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import heubr_gait as hg
from heubr_gait.envelope.space import SearchSettings
from heubr_gait.exceptions import HeubrGaitError, InvalidParameter, ModelLoadError, RobotSpecError, TooMuchWork
from heubr_gait.inputs.validation import MAX_BATCH_SAMPLES, check_output_file
from heubr_gait.io.files import read_manifest
from heubr_gait.io.jsonio import MAX_JSON_DEPTH, TooDeep, json_depth, loads_bounded
from heubr_gait.limits import LimitFileError
from heubr_gait.robots import reduction
from heubr_gait.robots.automatic import reduce_urdf
from heubr_gait.robots.reduction import example_robot_data_dir
from heubr_gait.robots.spec import read_spec
from heubr_gait.robots.urdf_file import (
    MAX_URDF_LINKS,
    MAX_URDF_MOVING_JOINTS,
    MAX_XML_DEPTH,
    check_robot_tree,
    native_reason,
    parse_root,
)
from support.cli_runs import run_script, script_refusal
from support.paths import ROOT
from support.urdf_texts import link, tiny_biped_values


# ---------------------------------------------------------------- hostile files
def chain(n_links: int, moving: int | None = None) -> str:
    """A URDF of ``n_links`` links in one chain, its first ``moving`` joints revolute (all by default)."""
    moving = n_links - 1 if moving is None else moving
    out = ['<?xml version="1.0"?>\n<robot name="chain">\n']
    out += [link(f"l{i}") for i in range(n_links)]
    for i in range(1, n_links):
        kind = "revolute" if i <= moving else "fixed"
        out.append(
            f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            '<origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/>'
            "</joint>\n"
        )
    out.append("</robot>\n")
    return "".join(out)


def _file(tmp_path: Path, text: str, name: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.fixture
def no_pinocchio_model(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail the test if Pinocchio is asked to build a 3D model (the bounds must come first)."""

    def refuse(*_: object, **__: object) -> None:
        raise AssertionError("Pinocchio was asked to build the model")

    monkeypatch.setattr(reduction.pin, "buildModelFromXML", refuse)
    monkeypatch.setattr(reduction.pin, "buildModelFromUrdf", refuse)


def _special(tmp_path: Path, kind: str, suffix: str) -> Path:
    if kind == "fifo":
        path = tmp_path / f"fifo{suffix}"
        os.mkfifo(path)
        return path
    if kind == "device":
        return Path("/dev/zero")
    if kind == "folder":
        path = tmp_path / f"folder{suffix}"
        path.mkdir()
        return path
    a, b = tmp_path / f"loop_a{suffix}", tmp_path / f"loop_b{suffix}"
    a.symlink_to(b.name)
    b.symlink_to(a.name)
    return a


READERS: dict[str, tuple[Callable[[Path], object], type[HeubrGaitError], str]] = {
    "limits_from_urdf": (lambda p: hg.limits_from_urdf(p), ModelLoadError, ".urdf"),
    "load": (lambda p: hg.load(p), ModelLoadError, ".urdf"),
    "robot(urdf=)": (lambda p: hg.robot(urdf=p), ModelLoadError, ".urdf"),
    "read_spec": (read_spec, RobotSpecError, ".toml"),
    "load_limits": (lambda p: hg.load_limits(p), LimitFileError, ".toml"),
}
EXPECTED = {
    "fifo": "is not a regular file",
    "device": "is not a regular file",
    "folder": "is not a regular file",
    "loop": "is a symlink loop",
}


@pytest.mark.parametrize("kind", list(EXPECTED))
@pytest.mark.parametrize("reader", list(READERS))
def test_every_reader_refuses_a_fifo_a_device_a_folder_and_a_symlink_loop_in_one_line(tmp_path, no_hang, reader, kind):
    read, error, suffix = READERS[reader]
    path = _special(tmp_path, kind, suffix)
    with pytest.raises(error) as caught:
        read(path)
    message = str(caught.value)
    assert EXPECTED[kind] in message and str(path) in message, message
    assert "\n" not in message


def test_limits_from_urdf_of_a_fifo_with_a_writer_waiting_does_not_block(tmp_path, no_hang):
    fifo = tmp_path / "limits.urdf"
    os.mkfifo(fifo)
    writer = subprocess.Popen(["sh", "-c", f"echo '<robot/>' > {fifo}"])
    try:
        with pytest.raises(ModelLoadError, match="is not a regular file; name a URDF file"):
            hg.limits_from_urdf(fifo)
    finally:
        writer.kill()
        writer.wait()


def test_readers_refuse_what_is_not_a_path():
    with pytest.raises(ModelLoadError, match="is not a path"):
        hg.limits_from_urdf(5)  # type: ignore[arg-type]
    with pytest.raises(LimitFileError, match="is not a path"):
        hg.load_limits(5)  # type: ignore[arg-type]
    with pytest.raises(RobotSpecError, match="is not a path"):
        read_spec(["spec.toml"])  # type: ignore[arg-type]
    with pytest.raises(InvalidParameter, match=r"urdf = 5 is out of bounds: must be the path of a URDF file"):
        hg.robot(urdf=5)  # type: ignore[arg-type]


# ---------------------------------------------------------------- URDF size, links, joints, depth
def test_a_urdf_of_1000_links_is_refused_before_pinocchio_builds_a_model(tmp_path, no_pinocchio_model):
    path = _file(tmp_path, chain(1000), "chain.urdf")
    assert 300_000 < path.stat().st_size < 400_000  # the report's 316 KB file, well under the size bound
    with pytest.raises(ModelLoadError) as caught:
        hg.robot(urdf=path)
    message = str(caught.value)
    assert f"1000 <link> elements, more than the bound {MAX_URDF_LINKS}" in message, message
    assert "\n" not in message


def test_a_urdf_of_150_moving_joints_is_refused_before_pinocchio_builds_a_model(tmp_path, no_pinocchio_model):
    path = _file(tmp_path, chain(151), "chain.urdf")
    with pytest.raises(ModelLoadError, match=f"150 moving joints, more than the bound {MAX_URDF_MOVING_JOINTS}"):
        reduce_urdf(path)
    fixed = _file(tmp_path, chain(199, moving=10), "fixed.urdf")  # 198 joints, 10 moving: within both bounds
    check_robot_tree(parse_root(fixed), fixed)


def test_xml_nested_past_the_depth_bound_is_refused_while_it_is_read(tmp_path):
    deep = "<robot>" + "<a>" * MAX_XML_DEPTH + "</a>" * MAX_XML_DEPTH + "</robot>"
    path = _file(tmp_path, deep, "deep.urdf")
    with pytest.raises(ModelLoadError, match=f"XML nested more than {MAX_XML_DEPTH} levels deep"):
        parse_root(path)
    shallow = "<robot>" + "<a>" * (MAX_XML_DEPTH - 1) + "</a>" * (MAX_XML_DEPTH - 1) + "</robot>"
    assert parse_root(_file(tmp_path, shallow, "shallow.urdf")).tag == "robot"


BIPEDS = (
    "romeo_description/urdf/romeo_laas_small.urdf",
    "romeo_description/urdf/romeo.urdf",
    "talos_data/robots/talos_full_v2.urdf",
    "g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf",
    "icub_description/robots/icub.urdf",
)


@pytest.mark.parametrize("source", BIPEDS)
def test_the_largest_bipeds_of_example_robot_data_are_well_within_the_urdf_bounds(source):
    path = example_robot_data_dir() / source
    root = parse_root(path)
    check_robot_tree(root, path)
    links, joints = root.findall("link"), root.findall("joint")
    moving = [j for j in joints if j.get("type") != "fixed"]
    assert len(links) <= 83 < MAX_URDF_LINKS / 2 and len(joints) <= 82
    assert len(moving) <= 56 < MAX_URDF_MOVING_JOINTS / 2


# ---------------------------------------------------------------- URDF numbers and axes (classes 5, 6)
def test_a_knee_axis_of_zero_length_is_refused_in_one_line(tmp_path, no_pinocchio_model):
    path = _file(tmp_path, tiny_biped_values(knee_axis="0 0 0"), "axis.urdf")
    with pytest.raises(ModelLoadError) as caught:
        reduce_urdf(path)
    message = str(caught.value)
    assert "joint 'l_knee' axis xyz = '0 0 0' is not a direction (zero length)" in message, message


@pytest.mark.parametrize("mass", ["nan", "inf", "-2", "1e999"])
def test_a_link_mass_that_is_not_finite_and_positive_names_the_link_and_the_value(tmp_path, mass):
    path = _file(tmp_path, tiny_biped_values(shank_mass=mass), "mass.urdf")
    with pytest.raises(ModelLoadError) as caught:
        reduce_urdf(path)
    message = str(caught.value)
    assert f"link 'l_shank' mass value = '{mass}'" in message and "\n" not in message, message


def test_a_foot_mesh_the_loader_rejects_keeps_the_loaders_reason(tmp_path):
    foot = '<collision><origin xyz="0 0 -0.06"/><geometry><mesh filename="foot.stl"/></geometry></collision>'
    path = _file(tmp_path, tiny_biped_values(foot=foot), "mesh.urdf")
    (tmp_path / "foot.stl").write_bytes(bytes(range(256)) * 2)  # neither ASCII nor binary STL
    with pytest.raises(ModelLoadError) as caught:
        reduce_urdf(path)
    message = str(caught.value)
    assert "Failed to determine STL storage representation" in message, message
    assert "From file:" not in message and "\n" not in message


def test_native_reason_drops_the_location_and_keeps_the_whole_reason():
    text = (
        "From file: /project/src/mesh_loader/assimp.cpp\nin function: void coal::internal::Loader::load()\n"
        "at line: 91\nmessage: Could not load resource foot.stl\nOBJ-file is too small.\n"
        "Hint: the mesh directory may be wrong.\n"
    )
    assert native_reason(ValueError(text)) == "OBJ-file is too small"
    assert native_reason(RuntimeError("a\nb")) == "a; b"
    assert len(native_reason(RuntimeError("x" * 1000), limit=50)) == 50


# ---------------------------------------------------------------- JSON and TOML depth
def test_json_depth_counts_brackets_outside_strings_only():
    assert json_depth('{"a": "[[[[{{", "b": [1, {"c": []}]}') == 4
    assert json_depth('"\\"[[["') == 0
    assert json_depth("[" * 100_000) == 100_000
    assert loads_bounded('{"files": ["a", "b"]}') == {"files": ["a", "b"]}
    with pytest.raises(TooDeep, match=f"nested {MAX_JSON_DEPTH + 1} levels deep, more than the bound"):
        loads_bounded("[" * (MAX_JSON_DEPTH + 1) + "]" * (MAX_JSON_DEPTH + 1))


def test_a_manifest_nested_100000_deep_is_one_output_error(tmp_path):
    manifest = tmp_path / ".heubr_gait-compare.json"
    manifest.write_text('{"files": ' + "[" * 100_000 + "]" * 100_000 + "}")
    folder = os.open(tmp_path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        with pytest.raises(hg.OutputError) as caught:
            read_manifest(folder, manifest.name, str(tmp_path))
    finally:
        os.close(folder)
    message = str(caught.value)
    assert "nested 100001 levels deep, more than the bound" in message and "\n" not in message, message


@pytest.mark.parametrize(
    ("text", "depth"),
    [("a = " + "[" * 5000 + "]" * 5000 + "\n", 5001), (".".join(["a"] * 10_000) + " = 1\n", 10_000)],
    ids=["5000-deep array", "10000-part dotted key"],
)
def test_a_robot_spec_nested_thousands_deep_is_refused_before_the_toml_parser(tmp_path, text, depth):
    with pytest.raises(RobotSpecError) as caught:
        read_spec(_file(tmp_path, text, "spec.toml"))
    message = str(caught.value)
    assert message.startswith("robot spec ") and f"nested too deeply: {depth} levels" in message, message


# ---------------------------------------------------------------- work bounded before it is spent
def test_inverse_dynamics_refuses_two_million_samples_before_allocating_anything():
    n = 2_000_000
    big = {  # read-only views of one number: nothing of 2 million samples is allocated by the test
        "t": np.broadcast_to(0.0, (n,)),
        "q": np.broadcast_to(0.0, (n, 11)),
        "v": np.broadcast_to(0.0, (n, 11)),
        "a": np.broadcast_to(0.0, (n, 11)),
        "contacts": np.broadcast_to(True, (n, 6)),
        "support_min_x": np.broadcast_to(0.0, (n,)),
        "support_max_x": np.broadcast_to(0.1, (n,)),
    }
    with pytest.raises(TooMuchWork) as caught:
        hg.inverse_dynamics(**big)
    message = str(caught.value)
    assert f"samples of t = {n}" in message and f"at most {MAX_BATCH_SAMPLES} samples per call" in message


def test_an_output_file_is_checked_before_any_work(tmp_path):
    assert check_output_file("--out", tmp_path / "x.json") == tmp_path / "x.json"
    for bad, fragment in (("", "must name a file"), (tmp_path, "is a folder"), (tmp_path / "no/x.json", "folder")):
        with pytest.raises(InvalidParameter, match=fragment):
            check_output_file("--out", bad)


# ---------------------------------------------------------------- the library's wrong types (class 4)
@pytest.fixture(scope="module")
def result() -> hg.CaseResult:
    return hg.run_case(hg.Case("A_D0.5", "A", hg.PRESETS["A_D0.5"][1]), dt=0.02)


def _track(result: hg.CaseResult, robot: str = "") -> object:
    d = result.dynamics
    return hg.AnimationTrack("A", result.cycle.t, result.cycle.q, d.zmp_x, d.support_min_x, d.support_max_x, robot)


WRONG_TYPES: dict[str, tuple[Callable[..., object], str]] = {
    "check_case_result(None)": (lambda r: hg.check_case_result(None, hg.limits_from_urdf()), "result = None"),
    "check_case_result(limits=5)": (lambda r: hg.check_case_result(r, 5), "limits = 5"),
    "robot(urdf=5)": (lambda r: hg.robot(urdf=5), "urdf = 5"),
    "run_case(None)": (lambda r: hg.run_case(None), "case = None"),
    "Case(5, ...)": (lambda r: hg.Case(5, "A", {}), "name = 5"),
    "CaseResult(None, ...)": (lambda r: hg.CaseResult(None, r.cycle, r.dynamics), "case = None"),
    "Limits(joints=None)": (lambda r: hg.Limits(None), "joints = None"),
    "Limits(friction='x')": (lambda r: hg.Limits(hg.limits_from_urdf().joints, friction="x"), "friction = 'x'"),
    "JointLimit(None, ...)": (lambda r: hg.JointLimit(None, 1.0, 1.0, 1.0), "lower_rad = None"),
    "RobotParameters(l_foot='x')": (lambda r: hg.RobotParameters(l_foot="x"), "l_foot = 'x'"),
    "RobotParameters(joint_limits=5)": (lambda r: hg.RobotParameters(joint_limits=5), "joint_limits = 5"),
    "SearchSettings(population='x')": (lambda r: SearchSettings(population="x"), "population = 'x'"),
    "SearchSettings(force_split=[])": (lambda r: SearchSettings(force_split=[]), "force_split = []"),
    "inverse_dynamics(locked_joints=5)": (
        lambda r: hg.inverse_dynamics(
            r.cycle.t, r.cycle.q, r.cycle.v, r.cycle.a, r.cycle.contacts, r.cycle.support_min_x,
            r.cycle.support_max_x, locked_joints=5,
        ),
        "locked_joints = 5",
    ),
    "search_feasible(D=None)": (lambda r: hg.search_feasible("A", None, 2.0), "D = None"),
    "search_feasible(settings='x')": (lambda r: hg.search_feasible("A", 0.5, 2.0, settings="x"), "settings = 'x'"),
    "search_feasible(warm=5)": (lambda r: hg.search_feasible("A", 0.5, 2.0, warm=5), "warm = 5"),
    "Robot.with_urdf(5)": (lambda r: hg.robot().with_urdf(5), "path = 5"),
    "Robot.with_urdf_in(None)": (lambda r: hg.robot().with_urdf_in(None), "folder = None"),
    "write_animation_html(folder)": (lambda r: hg.write_animation_html(ROOT / "tests", [_track(r)]), "is a folder"),
    "write_animation_html(tracks=None)": (lambda r: hg.write_animation_html(ROOT / "x.html", None), "tracks"),
}  # fmt: skip


@pytest.mark.parametrize("call", list(WRONG_TYPES))
def test_a_library_call_with_a_wrong_type_raises_the_packages_exception_naming_the_value(result, call):
    function, fragment = WRONG_TYPES[call]
    with pytest.raises(InvalidParameter) as caught:
        function(result)
    message = str(caught.value)
    assert fragment in message and "\n" not in message, message


# ---------------------------------------------------------------- another robot's objects (class 5)
def test_limits_carry_their_robot_and_another_robots_are_refused(result):
    own = hg.limits_from_urdf()
    assert own.robot == "heubr1" and hg.check_case_result(result, own).feasible in (True, False)
    theirs = own.replace(robot="talos")
    for call in (
        lambda: hg.check_case_result(result, theirs),
        lambda: result.dynamics.limit_check(theirs),
        lambda: hg.search_feasible("A", 0.5, 2.0, limits=theirs),
        lambda: hg.load_limits(None, base=theirs, robot=hg.robot()),
    ):
        with pytest.raises(InvalidParameter) as caught:
            call()
        message = str(caught.value)
        assert "the limits of talos" in message and "is of heubr1" in message, message
    anyone = own.replace(robot="")  # limits of no robot in particular: any robot's motion may be checked
    assert hg.check_case_result(result, anyone).usage == hg.check_case_result(result, own).usage


def test_a_result_or_an_animation_of_another_robot_is_refused(result, tmp_path):
    other = dataclasses.replace(hg.robot(), name="other")
    with pytest.raises(InvalidParameter, match="a cycle of heubr1.* the result is of other"):
        hg.CaseResult(result.case, result.cycle, result.dynamics, other)
    with pytest.raises(InvalidParameter, match="a motion of talos.* the page draws heubr1"):
        hg.write_animation_html(tmp_path / "a.html", [_track(result, robot="talos")])
    assert not (tmp_path / "a.html").exists()


# ---------------------------------------------------------------- the command lines: exit 2, one line
@pytest.mark.slow
@pytest.mark.parametrize(
    ("files", "argv", "fragment"),
    [
        ({"a.urdf": tiny_biped_values(shank_mass="nan")}, ["--urdf", "a.urdf"], "link 'l_shank' mass value = 'nan'"),
        (
            {"a.urdf": tiny_biped_values(knee_axis="0 0 0")},
            ["--urdf", "a.urdf"],
            "axis xyz = '0 0 0' is not a direction",
        ),
        ({"a.urdf": chain(1000)}, ["--urdf", "a.urdf"], f"1000 <link> elements, more than the bound {MAX_URDF_LINKS}"),
        (
            {"a.urdf": tiny_biped_values(), "s.toml": "a = " + "[" * 5000 + "]" * 5000},
            ["--urdf", "a.urdf", "--robot-spec", "s.toml"],
            "robot spec 's.toml': nested too deeply: 5001 levels",
        ),
        (
            {"a.urdf": tiny_biped_values(), "s.toml": ".".join(["a"] * 10_000) + " = 1"},
            ["--urdf", "a.urdf", "--robot-spec", "s.toml"],
            "robot spec 's.toml': nested too deeply: 10000 levels",
        ),
        ({}, ["--urdf", "loop.urdf"], "loop.urdf': is a symlink loop; name the URDF file itself"),
    ],
    ids=["nan mass", "zero knee axis", "1000 links", "5000-deep spec", "10000-part key", "symlink loop"],
)
def test_compare_gaits_refuses_a_hostile_urdf_or_spec_with_exit_2_and_one_line(tmp_path, files, argv, fragment):
    for name, text in files.items():
        _file(tmp_path, text, name)
    (tmp_path / "loop.urdf").symlink_to("loop2.urdf")
    (tmp_path / "loop2.urdf").symlink_to("loop.urdf")
    before = sorted(p.name for p in tmp_path.iterdir())
    script_refusal(run_script("compare_gaits.py", [*argv, "--out", "out"], tmp_path), 2, fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


@pytest.mark.slow
@pytest.mark.parametrize(
    ("argv", "fragment"),
    [(["--out", ""], "--out = '' is out of bounds: must name a file"), (["--out", "."], "is a folder")],
)
def test_sample_parameter_sets_refuses_its_output_before_any_work(tmp_path, argv, fragment):
    script_refusal(run_script("sample_parameter_sets.py", [*argv, "--quiet"], tmp_path), 2, fragment)
    assert list(tmp_path.iterdir()) == []
