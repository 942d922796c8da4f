"""The batched API (plan_cycles, cycle_dynamics_batch) equals one-at-a-time calls."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import heubr_gait as hg
from heubr_gait.planning.gait_params import PRESETS

SEARCH_DT = 0.01


def _candidates(name: str, count: int) -> tuple[str, list[hg.GaitParameters]]:
    """``count`` nearby candidates of one preset (hip knots and height varied), as a search makes them."""
    gait, params = PRESETS[name]
    out = []
    for i in range(count):
        u = (i + 0.5) / count - 0.5
        out.append(dataclasses.replace(params, x_h1=params.x_h1 + 0.01 * u, H=params.H - 0.01 * abs(u)))
    return gait, out


def _assert_cycles_equal(a: hg.PlannedCycle, b: hg.PlannedCycle) -> None:
    assert a.gait == b.gait and a.params == b.params
    assert a.locked_joints == b.locked_joints and a.discontinuities == b.discontinuities
    for name in ("t", "q", "v", "a", "support_min_x", "support_max_x", "contact_positions"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-12, err_msg=name)
    np.testing.assert_array_equal(a.contacts, b.contacts)
    np.testing.assert_array_equal(a.phase, b.phase)


def _assert_dynamics_equal(a: hg.CycleDynamics, b: hg.CycleDynamics) -> None:
    np.testing.assert_array_equal(a.valid, b.valid)
    np.testing.assert_array_equal(a.contacts, b.contacts)
    unique = a.valid  # the split is unique (strictly convex QP) wherever it is valid
    np.testing.assert_allclose(a.tau[unique], b.tau[unique], rtol=0, atol=1e-6)
    np.testing.assert_allclose(a.zmp_x, b.zmp_x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.margin_m, b.margin_m, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.com, b.com, rtol=0, atol=1e-12)
    assert a.force_distribution == b.force_distribution and a.method == b.method
    assert a.friction == b.friction and a.locked_joints == b.locked_joints
    assert a.stable == b.stable


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_plan_cycles_equals_plan_cycle_one_at_a_time(name):
    gait, candidates = _candidates(name, 5)
    batch = hg.plan_cycles(gait, candidates, dt=SEARCH_DT)
    assert len(batch) == len(candidates)
    for cycle, params in zip(batch, candidates, strict=True):
        _assert_cycles_equal(cycle, hg.plan_cycle(gait, params, dt=SEARCH_DT))


def test_plan_cycles_takes_each_candidates_own_dt_by_default():
    gait, candidates = _candidates("B_D0.5", 2)
    candidates[1] = dataclasses.replace(candidates[1], dt=0.004)
    batch = hg.plan_cycles(gait, candidates)
    for cycle, params in zip(batch, candidates, strict=True):
        _assert_cycles_equal(cycle, hg.plan_cycle(gait, params))


@pytest.mark.parametrize("force_split", ["smooth", "min-torque"])
@pytest.mark.parametrize("name", sorted(PRESETS))
def test_cycle_dynamics_batch_equals_cycle_dynamics_one_at_a_time(name, force_split):
    gait, candidates = _candidates(name, 4)
    cycles = hg.plan_cycles(gait, candidates, dt=SEARCH_DT)
    robot = hg.robot()
    batch = hg.cycle_dynamics_batch(cycles, friction=0.7, robot=robot, force_split=force_split)
    assert len(batch) == len(cycles)
    for dyn, cycle in zip(batch, cycles, strict=True):
        _assert_dynamics_equal(dyn, hg.cycle_dynamics(cycle, friction=0.7, robot=robot, force_split=force_split))


def test_cycle_dynamics_batch_at_1khz_equals_cycle_dynamics():
    gait, params = PRESETS["C_D0.5"]
    cycles = hg.plan_cycles(gait, [params, dataclasses.replace(params, x_h1=params.x_h1 + 0.005)])
    for dyn, cycle in zip(hg.cycle_dynamics_batch(cycles), cycles, strict=True):
        _assert_dynamics_equal(dyn, hg.cycle_dynamics(cycle))


def test_a_batch_with_an_unstable_candidate_flags_it_as_one_at_a_time_does():
    gait, params = PRESETS["A_D0.5"]
    candidates = [params, dataclasses.replace(params, Tc=0.6)]  # the fast cycle is unstable (test_dynamics_cycles)
    cycles = hg.plan_cycles(gait, candidates, dt=SEARCH_DT)
    batch = hg.cycle_dynamics_batch(cycles)
    assert batch[0].stable and not batch[1].stable
    for dyn, cycle in zip(batch, cycles, strict=True):
        _assert_dynamics_equal(dyn, hg.cycle_dynamics(cycle))


def test_an_empty_batch_gives_empty_lists():
    assert hg.plan_cycles("C", []) == []
    assert hg.cycle_dynamics_batch([]) == []


def test_the_batch_api_refuses_what_the_single_calls_refuse():
    gait, params = PRESETS["C_D0.5"]
    with pytest.raises(hg.InvalidParameter):
        hg.plan_cycles("Z", [params])
    with pytest.raises(hg.InvalidParameter):
        hg.plan_cycles(gait, [params], dt=-1.0)
    cycle = hg.plan_cycle(gait, params, dt=SEARCH_DT)
    with pytest.raises(hg.InvalidParameter):
        hg.cycle_dynamics_batch([cycle], friction=0.0)
    with pytest.raises(hg.InvalidParameter):
        hg.cycle_dynamics_batch([cycle], force_split="nope")


def test_plan_cycles_raises_the_error_of_the_first_candidate_that_plan_cycle_refuses():
    gait, params = PRESETS["C_D0.5"]
    unreachable = dataclasses.replace(params, H=1.2)  # a leg too short for this hip height
    with pytest.raises(hg.UnreachableStance) as single:
        hg.plan_cycle(gait, unreachable, dt=SEARCH_DT)
    other_alpha = dataclasses.replace(params, alpha=0.5)  # not the robot's: refused before planning
    with pytest.raises(hg.UnreachableStance) as batch:
        hg.plan_cycles(gait, [params, unreachable, other_alpha], dt=SEARCH_DT)
    assert str(batch.value) == str(single.value)
    with pytest.raises(hg.InvalidParameter, match="alpha"):
        hg.plan_cycles(gait, [params, other_alpha, unreachable], dt=SEARCH_DT)


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_the_planners_position_only_evaluation_equals_its_full_evaluation(name):
    from support.reference_planner import ReferencePlan

    gait, candidates = _candidates(name, 3)
    plan = ReferencePlan(gait, candidates, hg.HEUBR1)
    s = np.stack([np.linspace(0.0, p.Tc, 997) for p in candidates])
    at = plan.positions(s)
    ev = plan.evaluate(s)
    np.testing.assert_array_equal(np.stack(at.hip, axis=-1), ev.hip[0])
    np.testing.assert_array_equal(np.stack(at.left, axis=-1), ev.left.ankle[0])
    np.testing.assert_array_equal(np.stack(at.right, axis=-1), ev.right.ankle[0])
    np.testing.assert_array_equal(at.points_z, plan.points(s, ev)[..., 1])


def test_plan_cycles_can_return_each_candidates_planning_error_in_its_place():
    gait, params = PRESETS["C_D0.5"]
    unreachable = dataclasses.replace(params, H=1.2)
    nearby = dataclasses.replace(params, x_h1=params.x_h1 + 0.003)
    out = hg.plan_cycles(gait, [params, unreachable, nearby], dt=SEARCH_DT, errors="return")
    assert isinstance(out[1], hg.UnreachableStance)
    with pytest.raises(hg.UnreachableStance) as single:
        hg.plan_cycle(gait, unreachable, dt=SEARCH_DT)
    assert str(out[1]) == str(single.value)
    for got, p in ((out[0], params), (out[2], nearby)):
        np.testing.assert_array_equal(got.q, hg.plan_cycle(gait, p, dt=SEARCH_DT).q)
    with pytest.raises(hg.InvalidParameter, match="alpha"):  # bad input still raises
        hg.plan_cycles(gait, [params, dataclasses.replace(params, alpha=0.5)], dt=SEARCH_DT, errors="return")
    with pytest.raises(hg.InvalidParameter, match="errors"):
        hg.plan_cycles(gait, [params], errors="ignore")


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_the_compiled_evaluation_equals_the_numpy_evaluation(name):
    """The planner's compiled pass (joint state, contact points) against the numpy trajectories, feet and leg
    inverse kinematics it replaces in plan_cycle, at instants that include the contact events and the
    mid-swing switch; stance/swing and tip/heel branches are both exercised."""
    from heubr_gait.planning.batch import _evaluate_compiled
    from support.reference_planner import ReferencePlan

    gait, candidates = _candidates(name, 5)
    candidates.append(dataclasses.replace(candidates[0], Tc=1.3))  # other event times in the batch
    plan = ReferencePlan(gait, candidates, hg.HEUBR1)
    s = np.stack([np.sort(np.r_[np.linspace(0.0, p.Tc, 1601), p.Td, p.th, 0.5 * (p.Td + p.Tc)]) for p in candidates])
    got = _evaluate_compiled(plan, s)
    ev = plan.evaluate(s)
    q, v, a = plan.state(s, ev)
    scale = {"q": 1e-12, "v": 1e-11, "a": 1e-9}  # rad, rad/s, rad/s^2: rounding of libm's against numpy's
    for key, ref, mine in (("q", q, got.q), ("v", v, got.v), ("a", a, got.a)):
        assert np.abs(mine - ref).max() <= scale[key] * (1.0 + np.abs(ref).max()), key
    np.testing.assert_allclose(got.points, plan.points(s, ev), rtol=0, atol=1e-14)
    swing = s >= plan.Td[:, None]
    assert swing.any() and (~swing).any()
    first_half = swing & (s < plan.t_mid[:, None])
    assert first_half.any() and (swing & ~first_half).any()


def test_a_1khz_plan_reports_a_failing_candidate_as_the_numpy_check_of_every_instant_does():
    """At 1 kHz the check runs on the distinct instants first; a failure is reported as the check of every
    instant (samples, then the grid) in order reports it: same instant, leg and length."""
    from heubr_gait.planning.cycle import _CHECK_SAMPLES, _sample_times
    from support.reference_planner import ReferencePlan

    gait, params = PRESETS["C_D0.5"]
    for bad in (dataclasses.replace(params, H=1.2), dataclasses.replace(params, H=1.1, Tc=1.7)):
        with pytest.raises(hg.UnreachableStance) as got:
            hg.plan_cycle(gait, bad)
        plan = ReferencePlan(gait, [bad], hg.HEUBR1)
        s = np.concatenate([_sample_times(bad, 0.001), np.linspace(0.0, bad.Tc, _CHECK_SAMPLES)])[None]
        (ref,) = plan.failures(s, plan.positions_of(s, plan.evaluate(s)))
        assert str(got.value) == str(ref)
