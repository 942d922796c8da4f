"""``envelope --robot``: another robot's limits (its 3D URDF's), its scaled search box, the robot by name in workers."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from heubr_gait.analysis.comparison import Case, run_case
from heubr_gait.cli.envelope import main
from heubr_gait.envelope import (
    QUICK_D,
    QUICK_SETTINGS,
    QUICK_TC,
    SearchSettings,
    SearchSpace,
    code_version,
    row_key,
    search_box,
)
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.robots import limits_from_urdf, robot
from support.robots import NAMED, REDUCED_NAMES, expected
from support.urdf_limits import peak_load

# One point of Talos, gaits A and C, every process of the pool (the robot reaches it by name).
TALOS_ARGV = ["--robot", "talos", "--quick", "--D", "0.282", "--Tc", "1.6793", "--gaits", "A,C", "--quiet"]


LEG_LENGTH_M = {
    "talos": 0.705,
    "g1": 0.637,
    "romeo": 0.610,
    "alexander": 0.730,
    "simple_humanoid": 0.6535,
    "human": 0.879,
}
"""Hip pitch axis to ankle pitch axis [m] (:func:`_leg_length_m`), to 0.5 mm."""


def _source_limits(name: str) -> dict[str, tuple[float, float, float, float]]:
    """The sagittal joints' <limit> read straight from the robot's 3D URDF of example-robot-data (mirrored for a
    joint about -y of the walking frame: its angle negated, lower and upper swapped)."""
    sag = robot(name).reduce()
    root = ET.parse(sag.source_urdf).getroot()
    by_name = {j.get("name"): j.find("limit") for j in root.findall("joint")}
    out = {}
    for planar, source in sag.source_joints.items():
        lim = by_name[source]
        lower, upper, velocity, effort = (float(lim.get(k)) for k in ("lower", "upper", "velocity", "effort"))
        if sag.joint_signs.get(planar, 1) < 0:
            lower, upper = -upper, -lower
        out[planar] = (lower, upper, velocity, effort)
    return out


def _limit(r, joint: str) -> tuple[float, float, float, float]:
    """The robot's own limits of ``joint`` (for a toe, assumed: docs/robots.md)."""
    lim = r.joint_limits[joint]
    return (lim.lower_rad, lim.upper_rad, lim.velocity_radps, lim.effort_nm)


def _leg_length_m(name: str) -> float:
    """Hip pitch axis to ankle pitch axis in the planar model at q = 0 (Pinocchio), independent of params."""
    r = robot(name)
    data = r.model.createData()
    pin.forwardKinematics(r.model, data, pin.neutral(r.model))
    hip, ankle = (data.oMi[r.model.getJointId(f"right_{k}_joint")].translation for k in ("hip", "ankle"))
    return float(np.linalg.norm((hip - ankle)[[0, 2]]))


@pytest.fixture(scope="module")
def talos_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("talos_envelope")
    assert main([*TALOS_ARGV, "--out", str(out), "--jobs", "2", "--no-cache"]) == 0
    return out, json.loads((out / "envelope.json").read_text())


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_the_limits_are_the_robots_own_urdf_numbers(name):
    limits = limits_from_urdf(robot=robot(name))
    source = _source_limits(name)
    assert len(source) == 6  # hip, knee, ankle pitch of both legs
    for joint, lim in limits.joints.items():
        assert lim == robot(name).joint_limits[joint]  # the one source: the robot object
        if joint in source:
            assert (lim.lower_rad, lim.upper_rad, lim.velocity_radps, lim.effort_nm) == source[joint], joint
    assert limits.source.endswith(f"robots/{name}_sagittal.urdf")
    assert limits_from_urdf().joints["left_knee_joint"].effort_nm == 150.0  # HEUBR_1 stays the default


@pytest.mark.parametrize("name", REDUCED_NAMES)
def test_the_search_box_scales_with_the_leg_length(name):
    k = _leg_length_m(name) / 1.0  # HEUBR_1's thigh + shank: 0.5 + 0.5 m
    assert k == pytest.approx(expected(LEG_LENGTH_M, name, "LEG_LENGTH_M: the leg's length, hip to ankle"), abs=5e-4)
    box = search_box(robot(name), QUICK_D, QUICK_TC, QUICK_SETTINGS)
    np.testing.assert_allclose(box.D, [0.2 * k, 0.4 * k, 0.6 * k, 0.8 * k], atol=6e-5)
    np.testing.assert_allclose(box.Tc, [t * math.sqrt(k) for t in (1.0, 2.0, 3.0)], atol=6e-5)
    np.testing.assert_allclose(box.settings.H_range, [0.70 * k, 1.08 * k], atol=6e-5)
    assert box.reference_Tc == box.Tc[1]
    assert (box.settings.mu_range, box.settings.beta_range) == (QUICK_SETTINGS.mu_range, QUICK_SETTINGS.beta_range)
    heubr1 = search_box(robot("heubr1"), QUICK_D, QUICK_TC, QUICK_SETTINGS)
    assert (heubr1.D, heubr1.Tc, heubr1.settings, heubr1.reference_Tc) == (QUICK_D, QUICK_TC, QUICK_SETTINGS, 2.0)


