"""Case files and command lines are untrusted input (issue 11).

Every hostile input below must end with exit 2 (or 3 for a case that cannot be
walked), one line on stderr from our own exceptions, no traceback, nothing
written outside ``--out`` and no report left in it.
"""

from __future__ import annotations

import fcntl
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from heubr_gait.exceptions import GroundPenetration, InvalidParameter, PlanningFailure, TooMuchWork, UnreachableStance
from heubr_gait.gaits import PRESETS, gait_parameters
from heubr_gait.inputs.validation import MAX_SAMPLES_PER_CYCLE, UNUSED_FIELDS, case_folder, check_case_name
from heubr_gait.io.files import LOCK_NAME, STAGE_PREFIX, OutputFolder, manifest_name, write_atomic
from heubr_gait.planning.cycle import plan_cycle
from heubr_gait.robots.params import JOINT_NAMES
from support.cli_runs import PROGS, in_process, refusal
from support.paths import ROOT

REPORTS = {"compare": "report.json", "simulate": "simulation.json", "envelope": "envelope.json"}
FAST = ("--quiet", "--no-figures", "--no-animation")
A_SMALL = 'gait = "A"\nD = 0.3\nH = 1.0\nx_h1 = 0.0\nx_h3 = 0.0\n'
GROUND = 'gait = "B"\npsi1 = 1.09\nphi1 = -0.4\nheel_off_fraction = 0.3\n'  # the rear heel dips 18 um after heel-off


def snapshot(root: Path) -> set[Path]:
    return {p for p in root.rglob("*")}


def earlier_output(out: Path, tool: str, *files: str) -> None:
    """Mark ``files`` of ``out`` as written by an earlier run of ``tool`` (its manifest lists them)."""
    prog = PROGS[tool]
    (out / manifest_name(prog)).write_text(json.dumps({"command": prog, "files": list(files)}))


def not_ours(out: Path) -> list[Path]:
    """Hidden files in ``out`` other than the commands' manifests: staging folders, locks, temporary files."""
    manifests = {manifest_name(p) for p in PROGS.values()}
    return [p for p in out.rglob("*") if p.name.startswith(".") and p.name not in manifests]


def assert_refused(tool: str, code: int, stderr: str, expected: int, fragments: tuple[str, ...], out: Path) -> None:
    line = refusal(code, stderr, expected, *fragments)
    assert line.startswith(PROGS[tool]) and "error:" in line
    # A refused run changes nothing: an earlier run's report is left as it was.
    report = out / REPORTS[tool]
    assert not report.exists() or report.read_text() == "{}"
    assert not (out / LOCK_NAME).exists()
    if out.is_dir():
        assert not [p for p in out.rglob("*") if p.name.startswith(STAGE_PREFIX)]


@pytest.fixture
def sandbox(tmp_path: Path) -> Path:
    """A folder with ``out/`` holding a stale report, and the files written outside it watched."""
    out = tmp_path / "out"
    out.mkdir()
    for tool, name in REPORTS.items():
        (out / name).write_text("{}")  # an earlier run's report: a refused run leaves it as it was
        earlier_output(out, tool, name)
    return tmp_path


def refused(tool: str, sandbox: Path, argv: list[str], expected: int, fragments: tuple[str, ...]) -> None:
    out = sandbox / "out"
    before = snapshot(sandbox)
    code, stderr = in_process(tool, ["--out", str(out), *argv])
    assert_refused(tool, code, stderr, expected, fragments, out)
    created = {p for p in snapshot(sandbox) - before if out not in p.parents}
    assert not created, f"written outside --out: {sorted(map(str, created))}"


# ---------------------------------------------------------------- 1. writes outside the output folder
HOSTILE_NAMES = [
    "../escape",
    "../../escape",
    "a/b",
    "a\\\\b",
    ".hidden",
    "..",
    ".",
    "",
    "-rf",
    "x" * 65,
    "caf\\u00e9",
    "a\\nb",
    "a\\u0000b",
    "report.json",
    "Figures",
    "animation.html",
    "~",
    "a b",
    "$HOME",
]


