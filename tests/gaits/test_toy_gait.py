"""A gait added from the test folder alone (no package file edited) runs through plan, dynamics, limits, envelope.

Two toy gaits, registered only for the test that uses them:

- ``D``: gait C's object under another letter, title and style. Everything the package computes for it must be
  C's numbers (the planner, the dynamics, the limit check, the envelope's point search with C's seeds).
- ``E``: a gait no package file names: the front foot strikes on its heel and rolls flat (as B, C), the rear
  foot stays flat until lift-off (as A) and the toe is locked. Its toe joints must not move, its rear foot's three
  points stay on the ground through double support, and the fields it does not use change nothing.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import heubr_gait.envelope.point as point_module
from heubr_gait.dynamics.inverse import cycle_dynamics
from heubr_gait.envelope import QUICK_BRACKET, search_feasible
from heubr_gait.envelope.frontier import FrontierSearch, search_and_certify
from heubr_gait.envelope.maximise import OptimumSettings
from heubr_gait.envelope.space import SearchSettings, SearchSpace
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import (
    PRESETS,
    Gait,
    PlotStyle,
    SearchBox,
    gait,
    gait_letters,
    gait_parameters,
    registered,
)
from heubr_gait.limits import check_limits
from heubr_gait.planning.contacts import event_times, foot_modes
from heubr_gait.planning.cycle import plan_cycle
from heubr_gait.robots import limits_from_urdf
from heubr_gait.robots import robot as hg_robot
from heubr_gait.robots.params import CONTACT_NAMES, JOINT_NAMES
from support.cli_runs import in_process, refusal

C = gait("C")
D_GAIT = dataclasses.replace(
    C,
    letter="D",
    title="gait C under another letter",
    presets={"D_D0.5": C.presets["C_D0.5"]},
    default_preset="D_D0.5",
    paper_presets=(),
    style=PlotStyle("tab:red", "D", 0.016),
)
E_GAIT = Gait(
    letter="E",
    title="heel strike, rear foot flat until lift-off, toe locked",
    front_modes=("heel", "flat"),
    rear_modes=("flat",),
    toe_locked=True,
    unused_fields=("psi1", "phi1", "gamma", "heel_off_fraction", "event_order"),
    presets={"E_D0.4": gait("B").defaults.replace(D=0.4, x_h1=0.0, x_h3=0.0)},
    default_preset="E_D0.4",
    search=SearchBox(
        free=("H", "mu", "x_h1", "x_h3", "beta", "varphi1", "Th", "foot_flat_fraction"),
        fixed={"heel_off_fraction": 0.0},  # unused, but the paper's event order bounds it by foot_flat_fraction
    ),
    style=PlotStyle("tab:purple", "v"),
)
TOE = [3 + JOINT_NAMES.index(j) for j in ("left_toe_joint", "right_toe_joint")]
"""The toe joints' columns in ``q`` and ``v`` (after the 3 base coordinates)."""


@pytest.fixture
def toy_d():
    with registered(D_GAIT) as g:
        yield g


@pytest.fixture
def toy_e():
    with registered(E_GAIT) as g:
        yield g


def test_a_registered_gait_is_known_by_its_letter_and_its_presets_and_leaves_again():
    assert "D" not in gait_letters() and "D_D0.5" not in PRESETS
    with registered(D_GAIT):
        assert gait_letters() == ("A", "B", "C", "D")
        assert gait("D") is D_GAIT
        assert PRESETS["D_D0.5"] == ("D", C.defaults)
        assert gait_parameters("D", {"D": 0.45}) == C.defaults.replace(D=0.45)
    assert gait_letters() == ("A", "B", "C") and "D_D0.5" not in PRESETS
    with pytest.raises(InvalidParameter, match=r"gait = 'D'.*must be one of \['A', 'B', 'C'\]"):
        gait("D")


def test_a_gait_cannot_take_a_registered_letter_or_preset_name():
    with pytest.raises(InvalidParameter, match="letter taken"):
        with registered(dataclasses.replace(D_GAIT, letter="C")):
            pass
    with pytest.raises(InvalidParameter, match="name taken"):
        with registered(dataclasses.replace(D_GAIT, presets={"C_D0.5": C.defaults}, default_preset="C_D0.5")):
            pass
    assert gait_letters() == ("A", "B", "C")