@pytest.mark.parametrize("gait", ["A", "B", "C"])
def test_every_corner_of_another_robots_search_box_is_a_valid_case_on_its_foot(gait):
    r = robot("g1")  # the ankle is not midway along G1's sole: alpha and alpha_ball differ
    a, a_ball = r.params.alpha, r.params.alpha_ball
    assert abs(a - a_ball) > 0.1
    space = SearchSpace(gait, 0.3, 1.6, SearchSettings(), r)
    for k in range(2**space.dim):
        p = space.params(np.array([(k >> i) & 1 for i in range(space.dim)], float))
        assert (p.alpha, p.ball_alpha) == (a, a_ball)
        assert p.phi1 < p.psi1 < math.pi / 2 - a_ball and a - math.pi / 2 < p.varphi1 < 0.0


def test_an_unknown_robot_exits_2_listing_the_known_ones_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["--robot", "atlas", "--out", str(out), "--quick"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("heubr-envelope: error: ")
    assert "'atlas'" in err and ", ".join(NAMED) in err
    assert not out.exists()


def test_the_row_cache_key_names_the_robot():
    from heubr_gait.envelope import FrontierSearch
    from heubr_gait.robots import limits_from_urdf

    limits, version = limits_from_urdf(), code_version()
    keys = {row_key(FrontierSearch(limits, QUICK_SETTINGS, robot_name=n), "C", 2.0, (0.3,), version)
            for n in NAMED}  # fmt: skip
    assert len(keys) == len(NAMED)
    assert row_key(FrontierSearch(limits, QUICK_SETTINGS), "C", 2.0, (0.3,), version) == row_key(
        FrontierSearch(limits, QUICK_SETTINGS, robot_name="heubr1"), "C", 2.0, (0.3,), version
    )


@pytest.mark.slow
def test_talos_envelope_points_rerun_on_talos_are_within_its_urdf_limits(talos_run):
    _, data = talos_run
    assert data["robot"] == "talos" and data["model"]["robot"] == "talos"
    assert data["reference_Tc_s"] == 1.6793
    assert data["search"]["H_range"] == [0.4935, 0.7614]
    source = _source_limits("talos")
    n = 0
    for gait, g in data["gaits"].items():
        for p in g["points"]:
            params = GaitParameters(**p["params"])
            assert 0.4935 <= params.H <= 0.7614
            assert params.alpha == robot("talos").params.alpha
            if not p["feasible"]:
                continue
            result = run_case(Case("p", gait, params), dt=1e-3, friction=0.8, robot=robot("talos"))
            cyc, dyn = result.cycle, result.dynamics
            assert dyn.min_margin_m >= 0.01
            assert dyn.min_margin_m == pytest.approx(p["min_zmp_margin_m"], abs=1e-12)
            assert peak_load(cyc, dyn, lambda name: source.get(name, _limit(robot("talos"), name))) == pytest.approx(
                p["peak_load"], rel=1e-12
            )
            n += 1
    assert n >= 1


@pytest.mark.slow
def test_talos_on_a_dask_worker_gives_the_local_result(talos_run, tmp_path):
    from distributed import LocalCluster

    _, local = talos_run
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        code = main([*TALOS_ARGV, "--out", str(tmp_path), "--no-cache", "--scheduler", cluster.scheduler_address])
    assert code == 0
    dask = json.loads((tmp_path / "envelope.json").read_text())
    for key in ("robot", "limits", "grid", "search", "gaits", "verdict"):
        assert dask[key] == local[key], key


def test_the_sensitivity_of_a_robot_with_real_limits_scales_only_what_we_assumed():
    from heubr_gait.envelope import assumed_limits, default_sensitivity
    from heubr_gait.limits import limit_names

    talos = robot("talos")
    assert assumed_limits(robot("heubr1")) == limit_names()  # every limit of HEUBR_1 is ours
    assert assumed_limits(talos) == (
        "toe_joint position", "toe_joint velocity", "toe_joint effort", "zmp margin", "friction",
    )  # fmt: skip
    assert default_sensitivity(talos, quick=False) == assumed_limits(talos)
    assert set(default_sensitivity(talos, quick=True)) <= set(assumed_limits(talos))
    # HEUBR_1's default is the issue's list (every assumed limit is --sensitivity all)
    assert default_sensitivity(robot("heubr1"), quick=False) == (
        "toe_joint velocity", "toe_joint effort", "ankle_joint position", "zmp margin",
    )  # fmt: skip


def test_the_frontier_search_range_scales_with_the_leg():
    from heubr_gait.envelope import BracketSettings

    k = 0.705
    b = BracketSettings().scaled(k)
    assert b.D_range_m == (round(0.05 * k, 4), round(1.5 * k, 4)) and b.resolution_m == 0.01
    assert b.ladder_m == tuple(round(x * k, 4) for x in (0.05, 0.15))
