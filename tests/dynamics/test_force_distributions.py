"""Every force distribution satisfies the equations of motion, the cone and the two ZMPs; the smooth one moves
load continuously (no torque jumps at contact events)."""

from __future__ import annotations

import numpy as np
import pytest

from heubr_gait.analysis.cases import PAPER_CASES
from heubr_gait.dynamics.distributions import FORCE_DISTRIBUTIONS, SmoothTransfer, force_distribution
from heubr_gait.dynamics.energy import max_torque_step_nm
from heubr_gait.dynamics.inverse import cycle_dynamics
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.planning.contacts import contact_timing
from heubr_gait.planning.cycle import plan_cycle
from heubr_gait.planning.gait_params import PRESETS
from heubr_gait.robots import robot

ROBOT = robot()
CASES = sorted(PRESETS)
CYCLES = {name: plan_cycle(*PRESETS[name]) for name in CASES}


@pytest.fixture(scope="module")
def analysed():
    return {(m, n): cycle_dynamics(CYCLES[n], robot=ROBOT, force_split=m) for m in FORCE_DISTRIBUTIONS for n in CASES}


@pytest.mark.parametrize("method", sorted(FORCE_DISTRIBUTIONS))
@pytest.mark.parametrize("name", CASES)
def test_every_method_satisfies_the_equations_of_motion_the_cone_and_both_zmps(analysed, method, name):
    dyn = analysed[(method, name)]
    assert dyn.force_distribution == method and dyn.valid.all()
    residual = dyn.eom_residual(ROBOT)[::20]  # recomputed from scratch per sample (every 20th)
    assert np.abs(residual).max() < 1e-8
    fx, fz = dyn.contact_forces[..., 0], dyn.contact_forces[..., 1]
    assert fz.min() >= -1e-9 and (np.abs(fx) <= dyn.friction * fz + 1e-9).all()
    assert np.all(dyn.contact_forces[~dyn.contacts] == 0.0)
    assert np.abs(dyn.cop_x - dyn.zmp_x).max() < 1e-6


class _R:  # what max_torque_step_nm reads
    def __init__(self, dyn):
        self.dynamics = dyn


@pytest.mark.parametrize("name", list(PAPER_CASES))
def test_the_smooth_split_changes_no_driving_torque_by_more_than_1_nm_per_ms(analysed, name):
    smooth = max_torque_step_nm(_R(analysed[("smooth", name)]))
    sharp = max_torque_step_nm(_R(analysed[("min-torque", name)]))
    assert smooth < 1.0
    assert sharp > 20.0  # the minimum-torque split jumps at lift-off or heel strike (measured 25-44 N m)
    # recomputed by hand over the samples of the cycle (the seam is in max_torque_step_nm)
    dyn = analysed[("smooth", name)]
    drive = [i for i in range(8) if i not in (3, 7)] if dyn.locked_joints else list(range(8))
    assert np.abs(np.diff(dyn.tau[:, drive], axis=0)).max() <= smooth + 1e-12


def test_the_smooth_split_cuts_the_toe_presets_torque_steps_by_more_than_20_times(analysed):
    """C_D0.5_toe, whose toe bends 1.18 rad at lift-off, is not held to the four cases' 1 N m (docs/dynamics.md)."""
    smooth = max_torque_step_nm(_R(analysed[("smooth", "C_D0.5_toe")]))
    sharp = max_torque_step_nm(_R(analysed[("min-torque", "C_D0.5_toe")]))
    assert sharp > 20.0 and smooth < sharp / 20.0


@pytest.mark.parametrize("name", ["A_D0.5", "C_D0.5"])
def test_the_smooth_split_unloads_a_contact_before_it_lifts_and_loads_it_after_it_lands(analysed, name):
    dyn = analysed[("smooth", name)]
    cycle = CYCLES[name]
    since, until = contact_timing(cycle.gait, cycle.params, cycle.t)
    fz = dyn.contact_forces[..., 1]
    near = dyn.contacts & (np.minimum(since, until) < 2e-3)  # within two samples of touchdown or lift-off
    assert near.any()
    assert fz[near].max() < 3.0  # [N]; the bound alone allows 10 m g w = 5.3 N there
    # the minimum-torque split carries tens of newtons at the same samples
    assert analysed[("min-torque", name)].contact_forces[..., 1][near].max() > 20.0


def test_far_from_every_transition_the_smooth_split_is_the_minimum_torque_split(analysed):
    cycle = CYCLES["C_D0.5"]
    since, until = contact_timing(cycle.gait, cycle.params, cycle.t)
    calm = np.all(~cycle.contacts | (np.minimum(since, until) > 0.2), axis=1)  # w = 1 on every contact
    assert calm.sum() > 300
    a, b = analysed[("smooth", "C_D0.5")], analysed[("min-torque", "C_D0.5")]
    np.testing.assert_allclose(a.tau[calm], b.tau[calm], atol=1e-6)


@pytest.mark.parametrize("bad", [0.0, -0.1, 1.5, float("nan"), "0.2", True])
def test_a_bad_transition_time_is_refused(bad):
    with pytest.raises(InvalidParameter) as info:
        SmoothTransfer(bad)  # type: ignore[arg-type]
    assert info.value.field == "transition_s"


def test_an_unknown_method_is_refused_listing_the_known_ones():
    with pytest.raises(InvalidParameter) as info:
        force_distribution("sharp")
    assert "min-torque" in info.value.bound and "smooth" in info.value.bound
    with pytest.raises(InvalidParameter):
        force_distribution("min-torque", transition_s=0.2)


def test_inverse_dynamics_refuses_the_smooth_split_without_contact_timing():
    from heubr_gait.dynamics.inverse import inverse_dynamics

    c = CYCLES["A_D0.3"]
    with pytest.raises(InvalidParameter) as info:
        inverse_dynamics(c.t, c.q, c.v, c.a, c.contacts, c.support_min_x, c.support_max_x, force_split="smooth")
    assert info.value.field == "contact_timing"
