"""Running the commands in the tests: in this process (exit status, stderr) or a script in a subprocess, and
the checks every refusal shares (its exit status, exactly one line on stderr holding given fragments).

Also the small run the output-folder tests share (:data:`CASE`, :data:`SMALL`) and the fingerprints they take
of a folder before and after (:func:`digest`, :func:`staging`, :func:`envelope_folder`).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import stat
import subprocess
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

from heubr_gait.cli import compare, envelope, make_urdf, robots, simulate
from heubr_gait.io.files import STAGE_PREFIX, manifest_name
from support.paths import ROOT

MAINS: dict[str, Callable[[Sequence[str] | None], int]] = {
    "heubr-compare-gaits": compare.main,
    "heubr-simulate": simulate.main,
    "heubr-envelope": envelope.main,
    "compare_robots": robots.main,
}
"""The commands that write an output folder, by the name they print, and their entry points."""
PROGS = {"compare": "heubr-compare-gaits", "simulate": "heubr-simulate", "envelope": "heubr-envelope"}
"""The short names the input tests parametrize on, and the commands' names."""
SMALL = ["-q", "--no-robustness", "--no-animation", "--no-figures", "--dt", "0.01"]
"""Options of a small compare-gaits run: no robustness, animation or figures, a 10 ms step."""
CASE = 'gait = "A"\nD = 0.3\nH = 1.0\nx_h1 = 0.0\nx_h3 = 0.0\nTc = 0.6\n'
"""One small gait-A case (the body of a case table in a cases file)."""


def in_process(tool: str, argv: list[str], *, warnings_fail: bool = False) -> tuple[int, str]:
    """Run the command ``tool`` (a name of :data:`MAINS` or :data:`PROGS`, or ``heubr-make-urdf``) in this
    process: its exit status and stderr (stdout dropped); with ``warnings_fail``, a warning fails the test."""
    main = make_urdf.main if tool == "heubr-make-urdf" else MAINS[PROGS.get(tool, tool)]
    err = io.StringIO()
    with contextlib.ExitStack() as stack:
        caught = stack.enter_context(warnings.catch_warnings(record=True)) if warnings_fail else None
        if warnings_fail:
            warnings.simplefilter("always")
        stack.enter_context(contextlib.redirect_stderr(err))
        stack.enter_context(contextlib.redirect_stdout(io.StringIO()))
        try:
            code = main(argv)
        except SystemExit as e:  # argparse
            code = int(e.code) if e.code is not None else 0
    assert not caught, [str(w.message) for w in caught or ()]
    return code, err.getvalue()


def run_script(
    script: str, argv: list[str], cwd: Path | None = None, timeout: float = 600
) -> subprocess.CompletedProcess:
    """Run ``scripts/<script>`` with this checkout's package in a subprocess (in ``cwd``), its output captured."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    return subprocess.run(
        [sys.executable, str(ROOT / "scripts" / script), *argv],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=env,
    )


def one_line(stderr: str, *fragments: str) -> str:
    """The one line of ``stderr``; fails on another number of lines, a traceback, or a fragment not in the line."""
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def refusal(code: int, stderr: str, expected: int, *fragments: str) -> str:
    """The line of a refusal: exit status ``expected`` and :func:`one_line` of ``stderr`` holding ``fragments``."""
    assert code == expected, stderr
    return one_line(stderr, *fragments)


def script_refusal(result: subprocess.CompletedProcess, expected: int, *fragments: str) -> str:
    """:func:`refusal` of a script run by :func:`run_script`."""
    return refusal(result.returncode, result.stderr, expected, *fragments)


def digest(root: Path) -> dict[str, str]:
    """Every entry below ``root`` (links not followed): a file's SHA-256, a folder, a link's target, a special file."""
    found = {}
    for dirpath, dirs, files in os.walk(root):
        for name in dirs + files:
            p = Path(dirpath) / name
            rel = p.relative_to(root).as_posix()
            st = os.lstat(p)
            if stat.S_ISLNK(st.st_mode):
                found[rel] = "link -> " + os.readlink(p)
            elif stat.S_ISDIR(st.st_mode):
                found[rel] = "folder"
            elif stat.S_ISREG(st.st_mode):
                found[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
            else:
                found[rel] = f"special {stat.S_IFMT(st.st_mode)}"
    return found


def staging(out: Path) -> list[Path]:
    """The staging folders a run left directly in ``out``."""
    return [p for p in out.iterdir() if p.name.startswith(STAGE_PREFIX)] if out.is_dir() else []


def envelope_folder(tmp_path: Path) -> Path:
    """An envelope output folder as an earlier run left it (its manifest and its report)."""
    out = tmp_path / "env"
    out.mkdir()
    (out / "envelope.json").write_text('{"earlier": true}\n')
    (out / manifest_name("heubr-envelope")).write_text(
        json.dumps({"command": "heubr-envelope", "files": ["envelope.json"]})
    )
    return out
