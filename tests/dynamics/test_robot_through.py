"""One Robot through the library: a cycle carries the robot it was planned for into its dynamics and limits.

Another robot passed to the dynamics is refused, naming both; a cycle planned for Talos gets Talos's mass
(its mean vertical ground reaction over a cycle is its weight); a Robot pickles by name and toe split.
"""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pinocchio as pin
import pytest

import heubr_gait as hg
from heubr_gait.analysis.cases import scaled_parameters
from heubr_gait.robots.catalogue import MEMBERS
from heubr_gait.robots.params import GRAVITY_MPS2
from heubr_gait.robots.toe import ToeSplit
from support.robots import NAMED, URDF_MASS_KG, expected

SAMPLES = 2000
"""Samples per cycle, ``dt = Tc / SAMPLES``: a whole period sampled evenly, so the mean over the samples of the
COM's vertical acceleration is zero to the sampling's rounding (about 1e-7 of g)."""


def _cycle(name: str, preset: str = "C_D0.5", samples: int = SAMPLES) -> hg.PlannedCycle:
    r = hg.robot(name)
    gait, params = hg.PRESETS[preset]
    params = scaled_parameters(r, params)
    return hg.plan_cycle(gait, params, dt=params.Tc / samples, robot=r)


@pytest.fixture(scope="module")
def talos_cycle() -> hg.PlannedCycle:
    return _cycle("talos", samples=100)


def test_the_dynamics_refuse_a_robot_other_than_the_cycles_naming_both(talos_cycle):
    heubr1 = hg.robot("heubr1")
    for call in (
        lambda: hg.cycle_dynamics(talos_cycle, robot=heubr1),
        lambda: hg.cycle_dynamics_batch([talos_cycle], robot=heubr1),
    ):
        with pytest.raises(hg.InvalidParameter) as e:
            call()
        message = str(e.value)
        assert "robot = robot('heubr1')" in message and "planned for Talos, robot('talos'), not HEUBR_1" in message
        assert "drop robot=" in message and "\n" not in message


def test_a_batch_of_cycles_planned_for_two_robots_is_refused_naming_the_odd_one(talos_cycle):
    heubr1_cycle = hg.plan_cycle("C_D0.5", dt=0.02)
    with pytest.raises(hg.InvalidParameter) as e:
        hg.cycle_dynamics_batch([talos_cycle, heubr1_cycle])
    assert "cycles[1].robot = robot('heubr1')" in str(e.value)
    assert "cycles[0] was planned for Talos, robot('talos')" in str(e.value)


def test_a_result_refuses_another_robots_limits_and_model(talos_cycle):
    dyn = hg.cycle_dynamics(talos_cycle)
    assert dyn.robot is hg.robot("talos")
    assert dyn.limit_check() == dyn.limit_check(hg.limits_from_urdf(robot=hg.robot("talos")))
    with pytest.raises(hg.InvalidParameter, match="the motion is of talos"):  # another robot's limits
        dyn.limit_check(hg.limits_from_urdf())
    anonymous = dataclasses.replace(hg.limits_from_urdf(), robot="")  # HEUBR_1's numbers, built by hand
    assert dyn.limit_check() != dyn.limit_check(anonymous)  # HEUBR_1's limits differ
    with pytest.raises(hg.InvalidParameter, match="motion was analysed for Talos"):
        dyn.limit_check(hg.robot("heubr1"))
    with pytest.raises(hg.InvalidParameter, match="motion was analysed for Talos"):
        dyn.eom_residual(hg.robot("heubr1"))
    assert np.abs(dyn.eom_residual()).max() < 1e-6


SPLIT_FAILS = ("simple_humanoid", "human")
"""The robots whose scaled C_D0.5 has samples the force split cannot carry (docs/robots.md: 2 of 4 stable)."""


@pytest.mark.parametrize("name", [n for n in NAMED if n not in SPLIT_FAILS])
def test_a_cycles_mean_vertical_ground_reaction_is_its_own_robots_weight(name):
    mass_kg = expected({"heubr1": 27.0, **URDF_MASS_KG}, name, "its mass (URDF_MASS_KG)", NAMED)
    # momentum balance over a periodic cycle: the mean of sum f_z is m g (the COM's vertical velocity is periodic)
    cycle = _cycle(name)
    assert cycle.robot is hg.robot(name) and len(cycle.t) == SAMPLES
    mass = pin.computeTotalMass(hg.robot(name).model)
    assert mass == pytest.approx(mass_kg, abs=0.005)
    for dyn in (hg.cycle_dynamics(cycle), hg.cycle_dynamics_batch([cycle])[0]):
        assert dyn.robot is cycle.robot and dyn.valid.all()
        mean_fz = dyn.contact_forces[:, :, 1].sum(axis=1).mean()
        assert mean_fz == pytest.approx(mass * GRAVITY_MPS2, rel=1e-6)


