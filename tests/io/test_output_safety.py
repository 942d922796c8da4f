"""Outputs never destroy what the user had: the output folder's rules, refused, killed and interrupted runs.

Every test hashes the folders involved before and after and asserts the exit
status and the single stderr line. Runs are small (one short case, no figures,
no animation, no robustness) unless a run must last long enough to be
interrupted; signals are real (``os.kill``), a full disk is ``RLIMIT_FSIZE``.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import resource
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from heubr_gait.cli import make_urdf
from heubr_gait.io.files import LOCK_NAME, STAGE_PREFIX, Interrupted, OutputFolder, interrupt, manifest_name
from heubr_gait.reports.animation import MAX_ANIMATION_FRAMES, animation_frames
from support.artefacts import assert_same_urdf
from support.cli_runs import CASE, MAINS, SMALL, digest, envelope_folder, in_process, one_line, staging
from support.paths import ROOT

MODULES = {
    "heubr-compare-gaits": "heubr_gait.cli.compare",
    "heubr-simulate": "heubr_gait.cli.simulate",
    "heubr-envelope": "heubr_gait.cli.envelope",
    "compare_robots": "heubr_gait.cli.robots",
    "heubr-make-urdf": "heubr_gait.cli.make_urdf",
}
FAST = ["-q", "--no-figures", "--no-animation"]


def cli(tool: str, argv: list[str], **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", MODULES[tool], *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, **kw
    )


def finished(proc: subprocess.Popen, timeout: float = 300) -> tuple[int, str]:
    _, err = proc.communicate(timeout=timeout)
    return proc.returncode, err


def wait_for(predicate, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        assert proc.poll() is None, proc.communicate()[1]
        assert time.monotonic() < end, "the run did not get there in time"
        time.sleep(0.05)


def workers(pid: int) -> list[int]:
    """The worker processes of ``pid`` (its children running the same command line)."""
    try:
        me = Path(f"/proc/{pid}/cmdline").read_bytes()
        kids = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
        return [int(k) for k in kids if Path(f"/proc/{k}/cmdline").read_bytes() == me]
    except OSError:
        return []


# ---------------------------------------------------------------- 1. the output folder
@pytest.mark.parametrize("tool", [*MAINS, "heubr-make-urdf"])
def test_an_empty_out_is_refused_and_the_current_folder_is_left_as_it_was(tmp_path, monkeypatch, tool):
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "a.py").write_text("mine\n")
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "b.png").write_bytes(b"mine")
    monkeypatch.chdir(tmp_path)
    before = digest(tmp_path)
    code, err = in_process(tool, ["--out", "", "-q"])
    assert code == 2
    one_line(err, "--out", "''")
    assert digest(tmp_path) == before


@pytest.mark.parametrize("tool", list(MAINS))
def test_a_folder_holding_the_users_files_is_refused_whatever_the_case_names(tmp_path, monkeypatch, tool):
    """The folder of the report: a user's src/ and figures/, a case named src, --out . and --out DIR."""
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "a.py").write_text("mine\n")
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "b.png").write_bytes(b"mine")
    cases = tmp_path / "c.toml"
    cases.write_text(f'["src"]\n{CASE}')
    monkeypatch.chdir(tmp_path)
    argv = {
        "heubr-compare-gaits": ["--cases", str(cases), *SMALL],
        "heubr-simulate": ["--cases", str(cases), *FAST],
        "heubr-envelope": ["-q", "--quick"],
        "compare_robots": ["-q"],
    }[tool]
    before = digest(tmp_path)
    for out in (".", str(tmp_path)):
        code, err = in_process(tool, ["--out", out, *argv])
        assert code == 2
        one_line(err, f"--out {out!r}", "heubr_gait did not write", "'figures'", "'src'", "new or empty folder")
        assert digest(tmp_path) == before


