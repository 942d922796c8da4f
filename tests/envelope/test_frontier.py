"""The frontier with D a decision variable: the maximiser, the archive, the restarts, the gap rule.

The archived points are checked at 1 ms against the URDF's numbers written out here, independently of
:mod:`heubr_gait.limits`; the frontier runs are small (two cycle times, the quick effort) but real.
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from heubr_gait.envelope import QUICK_BRACKET, FrontierEntry, FrontierSearch, PointResult, SearchSettings
from heubr_gait.envelope.archive import ArchiveError, archive_text, load_archive, parse_archive
from heubr_gait.envelope.continuation import _gap_rule, _Walk, gait_frontier, point_starts
from heubr_gait.envelope.frontier import search_and_certify
from heubr_gait.envelope.maximise import OptimumSettings, StepProblem, maximise_step
from heubr_gait.gaits import PRESETS
from heubr_gait.robots import limits_from_urdf
from support.paths import ROOT
from support.urdf_limits import within_urdf_limits

SEEDED = {("A", 0.645): 0.64, ("B", 1.0): 0.5, ("C", 1.0): 0.5}


def test_the_archive_round_trips_and_every_archived_point_is_within_every_urdf_limit_at_1_ms():
    points = load_archive()
    assert parse_archive(archive_text(points)) == points
    seeded = {(p.gait, p.Tc_s): p.D_m for p in points if p.robot == "heubr1"}
    for key, D in SEEDED.items():
        assert seeded[key] >= D
    for p in points:
        assert (p.params.D, p.params.Tc) == (p.D_m, p.Tc_s)
        within_urdf_limits(p.gait, p.params)


@pytest.mark.slow
def test_the_archive_script_confirms_every_point_in_check_mode():
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "update_frontier_archive.py"), "--check"],
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 infeasible, 0 of the run missing" in proc.stdout


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (lambda r: r.pop("robot"), "must have exactly the keys"),
        (lambda r: r.__setitem__("D_m", r["D_m"] + 0.1), "D_m and Tc_s must equal"),
        (lambda r: r.__setitem__("gait", "Z"), "gait in"),
        (lambda r: r["params"].__setitem__("H", -1.0), "not valid gait parameters"),
    ],
)
def test_a_bad_archive_record_is_refused_naming_it(edit, needle):
    records = json.loads(archive_text(load_archive()))
    edit(records[0])
    with pytest.raises(ArchiveError) as err:
        parse_archive(json.dumps(records), "x.json")
    assert needle in str(err.value) and "record 0" in str(err.value) and "\n" not in str(err.value)


def test_the_maximiser_lengthens_a_holding_start_and_every_candidate_it_keeps_holds():
    search = FrontierSearch(limits_from_urdf(), SearchSettings())
    problem = StepProblem("A", (0.05, 1.5), (2.0, 2.0), search.limits, search.settings, search.robot)
    gait, preset = PRESETS["A_D0.3"]  # the paper's case: 0.3 m at Tc = 2 s
    start = problem.space(0.3, 2.0).point(preset)
    assert problem.evaluate(problem.vector(0.3, 2.0, start)[None, :])[0].holds
    hold = maximise_step(problem, [(0.3, 2.0, tuple(start))], OptimumSettings(16, 10, polish=1), seed=3)
    assert hold[0].D > 0.45 and all(c.holds for c in hold)
    assert [c.D for c in hold] == sorted((c.D for c in hold), reverse=True)
    again = problem.evaluate(np.array([c.x for c in hold[:3]]))
    assert all(c.evaluation.check.feasible for c in again)


def _entry(tc: float, d: float, binding: str) -> FrontierEntry:
    p = PointResult("C", d, tc, True, None, math.nan, None, u=(0.5,) * 11)
    return FrontierEntry("C", tc, d, binding, False, p, None, (p,))


def test_the_gap_rule_searches_the_shorter_entry_again_from_both_neighbours_and_notes_a_remaining_gap():
    search = FrontierSearch(limits_from_urdf(), SearchSettings(), QUICK_BRACKET)
    walk = _Walk(search, "C", 0.5, ())
    walk.entries = {0.8: _entry(0.8, 0.55, "zmp margin"), 1.0: _entry(1.0, 0.30, "zmp margin"),
                    1.25: _entry(1.25, 0.62, "zmp margin"), 1.5: _entry(1.5, 0.20, "friction")}  # fmt: skip
    calls = []

    def again(tc, seeds, stage, full=False):
        calls.append((tc, tuple(walk.neighbours(tc)), stage, full))
        walk.entries[tc] = _entry(tc, 0.52, "zmp margin")  # closes the 0.8-1.0 gap, 1.0-1.25 stays within 30 %
        return 0.22

    walk.again = again  # type: ignore[method-assign]
    _gap_rule(walk, 0.3, seed=1)
    # 0.30 m at 1 s is more than 30 % below both neighbours under the same limit: searched again once, from both
    assert calls == [(1.0, (0.8, 1.25), "gap", True)]
    assert walk.entries[1.0].max_D_m == 0.52 and walk.entries[1.0].gap == ""
    # 1.25 -> 1.5 s: different binding limits, not searched again, the gap is noted with the limit on each side
    note = walk.entries[1.5].gap
    assert "0.62 m at Tc 1.25 s (zmp margin) vs 0.20 m at Tc 1.5 s (friction)" in note and "searched again" not in note


@pytest.mark.slow
def test_the_frontier_reaches_every_archived_point_within_its_cycle_times():
    search = FrontierSearch(limits_from_urdf(), SearchSettings(), dataclasses.replace(QUICK_BRACKET, top_speed=False))
    archive = load_archive()
    entries = gait_frontier(search, "A", (0.6, 0.8), 2.0, archive=archive)
    at = {e.Tc: e for e in entries}
    assert set(at) == {0.6, 0.645, 0.679, 0.8} and at[0.645].origin == "archive"  # archived Tcs are entries
    assert at[0.645].max_D_m >= 0.64 - 0.01
    entries = gait_frontier(search, "C", (1.0,), 2.0, archive=archive)
    assert entries[0].max_D_m >= 0.5 - 0.01
    for e in (at[0.645], entries[0]):
        assert within_urdf_limits(e.gait, e.point.params) >= 0.01
        assert e.beyond.D == pytest.approx(e.max_D_m + 0.01) and not e.beyond.feasible


@pytest.mark.slow
def test_an_independent_restart_with_another_seed_does_not_beat_any_entry_by_more_than_2_cm():
    bracket = dataclasses.replace(QUICK_BRACKET, top_speed=False, restarts=1)
    search = FrontierSearch(limits_from_urdf(), SearchSettings(), bracket)
    entries = gait_frontier(search, "A", (1.5, 2.0), 2.0, archive=())
    for e in entries:
        assert e.restarts["seeds"] == [bracket.seed, bracket.seed + 1] and len(e.restarts["max_D_m"]) == 2
        assert e.max_D_m >= max(d for d in e.restarts["max_D_m"] if d is not None) - 1e-9
        others = [n for n in entries if n is not e]
        starts = [s for n in others for s in point_starts(n, e.Tc)]
        fresh = search_and_certify(search, "A", e.Tc, starts, [77], stage="test")
        assert fresh.max_D_m is not None and fresh.max_D_m <= e.max_D_m + 0.02, (e.Tc, fresh.max_D_m, e.max_D_m)


@pytest.mark.slow
def test_the_archive_script_adds_a_runs_confirmed_points_once_and_checks_them(tmp_path):
    from heubr_gait.robots import limits_from_urdf as urdf

    point = next(p for p in load_archive() if p.gait == "C")
    run = tmp_path / "run"
    run.mkdir()
    entry = {"Tc": point.Tc_s, "max_D_m": point.D_m, "params": dataclasses.asdict(point.params)}
    none = {"Tc": 0.6, "max_D_m": None, "params": None}
    (run / "envelope.json").write_text(json.dumps({"robot": "heubr1", "limits": urdf().to_dict(),
                                                   "gaits": {"C": {"frontier": [none, entry]}}}))  # fmt: skip
    archive = tmp_path / "archive.json"
    archive.write_text("[]\n")
    script = [sys.executable, str(ROOT / "scripts" / "update_frontier_archive.py"), "--archive", str(archive)]

    def run_script(*argv):
        return subprocess.run([*script, *argv], capture_output=True, text=True, timeout=300)

    assert run_script("--from", str(run), "--check").returncode == 1  # the run's point is not archived yet
    added = run_script("--from", str(run))
    assert added.returncode == 0 and "added 1 points" in added.stdout
    assert load_archive(archive) == (point,)
    assert "added 0 points" in run_script("--from", str(run)).stdout  # as long as an archived one: skipped
    checked = run_script("--from", str(run), "--check")
    assert checked.returncode == 0 and "1 archived points, 0 infeasible, 0 of the run missing" in checked.stdout
    strict = json.loads((run / "envelope.json").read_text())
    strict["limits"]["min_zmp_margin_m"] = 0.02
    (run / "envelope.json").write_text(json.dumps(strict))
    refused = run_script("--from", str(run))
    assert refused.returncode == 2 and "not the URDF defaults" in refused.stderr


def test_an_entry_is_uncertain_when_a_seed_confirmed_a_step_more_than_1_cm_shorter_or_none():
    from heubr_gait.envelope import GaitFrontier

    def entry(tc, d, seeds):
        return dataclasses.replace(_entry(tc, d, "zmp margin"), restarts={"seeds": [1, 2, 3], "max_D_m": seeds})

    sure = entry(1.0, 0.52, [0.52, 0.51, 0.52])
    spread = entry(1.25, 0.6, [0.53, 0.6, 0.58])
    missed = entry(1.5, 0.7, [0.7, None, 0.7])
    assert sure.restart_spread_m() == pytest.approx(0.01) and spread.restart_spread_m() == pytest.approx(0.07)
    assert missed.restart_spread_m() == 0.0 and missed.missed_seeds() == 1
    f = GaitFrontier("C", (sure, spread, missed))
    assert f.uncertain(0.01) == [{"Tc": 1.25, "spread_m": pytest.approx(0.07), "missed_seeds": 0},
                                 {"Tc": 1.5, "spread_m": 0.0, "missed_seeds": 1}]  # fmt: skip
    assert _entry(2.0, 0.5, "zmp margin").restart_spread_m() is None  # no restarts: not measured


@pytest.mark.slow
@pytest.mark.parametrize(
    "point",
    [
        p
        for p in load_archive()
        if all(q.D_m <= p.D_m for q in load_archive() if (q.robot, q.gait, q.Tc_s) == (p.robot, p.gait, p.Tc_s))
    ],
    ids=lambda p: f"{p.robot}-{p.gait}-{p.D_m:g}m-{p.Tc_s:g}s",
)
def test_the_frontier_at_an_archived_points_cycle_time_reaches_it_to_1_cm(point):
    search = FrontierSearch(limits_from_urdf(), SearchSettings(), dataclasses.replace(QUICK_BRACKET, top_speed=False))
    entries = gait_frontier(search, point.gait, (point.Tc_s,), point.Tc_s, archive=load_archive())
    (entry,) = [e for e in entries if abs(e.Tc - point.Tc_s) < 1e-9]
    assert entry.max_D_m is not None and entry.max_D_m >= point.D_m - 0.01, (entry.max_D_m, point.D_m)
    assert within_urdf_limits(point.gait, entry.point.params) >= 0.01


@pytest.mark.slow
def test_the_archive_script_adds_each_gaits_fastest_cost_point_once(tmp_path):
    fast = next(p for p in load_archive() if p.gait == "B")
    slow = PRESETS["B_D0.5"][1]  # 0.25 m/s, slower than the archived 0.7 m/s
    record = {"gaits": {"B": {"cot_frontier": [
        {"speed_mps": slow.D / slow.Tc, "params": dataclasses.asdict(slow)},
        {"speed_mps": fast.D_m / fast.Tc_s, "params": dataclasses.asdict(fast.params)},
    ]}}}  # fmt: skip
    cot = tmp_path / "cot.json"
    cot.write_text(json.dumps(record))
    archive = tmp_path / "archive.json"
    archive.write_text("[]\n")
    script = [sys.executable, str(ROOT / "scripts" / "update_frontier_archive.py"), "--archive", str(archive)]
    added = subprocess.run([*script, "--from-cost", str(cot)], capture_output=True, text=True, timeout=300)
    assert added.returncode == 0 and "added 1 points" in added.stdout, added.stderr
    (kept,) = load_archive(archive)
    assert (kept.gait, kept.D_m, kept.Tc_s) == ("B", fast.D_m, fast.Tc_s)
    again = subprocess.run([*script, "--from-cost", str(cot)], capture_output=True, text=True, timeout=300)
    assert "added 0 points" in again.stdout


@pytest.mark.slow
@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--from-cost", "{dir}/list.json"], "is not a JSON object"),
        (["--from-cost", "{dir}/missing.json"], "file not found"),
        (["--from-cost", "{dir}/cot.json", "--robot", "asimo"], "asimo"),
    ],
)
def test_a_bad_cost_run_or_robot_is_refused_in_one_line_and_the_archive_is_unchanged(tmp_path, argv, needle):
    (tmp_path / "list.json").write_text("[1, 2]")
    (tmp_path / "cot.json").write_text(json.dumps({"gaits": {}}))
    archive = tmp_path / "archive.json"
    archive.write_text("[]\n")
    script = [sys.executable, str(ROOT / "scripts" / "update_frontier_archive.py"), "--archive", str(archive)]
    args = [a.format(dir=tmp_path) for a in argv]
    done = subprocess.run([*script, *args], capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and needle in done.stderr, done.stderr
    assert archive.read_text() == "[]\n"
