"""Planning of gaits A, B and C: knots, contacts, ground, derivatives, periodicity, speed."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import heubr_gait
from heubr_gait.exceptions import HeubrGaitError, InvalidParameter, UnreachableStance
from heubr_gait.gaits import PRESETS
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.planning.contacts import contacts_at, event_times, foot_modes
from heubr_gait.planning.cycle import (
    GroundPenetration,
    PlannedCycle,
    contact_points_in_world,
    knot_positions,
    knot_times,
    plan_cycle,
    plan_state,
    planned_knots,
)
from heubr_gait.robots.params import CONTACT_NAMES, HEUBR1, JOINT_NAMES
from support.reference_planner import CyclePlan, ReferencePlan

PRESET_NAMES = sorted(PRESETS)
FD_STEP = 2e-7  # the error of a central difference across a spline knot (a jump in jerk) is O(h)


@pytest.fixture(scope="module")
def cycles() -> dict[str, PlannedCycle]:
    return {name: plan_cycle(*PRESETS[name]) for name in PRESET_NAMES}


# ------------------------------------------------------------------ checks shared with the property test
def max_contact_slip(cycle: PlannedCycle) -> float:
    """Largest displacement of a point over a run of samples where the phase puts it on the ground [m]."""
    worst = 0.0
    for k in range(len(CONTACT_NAMES)):
        on = cycle.contacts[:, k]
        edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            run = cycle.contact_positions[start:stop, k]
            worst = max(worst, float(np.abs(run - run[0]).max()))
            worst = max(worst, float(np.abs(run[:, 1]).max()))  # and on the ground, z = 0
    return worst


def periodicity_error(gait: str, params: GaitParameters) -> float:
    """|state at Tc (end of the cycle's own pieces) - state at 0 with legs swapped and shifted by D|."""
    plan = CyclePlan(gait, params, HEUBR1)
    q0, v0, a0 = plan.state(np.array([0.0]))
    q1, v1, _ = plan.state(np.array([params.Tc]))
    swapped_q = np.concatenate([q0[0, :3], q0[0, 7:11], q0[0, 3:7]])
    swapped_q[0] += params.D
    swapped_v = np.concatenate([v0[0, :3], v0[0, 7:11], v0[0, 3:7]])
    return float(max(np.abs(q1[0] - swapped_q).max(), np.abs(v1[0] - swapped_v).max()))


def finite_difference_errors(gait: str, params: GaitParameters, t: np.ndarray, disc: tuple[float, ...]) -> tuple:
    """Max |v - FD(q)| and |a - FD(v)| at times ``t`` farther than 3 h from every declared discontinuity."""
    Tc = params.Tc
    instants = np.array(disc + tuple(d + Tc for d in disc) + tuple(d - Tc for d in disc))
    if instants.size:
        t = t[np.abs(t[:, None] - instants[None, :]).min(axis=1) > 3 * FD_STEP]
    q, v, a = plan_state(gait, params, t)
    qp, vp, _ = plan_state(gait, params, t + FD_STEP)
    qm, vm, _ = plan_state(gait, params, t - FD_STEP)
    ev = np.abs(v - (qp - qm) / (2 * FD_STEP)) / (1.0 + np.abs(v))
    ea = np.abs(a - (vp - vm) / (2 * FD_STEP)) / (1.0 + np.abs(a))
    return float(ev.max()), float(ea.max())


def swing_sole_height_at_mid_swing(gait: str, params: GaitParameters) -> float:
    t_mid = 0.5 * (params.Td + params.Tc)
    pts = contact_points_in_world(gait, params, t_mid)
    return float(pts[3:, 1].min())


# ------------------------------------------------------------------ knots
@pytest.mark.parametrize("name", PRESET_NAMES)
def test_hip_and_ankles_pass_through_the_knots_of_eqs_3_to_8(name: str) -> None:
    gait, params = PRESETS[name]
    expected = knot_positions(gait, params)
    planned = planned_knots(gait, params)
    for key in ("hip", "rear_ankle", "front_ankle"):
        np.testing.assert_allclose(planned[key], expected[key], rtol=0, atol=1e-12, err_msg=key)


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_the_sampled_hip_hits_its_knots_at_the_sample_instants(name: str, cycles: dict[str, PlannedCycle]) -> None:
    gait, params = PRESETS[name]
    cycle = cycles[name]
    expected = knot_positions(gait, params)["hip"]
    for i, tk in enumerate(knot_times(params)[:3]):
        k = int(round(tk / params.dt))
        assert cycle.t[k] == pytest.approx(tk, abs=1e-12)
        np.testing.assert_allclose(cycle.q[k, 0:2], expected[i], atol=1e-12)


def test_gait_c_rear_toe_reaches_gamma_and_gait_b_rear_toe_stays_locked() -> None:
    _, params = PRESETS["C_D0.5"]
    plan = CyclePlan("C", params, HEUBR1)
    sigma = plan.right_foot(np.array([params.Td]))
    q83 = -math.pi / 2 - float(sigma.sigma[0][0])  # bar angle of the toe
    assert q83 == pytest.approx(params.gamma, abs=1e-12)
    cycle_b = plan_cycle(*PRESETS["B_D0.5"])
    assert np.all(cycle_b.q[:, [6, 10]] == 0.0) and np.all(cycle_b.v[:, [6, 10]] == 0.0)


# ------------------------------------------------------------------ contacts and ground
@pytest.mark.parametrize("name", PRESET_NAMES)
def test_points_on_the_ground_do_not_slip_or_sink(name: str, cycles: dict[str, PlannedCycle]) -> None:
    assert max_contact_slip(cycles[name]) < 1e-9


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_no_foot_point_goes_below_the_ground(name: str, cycles: dict[str, PlannedCycle]) -> None:
    gait, params = PRESETS[name]
    assert cycles[name].contact_positions[..., 1].min() >= -1e-9
    dense = contact_points_in_world(gait, params, np.linspace(0.0, params.Tc, 40001))
    assert dense[..., 1].min() >= -1e-9


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_the_swing_foot_clears_the_ground_by_the_clearance(name: str) -> None:
    gait, params = PRESETS[name]
    assert swing_sole_height_at_mid_swing(gait, params) >= params.clearance - 1e-12
    # and is off the ground in the open single support
    t = np.linspace(params.Td, params.Tc, 2001)[1:-1]
    assert contact_points_in_world(gait, params, t)[:, 3:, 1].min() > 0.0


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_planner_contact_points_match_pinocchio_frames(name: str, cycles: dict[str, PlannedCycle]) -> None:
    robot = heubr_gait.load()
    model, data = robot.model, robot.data
    ids = [model.getFrameId(n) for n in CONTACT_NAMES]
    cycle = cycles[name]
    worst = 0.0
    for k in range(0, cycle.n_samples, 25):
        pin.framesForwardKinematics(model, data, cycle.q[k])
        for j, fid in enumerate(ids):
            p = data.oMf[fid].translation
            mine = cycle.contact_positions[k, j]
            worst = max(worst, abs(p[0] - mine[0]), abs(p[2] - mine[1]))
    assert worst < 1e-12


def test_contact_phases_follow_the_papers_event_order() -> None:
    # Paper's order: front heel strike, rear heel off (t_ho), front foot flat (t_ff = Th); in C the rear
    # foot rolls about the ball (ball and tip on the ground) until t_ff, then about the tip.
    _, p = PRESETS["C_D0.5"]
    t_ho, t_ff, Td = p.t_heel_off, p.t_foot_flat, p.Td
    assert 0.0 <= t_ho < t_ff == p.th and p.t_ball_to_tip == t_ff
    expect = {
        "A": {0.2: "111111", 0.9: "111111", 1.5: "111000"},
        "B": {0.5 * t_ho: "100111", 0.5 * (t_ho + t_ff): "100001", 0.5 * (t_ff + Td): "111001", 1.5: "111000"},
        "C": {0.5 * t_ho: "100111", 0.5 * (t_ho + t_ff): "100011", 0.5 * (t_ff + Td): "111001", 1.5: "111000"},
    }
    for gait, cases in expect.items():
        params = PRESETS["A_D0.5" if gait == "A" else f"{gait}_D0.5"][1]
        cycle = plan_cycle(gait, params)
        for tk, flags in cases.items():
            k = int(round(tk / params.dt))
            assert "".join("1" if f else "0" for f in cycle.contacts[k]) == flags, (gait, tk)
            assert cycle.phase[k] == ("DS" if tk < params.Td else "SS")


def test_the_legacy_order_puts_the_front_foot_flat_before_the_heel_lifts() -> None:
    # event_order = "legacy": the package's earlier order (not the paper's), kept behind the option.
    p = PRESETS["C_D0.5"][1].replace(event_order="legacy", foot_flat_fraction=0.5, heel_off_fraction=0.7)
    t_ff, t_ho, Th, Td = p.t_foot_flat, p.t_heel_off, p.th, p.Td
    assert t_ff < t_ho < Th and p.t_ball_to_tip == Th and not p.is_paper_order
    expect = {
        "B": {0.5 * t_ff: "100111", 0.5 * (t_ff + t_ho): "111111", 0.5 * (t_ho + Th): "111001"},
        "C": {
            0.5 * t_ff: "100111",
            0.5 * (t_ff + t_ho): "111111",
            0.5 * (t_ho + Th): "111011",
            0.5 * (Th + Td): "111001",
        },
    }
    for gait, cases in expect.items():
        contacts = contacts_at(gait, p, np.array(list(cases)))
        for flags, row in zip(cases.values(), contacts, strict=True):
            assert "".join("1" if f else "0" for f in row) == flags, gait


def test_at_th_the_front_foot_is_flat_and_cs_toe_still_flat_as_table_1_reads() -> None:
    for gait in "BC":
        p = PRESETS[f"{gait}_D0.5"][1]
        pts = contact_points_in_world(gait, p, p.th)
        names = list(CONTACT_NAMES)
        # front (left) foot flat: heel, ball and tip on the ground
        for point in ("left_heel", "left_ball", "left_tip"):
            assert abs(pts[names.index(point), 1]) < 1e-12
        q = plan_state(gait, p, p.th)[0]
        rho_psi = math.pi / 2 - p.alpha - p.psi1  # rear foot pitch at Th (Table I: q72 = psi1)
        rear_pitch = q[7] + q[8] + q[9]  # right hip + knee + ankle = foot pitch (trunk upright)
        assert rear_pitch == pytest.approx(rho_psi, abs=1e-12)
        toe = q[3 + JOINT_NAMES.index("right_toe_joint")]
        # C: toe flat on the ground (q82 = -pi/2), so the toe joint is bent by -rho_psi; B: toe locked
        assert toe == pytest.approx(-rho_psi if gait == "C" else 0.0, abs=1e-12)
        assert abs(pts[names.index("right_ball"), 1]) < 1e-12 if gait == "C" else pts[names.index("right_ball"), 1] > 0


def test_support_interval_is_the_hull_of_the_points_on_the_ground(cycles: dict[str, PlannedCycle]) -> None:
    c = cycles["A_D0.5"]
    foot = 2 * HEUBR1.half_sole + HEUBR1.l_toe
    ss = c.phase == "SS"
    np.testing.assert_allclose(c.support_min_x[ss], 0.0, atol=1e-12)
    np.testing.assert_allclose(c.support_max_x[ss], foot, atol=1e-12)
    np.testing.assert_allclose(c.support_min_x[~ss], -0.5, atol=1e-12)
    b = cycles["B_D0.5"]
    p = PRESETS["B_D0.5"][1]
    k = int(round(0.5 * (p.t_heel_off + p.Td) / p.dt))
    assert b.support_min_x[k] == pytest.approx(-p.D + foot, abs=1e-12)  # the rear tip
    assert b.support_max_x[k] == pytest.approx(foot, abs=1e-12)  # the front tip


def test_front_foot_modes_in_b_and_c_are_heel_then_flat() -> None:
    for gait in "BC":
        modes = foot_modes(gait, PRESETS[f"{gait}_D0.5"][1])
        assert [m.mode for m in modes["left"]] == ["heel", "flat"]
    assert [m.mode for m in foot_modes("C", PRESETS["C_D0.5"][1])["right"]] == ["flat", "ball", "tip", "swing"]


# ------------------------------------------------------------------ kinematics
@pytest.mark.parametrize("name", PRESET_NAMES)
def test_knees_bend_forward_and_trunk_stays_upright(name: str, cycles: dict[str, PlannedCycle]) -> None:
    c = cycles[name]
    knees = [3 + JOINT_NAMES.index(f"{s}_knee_joint") for s in ("left", "right")]
    assert c.q[:, knees].min() > 0.1
    assert np.all(c.q[:, 2] == 0.0) and np.all(c.v[:, 2] == 0.0) and np.all(c.a[:, 2] == 0.0)


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_velocities_and_accelerations_match_central_differences(name: str, cycles: dict[str, PlannedCycle]) -> None:
    gait, params = PRESETS[name]
    t = np.linspace(0.0, params.Tc, 1001)
    # Central differences are second-order only where the motion is C3: the jerk jumps at the contact
    # events and at mid-swing, where the swing's pieces hand over (the motion is C2 there: the next test),
    # so those instants are left out.
    events = tuple(sorted(set(event_times(gait, params).values()) | {0.5 * (params.Td + params.Tc)}))
    ev, ea = finite_difference_errors(gait, params, t, events)
    assert ev < 1e-6
    assert ea < 1e-5


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_velocities_and_accelerations_are_continuous_at_every_contact_event(name: str) -> None:
    # C2 everywhere (the paper: "first and second derivative continuity"), contact events and the seam
    # between cycles included: one-sided limits 1e-9 s apart agree at every event and on a fine grid.
    gait, params = PRESETS[name]
    eps = 1e-9
    events = np.array(sorted(set(event_times(gait, params).values())))
    t = np.concatenate([np.linspace(0.0, params.Tc, 4001), events, events + params.Tc])
    _, v_lo, a_lo = plan_state(gait, params, t - eps)
    _, v_hi, a_hi = plan_state(gait, params, t + eps)
    assert np.abs(v_hi - v_lo).max() < 1e-6
    assert np.abs(a_hi - a_lo).max() < 1e-5
    assert plan_cycle(gait, params).discontinuities == ()


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_joint_accelerations_change_by_less_than_1_rad_s2_per_ms_sample(name: str) -> None:
    gait, params = PRESETS[name]
    t = np.arange(round(params.Tc / 1e-3) + 1) * 1e-3  # one cycle and the first sample of the next
    a = plan_state(gait, params, t)[2]
    assert np.abs(np.diff(a, axis=0)).max() < 1.0


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_the_cycle_is_periodic_with_the_legs_swapped_and_shifted_by_d(name: str) -> None:
    assert periodicity_error(*PRESETS[name]) < 1e-9


def test_locked_toes_and_declared_discontinuities(cycles: dict[str, PlannedCycle]) -> None:
    assert cycles["A_D0.5"].locked_joints == ("left_toe_joint", "right_toe_joint")
    assert cycles["B_D0.5"].locked_joints == ("left_toe_joint", "right_toe_joint")
    assert cycles["C_D0.5"].locked_joints == ()
    assert all(c.discontinuities == () for c in cycles.values())


def test_samples_cover_the_cycle_and_arrays_are_read_only(cycles: dict[str, PlannedCycle]) -> None:
    c = cycles["C_D0.5"]
    assert c.t.shape == (2000,) and c.t[0] == 0.0 and c.t[-1] == pytest.approx(1.999)
    assert c.q.shape == c.v.shape == c.a.shape == (2000, 11)
    assert c.contacts.shape == (2000, 6) and c.contacts.dtype == bool
    for arr in (c.t, c.q, c.v, c.a, c.phase, c.contacts, c.support_min_x, c.support_max_x, c.contact_positions):
        assert not arr.flags.writeable
    coarse = plan_cycle("A", PRESETS["A_D0.3"][1], dt=0.3)
    np.testing.assert_allclose(coarse.t, np.arange(7) * 0.3)


def test_plan_state_of_a_later_step_is_the_first_shifted_with_legs_swapped() -> None:
    gait, params = PRESETS["C_D0.5"]
    q0, v0, _ = plan_state(gait, params, 0.3)
    q3, v3, _ = plan_state(gait, params, 0.3 + 3 * params.Tc)
    np.testing.assert_allclose(q3[0], q0[0] + 3 * params.D, atol=1e-12)
    np.testing.assert_allclose(q3[3:7], q0[7:11], atol=1e-12)
    np.testing.assert_allclose(v3[7:11], v0[3:7], atol=1e-12)


# ------------------------------------------------------------------ errors
def test_an_unreachable_stance_names_the_gait_time_and_leg_lengths() -> None:
    params = PRESETS["A_D0.5"][1].replace(H=1.0)
    with pytest.raises(UnreachableStance) as info:
        plan_cycle("A", params)
    err = info.value
    assert err.gait == "A" and 0.0 <= err.time_s <= params.Tc
    assert err.required_m > err.available_m == pytest.approx(params.max_leg_extension * HEUBR1.leg_length)
    assert "gait A" in str(err)


def test_alpha_must_match_the_robot() -> None:
    with pytest.raises(InvalidParameter) as info:
        plan_cycle("A", GaitParameters(alpha=0.5))
    assert info.value.field == "alpha"


def test_bad_gait_and_dt_are_rejected() -> None:
    with pytest.raises(InvalidParameter):
        plan_cycle("D", GaitParameters())
    with pytest.raises(InvalidParameter) as info:
        plan_cycle("A", PRESETS["A_D0.3"][1], dt=-1.0)
    assert info.value.field == "dt"


# ------------------------------------------------------------------ property-based
@st.composite
def gait_cases(draw: st.DrawFn) -> tuple[str, GaitParameters]:
    a = HEUBR1.alpha
    gait = draw(st.sampled_from("ABC"))
    D = draw(st.floats(0.05, 0.7))
    H = draw(st.floats(0.7, 1.05))
    Tc = draw(st.floats(0.8, 3.0))
    beta = draw(st.floats(0.15, 0.85))
    psi1 = draw(st.floats(0.2, math.pi / 2 - a - 1e-3))
    phi1 = draw(st.floats(-a + 1e-3, psi1 - 1e-3))
    order = draw(st.sampled_from(["paper", "legacy"]))
    # gait C in the paper's order has the front foot flat at Th (Table I); B and the legacy order may be earlier
    ff = 1.0 if (gait == "C" and order == "paper") else draw(st.floats(0.1, 1.0))
    kw = dict(
        D=D,
        H=H,
        Tc=Tc,
        beta=beta,
        mu=draw(st.floats(0.85, 1.0)),
        x_h1=draw(st.floats(-0.5 * D, 0.5 * D)),
        x_h3=draw(st.floats(-0.5 * D, 0.5 * D)),
        varphi1=draw(st.floats(a - math.pi / 2 + 1e-3, -1e-3)),
        psi1=psi1,
        phi1=phi1,
        gamma=draw(st.floats(-math.pi + 1e-3, -math.pi / 2 - 1e-3)),
        clearance=draw(st.floats(0.005, 0.1)),
        foot_flat_fraction=ff,
        heel_off_fraction=draw(st.floats(0.0, 0.9) if order == "legacy" else st.floats(0.0, 0.99 * ff)),
        event_order=order,
        dt=0.01,
    )
    return gait, GaitParameters(**kw)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gait_cases())
