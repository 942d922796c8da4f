"""Inverse dynamics, the force split and the ZMP on hand-built stances."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import heubr_gait as hg
from heubr_gait.dynamics.inverse import inverse_dynamics, zmp_from_momentum_rate
from heubr_gait.exceptions import InvalidParameter

P = hg.HEUBR1
ROBOT = hg.robot()
G = 9.81


def leg_ik(hip: tuple[float, float], ankle: tuple[float, float]) -> tuple[float, float, float]:
    """Hip, knee, ankle angles of a leg with a flat foot, knee forward (independent of the planner)."""
    d = np.asarray(ankle) - np.asarray(hip)
    length = float(np.hypot(*d))
    beta = np.arctan2(-d[0], -d[1])
    l1, l2 = P.l_thigh, P.l_shank
    delta = np.arccos((l1**2 + length**2 - l2**2) / (2 * l1 * length))
    knee = np.arccos((length**2 - l1**2 - l2**2) / (2 * l1 * l2))
    thigh = beta - delta
    return float(thigh), float(knee), float(-(thigh + knee))


def flat_stance(x_hip: float, z_hip: float, x_left_ankle: float, x_right_ankle: float) -> np.ndarray:
    q = np.zeros(11)
    q[0], q[1] = x_hip, z_hip
    q[3:6] = leg_ik((x_hip, z_hip), (x_left_ankle, P.ankle_height))
    q[7:10] = leg_ik((x_hip, z_hip), (x_right_ankle, P.ankle_height))
    return q


def held_still(q: np.ndarray, n: int = 3, contacts: np.ndarray | None = None, **kwargs):
    Q = np.tile(q, (n, 1))
    Z = np.zeros_like(Q)
    C = np.ones((n, 6), bool) if contacts is None else np.tile(contacts, (n, 1))
    return inverse_dynamics(np.arange(n) * 1e-3, Q, Z, Z, C, np.full(n, -1.0), np.full(n, 1.0), robot=ROBOT, **kwargs)


def test_the_hand_built_stance_puts_every_sole_point_on_the_ground():
    q = flat_stance(0.05, 0.95, P.half_sole, P.half_sole - 0.3)
    pin.framesForwardKinematics(ROBOT.model, ROBOT.data, q)
    for name in hg.CONTACT_NAMES:
        assert abs(ROBOT.data.oMf[ROBOT.model.getFrameId(name)].translation[2]) < 1e-12


@pytest.mark.parametrize("x_hip", [-0.1, 0.0, 0.05, 0.15])
def test_a_double_support_stance_held_still_carries_m_g_with_the_zmp_at_the_com(x_hip):
    q = flat_stance(x_hip, 0.95, P.half_sole, P.half_sole - 0.3)
    res = held_still(q)
    assert res.contact_forces[:, :, 1].sum(axis=1) == pytest.approx(np.full(3, 27.0 * G), abs=1e-9)
    assert np.allclose(res.contact_forces[:, :, 0].sum(axis=1), 0.0, atol=1e-9)
    assert np.allclose(res.zmp_x, res.com[:, 0], atol=1e-9)
    assert np.allclose(res.cop_x, res.com[:, 0], atol=1e-9)
    assert res.valid.all() and res.stable
    assert np.abs(res.eom_residual(ROBOT)).max() < 1e-8
    assert res.contact_forces[:, :, 1].min() >= -1e-9
    tangential_ok = np.abs(res.contact_forces[:, :, 0]) <= res.friction * res.contact_forces[:, :, 1] + 1e-9
    assert tangential_ok.all()


def test_a_com_outside_the_only_contact_is_flagged_and_not_forced():
    # Standing on the left heel alone with the COM well ahead of it: no valid split.
    q = flat_stance(0.25, 0.95, P.half_sole, P.half_sole - 0.3)
    only_heel = np.array([True, False, False, False, False, False])
    res = held_still(q, contacts=only_heel)
    assert not res.valid.any()
    assert res.n_invalid == 3
    assert not res.stable


@pytest.mark.parametrize("seed", range(5))
def test_equations_of_motion_hold_with_the_split_forces_at_random_states(seed):
    rng = np.random.default_rng(seed)
    n = 20
    q = np.array(
        [flat_stance(rng.uniform(-0.05, 0.1), rng.uniform(0.9, 0.97), P.half_sole, P.half_sole - 0.3) for _ in range(n)]
    )
    v = rng.normal(scale=0.3, size=(n, 11))
    a = rng.normal(scale=0.5, size=(n, 11))
    res = inverse_dynamics(
        np.arange(n) * 1e-3,
        q,
        v,
        a,
        np.ones((n, 6), bool),
        np.full(n, -1.0),
        np.full(n, 1.0),
        robot=ROBOT,
        locked_joints=("left_toe_joint", "right_toe_joint"),
    )
    assert np.abs(res.eom_residual(ROBOT)).max() < 1e-8
    fz = res.contact_forces[:, :, 1]
    assert fz[res.valid].min() >= -1e-9


def test_momentum_rate_zmp_of_a_static_pose_is_the_com_x():
    q = flat_stance(0.07, 0.93, P.half_sole, P.half_sole - 0.3)
    z = np.zeros(11)
    x = zmp_from_momentum_rate(ROBOT.model, ROBOT.data, q, z, z)
    assert x == pytest.approx(pin.centerOfMass(ROBOT.model, ROBOT.data, q)[0], abs=1e-12)


def test_bad_friction_and_empty_contact_sets_name_the_problem():
    q = flat_stance(0.0, 0.95, P.half_sole, P.half_sole - 0.3)
    with pytest.raises(InvalidParameter, match="friction"):
        held_still(q, friction=-0.1)
    with pytest.raises(InvalidParameter, match="at least one point"):
        held_still(q, contacts=np.zeros(6, bool))


def test_results_never_alias_a_callers_writable_arrays():
    """inverse_dynamics of a caller's own (writable) arrays copies them; a planned cycle's read-only arrays
    are passed on to the dynamics unchanged (no copy needed: neither can be written)."""
    import heubr_gait as hg
    from heubr_gait.planning.gait_params import PRESETS

    gait, params = PRESETS["A_D0.5"]
    cycle = hg.plan_cycle(gait, params, dt=0.01)
    q = np.array(cycle.q)  # the caller's own, writable
    dyn = hg.inverse_dynamics(
        cycle.t, q, np.array(cycle.v), np.array(cycle.a), np.array(cycle.contacts), np.array(cycle.support_min_x),
        np.array(cycle.support_max_x), locked_joints=cycle.locked_joints,
    )  # fmt: skip
    assert not np.shares_memory(dyn.q, q)
    q[:] = 0.0
    np.testing.assert_array_equal(dyn.q, cycle.q)
    for name in ("t", "q", "v", "a", "tau", "contact_forces", "zmp_x", "margin_m", "support_min_x", "valid"):
        assert not getattr(dyn, name).flags.writeable, name
    shared = hg.cycle_dynamics(cycle)
    assert shared.q is cycle.q and shared.contacts is cycle.contacts


def test_readonly_shares_only_what_nothing_can_write_and_no_larger_array():
    from heubr_gait.arrays import readonly

    owned = np.arange(12.0)
    owned.setflags(write=False)
    assert readonly(owned) is owned
    whole_view = owned.reshape(3, 4)
    assert readonly(whole_view) is whole_view  # all of a read-only array: as safe as it
    part = owned[:6]
    assert readonly(part) is not part and readonly(part).base is None  # a part is copied
    writable = np.arange(4.0)
    got = readonly(writable)
    assert got is not writable and not got.flags.writeable
    writable[0] = 99.0
    assert got[0] == 0.0


def test_a_batchs_cycles_and_dynamics_keep_no_larger_array_alive():
    import heubr_gait as hg
    from heubr_gait.planning.gait_params import PRESETS

    gait, params = PRESETS["C_D0.5"]
    cycles = hg.plan_cycles(gait, [params, params.replace(x_h1=params.x_h1 + 0.002)], dt=0.01)
    dyns = hg.cycle_dynamics_batch(cycles)
    for obj in (*cycles, *dyns):
        for name in ("q", "v", "a", "contacts"):
            x = getattr(obj, name)
            assert not x.flags.writeable
            assert x.base is None or x.base.nbytes == x.nbytes, name
    for d in dyns:
        for name in ("tau", "contact_forces", "zmp_x", "margin_m", "valid"):
            x = getattr(d, name)
            assert not x.flags.writeable and (x.base is None or x.base.nbytes == x.nbytes), name
