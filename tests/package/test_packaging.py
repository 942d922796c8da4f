"""The package carries its planar URDFs: the repository's robots/*.urdf are links to the packaged copies, a built
wheel holds them, and an install outside the checkout loads every robot from them."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from heubr_gait.robots import robot, robot_names
from heubr_gait.robots.model import default_urdf_path, packaged_urdf_path
from support.paths import ROOT

PACKAGED = ROOT / "src" / "heubr_gait" / "data" / "robots"
URDFS = tuple(f"{name}_sagittal.urdf" for name in robot_names())  # every named robot has one committed


def test_each_repository_urdf_is_a_relative_link_to_the_packaged_one():
    assert sorted(p.name for p in (ROOT / "robots").glob("*.urdf")) == sorted(URDFS)
    assert sorted(p.name for p in PACKAGED.glob("*.urdf")) == sorted(URDFS)
    for name in URDFS:
        link = ROOT / "robots" / name
        fix = f"fix: ln -sf ../src/heubr_gait/data/robots/{name} robots/{name}"
        assert link.is_symlink(), f"robots/{name} is not a link to the packaged copy; {fix}"
        assert os.readlink(link) == f"../src/heubr_gait/data/robots/{name}", f"robots/{name}: {fix}"
        assert link.resolve() == (PACKAGED / name).resolve() and not (PACKAGED / name).is_symlink()


def test_every_robot_loads_from_the_package_data_folder():
    assert default_urdf_path() == packaged_urdf_path("heubr1_sagittal.urdf")
    for name in robot_names():
        path = robot(name).urdf_path()
        assert path.parent.parts[-3:] == ("heubr_gait", "data", "robots") and path.is_file()


def test_a_missing_packaged_urdf_is_a_one_line_model_load_error():
    from heubr_gait.exceptions import ModelLoadError

    with pytest.raises(ModelLoadError, match="file not found; reinstall heubr_gait") as info:
        packaged_urdf_path("asimo_sagittal.urdf")
    assert "\n" not in str(info.value)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    source, out = tmp_path_factory.mktemp("source"), tmp_path_factory.mktemp("wheel")
    for name in ("pyproject.toml", "README.md"):  # a clean copy: no build/ folder of an earlier build
        shutil.copy(ROOT / name, source / name)
    shutil.copytree(ROOT / "src", source / "src", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(source)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    (path,) = out.glob("heubr_gait-*.whl")
    return path


@pytest.mark.slow
def test_the_wheel_holds_the_planar_urdfs_and_no_compiled_cache(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    for name in URDFS:
        assert f"heubr_gait/data/robots/{name}" in names
    assert "heubr_gait/data/parameter_sets.json" in names
    assert not [n for n in names if n.endswith((".nbi", ".nbc", ".pyc"))]


@pytest.mark.slow
def test_an_install_of_the_wheel_outside_the_checkout_loads_every_robot(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(wheel)],
        check=True,
        capture_output=True,
    )
    code = (
        "import heubr_gait as hg; from heubr_gait.robots import robot, robot_names\n"
        "print(hg.__file__)\n"
        "print(round(float(__import__('pinocchio').computeTotalMass(hg.load().model)), 9))\n"
        "for n in robot_names(): print(n, robot(n).urdf_path(), robot(n).model.nq)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} | {"PYTHONPATH": str(target)}
    run = tmp_path / "elsewhere"
    run.mkdir()
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=run, env=env, capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr[-2000:]
    lines = result.stdout.splitlines()
    assert lines[0].startswith(str(target / "heubr_gait"))
    assert lines[1] == "27.0"
    for line, name in zip(lines[2:], robot_names(), strict=True):
        got, path, nq = line.split()
        assert got == name and nq == "11"
        assert path == str(target / "heubr_gait" / "data" / "robots" / f"{name}_sagittal.urdf")
