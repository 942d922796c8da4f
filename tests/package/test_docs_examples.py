"""The code a newcomer copies: examples/tutorial.py (docs/tutorial.md) and the README's library quickstart."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time

import pytest

import heubr_gait as hg
from heubr_gait.reports.animation import find_remote_fetches
from support.paths import ROOT

TUTORIAL = ROOT / "examples" / "tutorial.py"
BUDGET_S = 60.0  # each must finish well within a minute on a 2-core machine, the kernels compiled


@pytest.fixture(scope="module", autouse=True)
def compiled_kernels() -> None:
    """Compile (or load from numba's disk cache) every kernel the two use, so the budget times their own work:
    a first run on a machine compiles them once, in about half a minute."""
    hg.check_case_result(hg.run_case(hg.Case("warm", *hg.PRESETS["C_D0.5"]), dt=0.01), hg.limits_from_urdf())
    hg.search_feasible("C", 0.5, 2.0)


def readme_quickstart() -> str:
    """The first ```python block under the README's "Library quickstart" heading."""
    text = (ROOT / "README.md").read_text()
    section = text.split("## Library quickstart", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    assert match is not None, "the README's quickstart has no python block"
    return match.group(1)


@pytest.mark.slow
def test_the_tutorial_runs_in_a_fresh_folder_and_writes_a_feasible_gait_a_plot_and_the_page(tmp_path):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT / "src"), env.get("PYTHONPATH")) if p)
    start = time.perf_counter()
    result = subprocess.run(
        [sys.executable, str(TUTORIAL)], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
    )
    elapsed = time.perf_counter() - start
    assert result.returncode == 0, result.stderr
    assert elapsed < BUDGET_S
    lines = result.stdout.splitlines()
    assert lines[0].startswith("1. my_C: stable False")  # the first guess leaves the support ...
    assert "within the limits: False; binding: zmp margin" in lines[1]
    assert lines[2].startswith("3. feasible gait C:")  # ... the search finds one within every limit
    assert "4. gait A feasible: True" in result.stdout
    knee = next(line for line in lines if "peak knee torque" in line)
    assert float(re.search(r"\(([-+]\d+\.\d) %\)", knee).group(1)) < 0  # C needs less knee torque than A
    png, page = tmp_path / "tutorial_out" / "knee_torque.png", tmp_path / "tutorial_out" / "animation.html"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert page.stat().st_size > 100_000 and find_remote_fetches(page.read_text()) == []  # opens offline


def test_the_readme_quickstart_runs_and_ends_in_a_feasible_gait_of_ones_own():
    code = readme_quickstart()
    namespace: dict[str, object] = {"__name__": "quickstart"}
    start = time.perf_counter()
    exec(compile(code, "README.md quickstart", "exec"), namespace)  # noqa: S102 - the README's own code
    assert time.perf_counter() - start < BUDGET_S
    found, result, first = namespace["found"], namespace["result"], namespace["first"]
    assert hg.check_case_result(first, hg.limits_from_urdf()).binding == "zmp margin"  # as its comment says
    assert isinstance(found, hg.PointResult) and found.feasible
    assert isinstance(result, hg.CaseResult) and result.case.params == found.params
    assert (found.D, found.Tc) == (result.case.params.D, result.case.params.Tc) == (0.45, 1.6)
    check = hg.check_case_result(result, hg.limits_from_urdf())
    assert check.feasible and result.dynamics.stable and result.dynamics.min_margin_m >= 0.01
