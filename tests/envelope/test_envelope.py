"""The step and speed frontier (issue 15): limits, the search box, the frontier, sensitivity, CLI, cache, Dask.

One reduced ``--quick`` frontier runs once per module (gaits A and C, Tc 1.25 and 2 s, the toe's
effort and the ZMP margin scaled by 1.5); every frontier point it reports is re-run through
``run_case`` (the code path of compare_gaits) at 1 ms and checked against the URDF's numbers
here, independently of :mod:`heubr_gait.limits`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import subprocess
import sys
import time

import numpy as np
import pytest

from heubr_gait.analysis.comparison import Case, run_case
from heubr_gait.cli.envelope import main
from heubr_gait.envelope import (
    FREE_PARAMETERS,
    QUICK_SETTINGS,
    FrontierEntry,
    Grid,
    PointResult,
    SearchSettings,
    SearchSpace,
    tightened,
)
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.limits import LimitFileError, check_limits, is_tighter, limit_names, scaled_limits
from heubr_gait.robots import limits_from_urdf, load_limits
from heubr_gait.robots.params import HEUBR1, JOINT_NAMES
from support.paths import ROOT
from support.urdf_limits import URDF_LIMITS, peak_load

BINDING = re.compile(
    r"^(reach|ground clearance|zmp margin|friction|search bound|"
    r"(left|right)_(hip|knee|ankle|toe)_joint (position|velocity|effort))$"
)


# ---------------------------------------------------------------- limits
def test_limits_read_from_the_urdf_are_the_documented_numbers():
    limits = limits_from_urdf()
    for name in JOINT_NAMES:
        lim = limits.joints[name]
        kind = name.split("_")[1]
        assert (lim.lower_rad, lim.upper_rad, lim.velocity_radps, lim.effort_nm) == URDF_LIMITS[kind]
        assert lim == HEUBR1.joint_limits[name]
    assert limits.min_zmp_margin_m == 0.01
    assert limits.friction == 0.8


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_a_limit_file_overrides_one_joint_and_the_margin(tmp_path, suffix):
    path = tmp_path / f"limits{suffix}"
    if suffix == ".toml":
        path.write_text("min_zmp_margin_m = 0.02\nfriction = 0.6\n[joints.right_knee_joint]\neffort = 120.0\n")
    else:
        path.write_text(json.dumps({"min_zmp_margin_m": 0.02, "friction": 0.6,
                                    "joints": {"right_knee_joint": {"effort": 120.0}}}))  # fmt: skip
    limits = load_limits(path)
    assert limits.joints["right_knee_joint"].effort_nm == 120.0
    assert limits.joints["left_knee_joint"].effort_nm == 150.0
    assert limits.joints["right_knee_joint"].upper_rad == 2.5
    assert (limits.min_zmp_margin_m, limits.friction) == (0.02, 0.6)
    assert limits.fingerprint() != limits_from_urdf().fingerprint()


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[joints.left_elbow_joint]\neffort = 1.0\n", "unknown joint 'left_elbow_joint'; valid joints are"),
        ("[joints.left_knee_joint]\ntorque = 1.0\n", "unknown key 'torque'"),
        ("[joints.left_knee_joint]\nlower = 3.0\n", "lower_rad"),
        ("[joints.left_knee_joint]\neffort = -5.0\n", "effort_nm"),
        ("margin = 0.1\n", "unknown key 'margin'"),
        ("min_zmp_margin_m = 'x'\n", "must be a finite number"),
        ("this is not toml", "not valid TOML"),
    ],
)
def test_a_bad_limit_file_is_refused_naming_the_problem(tmp_path, text, needle):
    path = tmp_path / "limits.toml"
    path.write_text(text)
    with pytest.raises(LimitFileError, match=re.escape(needle)):
        load_limits(path)


def test_check_limits_ignores_a_locked_toe_torque_and_names_the_worst_limit():
    limits = limits_from_urdf()
    n = 5
    q, v, tau = np.zeros((n, 11)), np.zeros((n, 11)), np.zeros((n, 8))
    q[:, 3 + JOINT_NAMES.index("left_knee_joint")] = 1.25  # mid range: position usage 0
    q[:, 3 + JOINT_NAMES.index("right_knee_joint")] = 0.5
    tau[:, JOINT_NAMES.index("left_toe_joint")] = 500.0  # a reaction, ten times the effort limit
    tau[2, JOINT_NAMES.index("right_hip_joint")] = -120.0
    v[1, 3 + JOINT_NAMES.index("left_ankle_joint")] = 3.0
    margin, valid = np.full(n, 0.05), np.ones(n, bool)
    locked = ("left_toe_joint", "right_toe_joint")
    check = check_limits(q, v, tau, margin, valid, locked, limits)
    assert check.feasible and check.binding is None
    assert check.peak_load == pytest.approx(120.0 / 150.0)
    assert "left_toe_joint effort" not in check.usage
    assert check.usage["right_knee_joint position"] == pytest.approx(0.75 / 1.25)
    assert check.usage["left_ankle_joint velocity"] == pytest.approx(0.5)
    # the same toe torque on a driven toe (gait C) binds
    driven = check_limits(q, v, tau, margin, valid, (), limits)
    assert driven.binding == "left_toe_joint effort"
    assert driven.usage["left_toe_joint effort"] == pytest.approx(10.0)
    # 4 mm of margin where 10 mm are asked: the margin binds
    thin = check_limits(q, v, tau, np.full(n, 0.004), valid, locked, limits)
    assert thin.binding == "zmp margin" and thin.usage["zmp margin"] == pytest.approx(1.6)


# ---------------------------------------------------------------- scaled limits
def test_a_scaled_limit_changes_both_joints_of_its_kind_and_nothing_else():
    base = limits_from_urdf()
    for name in limit_names():
        for scale in (0.5, 1.5):
            s = scaled_limits(base, name, scale)
            if name == "zmp margin":
                assert s.min_zmp_margin_m == pytest.approx(0.01 * scale) and s.joints == base.joints
                continue
            if name == "friction":
                assert s.friction == pytest.approx(0.8 * scale) and s.joints == base.joints
                continue
            kind, quantity = name.split(" ")
            for j in JOINT_NAMES:
                a, b = base.joints[j], s.joints[j]
                if not j.endswith(kind):
                    assert a == b
                elif quantity == "position":
                    mid, half = (a.upper_rad + a.lower_rad) / 2, (a.upper_rad - a.lower_rad) / 2
                    assert (b.lower_rad, b.upper_rad) == pytest.approx((mid - scale * half, mid + scale * half))
                elif quantity == "velocity":
                    assert b.velocity_radps == pytest.approx(a.velocity_radps * scale)
                else:
                    assert b.effort_nm == pytest.approx(a.effort_nm * scale)
    assert is_tighter("toe_joint effort", 0.5) and not is_tighter("toe_joint effort", 1.5)
    assert is_tighter("zmp margin", 1.5) and not is_tighter("zmp margin", 0.5)
    for bad in (-0.5, 0.0, math.inf):
        with pytest.raises(InvalidParameter, match="finite number > 0"):
            scaled_limits(base, "toe_joint effort", bad)
    with pytest.raises(InvalidParameter, match="must be one of"):
        scaled_limits(base, "elbow_joint effort", 0.5)


# ---------------------------------------------------------------- the search space
@pytest.mark.parametrize("gait", ["A", "B", "C"])
def test_every_corner_of_the_search_box_satisfies_the_papers_restrictions_and_event_order(gait):
    space = SearchSpace(gait, 0.6, 1.5, SearchSettings())
    assert space.names == FREE_PARAMETERS[gait]
    if gait in "BC":
        assert {"Th", "heel_off_fraction"} <= set(space.names)
        assert ("foot_flat_fraction" in space.names) == (gait == "B")  # C: the planner needs 1 (paper order)
    rng = np.random.default_rng(0)
    dims = range(space.dim)
    corners = [np.array([(k >> i) & 1 for i in dims], float) for k in range(0, 2**space.dim, 7 if space.dim > 8 else 1)]
    for u in corners + list(rng.random((50, space.dim))):
        p = space.params(u)  # GaitParameters validates the restrictions and the event order
        assert abs(p.x_h1) <= 0.3 and abs(p.x_h3) <= 0.3
        assert p.phi1 < p.psi1 < math.pi / 2 - p.alpha and -math.pi < p.gamma < -math.pi / 2
        assert (p.D, p.Tc) == (0.6, 1.5)
        if gait in "BC":
            assert p.event_order == "paper"
            assert 0.0 <= p.heel_off_fraction < p.foot_flat_fraction <= 1.0  # heel off before the foot is flat
            assert 0.0 < p.t_foot_flat <= p.th < p.Td  # the front foot flat no later than Th
            if gait == "C":
                assert p.foot_flat_fraction == 1.0
        back = space.point(p)
        if "phi1" in space.names and u[space.names.index("psi1")] == 0.0:  # phi1's interval is empty there
            back[space.names.index("phi1")] = u[space.names.index("phi1")]
        np.testing.assert_allclose(back, u, atol=1e-9)


def test_tightened_limits_shrink_ranges_about_their_middle():
    t = tightened(limits_from_urdf(), 0.1, 0.005)
    knee = t.joints["left_knee_joint"]
    assert (knee.lower_rad, knee.upper_rad) == pytest.approx((0.125, 2.375))
    assert knee.effort_nm == pytest.approx(135.0) and knee.velocity_radps == pytest.approx(5.4)
    assert t.min_zmp_margin_m == pytest.approx(0.015)


@pytest.mark.parametrize(
    ("kwargs", "field"), [({"D": ()}, "D"), ({"Tc": (2.0, -1.0)}, "Tc"), ({"Tc": (2.0, 2.0)}, "Tc")]
)
def test_a_bad_grid_is_refused(kwargs, field):
    args = {"D": (0.5,), "Tc": (2.0,), **kwargs}
    with pytest.raises(InvalidParameter) as err:
        Grid(**args)
    assert err.value.field == field


def _point(D: float, feasible: bool) -> PointResult:
    return PointResult("C", D, 1.0, feasible, None, math.nan, None if feasible else "zmp margin")


def test_a_feasible_step_with_an_infeasible_shorter_one_is_reported_as_a_search_failure():
    searches = tuple(dataclasses.replace(p, evaluations=10) for p in (_point(0.5, True), _point(0.3, False),
                                                                       _point(0.51, False)))  # fmt: skip
    e = FrontierEntry("C", 1.0, 0.5, "zmp margin", False, searches[0], searches[2], searches)
    assert e.monotonicity_failures() == [{"infeasible_D_m": 0.3, "feasible_D_m": 0.5}]
    # one candidate's failed 1 ms confirmation (no search of its own) says nothing about its step
    confirmation = dataclasses.replace(_point(0.3, False), confirmations=1)
    runs = (searches[0], confirmation, searches[2])
    assert FrontierEntry("C", 1.0, 0.5, "zmp margin", False, runs[0], runs[2], runs).monotonicity_failures() == []
    clean = FrontierEntry("C", 1.0, 0.5, "zmp margin", False, searches[0], searches[2], (searches[0], searches[2]))
    assert clean.monotonicity_failures() == []
    assert FrontierEntry.from_dict("C", e.to_dict()) == e


def test_a_later_search_replaces_an_entry_only_by_a_longer_step_and_keeps_both_histories():
    from heubr_gait.envelope.continuation import merged

    def entry(d, stage, evaluations):
        point = dataclasses.replace(_point(d, True), evaluations=evaluations)
        return FrontierEntry(
            "C",
            1.0,
            d,
            "zmp margin",
            False,
            point,
            _point(d + 0.01, False),
            (point,),
            history=({"stage": stage, "seeds": [1], "max_D_m": d},),
            n_evaluations=100,
            restarts={"seeds": [1, 2], "max_D_m": [0.2, 0.3]} if stage == "first pass" else {},
        )

    first = entry(0.3, "first pass", 10)
    longer = merged(first, entry(0.6, "sweep 1", 20))
    assert longer.max_D_m == 0.6 and longer.point.evaluations == 20
    assert [h["stage"] for h in longer.history] == ["first pass", "sweep 1"]
    assert longer.restarts == first.restarts  # the first pass's seeds stay
    assert longer.evaluations == 100 + 100 + 10 + 20  # both searches and the dropped entry's point search
    assert longer.restart_spread_m() == pytest.approx(0.4)
    kept = merged(first, entry(0.25, "sweep 1", 20))
    assert kept.max_D_m == 0.3 and kept.point is first.point and len(kept.history) == 2
    assert FrontierEntry.from_dict("C", longer.to_dict()) == longer


def _fake_search(calls, longest):
    """A point search that finds every step up to ``longest`` [m] feasible, recording D."""

    def search(gait, D, Tc, limits, settings, warm=(), robot=None):
        calls.append(D)
        ok = D <= longest + 1e-9
        return PointResult(gait, D, Tc, ok, None, math.nan, None if ok else "zmp margin", u=(0.5,) * 5)

    return search


def test_the_entry_climbs_while_the_step_1_cm_longer_holds_and_stops_at_the_first_that_does_not(monkeypatch):
    from heubr_gait.envelope import FrontierSearch
    from heubr_gait.envelope.entry import certify

    calls = []
    monkeypatch.setattr("heubr_gait.envelope.entry.search_feasible", _fake_search(calls, 0.63))
    search = FrontierSearch(limits_from_urdf(), QUICK_SETTINGS)
    start = PointResult("A", 0.6, 2.0, True, None, math.nan, None, u=(0.5,) * 5)
    c = certify(search, "A", 2.0, start, ())
    assert calls == pytest.approx([0.61, 0.62, 0.63, 0.64])
    assert (c.max_D_m, c.beyond.D, c.binding, c.at_search_bound) == (0.63, 0.64, "zmp margin", False)
    assert [p.D for p in c.runs] == pytest.approx([0.61, 0.62, 0.63, 0.64])


def test_a_known_infeasible_step_caps_the_climb_and_is_not_searched_again(monkeypatch):
    from heubr_gait.envelope import FrontierSearch
    from heubr_gait.envelope.entry import certify

    calls = []
    monkeypatch.setattr("heubr_gait.envelope.entry.search_feasible", _fake_search(calls, 1.0))
    cap = PointResult("A", 0.6, 2.0, False, None, math.nan, "right_ankle_joint position")
    search = FrontierSearch(limits_from_urdf(), QUICK_SETTINGS)
    start = PointResult("A", 0.57, 2.0, True, None, math.nan, None, u=(0.5,) * 5)
    c = certify(search, "A", 2.0, start, (), known_beyond=cap)
    assert calls == pytest.approx([0.58, 0.59])
    assert c.max_D_m == 0.59 and c.beyond is cap and c.binding == "right_ankle_joint position"


# ---------------------------------------------------------------- the CLI: bad input
@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--Tc", ""], "Tc = [] is out of bounds: the frontier needs at least one cycle time"),
        (["--Tc", "2,-1"], "--Tc = -1.0 is out of bounds"),
        (["--Tc", "0.5:3:0.05", "--sensitivity-all-tc"], "> 2000000"),
        (["--scales=-0.5,1.5"], "--scales = -0.5 is out of bounds: every scale must be a finite number > 0"),
        (["--sensitivity", "elbow_joint effort"], "must be among"),
        (["--D", ""], "D = [] is out of bounds: the grid needs at least one D value"),
        (["--limits", "LIMITS"], "unknown joint 'left_elbow_joint'; valid joints are ['left_hip_joint'"),
    ],
)
def test_bad_input_gives_one_line_and_no_envelope_json(tmp_path, capsys, argv, needle):
    limits = tmp_path / "bad.toml"
    limits.write_text("[joints.left_elbow_joint]\neffort = 10.0\n")
    out = tmp_path / "out"
    argv = [str(limits) if a == "LIMITS" else a for a in argv]
    code = main([*argv, "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("heubr-envelope: error: ")
    assert needle in err
    assert not (out / "envelope.json").exists()


def test_a_resolution_out_of_range_exits_2_with_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--resolution", "0.0001", "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and len(err.strip().splitlines()) == 1 and "--resolution" in err
    assert not (tmp_path / "out" / "envelope.json").exists()


@pytest.mark.slow
def test_an_unreachable_scheduler_gives_one_line_and_no_envelope_json(tmp_path, capsys):
    code = main(["--Tc", "2", "--gaits", "A", "--out", str(tmp_path), "--quiet", "--no-cache", "--quick",
                 "--scheduler", "tcp://127.0.0.1:1"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 3 and len(err.strip().splitlines()) == 1 and "cannot connect" in err
    assert not (tmp_path / "envelope.json").exists()


# ---------------------------------------------------------------- a reduced quick frontier (what CI runs)
QUICK_ARGV = ["--quick", "--Tc", "1.25,2", "--gaits", "A,C", "--jobs", "2",
              "--sensitivity", "toe_joint effort,zmp margin", "--scales", "1.5"]  # fmt: skip


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("quick")
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "envelope.py"), *QUICK_ARGV, "--out", str(out)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    wall = time.perf_counter() - start
    assert proc.returncode == 0, proc.stderr
    return out, json.loads((out / "envelope.json").read_text()), wall, proc.stderr


@pytest.mark.slow
def test_the_quick_frontier_writes_its_outputs_with_progress_lines(quick):
    # its wall time is measured, not asserted (a timed test flakes on a shared machine; docs/envelope.md)
    out, data, _wall, stderr = quick
    assert "envelope: frontier A" in stderr and "envelope: sensitivity C" in stderr and "done in" in stderr
    assert (out / "envelope.md").is_file() and (out / "envelope.png").stat().st_size > 10_000
    assert data["frontier_Tc"] == [1.25, 2.0] and set(data["gaits"]) == {"A", "C"}
    assert data["limits"]["joints"]["right_ankle_joint"] == {"lower": -1.0, "upper": 1.0, "velocity": 6.0,
                                                             "effort": 100.0}  # fmt: skip


@pytest.mark.slow
def test_the_frontier_has_the_documented_shape_and_its_summary_follows_from_it(quick):
    _, data, _, _ = quick
    for g in data["gaits"].values():
        fr = g["frontier"]
        assert {1.25, 2.0} <= {e["Tc"] for e in fr}
        for e in fr:
            assert {"Tc", "max_D_m", "speed_mps", "binding", "at_search_bound", "params", "peak_load"} <= set(e)
            assert e["binding"] is not None and BINDING.match(e["binding"]), e["binding"]
            assert e["at_search_bound"] == (e["binding"] == "search bound")
            if e["max_D_m"] is not None:
                assert e["speed_mps"] == pytest.approx(e["max_D_m"] / e["Tc"])
        ok = [e for e in fr if e["max_D_m"] is not None]
        assert g["max_D_m"] == (max(e["max_D_m"] for e in ok) if ok else None)
        assert g["max_D_at_Tc2_m"] == next(e["max_D_m"] for e in fr if e["Tc"] == 2.0)
        assert g["max_speed_mps"] == (max(e["speed_mps"] for e in ok) if ok else None)
        if ok:
            assert g["max_speed_at"]["D"] / g["max_speed_at"]["Tc"] == pytest.approx(g["max_speed_mps"])
    # the paper's case, 0.5 m at Tc = 2 s, is inside every gait's frontier
    for gait in "AC":
        assert data["gaits"][gait]["max_D_at_Tc2_m"] >= 0.5


@pytest.mark.slow
def test_every_frontier_point_rerun_through_run_case_at_1_ms_is_within_every_urdf_limit(quick):
    _, data, _, _ = quick
    n_checked = 0
    for gait, g in data["gaits"].items():
        for e in g["frontier"]:
            if e["max_D_m"] is None:
                continue
            params = GaitParameters(**e["params"])
            assert (params.D, params.Tc, params.dt) == (e["max_D_m"], e["Tc"], 1e-3)
            if gait in "BC":
                assert params.event_order == "paper"
            result = run_case(Case(f"{gait}_{e['max_D_m']}_{e['Tc']}", gait, params), dt=1e-3, friction=0.8)
            cyc, dyn = result.cycle, result.dynamics
            assert dyn.stable and dyn.valid.all()
            assert dyn.min_margin_m >= 0.01
            assert dyn.min_margin_m == pytest.approx(e["min_zmp_margin_m"], abs=1e-12)
            locked = set(dyn.locked_joints)
            assert locked == ({"left_toe_joint", "right_toe_joint"} if gait in "AB" else set())
            assert peak_load(cyc, dyn) == pytest.approx(e["peak_load"], rel=1e-12)
            n_checked += 1
    assert n_checked >= 3


@pytest.mark.slow
def test_the_step_1_cm_beyond_every_frontier_point_is_infeasible_in_the_search_that_produced_it(quick):
    _, data, _, _ = quick
    n = 0
    for g in data["gaits"].values():
        for e in g["frontier"]:
            if e["max_D_m"] is None or e["at_search_bound"]:
                continue
            beyond = e["beyond"]
            assert beyond["D"] == pytest.approx(e["max_D_m"] + 0.01, abs=1e-9)
            assert beyond["feasible"] is False and beyond["binding"] == e["binding"]
            i = next(k for k, d in enumerate(e["searched_D_m"]) if abs(d - beyond["D"]) < 1e-9)
            assert e["searched_feasible"][i] is False
            pairs = zip(e["searched_D_m"], e["searched_feasible"], strict=True)
            assert any(abs(d - e["max_D_m"]) < 1e-9 and ok for d, ok in pairs)
            n += 1
    assert n >= 2


@pytest.mark.slow
def test_the_frontier_reports_its_monotonicity_and_has_no_failure(quick):
    _, data, _, _ = quick
    assert data["monotonicity_failures"] == 0
    for g in data["gaits"].values():
        assert g["monotonicity_failures"] == []
        for e in g["frontier"]:
            assert e["monotonicity_failures"] == []


@pytest.mark.slow
def test_the_sensitivity_has_the_documented_shape_and_a_looser_limit_never_shortens_the_frontier(quick):
    _, data, _, _ = quick
    runs = data["sensitivity"]
    names = {(r["limit"], r["scale"]) for r in runs}
    assert names == {("toe_joint effort", 1.5), ("zmp margin", 1.5)}  # one looser, one tighter
    base = {g: data["gaits"][g]["max_D_at_Tc2_m"] for g in "AC"}
    for r in runs:
        assert set(r["max_D_m"]) == set(r["max_speed_mps"]) == {"A", "C"}
        for g in "AC":
            d = r["max_D_at_Tc2_m"][g]
            if not r["tighter"]:
                assert d is not None and d >= base[g] - 1e-9, (r["limit"], r["scale"], g)
            elif d is not None and base[g] is not None:
                assert d <= base[g] + 1e-9, (r["limit"], r["scale"], g)
            frontier = {e["Tc"]: e for e in data["gaits"][g]["frontier"]}
            for e in r["frontier"][g]:
                assert isinstance(e["re_searched"], bool) and e["reason"], (r["limit"], g, e["Tc"])
                if not e["re_searched"]:  # taken over: the base entry's step, no search of its own
                    assert e["max_D_m"] == frontier[e["Tc"]]["max_D_m"] and e["searches"] == []
                else:
                    assert e["searches"] and e["probes_D_m"] == []  # no monotonicity probe in a re-search
                    if r["tighter"] and e["max_D_m"] is not None:  # capped below the base step beyond
                        assert e["max_D_m"] <= frontier[e["Tc"]]["max_D_m"] + 1e-9


@pytest.mark.slow
def test_the_verdict_in_envelope_md_states_the_numbers_the_limits_and_the_literature(quick):
    out, data, _, _ = quick
    md = (out / "envelope.md").read_text()
    v = data["verdict"]["C_vs_A"]
    assert "Nishiwaki et al. 2002" in md and "80 %" in md and "arXiv 2606.19699" in md and "17.5 %" in md
    assert "ankle [-1, 1] rad, 6 rad/s, 100 N m" in md and "ZMP at least 10 mm" in md
    dc = v["max_D_at_Tc2_m"]["C"]
    assert f"{dc:.2f} m (C)" in md
    assert "## Sensitivity to the assumed limits" in md and "| toe_joint effort | 1.5 |" in md


@pytest.mark.slow
def test_a_rerun_with_the_same_inputs_comes_from_the_cache(quick):
    out, data, wall, _ = quick

    def cache_files() -> dict[str, tuple[int, int]]:
        return {f.name: (f.stat().st_ino, f.stat().st_mtime_ns) for f in (out / ".cache").iterdir()}

    before = cache_files()
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "envelope.py"), *QUICK_ARGV, "--out", str(out), "--quiet"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0 and proc.stderr == ""
    again = json.loads((out / "envelope.json").read_text())
    assert again["gaits"] == data["gaits"] and again["sensitivity"] == data["sensitivity"]
    # the rerun reads every unit from the cache: no entry is recomputed (each would be written anew: another
    # file, another time stamp) and none is added
    assert before and cache_files() == before
    assert data["run"]["wall_s"] < wall


# ---------------------------------------------------------------- Dask
@pytest.mark.slow
def test_a_dask_cluster_with_two_workers_gives_the_local_results(tmp_path):
    from distributed import LocalCluster

    argv = ["--Tc", "2", "--gaits", "A,C", "--quick", "--quiet", "--no-cache",
            "--sensitivity", "toe_joint effort,zmp margin", "--scales", "1.5"]  # fmt: skip
    assert main([*argv, "--out", str(tmp_path / "local"), "--jobs", "1"]) == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert len(cluster.workers) == 2
        assert main([*argv, "--out", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address]) == 0
    local = json.loads((tmp_path / "local" / "envelope.json").read_text())
    dask = json.loads((tmp_path / "dask" / "envelope.json").read_text())
    assert dask["run"]["scheduler"].startswith("tcp://")
    for key in ("limits", "frontier_Tc", "search", "gaits", "verdict", "sensitivity"):
        assert dask[key] == local[key], key
    assert all(g["max_D_at_Tc2_m"] is not None for g in local["gaits"].values())


# ---------------------------------------------------------------- given points (--D)
def test_given_step_lengths_are_searched_by_the_frontiers_point_search(tmp_path):
    from heubr_gait.envelope import search_feasible

    argv = ["--D", "0.3,0.35", "--Tc", "2", "--gaits", "A", "--quick", "--quiet", "--no-cache", "--jobs", "1"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "envelope.json").read_text())
    assert data["grid"] == {"D": [0.3, 0.35], "Tc": [2.0], "gaits": ["A"]}
    assert "differential_evolution" in data["search"]["method"]
    first, second = data["gaits"]["A"]["points"]
    assert (first["D"], first["Tc"], second["D"]) == (0.3, 2.0, 0.35) and first["feasible"] and second["feasible"]
    # the row's first point: the point search itself, twice the generations (nothing to warm-start from yet)
    effort = dataclasses.replace(QUICK_SETTINGS, generations=2 * QUICK_SETTINGS.generations)
    assert first == search_feasible("A", 0.3, 2.0, limits_from_urdf(), effort).to_dict()
    g = data["gaits"]["A"]
    assert g["n_feasible"] == 2 and g["max_D_at_Tc2_m"] == 0.35 and g["max_speed_point"] == {"D": 0.35, "Tc": 2.0}
    assert g["binding_counts"] == {} and data["verdict"] == {}
    assert "at given points" in (tmp_path / "envelope.md").read_text()


@pytest.mark.parametrize("name", ["A_D0.3", "B_D0.5", "C_D0.5"])  # A_D0.5 exceeds the ankle's range
def test_the_screen_before_the_split_changes_no_candidates_feasibility(name):
    """evaluate_batch with and without the screen: the same feasible candidates, the same merits for those;
    every screened candidate is infeasible in the full check too. Candidates around the preset and at
    random in the box."""
    from heubr_gait.envelope.evaluation import SCREENED, evaluate_batch
    from heubr_gait.gaits import PRESETS
    from heubr_gait.robots import load_limits

    gait, preset = PRESETS[name]
    space = SearchSpace(gait, preset.D, preset.Tc, SearchSettings())
    rng = np.random.default_rng(5)
    near = np.clip(space.point(preset) + rng.normal(scale=0.03, size=(16, space.dim)), 0.0, 1.0)
    params = [space.params(u) for u in np.vstack([near, rng.random((16, space.dim))])]
    limits = load_limits()
    screened = evaluate_batch(gait, params, limits, 0.01, screen=True)
    full = evaluate_batch(gait, params, limits, 0.01, screen=False)
    counts = {"screened": 0, "feasible": 0}
    for s, f in zip(screened, full, strict=True):
        feasible = f.check is not None and f.check.feasible
        assert (s.check is not None and s.check.feasible) == feasible
        if s.detail == SCREENED:
            counts["screened"] += 1
            assert not feasible and s.merit > 1.0
        elif feasible:
            counts["feasible"] += 1
            assert s.merit == f.merit
    assert counts["screened"] > 0 and counts["feasible"] > 0, counts  # both paths exercised
