"""Nothing outside the output folder is written or removed, and a signal at any moment ends in one line (issue 31).

Links are put at every level of an output folder (the lock, the manifest, an old output, a folder on the
way to one, a staging folder, the envelope's cache and a folder or an entry in it); every test hashes
the output folder's files that the run must leave alone and a decoy folder outside it, before and after.
Signals are sent at fixed points (an import, a compiled kernel's call back into Python, the steps of the
output folder) by the process to itself, so no test depends on timing; one test sends them to a real
command at several moments.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from heubr_gait.cli import common
from heubr_gait.cli.common import _signals
from heubr_gait.cli.startup import command_name
from heubr_gait.exceptions import OutputError
from heubr_gait.io import files
from heubr_gait.io.files import LOCK_NAME, InsidePath, Interrupted, OutputFolder, manifest_name, write_atomic
from support.cli_runs import CASE, SMALL, digest, envelope_folder, in_process, one_line, staging
from support.paths import ROOT

COMPARE = "heubr-compare-gaits"
ENVELOPE_SMALL = ["--quick", "--D", "0.3", "--Tc", "2", "--gaits", "A", "--jobs", "1", "-q"]


@pytest.fixture
def decoy(tmp_path: Path) -> Path:
    """A folder outside the output folder: a file, an empty folder, a folder with a file."""
    d = tmp_path / "outside"
    (d / "emptydir").mkdir(parents=True)
    (d / "sub").mkdir()
    (d / "precious.txt").write_text("the user's file\n")
    (d / "sub" / "x").write_text("another\n")
    return d


def compare(out: Path, cases: Path) -> tuple[int, str]:
    return in_process(COMPARE, ["--out", str(out), "--cases", str(cases), *SMALL])


def _with_manifest_listing(out: Path, *extra: str) -> None:
    manifest = out / manifest_name(COMPARE)
    data = json.loads(manifest.read_text())
    manifest.write_text(json.dumps({**data, "files": sorted({*data["files"], *extra})}))


# ---------------------------------------------------------------- 1a. the lock
def test_a_lock_that_is_a_hard_link_to_a_file_elsewhere_is_refused_and_the_file_left_unchanged(previous, cases, decoy):
    os.link(decoy / "precious.txt", previous / LOCK_NAME)
    before, outside = digest(previous), digest(decoy)
    code, err = compare(previous, cases)
    assert code == 2
    one_line(err, f"its lock {LOCK_NAME} is a hard link (2 names of one file)", "remove it by hand")
    assert digest(previous) == before and digest(decoy) == outside
    assert (decoy / "precious.txt").read_text() == "the user's file\n"


def test_the_lock_a_run_holds_is_a_regular_file_with_one_name_and_is_gone_after(tmp_path):
    with OutputFolder(tmp_path / "out", COMPARE) as folder:
        st = os.lstat(folder.path / LOCK_NAME)
        assert st.st_nlink == 1 and (folder.path / LOCK_NAME).read_text() == f"{os.getpid()}\n"
    assert not (tmp_path / "out" / LOCK_NAME).exists()


# ---------------------------------------------------------------- 1b. the envelope's cache
def test_an_envelope_cache_that_is_a_link_to_another_folder_is_refused_before_any_work(tmp_path, decoy):
    out = envelope_folder(tmp_path)
    (out / ".cache").symlink_to(decoy)
    before, outside = digest(out), digest(decoy)
    code, err = in_process("heubr-envelope", ["--out", str(out), *ENVELOPE_SMALL])
    assert code == 2
    one_line(err, f"{str(out / '.cache')!r} is a symbolic link, not a folder", "--no-cache")
    assert digest(out) == before and digest(decoy) == outside
    assert not staging(out) and not (out / LOCK_NAME).exists()


def test_a_robots_cache_folder_that_is_a_link_is_refused_before_any_work(tmp_path, decoy):
    from heubr_gait.cli import robots

    out = tmp_path / "robots"
    out.mkdir()
    (out / manifest_name("compare_robots")).write_text(json.dumps({"command": "compare_robots", "files": []}))
    (out / ".cache").mkdir()
    (out / ".cache" / "g1").symlink_to(decoy)
    before, outside = digest(out), digest(decoy)
    argv = ["--robots", "g1", "--envelope-Tc", "2", "--cot-speeds", "0.25", "--gaits", "A", "--jobs", "1", "-q"]
    code, err = _robots(robots, out, argv)
    assert code == 2
    one_line(err, f"{str(out / '.cache' / 'g1')!r} is a symbolic link, not a folder")
    assert digest(out) == before and digest(decoy) == outside


def _robots(robots, out: Path, argv: list[str]) -> tuple[int, str]:
    import contextlib
    import io

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = robots.main(["--out", str(out), *argv])
    return code, err.getvalue()


@pytest.mark.parametrize("level", ["cache", "entry-symlink", "entry-hardlink", "subfolder"])
def test_cache_entries_are_read_and_written_without_following_a_link_at_any_level(tmp_path, decoy, capsys, level):
    from heubr_gait.envelope.units import UnitCache

    out = tmp_path / "out"
    out.mkdir()
    parts = (".cache", "g1") if level == "subfolder" else (".cache",)
    cache_dir = InsidePath(out, parts)
    cache = UnitCache(cache_dir, "heubr1")
    path, _ = cache.lookup("frontier", {"x": 1})
    assert path is not None and path.parts[:-1] == parts
    if level in ("cache", "subfolder"):
        if level == "subfolder":
            (out / ".cache").mkdir()
        (out.joinpath(*parts)).symlink_to(decoy)
        (decoy / path.name).write_text(json.dumps({"entries": []}))  # a planted entry through the link
    elif level == "entry-symlink":
        (out / ".cache").mkdir()
        (out / ".cache" / path.name).symlink_to(decoy / "precious.txt")
    else:
        (out / ".cache").mkdir()
        os.link(decoy / "precious.txt", out / ".cache" / path.name)
    outside = digest(decoy)
    assert cache.lookup("frontier", {"x": 1})[1] is None  # nothing read through a link
    entry = {"Tc": 2.0, "max_D_m": 0.3, "binding": None, "at_search_bound": False, "point": None, "beyond": None,
             "searches": [], "probes_D_m": [], "refined": False, "reused": ""}  # fmt: skip
    if level in ("cache", "subfolder"):
        with pytest.raises(OSError) as caught:
            cache.store(path, [entry])
        assert caught.value.filename == str(path)
    else:
        cache.store(path, [entry])  # the link itself is replaced by the entry
        st = os.lstat(out / ".cache" / path.name)
        assert st.st_nlink == 1 and not os.path.islink(out / ".cache" / path.name)
        assert cache.lookup("frontier", {"x": 1})[1] == [entry]
    assert digest(decoy) == outside
    capsys.readouterr()


def test_an_inside_path_takes_plain_names_only(tmp_path):
    root = InsidePath(tmp_path)
    for bad in ("..", ".", "", "a/b", "x\x00"):
        with pytest.raises(ValueError, match="not a plain file name"):
            root / bad
    assert str(root / "a" / "b") == str(tmp_path / "a" / "b")


# ---------------------------------------------------------------- 1c. removals and moves
@pytest.mark.parametrize("depth", [0, 1, 2])
def test_pruning_and_discarding_never_follow_a_link_on_the_way(previous, cases, decoy, depth):
    """A listed old output below a link (``lnk/emptydir/x``, ``a/lnk/...``): neither it nor its folders are removed."""
    real = ["a", "b"][:depth]
    here = previous.joinpath(*real)
    here.mkdir(parents=True, exist_ok=True)
    (here / "lnk").symlink_to(decoy)
    listed = "/".join([*real, "lnk", "emptydir", "x"])
    _with_manifest_listing(previous, listed, "/".join([*real, "lnk", "precious.txt"]),
                           "/".join([*real, "lnk", "sub", "x"]))  # fmt: skip
    outside = digest(decoy)
    code, err = compare(previous, cases)
    assert code == 0, err
    assert digest(decoy) == outside
    assert (decoy / "emptydir").is_dir() and (decoy / "sub" / "x").is_file()
    assert listed not in json.loads((previous / manifest_name(COMPARE)).read_text())["files"]


def test_publishing_replaces_a_link_where_a_folder_goes_and_never_writes_through_it(tmp_path, decoy):
    out = tmp_path / "out"
    with OutputFolder(out, COMPARE, ["A1"]) as folder:
        write_atomic(folder.stage / "A1" / "timeseries.csv", "t\n0\n")
        folder.publish(last="A1/timeseries.csv")
    (out / "A1" / "timeseries.csv").unlink()
    (out / "A1").rmdir()
    (out / "A1").symlink_to(decoy)  # an old output folder replaced by a link
    outside = digest(decoy)
    with OutputFolder(out, COMPARE, ["A1"]) as folder:
        write_atomic(folder.stage / "A1" / "timeseries.csv", "t\n1\n")
        folder.publish(last="A1/timeseries.csv")
    assert not (out / "A1").is_symlink() and (out / "A1" / "timeseries.csv").read_text() == "t\n1\n"
    assert digest(decoy) == outside


@pytest.mark.parametrize("what", ["manifest", "report"])
def test_an_old_output_or_manifest_that_is_a_hard_link_is_replaced_not_written_through(previous, cases, tmp_path,
                                                                                         what):  # fmt: skip
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    name = manifest_name(COMPARE) if what == "manifest" else "report.json"
    os.link(previous / name, elsewhere / "copy")
    outside = digest(elsewhere)
    cases.write_text(f'["B1"]\n{CASE}')
    code, err = compare(previous, cases)
    assert code == 0, err
    assert digest(elsewhere) == outside
    assert os.lstat(previous / name).st_nlink == 1
    assert "B1" in (previous / "report.json").read_text()


def test_a_manifest_that_is_a_link_is_refused_and_left_alone(previous, cases, decoy):
    manifest = previous / manifest_name(COMPARE)
    (decoy / "m.json").write_text(manifest.read_text())
    manifest.unlink()
    manifest.symlink_to(decoy / "m.json")
    before, outside = digest(previous), digest(decoy)
    code, err = compare(previous, cases)
    assert code == 2
    one_line(err, f"its manifest {manifest.name} is not a small regular file")
    assert digest(previous) == before and digest(decoy) == outside


def test_a_staging_folder_that_is_a_link_is_neither_followed_nor_removed(previous, cases, decoy):
    stale = previous / f"{files.STAGE_PREFIX}compare-gaits.1.abcd"  # a dead process's name
    stale.symlink_to(decoy)
    outside = digest(decoy)
    code, err = compare(previous, cases)
    assert code == 0, err
    assert stale.is_symlink() and digest(decoy) == outside


def test_a_link_planted_in_the_staging_folder_is_not_written_through(tmp_path, decoy):
    outside = digest(decoy)
    with OutputFolder(tmp_path / "out", COMPARE, ["figures"]) as folder:
        (folder.stage / "figures").symlink_to(decoy)
        with pytest.raises(OSError) as caught:
            write_atomic(folder.stage / "figures" / "a.png", b"png")
        assert caught.value.filename == str(folder.stage / "figures" / "a.png")
    assert digest(decoy) == outside


def test_a_cache_named_dot_cache_that_is_a_file_is_refused_with_the_fix(tmp_path):
    out = envelope_folder(tmp_path)
    (out / ".cache").write_text("not a folder")
    with OutputFolder(out, "heubr-envelope") as folder, pytest.raises(OutputError, match="is a file, not a folder"):
        folder.cache()


# ---------------------------------------------------------------- 4, 6. signals at fixed points
def test_a_signal_right_after_the_publish_says_the_new_outputs_are_complete_and_leaves_nothing(
    previous, cases, monkeypatch
):
    publish = OutputFolder.publish

    def publish_then_signal(self, last):
        publish(self, last)
        os.kill(os.getpid(), signal.SIGINT)  # where "done:" is printed

    monkeypatch.setattr(OutputFolder, "publish", publish_then_signal)
    cases.write_text(f'["B1"]\n{CASE}')
    code, err = compare(previous, cases)
    assert code == 130
    assert one_line(err) == f"{COMPARE}: interrupted; the new outputs are complete"
    assert "B1" in (previous / "report.json").read_text() and (previous / "B1" / "timeseries.csv").is_file()
    assert not staging(previous) and not (previous / LOCK_NAME).exists()


@pytest.mark.parametrize(
    ("step", "signum"),
    [("_clean_stale", signal.SIGTERM), ("_lock", signal.SIGINT), ("_check", signal.SIGINT),
     ("_write_manifest", signal.SIGINT), ("rmtree_at", signal.SIGINT), ("_unlock", signal.SIGTERM)],
)  # fmt: skip
def test_a_signal_while_the_folder_is_set_up_or_released_waits_for_that_step(previous, cases, monkeypatch, step,
                                                                           signum):  # fmt: skip
    owner = files if step == "rmtree_at" else OutputFolder  # rmtree_at: the staging folder's removal
    original = getattr(owner, step)
    sent = []

    def signalled(*args, **kwargs):
        if not sent:
            sent.append(signum)
            os.kill(os.getpid(), signum)
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, step, signalled)
    before = digest(previous)
    code, err = compare(previous, cases)
    assert sent == [signum] and code == 128 + signum
    published = step in ("_write_manifest", "rmtree_at", "_unlock")  # it came in the publish or after it
    expected = "the new outputs are complete" if published else "previous outputs kept"
    assert one_line(err) == f"{COMPARE}: interrupted; {expected}"
    assert not staging(previous) and not (previous / LOCK_NAME).exists()
    assert digest(previous) == before  # the same case gives the same outputs; nothing else changed


def _first_unpickle_sends(signum: int):
    """A profile hook that sends ``signum`` when a compiled kernel first calls numba's ``_numba_unpickle``."""
    sent = []

    def hook(frame, event, arg):
        if event == "call" and frame.f_code.co_name == "_numba_unpickle" and not sent:
            sent.append(signum)
            os.kill(os.getpid(), signum)

    return hook, sent


