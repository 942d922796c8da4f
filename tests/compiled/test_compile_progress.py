"""A first run keeps talking while it compiles, and a closed stderr (``2>&1 | head -3``) does not fail a run.

The compile lines come from :func:`heubr_gait.compiled.warmup.compile_kernels` (one per kernel, ``k of n``, and a
heartbeat while one kernel takes long); the kernels are stubbed here except in the signature test.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from heubr_gait.compiled import warmup
from heubr_gait.compiled.warmup import KERNELS, SECOND_PROCESS
from support.paths import ROOT

CASE = 'gait = "A"\nD = 0.3\nH = 1.0\nx_h1 = 0.0\nx_h3 = 0.0\nTc = 0.6\n'


@pytest.fixture
def compiled(monkeypatch) -> list[str]:
    """Every kernel of a run to compile, the compilation stubbed: the labels compiled, in order."""
    done: list[str] = []
    monkeypatch.setattr(warmup, "to_compile", lambda kernels=KERNELS: list(kernels))
    monkeypatch.setattr(warmup, "compile_one", lambda kernel: done.append(kernel.label))
    return done


class FinishedProcess:
    """A second process that has ended with ``code``, and its stderr file."""

    def __init__(self, code: int, tmp_path: Path) -> None:
        self.code = code
        self.errors = (tmp_path / "errors.txt").open("w+")
        self.errors.write("numba.core.errors.TypingError: something went wrong\n" if code else "")

    def wait(self) -> int:
        return self.code


def test_each_kernel_gets_a_line_naming_it_as_k_of_n_then_one_closing_line(compiled):
    lines: list[str] = []
    assert warmup.compile_kernels(lines.append, parallel=False) == len(KERNELS)
    n = len(KERNELS)
    assert lines[:-1] == [f"compiling kernel {i} of {n}: {k.label} ({k.what})" for i, k in enumerate(KERNELS, 1)]
    assert lines[-1] == f"compiled {n} kernels; later runs load them from the cache"
    assert compiled == [k.label for k in KERNELS]


def test_the_second_processs_kernels_are_announced_first_and_loaded_here_after_it_ends(compiled, monkeypatch, tmp_path):
    finished = FinishedProcess(0, tmp_path)
    monkeypatch.setattr(warmup, "_second_process", lambda kernels: (finished, finished.errors))
    lines: list[str] = []
    warmup.compile_kernels(lines.append)
    apart = [k for k in KERNELS if k.label in SECOND_PROCESS]
    here = [k for k in KERNELS if k.label not in SECOND_PROCESS]
    n = len(KERNELS)
    assert [k.label for k in apart] == ["split_qp.split_qp"]
    assert lines[: len(apart)] == [
        f"compiling kernel {i} of {n} in a second process: {k.label} ({k.what})" for i, k in enumerate(apart, 1)
    ]
    assert lines[len(apart) : n] == [
        f"compiling kernel {i} of {n}: {k.label} ({k.what})" for i, k in enumerate(here, len(apart) + 1)
    ]
    assert compiled == [k.label for k in here + apart]  # the second process's, loaded from the cache it wrote
    assert not any("failed" in line for line in lines)


def test_a_failed_second_process_is_said_in_one_line_and_its_kernels_are_compiled_here(compiled, monkeypatch, tmp_path):
    failed = FinishedProcess(1, tmp_path)
    monkeypatch.setattr(warmup, "_second_process", lambda kernels: (failed, failed.errors))
    lines: list[str] = []
    warmup.compile_kernels(lines.append)
    [said] = [line for line in lines if "failed" in line]
    assert said.startswith("the second process failed (exit 1: numba.core.errors.TypingError: something went wrong)")
    assert said.endswith("compiling here instead")
    assert sorted(compiled) == sorted(k.label for k in KERNELS)


def test_the_second_process_compiles_its_kernels_into_the_cache_the_environment_names(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    kernel = next(k for k in KERNELS if k.label == "stretch.gather_points")
    started = warmup._second_process([kernel])
    assert started is not None  # this machine has two cores
    proc, errors = started
    code = proc.wait(timeout=300)
    errors.seek(0)
    assert code == 0, errors.read()
    assert [p.name.split("-")[0] for p in (tmp_path / "numba").rglob("*.nbi")] == ["stretch.gather_points"]


def test_the_second_process_refuses_a_kernel_it_does_not_know(capsys):
    assert warmup.main(["stretch.nosuch"]) == 2
    assert capsys.readouterr().err == "heubr_gait.compiled.warmup: error: unknown kernel 'stretch.nosuch'\n"


class RunningProcess:
    """A second process still compiling: it ends only when terminated."""

    def __init__(self) -> None:
        self.terminated = False

    def poll(self) -> int | None:
        return -15 if self.terminated else None

    def terminate(self) -> None:
        self.terminated = True

    def wait(self) -> int:
        assert self.terminated, "waited for a second process that never ends"
        return -15


def test_an_interrupted_compilation_ends_its_second_process(monkeypatch, tmp_path):
    running = RunningProcess()
    monkeypatch.setattr(warmup, "to_compile", lambda kernels=KERNELS: list(kernels))
    monkeypatch.setattr(warmup, "_second_process", lambda kernels: (running, (tmp_path / "e.txt").open("w+")))

    def interrupted(kernel) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(warmup, "compile_one", interrupted)
    with pytest.raises(KeyboardInterrupt):
        warmup.compile_kernels(lambda line: None)
    assert running.terminated


def test_a_kernel_that_takes_long_gets_still_compiling_lines_until_it_is_done():
    lines: list[str] = []
    two = threading.Event()

    def say(line: str) -> None:
        lines.append(line)
        if len(lines) >= 2:
            two.set()

    with warmup.heartbeat(say, "compiling split_qp.split_qp", every_s=0.01):
        assert two.wait(60)  # the block lasts until two lines came, however loaded the machine
    said = len(lines)
    assert all(line.startswith("still compiling split_qp.split_qp, ") and line.endswith(" s") for line in lines)
    two.wait(0.05)
    assert len(lines) == said  # the heartbeat ended with the block
    assert warmup.HEARTBEAT_S <= 5.0  # at least a line every 10 s, with room for a loaded machine


@pytest.mark.slow
def test_a_run_calls_every_kernel_with_the_signatures_compiled_before_it(tmp_path):
    """After compile_kernels, planning and the force split of the paper's cases compile no other specialisation."""
    code = (
        "import json, heubr_gait as hg\n"
        "from heubr_gait.compiled.warmup import KERNELS, compile_kernels\n"
        "compile_kernels(lambda line: None, parallel=False)\n"
        "for name in ('A_D0.3', 'B_D0.5', 'C_D0.5'):\n"
        "    hg.cycle_dynamics(hg.plan_cycle(*hg.PRESETS[name], dt=0.01))\n"
        "print(json.dumps({k.label: [len(k.dispatcher().signatures), len(k.signatures)] for k in KERNELS}))\n"
    )
    env = {k: v for k, v in os.environ.items() if not k.startswith("HEUBR_GAIT_")}
    env["PYTHONPATH"] = str(ROOT / "src")
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr[-3000:]
    counts = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(counts) == {k.label for k in KERNELS}
    assert {label: c for label, c in counts.items() if c[0] != c[1]} == {}  # [signatures used, declared]


