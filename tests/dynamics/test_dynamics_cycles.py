"""Inverse dynamics along the planned cycles of the paper's four cases, cross-checked independently."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import heubr_gait as hg
from heubr_gait.dynamics.force_split import cone_inequalities, split_forces
from heubr_gait.dynamics.inverse import CycleDynamics, cycle_dynamics, sample_terms, zmp_from_momentum_rate
from heubr_gait.gaits import PRESETS
from heubr_gait.planning.cycle import PlannedCycle, plan_cycle
from heubr_gait.robots.paper_coords import paper_from_configuration, paper_from_velocity, pinocchio_from_paper_matrix
from support import lagrange9

ROBOT = hg.robot()
CASES = sorted(PRESETS)


@pytest.fixture(scope="module")
def analysed() -> dict[str, tuple[PlannedCycle, CycleDynamics]]:
    out = {}
    for name in CASES:
        gait, params = PRESETS[name]
        cycle = plan_cycle(gait, params)
        out[name] = (cycle, cycle_dynamics(cycle, robot=ROBOT, force_split="min-torque"))
    return out


@pytest.mark.parametrize("name", CASES)
def test_the_equations_of_motion_hold_at_every_sample_base_rows_included(analysed, name):
    _, dyn = analysed[name]
    residual = dyn.eom_residual(ROBOT)
    assert np.abs(residual[:, :3]).max() < 1e-8
    assert np.abs(residual).max() < 1e-8


@pytest.mark.parametrize("name", CASES)
def test_normal_forces_are_non_negative_and_inside_the_friction_cone(analysed, name):
    _, dyn = analysed[name]
    assert dyn.valid.all()
    fx, fz = dyn.contact_forces[:, :, 0], dyn.contact_forces[:, :, 1]
    assert fz.min() >= -1e-9
    assert (np.abs(fx) <= dyn.friction * fz + 1e-9).all()
    # points off the ground carry nothing
    assert np.all(dyn.contact_forces[~dyn.contacts] == 0.0)


@pytest.mark.parametrize("name", CASES)
def test_the_two_zmps_agree_at_every_valid_sample(analysed, name):
    _, dyn = analysed[name]
    assert np.abs(dyn.cop_x[dyn.valid] - dyn.zmp_x[dyn.valid]).max() < 1e-6


@pytest.mark.parametrize("name", CASES)
def test_the_base_wrench_zmp_equals_the_centroidal_momentum_rate_zmp(analysed, name):
    cycle, dyn = analysed[name]
    model, data = ROBOT.model, ROBOT.data
    for k in range(0, len(cycle.t), 50):
        x = zmp_from_momentum_rate(model, data, cycle.q[k], cycle.v[k], cycle.a[k])
        assert x == pytest.approx(dyn.zmp_x[k], abs=1e-9)


@pytest.mark.parametrize("name", CASES)
def test_the_paper_cases_are_stable_with_the_zmp_inside_the_support(analysed, name):
    _, dyn = analysed[name]
    assert dyn.stable
    assert dyn.min_margin_m > 0.0
    inside = (dyn.zmp_x >= dyn.support_min_x) & (dyn.zmp_x <= dyn.support_max_x)
    assert inside.all()


@pytest.mark.parametrize("name", CASES)
def test_joint_torques_agree_with_the_hand_derived_lagrangian_and_j_transpose_f(analysed, name):
    """tau from Pinocchio equals the 9-link Lagrangian M qdd + C + G - sum J^T f, mapped to joints."""
    cycle, dyn = analysed[name]
    A, _ = pinocchio_from_paper_matrix()
    for k in range(0, len(cycle.t), 25):
        p = paper_from_configuration(cycle.q[k])
        pd = paper_from_velocity(cycle.v[k])
        pdd = paper_from_velocity(cycle.a[k])
        generalised = lagrange9.inverse_dynamics(p, pd, pdd)
        for c, contact in enumerate(hg.CONTACT_NAMES):
            if dyn.contacts[k, c]:
                generalised = generalised - lagrange9.contact_jacobian(p, contact).T @ dyn.contact_forces[k, c]
        # generalised = A^T S^T tau  =>  S^T tau = A^{-T} generalised
        actuated = np.linalg.solve(A.T, generalised)
        assert np.abs(actuated[:3]).max() < 1e-6  # the base is not actuated
        assert np.abs(actuated[3:] - dyn.tau[k]).max() < 1e-6


@pytest.mark.parametrize("name", CASES)
def test_the_batched_split_is_the_qp_optimum_found_by_proxsuite(analysed, name):
    cycle, dyn = analysed[name]
    terms = sample_terms(ROBOT, cycle.q, cycle.v, cycle.a)
    driving = np.array([3 + i for i, j in enumerate(hg.JOINT_NAMES) if j not in cycle.locked_joints])
    worst = 0.0
    for k in range(0, len(cycle.t), 40):
        on = np.flatnonzero(cycle.contacts[k])
        Jt = terms.jacobians[k][on].reshape(2 * len(on), -1).T
        ref = split_forces(Jt[:3], terms.tau_full[k, :3], Jt[driving], terms.tau_full[k, driving], dyn.friction)
        tau_ref = terms.tau_full[k, 3:] - Jt[3:] @ ref.forces.reshape(-1)
        worst = max(worst, float(np.abs(tau_ref - dyn.tau[k]).max()))
    assert worst < 1e-6


def test_the_batched_split_agrees_with_a_generic_qp_wrapper():
    qpsolvers = pytest.importorskip("qpsolvers")
    gait, params = PRESETS["C_D0.5"]
    cycle = plan_cycle(gait, params)
    dyn = cycle_dynamics(cycle, robot=ROBOT, force_split="min-torque")
    terms = sample_terms(ROBOT, cycle.q, cycle.v, cycle.a)
    driving = np.array([3 + i for i in range(8)])
    for k in range(0, len(cycle.t), 100):
        on = np.flatnonzero(cycle.contacts[k])
        Jt = terms.jacobians[k][on].reshape(2 * len(on), -1).T
        Jd, bd = Jt[driving], terms.tau_full[k, driving]
        n2 = Jt.shape[1]
        H = Jd.T @ Jd
        H = H + 1e-6 * max(1.0, np.trace(H) / n2) * np.eye(n2)
        C = cone_inequalities(len(on), dyn.friction)
        x = qpsolvers.solve_qp(
            H,
            -Jd.T @ bd,
            G=-C,
            h=np.zeros(len(C)),
            A=Jt[:3],
            b=terms.tau_full[k, :3],
            solver="proxqp",
            eps_abs=1e-11,
            eps_rel=0.0,
        )
        assert x is not None
        tau_ref = terms.tau_full[k, 3:] - Jt[3:] @ x
        assert np.abs(tau_ref - dyn.tau[k]).max() < 1e-5


@pytest.mark.parametrize(("name", "changes"), [("A_D0.5", {"Tc": 0.6}), ("C_D0.5", {"Tc": 0.8})])
def test_a_fast_cycle_is_reported_unstable_with_its_samples_and_margin(name, changes):
    gait, params = PRESETS[name]
    cycle = plan_cycle(gait, params.replace(**changes))
    # the cone-geometry criterion below is that of the unbounded (minimum-torque) split; the smooth split's
    # ramps may forbid a split that the geometry allows (tests/dynamics/test_force_distributions.py)
    dyn = cycle_dynamics(cycle, robot=ROBOT, force_split="min-torque")
    assert not dyn.stable
    assert dyn.min_margin_m < 0.0
    assert dyn.n_invalid > 0
    assert len(dyn.unstable_times_s) >= dyn.n_invalid
    # the valid samples still satisfy the equations of motion and the cone
    fz = dyn.contact_forces[:, :, 1]
    assert fz[dyn.valid].min() >= -1e-9
    # For points on the ground z = 0 a split inside the cone exists iff F_z > 0, |F_x| <= mu F_z and the
    # ZMP lies in the support: the flags must be exactly the samples that break one of these.
    terms = sample_terms(ROBOT, cycle.q, cycle.v, cycle.a)
    fx_total, fz_total = terms.tau_full[:, 0], terms.tau_full[:, 1]
    hull_min = np.where(cycle.contacts, terms.points[:, :, 0], np.inf).min(axis=1)
    hull_max = np.where(cycle.contacts, terms.points[:, :, 0], -np.inf).max(axis=1)
    clear = 1e-6
    surely_ok = (fz_total > clear) & (np.abs(fx_total) < dyn.friction * fz_total - clear)
    surely_ok &= (dyn.zmp_x > hull_min + clear) & (dyn.zmp_x < hull_max - clear)
    surely_bad = (fz_total < -clear) | (np.abs(fx_total) > dyn.friction * fz_total + clear)
    surely_bad |= (dyn.zmp_x < hull_min - clear) | (dyn.zmp_x > hull_max + clear)
    assert dyn.valid[surely_ok].all()
    assert not dyn.valid[surely_bad].any()
    assert surely_bad.sum() > 0


def test_total_normal_force_equals_weight_plus_vertical_momentum_rate(analysed):
    cycle, dyn = analysed["B_D0.5"]
    model, data = ROBOT.model, ROBOT.data
    mass = pin.computeTotalMass(model)
    for k in range(0, len(cycle.t), 100):
        pin.computeCentroidalMomentumTimeVariation(model, data, cycle.q[k], cycle.v[k], cycle.a[k])
        expected = data.dhg.linear[2] + mass * 9.81
        assert dyn.contact_forces[k, :, 1].sum() == pytest.approx(expected, abs=1e-8)