@pytest.fixture(scope="module")
def cycle():
    from heubr_gait.gaits import gait_parameters
    from heubr_gait.planning.cycle import plan_cycle

    return plan_cycle("C", gait_parameters("C", {"D": 0.5}), dt=0.01)


@pytest.mark.parametrize("deferred", [True, False])
def test_a_signal_inside_a_compiled_kernel_ends_as_an_interrupt_once_the_kernel_returns(cycle, monkeypatch,
                                                                                        deferred):  # fmt: skip
    """The kernel calls back into numba's Python code; a signal raised there became a SystemError (exit 1)."""
    from heubr_gait.dynamics.inverse import cycle_dynamics

    cycle_dynamics(cycle, force_split="smooth")  # compiled and loaded before the hook
    if not deferred:  # without the deferral the same point gives the SystemError: the test can fail
        monkeypatch.setattr(common, "_inside_numba", lambda frame: False)
    hook, sent = _first_unpickle_sends(signal.SIGINT)
    caught: BaseException | None = None
    with _signals():
        sys.setprofile(hook)
        try:
            for _ in range(500):  # the signal comes again 10 ms later, between kernel calls
                cycle_dynamics(cycle, force_split="smooth")
        except BaseException as e:  # noqa: BLE001 - what the signal turned into is the result
            caught = e
        finally:
            sys.setprofile(None)
    assert sent == [signal.SIGINT]
    if deferred:
        assert isinstance(caught, Interrupted) and caught.signum == signal.SIGINT
    else:
        assert isinstance(caught, SystemError) and isinstance(common._lost_interrupt(caught), Interrupted)