@pytest.mark.slow
def test_a_run_whose_stderr_reader_stops_after_three_lines_still_writes_everything_and_exits_0(tmp_path):
    cases = tmp_path / "cases.toml"
    cases.write_text(f'["A1"]\n{CASE}\n["A2"]\n{CASE}')
    out = tmp_path / "out"
    argv = ["--out", str(out), "--cases", str(cases), "--no-robustness", "--no-animation", "--no-figures"]
    env = {k: v for k, v in os.environ.items() if not k.startswith("HEUBR_GAIT_")}
    env["PYTHONPATH"] = str(ROOT / "src")
    proc = subprocess.Popen(
        [sys.executable, "-m", "heubr_gait.cli.compare", *argv, "--dt", "0.01"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert proc.stderr is not None
    first = [proc.stderr.readline() for _ in range(3)]  # what `2>&1 | head -3` reads, then it closes the pipe
    proc.stderr.close()
    assert proc.wait(timeout=600) == 0
    assert all(line.startswith("[") for line in first), first  # progress lines, not an error
    report = json.loads((out / "report.json").read_text())
    assert [c["name"] for c in report["cases"]] == ["A1", "A2"]
    for name in ("A1", "A2"):
        rows = (out / name / "timeseries.csv").read_text().splitlines()
        assert len(rows) == 1 + 60  # the header and one cycle of 0.6 s at 0.01 s
    assert (out / "report.md").is_file()
