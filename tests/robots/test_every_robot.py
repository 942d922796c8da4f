"""Every named robot through compare-gaits: its report checked against the run's own timeseries and URDF.

One run per robot (``--no-robustness --no-animation --no-figures``, default step), shared by the tests of a
module-scoped fixture (all of them together: well under a minute). The checks are independent of the report's
code: the contact points are Pinocchio's frames of the written q on a model built here from the planar URDF,
the peaks are recomputed from ``timeseries.csv`` and compared with the limits yourdfpy reads from the same URDF.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

import heubr_gait as hg
from heubr_gait.analysis.cases import PAPER_CASES, case_name
from heubr_gait.cli.compare import main as compare_main
from heubr_gait.robots import robot_names
from heubr_gait.robots.params import CONTACT_NAMES, JOINT_NAMES
from heubr_gait.studies.robot_sets import load_robot_sets
from support.robots import with_slow_marks

DATA = Path(hg.__file__).resolve().parent / "data" / "robots"
FLOOR_M = 1e-9
ON_GROUND = {"flat": ("heel", "ball", "tip"), "heel": ("heel",), "ball_tip": ("ball", "tip"), "tip": ("tip",)}
BASE = ("base_x", "base_z", "base_pitch")
TOES = ("left_toe_joint", "right_toe_joint")
# The robots whose compare-gaits run takes over about 1.5 s on a loaded 2-core machine (support.robots.SLOW_ROBOTS):
# their four tests (which share the run) are slow; the others stay in the fast subset.
ROBOTS = with_slow_marks(robot_names())


class _Runs(dict):
    """Robot name -> its compare-gaits output folder, run on first use."""

    def __init__(self, root: Path) -> None:
        super().__init__()
        self.root = root

    def __missing__(self, name: str) -> Path:
        out = self.root / name
        argv = ["--out", str(out), "-q", "--no-robustness", "--no-animation", "--no-figures", "--robot", name]
        assert compare_main(argv) == 0, name
        self[name] = out
        return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> _Runs:
    """Each named robot's compare-gaits output folder (one run per robot and module)."""
    return _Runs(tmp_path_factory.mktemp("every_robot"))


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


def _column(rows: list[dict[str, str]], name: str) -> np.ndarray:
    return np.array([float(r[name]) for r in rows])


def _planar_model(name: str) -> pin.Model:
    """The planar URDF with the base as x, z and pitch (a root built here, not the package's)."""
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPZ())
    root.addJoint(pin.JointModelRY())
    return pin.buildModelFromUrdf(str(DATA / f"{name}_sagittal.urdf"), root)


def _urdf_limits(name: str) -> dict[str, Any]:
    """Each joint's ``<limit>`` as yourdfpy reads it from the planar URDF."""
    urdf = yourdfpy.URDF.load(str(DATA / f"{name}_sagittal.urdf"), build_scene_graph=False, load_meshes=False)
    return {j: urdf.joint_map[j].limit for j in JOINT_NAMES}


def _recomputed_exceeded(rows: list[dict[str, str]], gait: str, limits: dict[str, Any]) -> dict[tuple, float]:
    """Every limit the written cycle leaves, ``{(joint, quantity): value}``, from the CSV and the URDF alone.

    Position for every joint (the extreme angle past its bound), velocity and effort (peak magnitudes) for the
    driving joints: the toes are locked in gaits A and B. Friction: samples with the ZMP inside the support
    and no valid force split.
    """
    out: dict[tuple, float] = {}
    for j in JOINT_NAMES:
        lim, q = limits[j], _column(rows, f"q_{j}")
        if q.min() < lim.lower:
            out[j, "position", "lower"] = float(q.min())
        if q.max() > lim.upper:
            out[j, "position", "upper"] = float(q.max())
        if gait in "AB" and j in TOES:
            continue
        v, tau = np.abs(_column(rows, f"v_{j}")).max(), np.abs(_column(rows, f"tau_{j}")).max()
        if v > lim.velocity:
            out[j, "velocity"] = float(v)
        if tau > lim.effort:
            out[j, "effort"] = float(tau)
    invalid = _column(rows, "split_valid") == 0.0
    short = int(np.count_nonzero(invalid & (_column(rows, "zmp_margin") >= 0.0)))
    if short:
        out[None, "friction"] = float(short)
    return out


def _reported_exceeded(case: dict[str, Any]) -> dict[tuple, float]:
    out = {}
    for v in case["exceeded"]:
        key: tuple = (v["joint"], v["quantity"])
        if v["quantity"] == "position":
            key += ("lower" if v["value"] < v["limit"] else "upper",)
        out[key] = float(v["value"])
    return out