@pytest.mark.parametrize("name", SPLIT_FAILS)
def test_a_robot_whose_split_cannot_carry_its_scaled_c_case_has_invalid_samples_and_says_so(name):
    assert set(SPLIT_FAILS) <= set(NAMED)
    cycle = _cycle(name)
    for dyn in (hg.cycle_dynamics(cycle), hg.cycle_dynamics_batch([cycle])[0]):
        assert 0 < dyn.n_invalid < len(cycle.t) and dyn.n_invalid == int((~dyn.valid).sum())


def test_plan_cycles_and_run_case_carry_the_robot():
    talos = hg.robot("talos")
    gait, params = hg.PRESETS["C_D0.5"]
    params = scaled_parameters(talos, params)
    cycles = hg.plan_cycles(gait, [params, params.replace(x_h1=params.x_h1 + 0.005)], dt=0.02, robot=talos)
    assert [c.robot for c in cycles] == [talos, talos]
    result = hg.run_case(hg.Case("talos_C", gait, params), dt=0.02, robot=talos)
    assert result.cycle.robot is talos and result.dynamics.robot is talos
    assert result.limit_violations() == result.limit_violations(talos)
    with pytest.raises(hg.InvalidParameter, match="case was analysed for Talos"):
        result.limit_violations(hg.robot("heubr1"))
    with pytest.raises(hg.InvalidParameter, match='robot=hg.robot\\("talos"\\)'):
        hg.plan_cycles(gait, [params], dt=0.02, robot="talos")


@pytest.mark.parametrize("name", NAMED)
def test_a_robot_pickles_as_its_name_and_comes_back_the_same(name):
    r = hg.robot(name)
    r.model  # noqa: B018  (its Pinocchio model loaded: not pickled)
    data = pickle.dumps(r)
    assert b"RobotParameters" not in data and len(data) < 1000
    assert pickle.loads(data) is r


def test_a_robot_with_its_own_toe_split_or_urdf_pickles_and_comes_back_equal(tmp_path):
    split = hg.robot("talos", ToeSplit(ball_fraction=0.95)).with_urdf_in(tmp_path / "talos")
    own = hg.robot("heubr1").with_urdf(hg.default_urdf_path())
    for r in (split, own):
        assert b"RobotParameters" not in pickle.dumps(r)  # by name, toe split and URDF location
        back = pickle.loads(pickle.dumps(r))
        assert back == r and hash(back) == hash(r) and back.urdf_path() == r.urdf_path()
        assert back.params == r.params and back.toe == r.toe
    assert split != hg.robot("talos") and own != hg.robot("heubr1")
    assert repr(own) == f"robot('heubr1').with_urdf({str(hg.default_urdf_path())!r})"


def test_a_robot_its_name_does_not_rebuild_pickles_field_by_field():
    heubr1 = hg.robot("heubr1")
    longer_foot = dataclasses.replace(
        heubr1, params=dataclasses.replace(heubr1.params, l_toe=heubr1.params.l_toe * 1.1)
    )
    back = pickle.loads(pickle.dumps(longer_foot))
    assert back == longer_foot and back != heubr1 and back.params.l_toe == longer_foot.params.l_toe


def test_a_cycle_pickles_with_its_robot_and_gives_the_same_dynamics(talos_cycle):
    back = pickle.loads(pickle.dumps(talos_cycle))
    assert back.robot is hg.robot("talos")
    np.testing.assert_array_equal(hg.cycle_dynamics(back).tau, hg.cycle_dynamics(talos_cycle).tau)


def test_robot_robot_names_and_robot_are_exported_from_the_package():
    for name in ("Robot", "robot", "robot_names"):
        assert name in hg.__all__
    assert hg.__all__ == sorted(hg.__all__)
    assert isinstance(hg.robot("g1"), hg.Robot)
    # the registry: HEUBR_1 first, then Talos, G1 and every member of the catalogue, each a Robot of its name
    assert hg.robot_names() == ("heubr1", "talos", "g1", *MEMBERS)
    assert all(hg.robot(name).name == name for name in hg.robot_names())
