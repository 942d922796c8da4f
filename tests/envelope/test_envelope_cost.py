"""The cost-of-transport frontier inside the envelope's sweep: run after each gait's frontier, cached, reported.

A small but real sweep (gait A at one cycle time, the quick efforts): the cost unit searches the speeds up to
the frontier's top speed, its points are confirmed independently at 1 ms against the URDF's numbers, a
rerun reads it from the cache unchanged, a damaged cache record is recomputed, and ``--no-cot`` leaves it out.
"""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from heubr_gait.envelope import QUICK_BRACKET, QUICK_SETTINGS, FrontierPlan, FrontierSearch, RunOptions, run_frontier
from heubr_gait.envelope.cost import QUICK_COST_SETTINGS, SPEED_STEP_MPS
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.reports.envelope import envelope_markdown
from heubr_gait.robots import limits_from_urdf
from support.urdf_limits import within_urdf_limits

COST = dataclasses.replace(QUICK_COST_SETTINGS, population=6, generations=2)


def _sweep(cache, cost=COST):
    plan = FrontierPlan((2.0,), ("A",), cost=cost)
    search = FrontierSearch(limits_from_urdf(), QUICK_SETTINGS, QUICK_BRACKET, "heubr1")
    return run_frontier(plan, search, RunOptions(jobs=1, cache_dir=cache), archive=())


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    cache = tmp_path_factory.mktemp("cache")
    return cache, _sweep(cache)


@pytest.mark.slow
def test_the_cost_frontier_searches_every_0_1_m_s_up_to_the_frontier_top_speed(swept):
    _, env = swept
    top = env.gaits["A"].top_speed()
    record = env.to_dict()["gaits"]["A"]
    speeds = record["cot_search"]["speeds_mps"]
    assert speeds == [round(k * SPEED_STEP_MPS, 10) for k in range(1, math.floor(top.speed_mps / 0.1 + 1e-9) + 1)]
    assert record["cot_frontier"], "no cost point at any speed"
    for p in record["cot_frontier"]:
        assert set(p) >= {"speed_mps", "cot", "D_m", "Tc_s", "peak_knee_torque_nm", "params"}
        assert abs(p["D_m"] - p["speed_mps"] * p["Tc_s"]) < 1e-12 and p["speed_mps"] <= top.speed_mps


@pytest.mark.slow
def test_every_cost_point_of_the_sweep_is_within_every_urdf_limit_at_1_ms(swept):
    _, env = swept
    for p in env.cost["A"].cot_frontier:
        params = p.params if isinstance(p.params, GaitParameters) else GaitParameters(**p.params)
        assert within_urdf_limits("A", params) >= 0.01


@pytest.mark.slow
def test_the_verdict_and_the_report_carry_the_cost_of_transport(swept):
    _, env = swept
    d = env.to_dict()
    cot = d["verdict"]["cot"]
    assert cot["cheapest_at"]["A"] == cot["speeds_mps"] and cot["speeds_mps"]
    text = envelope_markdown(env)
    assert "## Cost of transport" in text and "gait A is the cheapest" in text


@pytest.mark.slow
def test_a_rerun_reads_the_cost_frontier_from_the_cache_and_a_damaged_record_is_recomputed(swept, capsys):
    cache, env = swept
    files = sorted(cache.glob("cost-*.json"))
    assert len(files) == 1
    again = _sweep(cache)
    assert again.to_dict() == env.to_dict()
    files[0].write_text(json.dumps({"entries": [{"cot_frontier": "not a list"}]}))
    repaired = _sweep(cache)
    assert repaired.to_dict() == env.to_dict()
    assert "damaged cache entry" in capsys.readouterr().err


@pytest.mark.slow
def test_without_cost_settings_the_sweep_has_no_cost_frontier_and_says_so(tmp_path):
    env = _sweep(None, cost=None)
    assert "cot_frontier" not in env.to_dict()["gaits"]["A"] and "cot" not in env.to_dict()["verdict"]
    assert "Not searched in this run (--no-cot)" in envelope_markdown(env)


def test_a_plan_refuses_cost_settings_of_another_type():
    with pytest.raises(InvalidParameter, match="CostSettings"):
        FrontierPlan((2.0,), ("A",), cost={"population": 6})