def test_only_numbas_code_called_back_from_a_kernel_defers_a_signal():
    from types import SimpleNamespace

    def stack(*files_outermost_first):
        frame = None
        for name in files_outermost_first:
            frame = SimpleNamespace(f_code=SimpleNamespace(co_filename=name), f_back=frame)
        return frame

    ours = "/repo/src/heubr_gait/dynamics/inverse.py"
    numba = f"{os.sep}site-packages{os.sep}numba{os.sep}core{os.sep}"
    assert common._inside_numba(stack(ours, numba + "serialize.py"))  # a kernel unpickling a constant
    assert common._inside_numba(stack(ours, numba + "serialize.py", "/usr/lib/python3.11/pickle.py"))
    assert not common._inside_numba(stack(ours, numba + "dispatcher.py", numba + "compiler.py"))  # a compile
    assert not common._inside_numba(stack(ours))
    assert not common._inside_numba(None)


def test_a_signal_lost_by_compiled_code_still_exits_130_in_one_line(monkeypatch, tmp_path):
    def run(args):
        inner = SystemError("<function _numba_unpickle> returned a result with an exception set")
        inner.__cause__ = Interrupted(signal.SIGINT)
        raise SystemError("CPUDispatcher(<function split_qp>) returned a result with an exception set") from inner

    err = _stderr(lambda: common.run_main(COMPARE, run, None))
    assert err[0] == 130 and one_line(err[1]) == f"{COMPARE}: interrupted; previous outputs kept"