def test_a_rerun_replaces_its_own_outputs_only_and_keeps_what_the_user_added(previous, cases):
    out = previous
    (out / "notes.txt").write_text("mine\n")
    (out / "A1" / "mine.csv").write_text("mine\n")
    old = json.loads((out / manifest_name("heubr-compare-gaits")).read_text())
    assert old["command"] == "heubr-compare-gaits" and "A1/timeseries.csv" in old["files"]
    cases.write_text(f'["B1"]\n{CASE}')  # A1 is no longer a case: its timeseries.csv is ours to remove
    code, err = in_process("heubr-compare-gaits", ["--out", str(out), "--cases", str(cases), *SMALL])
    assert code == 0, err
    assert (out / "notes.txt").read_text() == "mine\n" and (out / "A1" / "mine.csv").read_text() == "mine\n"
    assert not (out / "A1" / "timeseries.csv").exists() and (out / "B1" / "timeseries.csv").is_file()
    assert json.loads((out / "report.json").read_text())["cases"][0]["name"] == "B1"
    files = json.loads((out / manifest_name("heubr-compare-gaits")).read_text())["files"]
    assert "B1/timeseries.csv" in files and "A1/timeseries.csv" not in files and "notes.txt" not in files


def test_a_case_named_like_a_folder_the_user_put_there_is_refused_before_any_work(previous, cases):
    (previous / "B1").mkdir()
    (previous / "B1" / "mine.txt").write_text("mine\n")
    cases.write_text(f'["B1"]\n{CASE}')
    before = digest(previous)
    start = time.perf_counter()
    code, err = in_process("heubr-compare-gaits", ["--out", str(previous), "--cases", str(cases), *SMALL])
    assert code == 2 and time.perf_counter() - start < 5.0
    one_line(err, "'B1' is there and heubr-compare-gaits did not write it", "move it away or name another --out")
    assert digest(previous) == before


# ---------------------------------------------------------------- 3. compare and simulate in one folder
@pytest.mark.slow
def test_simulate_into_a_compare_folder_refuses_the_figures_it_would_replace(tmp_path, cases):
    out = tmp_path / "out"
    code, err = in_process(
        "heubr-compare-gaits", ["--out", str(out), "--cases", str(cases), "-q", "--no-robustness", "--dt", "0.01",
                                "--no-animation"]
    )  # fmt: skip
    assert code == 0, err
    assert len(list((out / "figures").glob("*.png"))) == 6  # the paper's five figures and the joint angles
    before = digest(out)
    code, err = in_process("heubr-simulate", ["--out", str(out), "--cases", str(cases), "-q", "--cycles", "1"])
    assert code == 2
    one_line(err, "'figures' is an output of compare-gaits", "name another --out")
    assert digest(out) == before


@pytest.mark.slow
def test_simulate_shares_a_compare_folder_without_touching_its_outputs(previous, cases):
    before = digest(previous)
    code, err = in_process("heubr-simulate", ["--out", str(previous), "--cases", str(cases), *FAST, "--cycles", "1"])
    assert code == 0, err
    after = digest(previous)
    assert {k: v for k, v in after.items() if k in before} == before
    assert {"simulation.json", "simulation.md", manifest_name("heubr-simulate")} == set(after) - set(before)
    # and compare again: its rerun leaves simulate's outputs alone
    code, err = in_process("heubr-compare-gaits", ["--out", str(previous), "--cases", str(cases), *SMALL])
    assert code == 0, err
    assert digest(previous)["simulation.json"] == after["simulation.json"]


# ---------------------------------------------------------------- 4. a refused run changes nothing
@pytest.mark.parametrize(
    ("argv", "fragments"),
    [
        (["--cases", "nosuch.toml"], ("nosuch.toml",)),
        (["--dt", "-1"], ("--dt",)),
        (["--fps", "240", "--cases", "HUGE"], ("--fps", f"> {MAX_ANIMATION_FRAMES}", "--no-animation")),
    ],
)
def test_a_refused_run_keeps_the_previous_outputs(previous, tmp_path, argv, fragments):
    huge = tmp_path / "huge.toml"
    huge.write_text('["long"]\ngait = "A"\nD = 0.3\nH = 1.0\nx_h1 = 0.0\nx_h3 = 0.0\nTc = 100.0\n')
    argv = [str(huge) if a == "HUGE" else str(tmp_path / a) if a.endswith(".toml") else a for a in argv]
    before = digest(previous)
    code, err = in_process("heubr-compare-gaits", ["--out", str(previous), "-q", "--no-robustness", *argv])
    assert code == 2
    one_line(err, *fragments)
    assert digest(previous) == before


def test_the_animation_frames_are_counted_as_documented():
    assert animation_frames([2.0] * 4, 30.0) == 4 * (61 + 15)
    assert animation_frames([100.0], 240.0) > MAX_ANIMATION_FRAMES >= animation_frames([2.0] * 100, 30.0)