def test_every_admissible_draw_plans_a_valid_cycle_or_raises_a_documented_error(case: tuple) -> None:
    gait, params = case
    try:
        cycle = plan_cycle(gait, params)
    except (UnreachableStance, GroundPenetration) as e:
        assert isinstance(e, HeubrGaitError) and str(e).startswith(f"gait {gait}")
        return
    for arr in (cycle.q, cycle.v, cycle.a, cycle.contact_positions):
        assert np.all(np.isfinite(arr))
    assert max_contact_slip(cycle) < 1e-9
    assert cycle.contact_positions[..., 1].min() >= -1e-9
    assert swing_sole_height_at_mid_swing(gait, params) >= params.clearance - 1e-12
    assert periodicity_error(gait, params) < 1e-9
    expected, planned = knot_positions(gait, params), planned_knots(gait, params)
    for key in expected:
        np.testing.assert_allclose(planned[key], expected[key], atol=1e-12)
    knees = cycle.q[:, [4, 8]]
    assert knees.min() > 0.0
    # C2 at the events and at mid-swing (the swing splines join rest to rest there): the jerk jumps, so the
    # finite differences are not compared within 3 steps of them (a grid point can fall on mid-swing)
    mid_swing = 0.5 * (params.Td + params.Tc)
    events = tuple(sorted({*event_times(gait, params).values(), mid_swing}))
    ev, ea = finite_difference_errors(gait, params, np.linspace(0.0, params.Tc, 101), events)
    assert ev < 1e-4 and ea < 1e-3


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_contacts_are_the_points_of_each_foots_mode(name):
    """contacts_at (read from the intervals) against modes_at (the mode names) at every 1 ms and each event."""
    from heubr_gait.planning.contacts import _POINTS_ON_GROUND, modes_at

    gait, params = PRESETS[name]
    t = np.concatenate([np.arange(0.0, params.Tc, 0.001), list(event_times(gait, params).values())])
    t = t[t < params.Tc]
    modes = modes_at(gait, params, t)
    pairs = zip(modes["left"], modes["right"], strict=True)
    expected = np.array([_POINTS_ON_GROUND[left] + _POINTS_ON_GROUND[right] for left, right in pairs])
    np.testing.assert_array_equal(contacts_at(gait, params, t), expected)
    assert expected.any(axis=1).all() and (~expected).any()