def _stderr(fn) -> tuple[int, str]:
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stderr(buf):
        code = fn()
    return code, buf.getvalue()


# ---------------------------------------------------------------- 4. signals while the command loads
def test_only_the_packages_commands_get_the_early_signal_handling():
    assert command_name(["/venv/bin/heubr-compare-gaits"], ["python", "/venv/bin/heubr-compare-gaits"]) == COMPARE
    assert command_name(["-m"], ["python", "-m", "heubr_gait.cli.robots", "-q"]) == "compare_robots"
    wrapper = str(ROOT / "scripts" / "envelope.py")
    assert command_name([wrapper], ["python", wrapper]) == "heubr-envelope"
    assert command_name(["/elsewhere/scripts/envelope.py"], ["python", "/elsewhere/scripts/envelope.py"]) is None
    assert command_name(["/usr/bin/pytest"], ["python", "-m", "pytest"]) is None
    assert command_name(["-c"], ["python", "-c", "import heubr_gait"]) is None
    assert command_name(["/home/me/envelope.py"], ["python", "/home/me/envelope.py"]) is None
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # importing the package changed nothing


def _loading_command(out: Path, module: str, signum: int) -> subprocess.CompletedProcess:
    """``heubr-compare-gaits`` as its console script starts it, sending itself ``signum`` when ``module`` loads."""
    code = textwrap.dedent(f"""
        import os, signal, sys
        sys.argv = ["heubr-compare-gaits", "--out", {str(out)!r}, "-q", "--no-figures", "--no-animation"]
        class SignalOnImport:
            def find_spec(self, name, path=None, target=None):
                if name == {module!r}:
                    os.kill(os.getpid(), {int(signum)})
                return None
        sys.meta_path.insert(0, SignalOnImport())
        from heubr_gait.cli.compare import main
        sys.exit(main())
    """)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize(
    ("module", "signum"),
    [("numba", signal.SIGINT), ("pinocchio", signal.SIGINT), ("scipy.optimize", signal.SIGTERM),
     ("heubr_gait.cli.compare", signal.SIGINT), ("heubr_gait.analysis.cases", signal.SIGINT),
     ("heubr_gait.reports.compare", signal.SIGTERM)],  # the last two: in the run, the second with its folder held
)  # fmt: skip
@pytest.mark.slow
def test_a_signal_while_the_command_loads_exits_in_one_line_and_writes_nothing(tmp_path, decoy, module, signum):
    out = tmp_path / "out"
    outside = digest(decoy)
    done = _loading_command(out, module, signum)
    assert done.returncode == 128 + signum, done.stderr
    assert one_line(done.stderr) == f"{COMPARE}: interrupted; previous outputs kept"
    assert not out.exists() or (not staging(out) and not (out / LOCK_NAME).exists())
    assert digest(decoy) == outside