@pytest.mark.slow
def test_a_killed_runs_staging_folder_and_stale_lock_are_cleaned_by_the_next_run(previous, cases):
    before = digest(previous)
    proc = cli("heubr-compare-gaits", ["--out", str(previous), "-q", "--no-animation", "--no-figures"])
    wait_for(lambda: staging(previous), proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    left = staging(previous)
    assert left and (previous / LOCK_NAME).read_text().strip() == str(proc.pid)  # the lock names the dead run
    assert {k: v for k, v in digest(previous).items() if not k.startswith((STAGE_PREFIX, LOCK_NAME))} == before
    code, err = in_process("heubr-compare-gaits", ["--out", str(previous), "--cases", str(cases), *SMALL])
    assert code == 0, err
    assert not staging(previous) and not (previous / LOCK_NAME).exists()
    assert digest(previous) == before  # the same inputs give the same outputs


# ---------------------------------------------------------------- 8. signals
@pytest.mark.slow
@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_compare_run_exits_in_one_line_and_keeps_the_previous_outputs(previous, signum, code):
    before = digest(previous)
    proc = cli("heubr-compare-gaits", ["--out", str(previous), "-q", "--no-animation", "--no-figures"],
               start_new_session=True)  # fmt: skip
    wait_for(lambda: staging(previous), proc)
    time.sleep(0.5)
    if signum == signal.SIGINT:
        os.killpg(proc.pid, signum)  # Ctrl-C reaches the whole process group
    else:
        proc.send_signal(signum)
    rc, err = finished(proc, 60)
    assert rc == code
    assert one_line(err) == "heubr-compare-gaits: interrupted; previous outputs kept"
    assert digest(previous) == before


def test_a_signal_during_the_final_moves_waits_for_them(previous, cases, monkeypatch):
    """The folder holds the old outputs or the new ones, never a mix; the line says which."""
    place = OutputFolder._place

    def place_and_signal(self, rel, old):
        os.kill(os.getpid(), signal.SIGTERM)  # blocked until the moves are done
        return place(self, rel, old)

    monkeypatch.setattr(OutputFolder, "_place", place_and_signal)
    cases.write_text(f'["B1"]\n{CASE}')
    code, err = in_process("heubr-compare-gaits", ["--out", str(previous), "--cases", str(cases), *SMALL])
    assert code == 143
    assert one_line(err) == "heubr-compare-gaits: interrupted; the new outputs are complete"
    assert json.loads((previous / "report.json").read_text())["cases"][0]["name"] == "B1"
    assert (previous / "B1" / "timeseries.csv").is_file() and not (previous / "A1").exists()
    assert not staging(previous) and not (previous / LOCK_NAME).exists()


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
@pytest.mark.slow
def test_an_interrupted_envelope_run_ends_its_workers_and_keeps_the_previous_outputs(tmp_path, signum, code):
    out = envelope_folder(tmp_path)
    before = digest(out)
    proc = cli("heubr-envelope", ["--out", str(out), "-q", "--quick", "--no-cache", "--jobs", "2"],
               start_new_session=True)  # fmt: skip
    wait_for(lambda: len(workers(proc.pid)) == 2, proc)
    pool = workers(proc.pid)
    time.sleep(0.5)
    if signum == signal.SIGINT:
        os.killpg(proc.pid, signum)
    else:
        proc.send_signal(signum)
    rc, err = finished(proc, 60)
    assert rc == code
    assert one_line(err) == "heubr-envelope: interrupted; previous outputs kept"
    assert digest(out) == before
    time.sleep(0.5)
    assert not [w for w in pool if Path(f"/proc/{w}").exists() and "Z" not in Path(f"/proc/{w}/stat").read_text()]


# ---------------------------------------------------------------- 7. a killed worker
@pytest.mark.slow
def test_a_killed_envelope_worker_ends_the_run_in_one_line(tmp_path):
    out = envelope_folder(tmp_path)
    before = digest(out)
    proc = cli("heubr-envelope", ["--out", str(out), "-q", "--quick", "--no-cache", "--jobs", "2"])
    wait_for(lambda: len(workers(proc.pid)) == 2, proc)
    time.sleep(0.3)
    os.kill(workers(proc.pid)[0], signal.SIGKILL)
    rc, err = finished(proc, 120)
    assert rc == 1
    one_line(err, "heubr-envelope: error:", "a worker process died", "previous outputs kept")
    assert digest(out) == before


# ---------------------------------------------------------------- 15. full disk, locks that are not ours
def _file_size_limit() -> None:
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (64_000, 64_000))