# ------------------------------------------------------------------ the compiled check in the planner
@pytest.mark.parametrize("name", PRESET_NAMES)
def test_sparse_planning_refuses_exactly_the_candidates_the_numpy_check_refuses(name: str) -> None:
    """plan_cycles at dt = 10 ms (the compiled reach and ground check) against the numpy reference's failures
    on the samples and the check grid: the same candidates refused, with the same errors (type, message)."""
    import dataclasses

    from heubr_gait.planning.cycle import _CHECK_SAMPLES, _sample_times, plan_cycles

    gait, params = PRESETS[name]
    candidates = [
        dataclasses.replace(params, H=params.H + dh, x_h1=params.x_h1 + dx, psi1=psi1)
        for dh in (-0.05, 0.0, 0.08, 0.25)
        for dx in (-0.05, 0.0, 0.05)
        for psi1 in (params.psi1, 1.09)
    ]
    got = plan_cycles(gait, candidates, dt=0.01, errors="return")
    plan = ReferencePlan(gait, candidates, HEUBR1)
    s = np.stack([np.concatenate([_sample_times(p, 0.01), np.linspace(0.0, p.Tc, _CHECK_SAMPLES)]) for p in candidates])
    expected = plan.failures(s)
    for e, g in zip(expected, got, strict=True):
        if e is None:
            assert isinstance(g, PlannedCycle)
        else:
            assert type(g) is type(e) and str(g) == str(e)
    refused = sum(e is not None for e in expected)
    assert 0 < refused < len(candidates)