@pytest.mark.parametrize("name", HOSTILE_NAMES)
def test_a_case_name_that_is_not_a_plain_folder_name_is_refused(sandbox, name):
    cases = sandbox / "cases.toml"
    cases.write_text(f'["{name}"]\n{A_SMALL}')
    refused("compare", sandbox, ["--cases", str(cases), *FAST, "--dt", "0.02"], 2, ("case name", "rename the case"))


def test_an_absolute_case_name_writes_nothing_there(sandbox):
    target = sandbox / "elsewhere"
    cases = sandbox / "cases.toml"
    cases.write_text(f'["{target}"]\n{A_SMALL}')
    refused("compare", sandbox, ["--cases", str(cases), *FAST, "--dt", "0.02"], 2, ("case name",))
    assert not target.exists()


def test_case_names_that_collide_as_folders_are_refused(sandbox):
    cases = sandbox / "cases.toml"
    cases.write_text(f'["run"]\n{A_SMALL}\n["RUN"]\n{A_SMALL}')
    refused("compare", sandbox, ["--cases", str(cases), *FAST], 2, ("'RUN'", "'run'", "letter case"))
    cases.write_text(f'[x.y]\n{A_SMALL}\n["x.y"]\n{A_SMALL}')
    refused("compare", sandbox, ["--cases", str(cases), *FAST], 2, ("'x.y'", "given twice"))


def test_a_case_name_goes_to_a_folder_inside_out_only():
    out = Path("/tmp/some/out")
    assert case_folder(out, "C_long-1.5") == out / "C_long-1.5"
    assert check_case_name("A_D0.3") == "A_D0.3"
    for bad in ("../x", "/etc", "a/b", ".git", "", None, 3):
        with pytest.raises(InvalidParameter):
            case_folder(out, bad)  # type: ignore[arg-type]


def test_old_outputs_that_are_links_are_replaced_and_their_targets_left_alone(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "keep.txt").write_text("mine")
    victim = tmp_path / "victim.json"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    (out / "A1").symlink_to(outside, target_is_directory=True)
    (out / "report.json").symlink_to(victim)
    earlier_output(out, "compare", "A1/timeseries.csv", "report.json")  # names an earlier run wrote
    cases = tmp_path / "cases.toml"
    cases.write_text(f'["A1"]\n{A_SMALL}')
    code, stderr = in_process("compare", ["--out", str(out), "--cases", str(cases), *FAST, "--dt", "0.02"])
    assert code == 0, stderr
    assert victim.read_text() == "precious" and sorted(p.name for p in outside.iterdir()) == ["keep.txt"]
    assert not (out / "A1").is_symlink() and (out / "A1" / "timeseries.csv").is_file()
    assert not (out / "report.json").is_symlink()
    assert json.loads((out / "report.json").read_text())["cases"][0]["name"] == "A1"


# ---------------------------------------------------------------- 2. fields silently ignored
def test_a_case_dt_is_honoured_and_the_report_states_the_step_of_the_data(tmp_path):
    cases = tmp_path / "cases.toml"
    cases.write_text(f'["own"]\n{A_SMALL}dt = 0.025\n\n["default"]\n{A_SMALL}')
    out = tmp_path / "out"
    code, stderr = in_process("compare", ["--out", str(out), "--cases", str(cases), *FAST, "--dt", "0.01"])
    assert code == 0, stderr
    report = json.loads((out / "report.json").read_text())
    for case, dt in zip(report["cases"], (0.025, 0.01), strict=True):
        t = np.loadtxt(out / case["name"] / "timeseries.csv", delimiter=",", skiprows=1, usecols=0)
        assert case["params"]["dt"] == dt
        assert np.allclose(np.diff(t), dt, atol=1e-12)
        assert case["samples"] == len(t) == round(2.0 / dt)