@pytest.mark.parametrize("name", ROBOTS)
def test_compare_gaits_runs_every_robot_and_names_its_cases_from_their_real_steps(runs, name):
    report = json.loads((runs[name] / "report.json").read_text())
    cases = report["cases"]
    assert [c["role"] for c in cases] == list(PAPER_CASES)
    for c in cases:
        assert c["name"] == case_name(c["gait"], c["params"]["D"]) and c["gait"] == c["role"][0]
        assert (runs[name] / c["name"] / "timeseries.csv").is_file()
    sets = load_robot_sets(name)
    if name == "heubr1":
        assert sets is None and {c["params_origin"] for c in cases} == {"the paper's preset"}
    else:  # every other named robot has its searched sets, and its report says whether they are within its limits
        assert sets is not None
        for c in cases:
            outcome = sets.outcome[sets.key(c["role"])]
            assert c["params_origin"].startswith(f"searched for {name} under its own limits")
            assert ("no set within every limit found" in c["params_origin"]) == (not outcome["within_limits"])
            if outcome["within_limits"]:
                assert c["stable"] and c["within_limits"], (name, c["name"], c["binding"])


@pytest.mark.parametrize("name", ROBOTS)
def test_every_robots_loaded_contact_points_lie_on_the_floor_to_1e9_m(runs, name):
    model = _planar_model(name)
    data = model.createData()
    fids = {c: model.getFrameId(c) for c in CONTACT_NAMES}
    names = [*BASE, *(f"q_{j}" for j in JOINT_NAMES)]
    for path in sorted(runs[name].glob("*/timeseries.csv")):
        worst, n_loaded = 0.0, 0
        for row in _rows(path):
            pin.framesForwardKinematics(model, data, np.array([float(row[n]) for n in names]))
            for side in ("left", "right"):
                for point in ON_GROUND.get(row[f"mode_{side}"], ()):
                    z = float(data.oMf[fids[f"{side}_{point}"]].translation[2])
                    worst = max(worst, abs(z))
                    n_loaded += float(row[f"f_{side}_{point}_z"]) > 0.0
        assert n_loaded > 0 and worst < FLOOR_M, (name, path.parent.name, worst)


@pytest.mark.parametrize("name", ROBOTS)
def test_every_robots_verdicts_agree_with_the_peaks_of_its_timeseries_against_its_urdfs_limits(runs, name):
    report = json.loads((runs[name] / "report.json").read_text())
    limits = _urdf_limits(name)
    for c in report["cases"]:
        rows = _rows(runs[name] / c["name"] / "timeseries.csv")
        assert c["locked_joints"] == (list(TOES) if c["gait"] in "AB" else [])
        recomputed, reported = _recomputed_exceeded(rows, c["gait"], limits), _reported_exceeded(c)
        assert reported.keys() == recomputed.keys(), (name, c["name"])
        for key, value in recomputed.items():
            assert math.isclose(reported[key], value, rel_tol=0.0, abs_tol=1e-12), (name, c["name"], key)
        assert c["within_limits"] == (not recomputed)
        margin, valid = _column(rows, "zmp_margin"), _column(rows, "split_valid")
        assert c["stable"] == bool(np.all(valid == 1.0) and np.all(margin >= 0.0))
        assert c["min_zmp_margin_m"] == float(margin.min())
        ok = c["stable"] and c["within_limits"]
        assert (c["binding"] is None) == ok and (c["at_step"] is None) == ok, (name, c["name"])


@pytest.mark.parametrize("name", ROBOTS)
def test_every_robots_report_headline_lists_every_exceeded_limit_and_every_failing_case(runs, name):
    report = json.loads((runs[name] / "report.json").read_text())
    md = (runs[name] / "report.md").read_text()
    headline = next(line for line in md.splitlines() if line.startswith("- **What "))
    ok = sum(c["stable"] and c["within_limits"] for c in report["cases"])
    assert f"can and cannot do in these cases:** {ok} of 4 stable (ZMP) and within every limit" in headline
    for c in report["cases"]:
        if c["stable"] and c["within_limits"]:
            assert f"; {c['name']} " not in headline
            continue
        words = headline.split(f"; {c['name']} ", 1)[1].split("; at its step", 1)[0]
        assert ("**not stable**" in words) == (not c["stable"])
        for v in c["exceeded"]:
            assert (f"`{v['joint']}` {v['quantity']}" if v["joint"] else "friction (") in words, (c["name"], v)
        s = c["at_step"]
        found = f"finds a gait {s['gait']} within every limit" if s["feasible"] else f"finds **no gait {s['gait']}**"
        assert found in headline.split(f"; {c['name']} ", 1)[1]