def test_a_gait_the_planner_cannot_plan_is_refused_when_it_is_made():
    with pytest.raises(InvalidParameter, match="rear_modes"):
        dataclasses.replace(E_GAIT, rear_modes=("tip", "flat"))
    with pytest.raises(InvalidParameter, match="a driven toe needs the rear foot's ball mode"):
        dataclasses.replace(E_GAIT, toe_locked=False)


def test_a_copy_of_gait_c_plans_and_analyses_to_gait_cs_numbers(toy_d):
    params = C.presets["C_D0.5_toe"]
    c, d = plan_cycle("C", params), plan_cycle("D", params)
    assert d.gait == "D" and d.locked_joints == () and d.n_samples == c.n_samples == 2000
    for name in ("t", "q", "v", "a", "contacts", "support_min_x", "support_max_x", "contact_positions"):
        np.testing.assert_array_equal(getattr(d, name), getattr(c, name), err_msg=name)
    assert event_times("D", params) == event_times("C", params)
    assert foot_modes("D", params) == foot_modes("C", params)
    dyn_c, dyn_d = cycle_dynamics(c), cycle_dynamics(d)
    np.testing.assert_allclose(dyn_d.tau, dyn_c.tau, rtol=0, atol=1e-9)
    np.testing.assert_allclose(dyn_d.margin_m, dyn_c.margin_m, rtol=0, atol=1e-12)
    limits = limits_from_urdf()
    check_c = check_limits(dyn_c.q, dyn_c.v, dyn_c.tau, dyn_c.margin_m, dyn_c.valid, dyn_c.locked_joints, limits)
    check_d = check_limits(dyn_d.q, dyn_d.v, dyn_d.tau, dyn_d.margin_m, dyn_d.valid, dyn_d.locked_joints, limits)
    assert check_d.usage.keys() == check_c.usage.keys() and len(check_d.usage) > 20
    for name, value in check_c.usage.items():
        assert check_d.usage[name] == pytest.approx(value, abs=1e-9), name
    assert check_d.feasible == check_c.feasible
    assert check_d.peak_load == pytest.approx(check_c.peak_load, abs=1e-9) and 0.1 < check_c.peak_load < 10.0


def test_a_copy_of_gait_c_finds_gait_cs_envelope_point_with_gait_cs_seeds(toy_d, monkeypatch):
    seed_of = point_module.point_seed
    monkeypatch.setattr(point_module, "point_seed", lambda g, D, Tc, seed: seed_of("C", D, Tc, seed))
    settings = SearchSettings(n_sobol=4, population=5, generations=1, n_refine=1, maxfev=8, n_confirm=1)
    space = SearchSpace("D", 0.5, 2.0, settings)
    assert space.names == C.search.free and space.base.event_order == "paper"
    limits = limits_from_urdf()
    c = search_feasible("C", 0.8, 1.5, limits, settings)
    d = search_feasible("D", 0.8, 1.5, limits, settings)
    assert d.to_dict() == c.to_dict()  # every number: the point, its parameters, its usage, its box point
    assert d.gait == "D" and (d.D, d.Tc) == (0.8, 1.5) and len(d.u) == len(C.search.free) == 11
    assert d.evaluations == 10 and d.params.foot_flat_fraction == 1.0  # C's box fixes it
    # a step C cannot take at this Tc on this budget: its ZMP leaves the support by 15.5 mm
    assert not d.feasible and d.binding == "zmp margin"
    assert d.min_zmp_margin_m == pytest.approx(-0.0155, abs=5e-4)