def test_plan_state_raises_the_error_of_the_numpy_check_on_the_grid() -> None:
    from heubr_gait.planning.cycle import _CHECK_SAMPLES

    gait, params = PRESETS["C_D0.5"]
    unreachable = params.replace(H=1.2)
    with pytest.raises(UnreachableStance) as info:
        plan_state(gait, unreachable, 0.1)
    grid = np.linspace(0.0, unreachable.Tc, _CHECK_SAMPLES)[None]
    (expected,) = CyclePlan(gait, unreachable, HEUBR1).batch.failures(grid)
    assert isinstance(expected, UnreachableStance) and str(info.value) == str(expected)


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_plan_state_at_the_samples_is_the_planned_cycle_to_the_last_bit(name: str) -> None:
    """plan_state, contact_points_in_world and planned_knots take plan_cycle's compiled path: at the samples
    of the 10 ms cycle they give its q, v, a and contact points bit for bit, and the knots' hip is
    plan_state's."""
    gait, params = PRESETS[name]
    cycle = plan_cycle(gait, params, dt=0.01)
    q, v, a = plan_state(gait, params, cycle.t)
    for mine, planned in ((q, cycle.q), (v, cycle.v), (a, cycle.a)):
        np.testing.assert_array_equal(mine, planned)
    np.testing.assert_array_equal(contact_points_in_world(gait, params, cycle.t), cycle.contact_positions)
    knots = np.array(knot_times(params)[:3])  # in [0, Tc): plan_state's cycle, not the next one's
    np.testing.assert_array_equal(planned_knots(gait, params)["hip"][:3], plan_state(gait, params, knots)[0][:, :2])


@pytest.mark.parametrize("call", [plan_state, contact_points_in_world])
def test_the_state_at_a_time_takes_the_robot_and_refuses_its_bare_parameters_naming_the_call(call):
    gait, params = PRESETS["C_D0.5"]
    given, default = call(gait, params, 0.3, robot=heubr_gait.robot()), call(gait, params, 0.3)
    np.testing.assert_array_equal(np.asarray(given), np.asarray(default))  # None is HEUBR_1
    with pytest.raises(InvalidParameter) as info:
        call(gait, params, 0.3, robot=HEUBR1)  # its RobotParameters: no limits, no foot geometry of a Robot
    assert "hg.robot(" in str(info.value) and "\n" not in str(info.value)