@pytest.mark.parametrize(("gait", "field"), [(g, f) for g, fields in UNUSED_FIELDS.items() for f in fields])
def test_every_field_refused_as_unused_really_has_no_effect_on_that_gait(gait, field):
    base = gait_parameters(gait, {"D": 0.3, "H": 1.0, "x_h1": 0.0, "x_h3": 0.0, "dt": 0.02})
    value = getattr(base, field)
    other = {"heel_off_fraction": 0.3, "event_order": "legacy"}
    changed = base.replace(**{field: other[field] if field in other else value * 0.9})
    assert getattr(changed, field) != value
    a, b = plan_cycle(gait, base), plan_cycle(gait, changed)
    for name in ("q", "v", "a", "contacts", "phase", "support_min_x", "support_max_x", "contact_positions"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.discontinuities == b.discontinuities


@pytest.mark.parametrize(
    ("body", "fragments"),
    [
        ('gait = "A"\ngamma = -2.0\n', ("case x", "gamma", "does not use", "remove gamma")),
        ('gait = "B"\ngamma = -2.0\n', ("case x", "gamma", "does not use")),
        ('gait = "A"\nvarphi1 = -0.5\n', ("case x", "varphi1", "does not use")),
        ('gait = "C"\nspeed = 1.0\n', ("case x", "speed", "unknown field")),
        ('gait = "C"\nD = "0.5"\n', ("case x", "D", "'0.5'", "real number")),
        ('gait = "C"\nD = true\n', ("case x", "D", "True", "real number")),
        ('gait = "C"\nD = [0.5]\n', ("case x", "D", "real number")),
        ('gait = "C"\nD = {v = 0.5}\n', ("case x", "D", "real number")),
        ('gait = "C"\nD = 1979-05-27\n', ("case x", "D", "real number")),
        ('gait = "C"\nD = nan\n', ("case x", "D", "finite")),
        ('gait = "C"\nH = inf\n', ("case x", "H", "finite")),
        ('gait = "C"\nD = 99999999999999999999999999\n', ("case x", "D", "bounds")),
        (f'gait = "C"\nD = {"9" * 400}\n', ("case x", "D", "finite real number")),
        (f'gait = "C"\nD = {"9" * 5000}\n', ("not valid",)),
        ('gait = "C"\nD = 50.0\n', ("case x", "D", "0 < D <= 5 m")),
        ('gait = "C"\nTc = 1e9\n', ("case x", "Tc", "0 < Tc <= 100 s")),
        ('gait = "C"\ndt = 0\n', ("case x", "dt", "0 < dt")),
        ('gait = "C"\ndt = -0.01\n', ("case x", "dt")),
        ('gait = "C"\ndt = 1e-300\n', ("case x", "dt", "samples per cycle", "use dt >=")),
        ('gait = "C"\nTc = 100.0\ndt = 0.0001\n', ("case x", "samples per cycle", "100000")),
        ("gait = 1\n", ("case x", "gait", "must be one of")),
        ("D = 0.5\n", ("case x", "gait", "every case needs")),
        ('gait = "C"\n[x.sub]\ngait = "A"\n', ("case x", "sub", "unknown field")),
    ],
)
def test_every_case_field_is_honoured_or_refused(sandbox, body, fragments):
    cases = sandbox / "cases.toml"
    cases.write_text(f'["x"]\n{body}')
    refused("compare", sandbox, ["--cases", str(cases), *FAST, "--dt", "0.02"], 2, fragments)


def test_simulate_refuses_a_case_dt_it_would_ignore(sandbox):
    cases = sandbox / "cases.toml"
    cases.write_text(f'["x"]\n{A_SMALL}dt = 0.002\n')
    refused("simulate", sandbox, ["--cases", str(cases), *FAST], 2, ("case x", "dt", "--sim-step", "remove dt"))


# ---------------------------------------------------------------- input files
def test_case_and_limit_files_that_are_not_small_regular_utf8_files_are_refused(sandbox):
    fifo = sandbox / "fifo.toml"
    os.mkfifo(fifo)
    big = sandbox / "big.toml"
    big.write_text("# " + "x" * 1_000_000 + "\n")
    latin = sandbox / "latin.toml"
    latin.write_bytes(b'["caf\xe9"]\ngait = "A"\n')
    deep = sandbox / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    many = sandbox / "many.toml"
    many.write_text("".join(f'["c{i}"]\ngait = "C"\n' for i in range(101)))
    for path, fragments in (
        (sandbox / "missing.toml", ("file not found",)),
        (sandbox, ("not a regular file",)),
        (Path("/dev/zero"), ("not a regular file",)),
        (fifo, ("not a regular file",)),
        (big, ("more than the bound 1000000",)),
        (latin, ("not UTF-8",)),
        (many, ("cases = 101", "at most 100")),
    ):
        refused("compare", sandbox, ["--cases", str(path), *FAST], 2, fragments)
    for path, fragments in (
        (Path("/dev/zero"), ("limit file", "not a regular file")),
        (fifo, ("limit file", "not a regular file")),
        (big, ("limit file", "more than the bound")),
        (deep, ("limit file", "nested too deeply")),
    ):
        refused("envelope", sandbox, ["--quick", "--limits", str(path)], 2, fragments)
    huge = sandbox / "huge.json"
    huge.write_text('{"friction": ' + "9" * 400 + "}")
    refused("envelope", sandbox, ["--quick", "--limits", str(huge)], 2, ("friction", "finite number"))


# ---------------------------------------------------------------- 3. unbounded work, 4. crashes
@pytest.mark.parametrize(
    ("tool", "argv", "fragments"),
    [
        ("compare", ["--dt", "1e-8"], ("dt = 1e-08", "samples per cycle > 100000", "use dt >= 2e-05 s")),
        ("compare", ["--dt", "1e-300"], ("dt = 1e-300", "samples per cycle")),
        ("compare", ["--dt", "5e-324"], ("samples per cycle",)),
        ("compare", ["--dt", "1.9e-5"], ("samples per cycle",)),
        ("compare", ["--dt", "nan"], ("--dt", "finite")),
        ("compare", ["--dt", "1e400"], ("--dt", "finite")),
        ("compare", ["--dt", "-1"], ("--dt", "> 0")),
        ("compare", ["--dt", "0"], ("--dt", "> 0")),
        ("compare", ["--dt", "3"], ("dt", "0 < dt < Tc")),
        ("compare", ["--dt", "x" * 10_000], ("--dt", "is not a number")),
        ("compare", ["--fps", "1e9"], ("--fps", "[1, 240]")),
        ("compare", ["--friction", "1e300"], ("--friction", "(0, 10]")),
        ("compare", ["--friction", "0"], ("--friction",)),
        ("compare", ["--bogus"], ("unrecognized arguments",)),
        ("simulate", ["--sim-step", "1e-9"], ("--sim-step", "[1e-05, 0.002]")),
        ("simulate", ["--sim-step", "1e-5"], ("--sim-step = 1e-05", "samples per cycle", "use --sim-step >=")),
        ("simulate", ["--sim-step", "1.5e-4", "--cycles", "50"], ("MuJoCo steps > 500000", "fewer --cycles")),
        ("simulate", ["--replay-step", "1.5e-5"], ("--replay-step", "RK4 steps > 100000")),
        ("simulate", ["--replay-step", "1e-300"], ("--replay-step",)),
        ("simulate", ["--cycles", "1e9"], ("--cycles", "not an integer")),
        ("simulate", ["--cycles", "9" * 5000], ("--cycles",)),
        ("simulate", ["--kp", "1e300"], ("--kp", "[0, 100000]")),
        ("simulate", ["--kd", "nan"], ("--kd", "finite")),
        ("simulate", ["--fps", "0"], ("--fps",)),
        ("envelope", ["--D", "0.2:0.8:1e-9"], ("--D", "values, more than the bound 200")),
        ("envelope", ["--D", "0.1:2:0.01", "--Tc", "0.5:3:0.5"], ("grid points = 3438", "> 1000", "fewer")),
        ("envelope", ["--Tc", "1e6"], ("--Tc", "0.1 <= Tc <= 10 s")),
        ("envelope", ["--Tc", "0.001"], ("--Tc",)),
        ("envelope", ["--D", "-1"], ("D = -1.0", "> 0 m")),
        ("envelope", ["--D", "7"], ("--D = 7.0", "0 < D <= 5 m")),
        ("envelope", ["--D", ""], ("D", "at least one")),
        ("envelope", ["--jobs", "100000"], ("--jobs", "[1, 64]")),
        ("envelope", ["--min-margin", "nan"], ("--min-margin", "finite")),
        ("envelope", ["--friction", "-1"], ("--friction",)),
        ("envelope", ["--gaits", "A,Z"], ("--gaits",)),
    ],
)
def test_a_bad_or_unbounded_command_line_is_refused_before_any_work(sandbox, tool, argv, fragments):
    start = time.perf_counter()
    refused(tool, sandbox, [*argv, *(FAST if tool != "envelope" else ("--quiet",))], 2, fragments)
    assert time.perf_counter() - start < 10.0


def test_too_many_samples_over_the_cases_of_one_run_are_refused(sandbox):
    cases = sandbox / "cases.toml"
    cases.write_text("".join(f'["c{i}"]\n{A_SMALL}' for i in range(5)))  # 5 x 100000 samples at 20 us
    refused("compare", sandbox, ["--cases", str(cases), "--dt", "2e-5", *FAST], 2, ("samples = 500000", "<= 400000"))


def test_envelope_refuses_a_cache_dir_that_is_a_file(sandbox):
    refused("envelope", sandbox, ["--quick", "--quiet", "--cache-dir", str(sandbox / "out" / "report.json")], 2, ())


@pytest.mark.parametrize("tool", ["compare", "simulate", "envelope"])
def test_an_out_that_is_not_a_usable_folder_is_refused(tmp_path, tool):
    afile = tmp_path / "afile"
    afile.write_text("mine")
    extra = FAST if tool != "envelope" else ("--quiet", "--quick")
    for out, fragment in ((afile, "not a folder"), (afile / "sub", "cannot be created")):
        code, stderr = in_process(tool, ["--out", str(out), *extra])
        assert_refused(tool, code, stderr, 2, (repr(str(out)), fragment), out)
    assert afile.read_text() == "mine"
    out = tmp_path / "out"
    (out / REPORTS[tool]).mkdir(parents=True)
    code, stderr = in_process(tool, ["--out", str(out), *extra])
    assert code == 2 and len(stderr.splitlines()) == 1
    assert f"holds files heubr_gait did not write ('{REPORTS[tool]}')" in stderr
    assert sorted(p.name for p in out.iterdir()) == [REPORTS[tool]]


@pytest.mark.slow
def test_refused_runs_of_the_scripts_take_seconds_and_print_one_line(tmp_path):
    """The examples of the issue, as a user runs them: measured at about 1 to 2 s each here (imports included)."""
    runs = [
        ("compare_gaits.py", ["--dt", "1e-8"]),
        ("simulate.py", ["--sim-step", "1e-5"]),
        ("simulate.py", ["--replay-step", "1.5e-5"]),
        ("envelope.py", ["--D", "0.1:2:0.01", "--Tc", "0.5:3:0.5"]),
    ]
    for script, argv in runs:
        start = time.perf_counter()
        result = subprocess.run(
            [sys.executable, str(ROOT / "scripts" / script), "--out", str(tmp_path / "out"), "--quiet", *argv],
            capture_output=True,
            text=True,
            timeout=120,
        )
        elapsed = time.perf_counter() - start
        assert result.returncode == 2, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
        assert elapsed < 20.0, f"{script} {argv} took {elapsed:.1f} s to refuse"


# ---------------------------------------------------------------- 5. exit class of planning failures
def test_planning_failures_share_one_base_and_exit_3(sandbox):
    assert issubclass(GroundPenetration, PlanningFailure) and issubclass(UnreachableStance, PlanningFailure)
    with pytest.raises(GroundPenetration):
        plan_cycle("B", gait_parameters("B", {"psi1": 1.09, "phi1": -0.4, "heel_off_fraction": 0.3, "dt": 0.02}))
    cases = sandbox / "cases.toml"
    cases.write_text(f'["dips"]\n{GROUND}')
    refused("compare", sandbox, ["--cases", str(cases), *FAST, "--dt", "0.02"], 3, ("case dips", "below the ground"))
    refused("simulate", sandbox, ["--cases", str(cases), *FAST], 3, ("case dips", "below the ground"))
    cases.write_text('["far"]\ngait = "A"\nD = 0.5\nH = 1.2\n')
    refused("simulate", sandbox, ["--cases", str(cases), *FAST], 3, ("case far", "cannot reach"))


# ---------------------------------------------------------------- the library validates the same way
def test_plan_cycle_refuses_a_dt_beyond_the_bound_before_allocating():
    gait, params = PRESETS["C_D0.5"]
    for dt in (1e-8, 1e-300, params.Tc / (MAX_SAMPLES_PER_CYCLE + 1)):
        start = time.perf_counter()
        with pytest.raises(InvalidParameter) as info:
            plan_cycle(gait, params, dt=dt)
        assert isinstance(info.value, TooMuchWork) and info.value.field == "dt" and info.value.value == dt
        assert "samples per cycle" in str(info.value) and time.perf_counter() - start < 1.0
    with pytest.raises(TooMuchWork):
        plan_cycle(gait, params.replace(dt=1e-7))  # the parameters' own dt is bounded too
    assert plan_cycle(gait, params, dt=params.Tc / MAX_SAMPLES_PER_CYCLE * 50).n_samples == MAX_SAMPLES_PER_CYCLE // 50


def test_an_error_message_stays_short_whatever_the_value():
    e = InvalidParameter("D", "x" * 1_000_000, "must be a real number")
    assert len(str(e)) < 200 and "..." in str(e)


# ---------------------------------------------------------------- concurrent runs into one --out
def test_a_run_into_a_folder_another_run_holds_is_refused_and_touches_nothing(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.json").write_text('{"theirs": true}')
    earlier_output(out, "compare", "report.json")
    fd = os.open(out / LOCK_NAME, os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        for tool in ("compare", "simulate", "envelope"):
            extra = FAST if tool != "envelope" else ("--quiet", "--quick")
            start = time.perf_counter()
            code, stderr = in_process(tool, ["--out", str(out), *extra])
            assert code == 2 and "in use" in stderr and len(stderr.strip().splitlines()) == 1, stderr
            assert time.perf_counter() - start < 5.0
        assert (out / "report.json").read_text() == '{"theirs": true}'  # the other run's output is left alone
        assert sorted(p.name for p in out.iterdir()) == [manifest_name(PROGS["compare"]), LOCK_NAME, "report.json"]
    finally:
        os.close(fd)


def test_the_lock_is_exclusive_and_released(tmp_path):
    with OutputFolder(tmp_path / "o") as held:
        assert (held.path / LOCK_NAME).exists()
        with pytest.raises(Exception, match="in use"), OutputFolder(tmp_path / "o"):
            pass
    assert not (tmp_path / "o" / LOCK_NAME).exists()
    with OutputFolder(tmp_path / "o"):  # free again
        pass


def _consistent(out: Path) -> dict:
    report = json.loads((out / "report.json").read_text())
    for case in report["cases"]:
        data = np.genfromtxt(out / case["name"] / "timeseries.csv", delimiter=",", names=True, dtype=None)
        assert case["samples"] == len(data)
        assert np.allclose(np.diff(data["t"]), case["params"]["dt"], atol=1e-12)
        for j in JOINT_NAMES:
            assert case["peak_abs"]["torque"][j] == pytest.approx(np.abs(data[f"tau_{j}"]).max(), rel=1e-12)
            assert case["peak_abs"]["velocity"][j] == pytest.approx(np.abs(data[f"v_{j}"]).max(), rel=1e-12)
    return report


@pytest.mark.slow
def test_two_runs_started_at_once_into_one_folder_leave_one_complete_output(tmp_path):
    out = tmp_path / "out"
    cases = tmp_path / "cases.toml"
    cases.write_text(f'["A1"]\n{A_SMALL}\n["C1"]\ngait = "C"\n')
    script = str(ROOT / "scripts" / "compare_gaits.py")
    procs = [
        subprocess.Popen(
            [sys.executable, script, "--out", str(out), "--cases", str(cases), *FAST, "--dt", dt],
            stderr=subprocess.PIPE,
            text=True,
        )
        for dt in ("0.01", "0.02")
    ]
    results = [(p.wait(timeout=300), p.stderr.read() if p.stderr else "") for p in procs]
    codes = [c for c, _ in results]
    assert all(c in (0, 2) for c in codes) and 0 in codes, results
    for code, stderr in results:
        if code == 2:
            assert "in use" in stderr and len(stderr.strip().splitlines()) == 1
    report = _consistent(out)
    dts = {c["params"]["dt"] for c in report["cases"]}
    assert len(dts) == 1  # every case of the folder comes from the same run
    assert not not_ours(out)


def test_publish_replaces_old_outputs_atomically_and_removes_only_its_own(tmp_path):
    out = tmp_path / "out"
    write_atomic(out / "c" / "stale.csv", "old\n")
    write_atomic(out / "c" / "users.csv", "mine\n")
    earlier_output(out, "compare", "c/stale.csv")
    with OutputFolder(out, PROGS["compare"], ["c", "report.json"]) as folder:
        write_atomic(folder.stage / "c" / "timeseries.csv", "new\n")
        write_atomic(folder.stage / "report.json", b"{}\n")
        folder.publish(last="report.json")
    assert (out / "c" / "timeseries.csv").read_text() == "new\n" and not (out / "c" / "stale.csv").exists()
    assert (out / "c" / "users.csv").read_text() == "mine\n"  # not listed in the manifest: not ours to remove
    assert (out / "report.json").read_bytes() == b"{}\n" and oct((out / "report.json").stat().st_mode)[-3:] == "644"
    assert not not_ours(out)


@pytest.mark.slow
def test_simulate_states_the_parameters_it_used_and_writes_its_figures_atomically(tmp_path):
    cases = tmp_path / "cases.toml"
    cases.write_text(f'["A1"]\n{A_SMALL}Tc = 1.5\n')
    out = tmp_path / "out"
    code, stderr = in_process(
        "simulate", ["--out", str(out), "--cases", str(cases), "--quiet", "--no-animation", "--cycles", "1"]
    )
    assert code == 0, stderr
    report = json.loads((out / "simulation.json").read_text())
    params = report["cases"][0]["params"]
    assert (params["D"], params["H"], params["Tc"], params["x_h3"]) == (0.3, 1.0, 1.5, 0.0) and "dt" not in params
    assert report["figures"] == ["figures/A1_mujoco.png"]
    assert (out / "figures" / "A1_mujoco.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not not_ours(out)
