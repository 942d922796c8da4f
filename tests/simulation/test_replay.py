"""Strict replay: the plan's torques through Pinocchio's rigid-contact forward dynamics reproduce the plan."""

from __future__ import annotations

import numpy as np
import pytest

from heubr_gait.dynamics.inverse import inverse_dynamics
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.planning.contacts import contacts_at
from heubr_gait.planning.cycle import plan_cycle, plan_state
from heubr_gait.planning.gait_params import PRESETS
from heubr_gait.robots import robot as robot_named
from heubr_gait.simulation.replay import ConstrainedDynamics, replay_cycle

STEP_S = 5e-4  # RK4's error is O(h^4): C's toe, which comes to rest at toe-off, needs 0.5 ms for 1e-4 rad
TOLERANCE_RAD = 1e-4


@pytest.fixture(scope="module")
def robot():
    return robot_named("heubr1")


@pytest.fixture(scope="module")
def replays(robot):
    return {name: replay_cycle(gait, params, step_s=STEP_S, robot=robot) for name, (gait, params) in PRESETS.items()}


@pytest.mark.parametrize("name", list(PRESETS))
@pytest.mark.slow
def test_replay_keeps_every_joint_within_1e_4_rad_of_the_plan_over_the_whole_cycle(replays, name):
    r = replays[name]
    assert r.horizon_s == pytest.approx(PRESETS[name][1].Tc)
    assert r.t[0] == 0.0 and r.t[-1] > PRESETS[name][1].Tc - 2 * STEP_S
    assert all(p.step_s <= STEP_S * (1 + 1e-9) for p in r.phases)
    # measured: C_D0.5 1.9e-4 rad at 1 ms, 1.2e-5 rad at 0.5 ms (the right toe at toe-off)
    assert r.max_abs_joint_error_rad < TOLERANCE_RAD
    assert np.abs(r.joint_error_rad).max() <= r.max_abs_joint_error_rad
    assert max(p.max_abs_base_position_error_m for p in r.phases) < 1e-4
    assert max(p.max_abs_base_pitch_error_rad for p in r.phases) < 1e-4


@pytest.mark.parametrize("name", list(PRESETS))
@pytest.mark.slow
def test_replay_restarts_at_every_declared_discontinuity_and_the_held_points_stay_put(replays, name):
    gait, params = PRESETS[name]
    r = replays[name]
    starts = [p.start_s for p in r.phases]
    for t in plan_cycle(gait, params).discontinuities:
        assert t in starts
    ends = [p.end_s for p in r.phases]
    assert starts[1:] == ends[:-1] and ends[-1] == params.Tc
    for p in r.phases:
        mid = 0.5 * (p.start_s + p.end_s)
        assert tuple(contacts_at(gait, params, np.array([mid]))[0]) == p.contacts
        assert p.max_contact_drift_m < 1e-9
        # the ground reaction per foot equals the plan's (the split among a foot's points is not unique)
        assert p.max_force_error_n < 1e-2


def test_constrained_dynamics_at_a_planned_sample_gives_the_planned_acceleration(robot):
    gait, params = PRESETS["C_D0.5"]
    t = np.array([0.3, 0.42, 0.7, 1.4])
    q, v, a = plan_state(gait, params, t)
    contacts = contacts_at(gait, params, t)
    z = np.zeros(len(t))
    dyn = inverse_dynamics(t, q, v, a, contacts, z, z, robot=robot)
    for k in range(len(t)):
        acc, f = ConstrainedDynamics(robot, contacts[k]).acceleration(q[k], v[k], dyn.tau[k])
        assert np.abs(acc - a[k]).max() < 1e-8
        assert np.abs(f.sum(axis=0) - dyn.contact_forces[k].sum(axis=0)).max() < 1e-8


@pytest.mark.slow
def test_locked_toe_driven_by_its_reaction_torque_drifts_off_in_gait_b(robot, replays):
    # Why the replay locks toes by a constraint: the reaction torque as an open-loop input is unstable.
    gait, params = PRESETS["B_D0.5"]
    r = replay_cycle(gait, params, step_s=STEP_S, robot=robot, lock_toes=False)
    rear_on_tip = ("left_heel", "left_ball", "left_tip", "right_tip")
    tip_phase = next(p for p in r.phases if p.contact_names == rear_on_tip)
    locked = next(p for p in replays["B_D0.5"].phases if p.contact_names == rear_on_tip)
    # measured at 0.5 ms over that phase (0.5 s): 9.6e-5 rad, at the right toe, against 1e-7 rad locked
    assert tip_phase.max_abs_joint_error_rad > 300 * locked.max_abs_joint_error_rad
    assert r.worst_joint()[0] == "right_toe_joint"


@pytest.mark.parametrize("step", [0.0, -1e-3, 0.1, True])
def test_replay_rejects_a_bad_step(step):
    gait, params = PRESETS["A_D0.3"]
    with pytest.raises(InvalidParameter, match="step_s"):
        replay_cycle(gait, params, step_s=step)