@pytest.mark.slow
def test_a_full_disk_names_the_file_and_keeps_the_previous_outputs(previous, cases):
    before = digest(previous)
    argv = ["--out", str(previous), "--cases", str(cases), *SMALL[:-1], "0.002"]  # a 250 kB time series
    rc, err = finished(cli("heubr-compare-gaits", argv, preexec_fn=_file_size_limit))
    assert rc == 1
    line = one_line(err, f"cannot write {str(previous / 'A1' / 'timeseries.csv')!r}", "File too large")
    assert STAGE_PREFIX not in line and line.endswith("previous outputs kept")
    assert digest(previous) == before


@pytest.mark.parametrize("kind", ["symlink", "folder"])
def test_a_lock_that_is_not_a_lock_file_says_how_to_clear_it(previous, cases, kind):
    lock = previous / LOCK_NAME
    if kind == "symlink":
        lock.symlink_to(previous / "report.json")
    else:
        lock.mkdir()
    before = digest(previous)
    code, err = in_process("heubr-compare-gaits", ["--out", str(previous), "--cases", str(cases), *SMALL])
    assert code == 2
    word = "symbolic link" if kind == "symlink" else "folder"
    one_line(err, f"its lock {LOCK_NAME} is a {word}", "remove it by hand", str(lock))
    assert digest(previous) == before


def test_a_signal_whose_interrupt_was_swallowed_still_stops_the_publish(previous):
    """The handler's Interrupted can be lost (raised inside a finaliser, say): the run must not publish anyway."""
    before = digest(previous)
    with pytest.raises(Interrupted) as caught, OutputFolder(previous, "heubr-compare-gaits", ["report.json"]) as folder:
        (folder.stage / "report.json").write_text("{}\n")
        with contextlib.suppress(Interrupted):  # what a finaliser does to an exception raised in it
            interrupt(signal.SIGTERM)
        folder.publish(last="report.json")
    assert caught.value.signum == signal.SIGTERM and not caught.value.outputs_published
    assert digest(previous) == before and not staging(previous)


def test_an_interrupt_lost_in_a_finaliser_is_not_reported_and_the_publish_still_refuses(previous, monkeypatch):
    import sys
    import types

    from heubr_gait.cli.common import _signals

    class Finalised:
        def __del__(self):
            interrupt(signal.SIGTERM)  # what the handler does when the signal lands inside a finaliser

    reported: list[type] = []
    monkeypatch.setattr(sys, "unraisablehook", lambda info: reported.append(type(info.exc_value)))
    before = digest(previous)
    with _signals(), pytest.raises(Interrupted) as caught:
        with OutputFolder(previous, "heubr-compare-gaits", ["report.json"]) as folder:
            (folder.stage / "report.json").write_text("{}\n")
            Finalised()  # dropped at once: its __del__ raises, Python hands it to sys.unraisablehook and goes on
            sys.unraisablehook(types.SimpleNamespace(exc_value=ValueError("other")))  # anything else: reported
            folder.publish(last="report.json")
    assert reported == [ValueError]  # no "Exception ignored in" traceback for the Interrupted
    assert caught.value.signum == signal.SIGTERM
    assert digest(previous) == before and not staging(previous)


def test_a_folder_in_use_names_the_process_holding_it(previous, cases):
    with OutputFolder(previous, "heubr-compare-gaits"):
        assert (previous / LOCK_NAME).read_text().strip() == str(os.getpid())
        before = digest(previous)
        code, err = in_process("heubr-compare-gaits", ["--out", str(previous), "--cases", str(cases), *SMALL])
        assert code == 2
        one_line(err, "in use by another run", f"process {os.getpid()}")
        assert digest(previous) == before
    assert not (previous / LOCK_NAME).exists() and not staging(previous)


def test_a_lock_left_held_by_an_orphan_of_a_dead_run_is_taken_over(previous, cases):
    """A worker the run forked may outlive it and keep the lock's file locked: the pid in the file is what counts."""
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    fd = os.open(previous / LOCK_NAME, os.O_RDWR | os.O_CREAT)
    try:
        os.write(fd, f"{dead.stdout.strip()}\n".encode())
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        code, err = in_process("heubr-compare-gaits", ["--out", str(previous), "--cases", str(cases), *SMALL])
        assert code == 0, err
    finally:
        os.close(fd)
    assert not (previous / LOCK_NAME).exists()