def test_a_new_gait_with_a_heel_strike_and_a_flat_rear_foot_plans_with_its_toes_still(toy_e):
    params = E_GAIT.defaults
    cycle = plan_cycle("E", params)
    assert cycle.locked_joints == ("left_toe_joint", "right_toe_joint")
    np.testing.assert_array_equal(cycle.q[:, TOE], 0.0)
    np.testing.assert_array_equal(cycle.v[:, TOE], 0.0)
    assert event_times("E", params) == {"heel_strike": 0.0, "foot_flat": params.t_foot_flat, "toe_off": params.Td,
                                        "end": params.Tc}  # fmt: skip
    ds = cycle.t < params.Td
    rear = [CONTACT_NAMES.index(f"right_{p}") for p in ("heel", "ball", "tip")]
    assert cycle.contacts[np.ix_(ds, rear)].all() and not cycle.contacts[np.ix_(~ds, rear)].any()
    front_heel, front_tip = CONTACT_NAMES.index("left_heel"), CONTACT_NAMES.index("left_tip")
    rolling = cycle.t < params.t_foot_flat
    assert cycle.contacts[:, front_heel].all() and not cycle.contacts[rolling, front_tip].any()
    # the front foot lands pitched by the heel strike angle: its tip is up at t = 0, down once it is flat
    assert cycle.contact_positions[0, front_tip, 1] > 0.01
    assert abs(cycle.contact_positions[-1, front_tip, 1]) < 1e-9
    # the rear foot: flat on the ground (its three points at z = 0) through double support
    np.testing.assert_allclose(cycle.contact_positions[ds][:, rear, 1], 0.0, atol=1e-9)
    dyn = cycle_dynamics(cycle)
    assert dyn.locked_joints == cycle.locked_joints and np.isfinite(dyn.tau).all()
    check = check_limits(dyn.q, dyn.v, dyn.tau, dyn.margin_m, dyn.valid, dyn.locked_joints, limits_from_urdf())
    assert "left_toe_joint effort" not in check.usage  # a locked toe's torque is a reaction, not counted
    assert 0.0 < check.peak_load < 10.0


def test_a_new_gaits_unused_fields_change_nothing_in_its_plan(toy_e):
    base = E_GAIT.defaults
    reference = plan_cycle("E", base)
    changed = {"psi1": 0.8, "phi1": 0.2, "gamma": -2.0, "heel_off_fraction": 0.3, "event_order": "legacy"}
    assert set(changed) == set(E_GAIT.unused_fields)
    for name, value in changed.items():
        other = plan_cycle("E", base.replace(**{name: value}))
        np.testing.assert_array_equal(other.q, reference.q, err_msg=name)
        np.testing.assert_array_equal(other.contacts, reference.contacts, err_msg=name)
    with pytest.raises(InvalidParameter, match="gait E does not use gamma"):
        gait_parameters("E", {"gamma": -2.0})


@pytest.mark.slow
def test_a_new_gait_gets_a_frontier_entry_whose_step_holds_when_planned_and_checked_again(toy_e):
    """One envelope entry of gait E (search, 1 ms confirmation, the step beyond), then its point run again here."""
    robot = hg_robot()
    search = FrontierSearch(robot.limits, SearchSettings(), dataclasses.replace(QUICK_BRACKET, top_speed=False))
    effort = OptimumSettings(population=8, generations=4, polish=1, polish_iterations=5)
    entry = search_and_certify(search, "E", 2.0, [], [QUICK_BRACKET.seed], effort)
    assert entry.max_D_m is not None and entry.point is not None and entry.point.gait == "E"
    params = entry.point.params
    assert (params.D, params.Tc) == (pytest.approx(entry.max_D_m), 2.0) and params.heel_off_fraction == 0.0
    # the entry's point, planned and analysed again at 1 ms and checked against the URDF's limits
    cycle = plan_cycle("E", params.replace(dt=1e-3), robot=robot)
    dyn = cycle_dynamics(cycle)
    check = check_limits(dyn.q, dyn.v, dyn.tau, dyn.margin_m, dyn.valid, dyn.locked_joints, robot.limits)
    assert dyn.stable and dyn.valid.all() and check.feasible, check.worst()
    np.testing.assert_array_equal(cycle.q[:, TOE], 0.0)  # E's toe is locked at every sample
    # the entry's step is the longest of its 1 ms searches that held; the one beyond it (if searched) did not
    record = entry.to_dict()
    held = [D for D, ok in zip(record["searched_D_m"], record["searched_feasible"], strict=True) if ok]
    assert held and entry.max_D_m == pytest.approx(max(held))
    if entry.beyond is not None:
        assert not entry.beyond.feasible and entry.beyond.D == pytest.approx(entry.max_D_m + 0.01)


def test_a_gait_registered_in_this_process_is_refused_for_dask_workers_before_any_work(toy_d, tmp_path):
    out = tmp_path / "env"
    code, err = in_process("envelope", ["--out", str(out), "--quick", "--gaits", "D", "--scheduler", "tcp://127.0.0.1:9"])
    refusal(code, err, 2, "--gaits", "'D'", "Dask workers know the package's gaits (A, B, C)", "drop --scheduler")
    assert not out.exists()
