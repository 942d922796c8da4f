"""numba never breaks a run: an unwritable cache falls back to a private temporary folder, else to compilation
without a cache, with one line on stderr; a cold run says it compiles first.

Folders are made unwritable by placing them under a regular file, which even root cannot create."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import heubr_gait as hg
import heubr_gait.compiled as compiled
from heubr_gait.compiled import cache
from support.paths import ROOT


@pytest.fixture
def blocked(tmp_path) -> Path:
    """A regular file: every path under it is impossible to create."""
    path = tmp_path / "a_file"
    path.write_text("not a folder\n")
    return path


def test_a_writable_numba_cache_dir_is_used_as_numba_would(tmp_path, blocked):
    plan = cache.choose(str(tmp_path / "mine"), blocked / "pycache", blocked / "user", tmp_path)
    assert (plan.folder, plan.kind, plan.warning) == (tmp_path / "mine", "NUMBA_CACHE_DIR", None)
    assert (tmp_path / "mine").is_dir()


def test_numba_s_own_order_comes_first_beside_the_sources_then_the_user_cache(tmp_path, blocked):
    assert cache.choose(str(blocked / "x"), tmp_path / "pycache", blocked / "user", tmp_path).kind == (
        "beside the sources"
    )
    plan = cache.choose("", blocked / "pycache", tmp_path / "user", tmp_path)
    assert (plan.folder, plan.kind, plan.warning) == (tmp_path / "user", "user cache", None)


def test_with_no_folder_of_numba_writable_a_private_temporary_folder_is_used_with_one_line(tmp_path, blocked):
    plan = cache.choose(str(blocked / "numba"), blocked / "pycache", blocked / "user", tmp_path)
    assert plan.kind == "temporary folder"
    assert plan.folder is not None and plan.folder.parent == tmp_path and plan.folder.is_dir()
    assert stat.S_IMODE(plan.folder.stat().st_mode) == 0o700
    assert plan.warning is not None and "\n" not in plan.warning
    assert str(blocked / "numba") in plan.warning and str(plan.folder) in plan.warning


def test_a_temporary_folder_others_can_write_is_not_trusted_and_nothing_is_cached(tmp_path, blocked):
    planted = tmp_path / f"heubr_gait-numba-{os.getuid()}"
    planted.mkdir()
    planted.chmod(0o777)  # anyone could have put compiled code in it
    plan = cache.choose("", blocked / "pycache", blocked / "user", tmp_path)
    assert (plan.folder, plan.kind) == (None, "none")
    assert plan.warning is not None and "\n" not in plan.warning and "without a cache" in plan.warning


def test_with_no_writable_folder_at_all_the_kernels_compile_uncached(blocked, monkeypatch):
    plan = cache.choose("", blocked / "pycache", blocked / "user", blocked / "tmp")
    assert (plan.folder, plan.kind) == (None, "none")
    monkeypatch.setattr(cache, "CACHE", plan)

    @cache.njit(cache=True, error_model="numpy")
    def twice(x):
        return 2.0 * x

    assert twice(1.5) == 3.0
    assert type(twice._cache).__name__ == "NullCache"
    monkeypatch.setattr(compiled, "CACHE", plan)
    assert compiled.cold_start_message() == (
        f"compiling numerical kernels, about {compiled.COLD_START_S} s (no writable cache: every run compiles them)"
    )


@pytest.fixture
def read_only_copy(tmp_path, blocked) -> tuple[Path, dict[str, str]]:
    """A copy of src/ whose kernels' __pycache__ is a regular file, and an environment with HOME and
    NUMBA_CACHE_DIR under a regular file and TMPDIR a fresh folder: no folder of numba's is writable."""
    src = tmp_path / "src"
    shutil.copytree(ROOT / "src", src, ignore=shutil.ignore_patterns("__pycache__"))
    (src / "heubr_gait" / "compiled" / "__pycache__").write_text("a file, not a folder\n")
    temp = tmp_path / "tmp"
    temp.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "XDG_", "HEUBR_GAIT_"))}
    env |= {
        "PYTHONPATH": str(src),
        "HOME": str(blocked / "home"),
        "NUMBA_CACHE_DIR": str(blocked / "numba"),
        "TMPDIR": str(temp),
        "MPLCONFIGDIR": str(temp / "mpl"),
    }
    return src, env


@pytest.mark.slow
def test_an_import_with_no_writable_cache_folder_caches_in_the_temporary_folder_with_one_line(read_only_copy):
    src, env = read_only_copy
    code = (
        "import numpy as np, heubr_gait\n"
        "from heubr_gait.compiled import CACHE\n"
        "from heubr_gait.compiled.linalg import lu_solve\n"
        "G, r = np.array([[2.0, 1.0], [1.0, 3.0]]), np.array([3.0, 5.0])\n"
        "assert lu_solve(G, r, 2)\n"
        "print(CACHE.kind, CACHE.folder, heubr_gait.__file__, r.tolist())\n"
    )
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr[-3000:]
    kind, folder, where, *_ = result.stdout.replace("temporary folder", "temporary_folder").split()
    temp = Path(env["TMPDIR"])
    assert kind == "temporary_folder" and Path(folder) == temp / f"heubr_gait-numba-{os.getuid()}"
    assert where.startswith(str(src))
    assert result.stdout.rstrip().endswith("[0.8, 1.4]")  # the solve of the 2x2 system
    assert result.stderr.count("\n") == 1 and "caching the compiled kernels in" in result.stderr
    assert list(Path(folder).rglob("linalg.lu_solve-*.nbi"))  # the cache was written there
    again = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=False)
    assert again.returncode == 0 and again.stderr.count("\n") == 1


@pytest.mark.slow
def test_the_help_of_the_main_job_works_with_no_writable_cache_folder(read_only_copy):
    _, env = read_only_copy
    result = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "compare_gaits.py"), "--help"],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert "usage:" in result.stdout and "--out" in result.stdout
    assert result.stderr.count("\n") == 1 and "heubr_gait: cannot write numba's cache" in result.stderr


@pytest.mark.slow
def test_a_fresh_cache_says_the_run_compiles_first_and_a_warm_one_says_nothing(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "HEUBR_GAIT_"))}
    env |= {"NUMBA_CACHE_DIR": str(tmp_path / "numba"), "PYTHONPATH": str(ROOT / "src")}
    code = "from heubr_gait.compiled import cold_start_message as m; print(m())"
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert result.stdout.strip() == (
        f"compiling numerical kernels once, about {compiled.COLD_START_S} s; later runs reuse them"
    )
    assert result.stderr == ""
    # this process's kernels, once a cycle has been planned and its dynamics computed, are all cached
    cycle = hg.plan_cycle(*hg.PRESETS["C_D0.5"], dt=0.01)
    assert np.isfinite(hg.cycle_dynamics(cycle).tau).all()
    assert compiled.cold_start_message() is None