@pytest.mark.parametrize("listed", ["../../escape", "/etc/passwd", LOCK_NAME, ".heubr_gait-simulate.json", "a//b"])
def test_a_damaged_manifest_is_refused_and_left_alone(previous, cases, listed):
    manifest = previous / manifest_name("heubr-compare-gaits")
    manifest.write_text(json.dumps({"command": "heubr-compare-gaits", "files": ["report.json", listed]}))
    before = digest(previous)
    code, err = in_process("heubr-compare-gaits", ["--out", str(previous), "--cases", str(cases), *SMALL])
    assert code == 2
    one_line(err, "manifest", "damaged")
    assert digest(previous) == before


# ---------------------------------------------------------------- 2, 9. make_urdf writes regular files only
def test_make_urdf_refuses_anything_but_a_regular_file_or_a_new_path(tmp_path):
    folder = tmp_path / "folder"
    folder.mkdir()
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "target.urdf")
    before = digest(tmp_path)
    for out, word in ((folder, "a folder"), (fifo, "a FIFO"), (link, "a symbolic link"), ("/dev/null", "a device"),
                      ("", "is empty"), (tmp_path / "nosuch" / "x.urdf", "does not exist")):  # fmt: skip
        code, err = in_process("heubr-make-urdf", ["--out", str(out)])
        assert code == 2, (out, err)
        one_line(err, "heubr-make-urdf: error:", repr(str(out)), word)
    assert digest(tmp_path) == before and stat.S_ISCHR(os.stat("/dev/null").st_mode)
    old = tmp_path / "old.urdf"
    old.write_text("old")
    code, err = in_process("heubr-make-urdf", ["--out", str(old), "-q"])
    assert code == 0 and err == "" and old.read_text().startswith("<?xml")


def test_make_urdf_outside_a_source_checkout_requires_out(monkeypatch, tmp_path):
    assert make_urdf.source_checkout() == ROOT
    monkeypatch.setattr(make_urdf, "source_checkout", lambda: None)
    monkeypatch.chdir(tmp_path)
    code, err = in_process("heubr-make-urdf", [])
    assert code == 2
    one_line(err, "--out", "only in a source checkout", "give --out FILE")
    assert list(tmp_path.iterdir()) == []


def test_make_urdf_without_out_writes_the_packaged_copy_and_the_robots_link_stays_a_link(monkeypatch, tmp_path):
    packaged = tmp_path / "src" / "heubr_gait" / "data" / "robots"
    packaged.mkdir(parents=True)
    (packaged / "heubr1_sagittal.urdf").write_text("old")
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "heubr1_sagittal.urdf").symlink_to("../src/heubr_gait/data/robots/heubr1_sagittal.urdf")
    monkeypatch.setattr(make_urdf, "source_checkout", lambda: tmp_path)  # a checkout's layout, in tmp_path
    code, err = in_process("heubr-make-urdf", ["-q"])
    assert code == 0 and err == ""
    link = tmp_path / "robots" / "heubr1_sagittal.urdf"
    assert os.readlink(link) == "../src/heubr_gait/data/robots/heubr1_sagittal.urdf"
    committed = (ROOT / "robots" / "heubr1_sagittal.urdf").read_text()
    assert_same_urdf(committed, link.read_text(), "heubr1_sagittal.urdf written through the link")
    assert sorted(p.name for p in packaged.iterdir()) == ["heubr1_sagittal.urdf"]


# ---------------------------------------------------------------- conventions of every command
@pytest.mark.parametrize("tool", list(MODULES))
@pytest.mark.slow
def test_every_command_has_version_quiet_and_its_entry_point_name(tool):
    result = subprocess.run([sys.executable, "-m", MODULES[tool], "--version"], capture_output=True, text=True)
    assert result.returncode == 0 and result.stdout.startswith("heubr_gait ") and result.stdout.count(".") >= 2
    result = subprocess.run([sys.executable, "-m", MODULES[tool], "--help"], capture_output=True, text=True)
    assert result.returncode == 0 and result.stdout.startswith(f"usage: {tool} ")
    assert "-q, --quiet" in result.stdout and "--version" in result.stdout
    assert "issue" not in result.stdout.lower()


def test_no_command_line_text_mentions_an_issue():
    for path in (ROOT / "src" / "heubr_gait" / "cli").glob("*.py"):
        assert "issue" not in path.read_text().lower(), path