def _loaded_numba(pid: int) -> bool:
    """Whether process ``pid`` has mapped numba's compiled dispatcher (the package's own code is running)."""
    try:
        return "numba" in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


@pytest.mark.slow
@pytest.mark.parametrize("after_s", [0.0, 0.3, 1.0, 3.0])
def test_a_real_ctrl_c_at_any_moment_gives_130_one_line_and_leaves_nothing(previous, cases, after_s):
    """From the moment the package's code runs (before it, the interpreter is starting up: Python's own handling)."""
    import time

    before = digest(previous)
    proc = subprocess.Popen(
        [sys.executable, "-m", "heubr_gait.cli.compare", "--out", str(previous), "--cases", str(cases), *SMALL],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    end = time.monotonic() + 120
    while not _loaded_numba(proc.pid) and proc.poll() is None and time.monotonic() < end:
        time.sleep(0.005)
    time.sleep(after_s)
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 0:  # it finished first: the same case, the same outputs
        assert err == ""
    else:
        assert proc.returncode == 130, err
        line = one_line(err)
        assert line in (f"{COMPARE}: interrupted; previous outputs kept",
                        f"{COMPARE}: interrupted; the new outputs are complete")  # fmt: skip
    assert not staging(previous) and not (previous / LOCK_NAME).exists()
    assert digest(previous) == before


@pytest.mark.slow
def test_a_signal_after_the_run_before_the_process_exits_says_the_new_outputs_are_complete(previous, cases):
    code = textwrap.dedent(f"""
        import os, signal, sys, time
        sys.argv = ["heubr-compare-gaits", "--out", {str(previous)!r}, "--cases", {str(cases)!r}, *{SMALL!r}]
        from heubr_gait.cli.compare import main
        status = main()
        os.kill(os.getpid(), signal.SIGINT)  # after the run, before the exit
        time.sleep(30)
        sys.exit(status)
    """)
    before = digest(previous)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 130, done.stderr
    assert one_line(done.stderr) == f"{COMPARE}: interrupted; the new outputs are complete"
    assert not staging(previous) and not (previous / LOCK_NAME).exists()
    assert digest(previous) == before  # the same case: the same outputs
