"""The cost-of-transport frontier (heubr_gait.envelope.cost): its numbers recomputed independently.

One small frontier per module (gaits A and C at 0.3 and 0.4 m/s, gait A at 0.4 m/s and 2.4 m/s, a light
search); every reported point is re-run through ``run_case`` at 1 ms, its work integrated by hand from
``tau`` and ``v`` and its limits checked against the URDF's numbers here, independently of
:mod:`heubr_gait.limits`.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from heubr_gait.analysis.comparison import Case, run_case
from heubr_gait.dynamics.energy import energy
from heubr_gait.envelope.cost import (
    QUICK_COST_SETTINGS,
    CostFrontier,
    CostSettings,
    cost_frontier,
    cot_verdict,
)
from heubr_gait.exceptions import InvalidParameter, TooMuchWork
from heubr_gait.reports.envelope_cost import cost_markdown, write_cost_figure
from heubr_gait.robots.params import JOINT_NAMES
from support.paths import ROOT

SMALL = CostSettings(population=10, generations=4, polish_maxfev=20, n_confirm=2, retry_factor=2, repair_generations=2)
URDF_LIMITS = {"hip": (-1.6, 1.6, 6.0, 150.0), "knee": (0.0, 2.5, 6.0, 150.0), "ankle": (-1.0, 1.0, 6.0, 100.0),
               "toe": (-1.2, 1.2, 6.0, 50.0)}  # fmt: skip
G = 9.81


@pytest.fixture(scope="module")
def frontiers() -> dict[str, CostFrontier]:
    return {g: cost_frontier(g, speeds=[0.3, 0.4], settings=SMALL) for g in "AC"}


@pytest.fixture(scope="module")
def ended() -> CostFrontier:
    return cost_frontier("A", speeds=[0.4, 2.4], settings=SMALL)


def _points(frontiers):
    for g, f in frontiers.items():
        for p in (*f.cot_frontier, *f.knee_frontier):
            yield g, p


def _rerun(gait, p):
    return run_case(Case(f"{gait}_{p.speed_mps}", gait, p.params), dt=1e-3, friction=0.8)


@pytest.mark.slow
def test_the_small_frontier_has_a_point_at_every_speed_asked(frontiers):
    for f in frontiers.values():
        assert [p.speed_mps for p in f.cot_frontier] == [0.3, 0.4]
        assert [p.speed_mps for p in f.knee_frontier] == [0.3, 0.4]
        assert f.end is None


@pytest.mark.slow
def test_the_cot_of_each_point_is_report_json_s_and_the_work_integral_by_hand(frontiers):
    model = __import__("heubr_gait").robot().model
    mass = sum(inertia.mass for inertia in model.inertias)
    assert mass == pytest.approx(pin.computeTotalMass(model), rel=1e-12)
    for gait, p in _points(frontiers):
        result = _rerun(gait, p)
        e = energy(result, result.robot.total_mass)
        assert e["cost_of_transport"] == pytest.approx(p.cot, rel=1e-9)
        assert e["absolute_work_J"] == pytest.approx(p.absolute_work_J, rel=1e-9)
        tau, v = result.dynamics.tau, result.cycle.v
        dt = 1e-3
        work = 0.0
        for i, name in enumerate(JOINT_NAMES):
            if gait in "AB" and "toe" in name:
                continue  # a locked toe does no work on the motion
            work += float(np.sum(np.abs(tau[:, i] * v[:, 3 + i]))) * dt
        assert abs(p.Tc_s / dt - round(p.Tc_s / dt)) < 1e-9  # a whole number of samples
        assert len(result.cycle.t) == round(p.Tc_s / dt)
        assert work == pytest.approx(p.absolute_work_J, rel=1e-9)
        assert work / (mass * G * p.D_m) == pytest.approx(p.cot, rel=1e-9)
        assert 0.01 < p.cot < 5.0


@pytest.mark.slow
def test_every_reported_point_is_within_every_urdf_limit_at_1_ms(frontiers, ended):
    n = 0
    for gait, p in _points({**frontiers, "A2": ended}):
        gait = gait[0]
        assert p.params.dt == 1e-3
        result = _rerun(gait, p)
        cyc, dyn = result.cycle, result.dynamics
        assert dyn.valid.all()
        assert np.min(dyn.margin_m) >= 0.01
        assert np.min(dyn.margin_m) == pytest.approx(p.min_zmp_margin_m, abs=1e-12)
        knee = 0.0
        for i, name in enumerate(JOINT_NAMES):
            lower, upper, vel, eff = URDF_LIMITS[name.split("_")[1]]
            assert lower <= cyc.q[:, 3 + i].min() and cyc.q[:, 3 + i].max() <= upper, name
            if gait in "AB" and "toe" in name:
                continue
            assert np.abs(cyc.v[:, 3 + i]).max() <= vel and np.abs(dyn.tau[:, i]).max() <= eff, name
            if "knee" in name:
                knee = max(knee, float(np.abs(dyn.tau[:, i]).max()))
        assert knee == pytest.approx(p.peak_knee_torque_nm, rel=1e-12)
        n += 1
    assert n >= 9


@pytest.mark.slow
def test_each_optimum_is_at_least_as_good_as_the_other_optimum_in_its_own_metric(frontiers):
    for f in frontiers.values():
        for c, k in zip(f.cot_frontier, f.knee_frontier, strict=True):
            assert c.speed_mps == k.speed_mps
            assert c.cot <= k.cot
            assert k.peak_knee_torque_nm <= c.peak_knee_torque_nm


@pytest.mark.slow
def test_the_step_is_the_speed_times_the_cycle_time_inside_the_search_ranges(frontiers):
    for _, p in _points(frontiers):
        assert abs(p.D_m - p.speed_mps * p.Tc_s) <= 1e-12
        assert (p.params.D, p.params.Tc) == (p.D_m, p.Tc_s)
        assert 0.05 <= p.D_m <= 1.5 and 0.6 <= p.Tc_s <= 3.0


def test_a_speed_with_no_feasible_cycle_ends_the_frontier_and_names_its_binding_limit(ended):
    assert [p.speed_mps for p in ended.cot_frontier] == [0.4]
    assert ended.end is not None and ended.end.speed_mps == 2.4
    assert ended.end.binding and ended.end.cot_point is None
    d = ended.to_dict()
    assert d["cot_end"] == {"speed_mps": 2.4, "binding": ended.end.binding}


def test_a_miss_at_the_slowest_speed_does_not_end_the_frontier_before_its_first_point():
    from heubr_gait import robot

    f = cost_frontier("C", robot("talos"), speeds=[0.1, 0.3], settings=QUICK_COST_SETTINGS)
    first, second = f.results
    assert first.speed_mps == 0.1 and first.cot_point is None and first.binding
    assert second.cot_point is not None and [p.speed_mps for p in f.cot_frontier] == [0.3]
    assert f.end is None and f.robot == "talos"
    assert 0.6 * 0.705**0.5 - 1e-3 <= second.cot_point.Tc_s <= 3.0 * 0.705**0.5 + 1e-3  # the scaled Tc range


@pytest.mark.slow
def test_the_verdict_picks_the_gait_of_least_cot_and_gives_c_against_a_in_percent(frontiers):
    v = cot_verdict(frontiers)
    assert v["speeds_mps"] == [0.3, 0.4]
    for row in v["per_speed"]:
        cots = {g: f.cot_at(row["speed_mps"]) for g, f in frontiers.items()}
        assert row["cheapest"] == min(cots, key=cots.get)
        assert row["C_vs_A_pct"] == pytest.approx(100 * (cots["C"] - cots["A"]) / cots["A"], rel=1e-12)
        assert row["C_vs_B_pct"] is None  # no gait B here
    assert v["C_cheapest_anywhere"] == any(r["cheapest"] == "C" for r in v["per_speed"])
    assert sum(len(s) for s in v["cheapest_at"].values()) == 2


@pytest.mark.slow
def test_the_verdict_has_none_where_a_gait_has_no_point(frontiers, ended):
    v = cot_verdict({"A": ended, "C": frontiers["C"]})
    rows = {r["speed_mps"]: r for r in v["per_speed"]}
    assert rows[0.3]["cot"]["A"] is None and rows[0.3]["cheapest"] == "C" and rows[0.3]["C_vs_A_pct"] is None


@pytest.mark.slow
def test_to_dict_has_the_documented_fields_is_json_and_round_trips(frontiers):
    for f in frontiers.values():
        d = f.to_dict()
        for entry in d["cot_frontier"]:
            assert {"speed_mps", "cot", "D_m", "Tc_s", "peak_knee_torque_nm", "params"} <= set(entry)
            assert entry["params"]["D"] == entry["D_m"]
        back = CostFrontier.from_dict(json.loads(json.dumps(d, allow_nan=False)))
        assert back == f


@pytest.mark.slow
def test_the_repair_pass_keeps_the_walk_s_points_or_better_ones(frontiers):
    walk = cost_frontier("A", speeds=[0.3, 0.4], settings=dataclasses.replace(SMALL, repair_generations=0))
    repaired = frontiers["A"]
    assert SMALL.repair_generations > 0
    assert repaired.cot_frontier[-1] == walk.cot_frontier[-1]  # the fastest speed is not repaired
    for a, b in zip(repaired.cot_frontier, walk.cot_frontier, strict=True):
        assert a.cot <= b.cot
    for a, b in zip(repaired.knee_frontier, walk.knee_frontier, strict=True):
        assert a.peak_knee_torque_nm <= b.peak_knee_torque_nm
    assert repaired.evaluations > walk.evaluations


def test_the_search_is_deterministic():
    a = cost_frontier("B", speeds=[0.3], settings=SMALL)
    b = cost_frontier("B", speeds=[0.3], settings=SMALL)
    assert a.to_dict() == b.to_dict()


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"speeds": [-0.2]}, InvalidParameter, "speeds = -0.2"),
        ({"speeds": [0.3, 2.6]}, InvalidParameter, "2.5] m/s"),
        ({"top_speed_mps": 9.0}, InvalidParameter, "top_speed_mps = 9.0"),
        ({"speeds": [float("nan")]}, InvalidParameter, "speeds = nan"),
        ({"speeds": []}, InvalidParameter, "at least one speed"),
        ({"speeds": [0.02 * k for k in range(1, 102)]}, TooMuchWork, "at most 100 speeds"),
        ({"gait": "D"}, InvalidParameter, "gait = 'D'"),
        ({"warm": ["C_D0.5"]}, InvalidParameter, "warm[0] = 'C_D0.5'"),
        ({"settings": CostSettings(population=200, generations=200)}, TooMuchWork, "at most 2000000"),
    ],
)
def test_bad_input_is_one_line_naming_the_value_and_the_bound(kwargs, error, words):
    kwargs = {"gait": "A", "settings": SMALL, **kwargs}
    with pytest.raises(error) as e:
        cost_frontier(**kwargs)
    assert words in str(e.value) and "\n" not in str(e.value)


@pytest.mark.slow
def test_the_markdown_and_the_figure_report_every_speed(frontiers, tmp_path):
    md = cost_markdown(frontiers)
    v = cot_verdict(frontiers)
    for row in v["per_speed"]:
        assert f"| {row['speed_mps']:g} | {row['cot']['A']:.3f} | {row['cot']['C']:.3f} | {row['cheapest']} |" in md
    if not v["C_cheapest_anywhere"]:
        assert "Gait C (driven toe) is not the cheapest at any speed." in md
    assert "17.5 %" in md
    png = write_cost_figure(frontiers, tmp_path / "cot.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_the_script_prints_the_table_and_writes_its_reports(tmp_path):
    out = tmp_path / "cot"
    cmd = [sys.executable, str(ROOT / "scripts" / "cost_frontier.py"), "--quick", "--gaits", "A", "--speeds", "0.3",
           "--out", str(out), "--quiet"]  # fmt: skip
    run = subprocess.run(cmd, capture_output=True, text=True, env={"PYTHONPATH": str(ROOT / "src"), "PATH": ""})
    assert run.returncode == 0, run.stderr
    assert "0.3" in run.stdout and "cheapest" in run.stdout
    data = json.loads((out / "cot.json").read_text())
    assert data["gaits"]["A"]["cot_frontier"][0]["speed_mps"] == 0.3
    assert (out / "cot.png").exists() and (out / "cot.md").exists()
    bad = subprocess.run([*cmd[:2], "--speeds", "-1"], capture_output=True, text=True,
                         env={"PYTHONPATH": str(ROOT / "src"), "PATH": ""})  # fmt: skip
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "speeds = -1.0" in bad.stderr
