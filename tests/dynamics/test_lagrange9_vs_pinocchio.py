"""The hand-derived 9-link model (tests/support/lagrange9.py) against Pinocchio on the URDF.

Pinocchio works in q = A p + b, v = A pdot, a = A pddot
(heubr_gait.robots.paper_coords.pinocchio_from_paper_matrix); its generalised forces
map to the paper's coordinates as A^T f_pin and its mass matrix as A^T M A.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.robots.model import load
from heubr_gait.robots.paper_coords import bar_angles_zero, pinocchio_from_paper_matrix
from heubr_gait.robots.params import CONTACT_NAMES, GRAVITY_MPS2, HEUBR1, RobotParameters
from heubr_gait.robots.urdf import write_urdf
from support import lagrange9 as hand

N_STATES = 200
SEED = 20240905
A_MAP, B_MAP = pinocchio_from_paper_matrix(HEUBR1.alpha)

# The largest errors seen, reported by test_the_largest_errors_are_printed_for_the_record.
MAX_ERRORS: dict[str, float] = {}


def _record(name: str, value: float) -> None:
    MAX_ERRORS[name] = max(MAX_ERRORS.get(name, 0.0), float(value))


def _random_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n states (p, pdot, pddot): bar angles within +-0.8 rad of the zero pose (trunk +-0.3 rad)."""
    rng = np.random.default_rng(seed)
    spread = np.array([0.8, 0.8, 0.8, 0.8, 0.3, 0.8, 0.8, 0.8, 0.8])
    p = np.empty((n, 11))
    p[:, 0] = rng.uniform(-1.0, 1.0, n)
    p[:, 1] = rng.uniform(0.6, 1.1, n)
    p[:, 2:] = bar_angles_zero(HEUBR1.alpha) + rng.uniform(-1.0, 1.0, (n, 9)) * spread
    pdot = np.concatenate([rng.uniform(-1.0, 1.0, (n, 2)), rng.uniform(-3.0, 3.0, (n, 9))], axis=1)
    pddot = np.concatenate([rng.uniform(-3.0, 3.0, (n, 2)), rng.uniform(-10.0, 10.0, (n, 9))], axis=1)
    return p, pdot, pddot


P, PDOT, PDDOT = _random_states(N_STATES, SEED)
STATE_IDS = range(N_STATES)


@pytest.fixture(scope="module")
def robot() -> pin.RobotWrapper:
    return load()


def _pin_state(k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return A_MAP @ P[k] + B_MAP, A_MAP @ PDOT[k], A_MAP @ PDDOT[k]


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300))


@pytest.mark.parametrize("k", STATE_IDS)
def test_the_hand_mass_matrix_equals_pinocchios_crba_in_paper_coordinates(robot: pin.RobotWrapper, k: int) -> None:
    q, _, _ = _pin_state(k)
    m_pin = pin.crba(robot.model, robot.data, q)
    m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
    expected = A_MAP.T @ m_pin @ A_MAP
    err = _rel(hand.mass_matrix(P[k]), expected)
    _record("mass_matrix_rel", err)
    assert err < 1e-9


@pytest.mark.parametrize("k", STATE_IDS)
def test_the_hand_coriolis_and_gravity_vectors_equal_pinocchios(robot: pin.RobotWrapper, k: int) -> None:
    q, v, _ = _pin_state(k)
    g_pin = pin.computeGeneralizedGravity(robot.model, robot.data, q).copy()
    nle = pin.nonLinearEffects(robot.model, robot.data, q, v).copy()
    err_c = _rel(hand.coriolis(P[k], PDOT[k]), A_MAP.T @ (nle - g_pin))
    err_g = _rel(hand.gravity(P[k]), A_MAP.T @ g_pin)
    _record("coriolis_rel", err_c)
    _record("gravity_rel", err_g)
    assert err_c < 1e-9
    assert err_g < 1e-9


@pytest.mark.parametrize("k", STATE_IDS)
def test_the_hand_inverse_dynamics_equals_pinocchios_rnea(robot: pin.RobotWrapper, k: int) -> None:
    q, v, a = _pin_state(k)
    tau_pin = pin.rnea(robot.model, robot.data, q, v, a)
    err = _rel(hand.inverse_dynamics(P[k], PDOT[k], PDDOT[k]), A_MAP.T @ tau_pin)
    _record("inverse_dynamics_rel", err)
    assert err < 1e-9


def _pinocchio_zmp(robot: pin.RobotWrapper, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> tuple[float, float]:
    """ZMP x [m] and vertical ground force [N] from Pinocchio's centroidal momentum rate.

    dh_G (linear dP/dt, angular dL_G/dt about the COM, world axes) moves to the
    world origin as dL_O/dt = dL_G/dt + c x dP/dt. The ground wrench at O is
    f = dP/dt - m g_vec = dP/dt + m g e_z and n_O = dL_O/dt - c x (m g_vec);
    a ground force at (x_zmp, 0, 0) with no pitch moment there gives
    n_O,y = -x_zmp f_z.
    """
    dh = pin.computeCentroidalMomentumTimeVariation(robot.model, robot.data, q, v, a)
    c = robot.data.com[0].copy()
    mass = pin.computeTotalMass(robot.model)
    g_vec = np.array([0.0, 0.0, -GRAVITY_MPS2])
    np.testing.assert_allclose(robot.model.gravity.linear, g_vec, rtol=0, atol=1e-15)
    dp = dh.linear.copy()
    dl_origin = dh.angular + np.cross(c, dp)
    f = dp - mass * g_vec
    n_origin = dl_origin - np.cross(c, mass * g_vec)
    return float(-n_origin[1] / f[2]), float(f[2])


def _zmp_states() -> list[int]:
    """The states whose vertical ground force is at least 0.2 m g (a ZMP far from infinity)."""
    m = HEUBR1.total_mass
    acc = hand.com_accelerations(P, PDOT, PDDOT)
    f_z = np.sum(hand.hand_model().masses_kg * (acc[:, :, 1] + GRAVITY_MPS2), axis=1)
    keep = [k for k in STATE_IDS if f_z[k] >= 0.2 * m * GRAVITY_MPS2]
    return keep


ZMP_STATES = _zmp_states()


def test_most_random_states_are_usable_for_the_zmp_comparison() -> None:
    assert len(ZMP_STATES) >= 150


@pytest.mark.parametrize("k", ZMP_STATES)
def test_the_eq9_zmp_equals_the_zmp_of_pinocchios_centroidal_momentum_rate(robot: pin.RobotWrapper, k: int) -> None:
    q, v, a = _pin_state(k)
    expected, f_z = _pinocchio_zmp(robot, q, v, a)
    got = hand.zmp_eq9(P[k], PDOT[k], PDDOT[k])
    _record("zmp_abs_m", abs(got - expected))
    assert f_z > 0.0
    assert got == pytest.approx(expected, rel=0, abs=1e-9)


def test_the_zmp_sign_of_the_inertia_term_matters_and_thetadd_is_minus_qddot(robot: pin.RobotWrapper) -> None:
    """With thetadd_i = +qddot_i instead of -qddot_i the two ZMPs disagree by 2 sum I qdd / f_z."""
    k = ZMP_STATES[0]
    q, v, a = _pin_state(k)
    expected, f_z = _pinocchio_zmp(robot, q, v, a)
    inertia_term = float(np.sum(hand.hand_model().inertias_kgm2 * PDDOT[k, 2:]))
    wrong = hand.zmp_eq9(P[k], PDOT[k], PDDOT[k]) - 2.0 * inertia_term / f_z
    assert abs(inertia_term / f_z) > 1e-4
    assert abs(wrong - expected) > 1e-4
    assert hand.zmp_eq9(P[k], PDOT[k], PDDOT[k]) == pytest.approx(expected, rel=0, abs=1e-9)


@pytest.mark.parametrize("k", STATE_IDS)
def test_hand_contact_points_and_jacobians_equal_pinocchios_frames(robot: pin.RobotWrapper, k: int) -> None:
    q, _, _ = _pin_state(k)
    model, data = robot.model, robot.data
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    points = hand.contact_points(P[k])
    for name in CONTACT_NAMES:
        fid = model.getFrameId(name)
        xyz = data.oMf[fid].translation
        jac = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[[0, 2], :] @ A_MAP
        err_p = float(np.max(np.abs(points[name] - xyz[[0, 2]])))
        err_j = float(np.max(np.abs(hand.contact_jacobian(P[k], name) - jac)))
        _record("contact_point_abs_m", err_p)
        _record("contact_jacobian_abs", err_j)
        assert err_p < 1e-12
        assert err_j < 1e-12


@pytest.mark.parametrize("k", range(0, N_STATES, 10))
def test_hand_coms_and_link_pitches_equal_pinocchios_links(robot: pin.RobotWrapper, k: int) -> None:
    q, _, _ = _pin_state(k)
    model, data = robot.model, robot.data
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    coms, pitch = hand.com_positions(P[k]), hand.link_pitch(P[k])
    for i, link in enumerate(hand.BAR_LINKS):
        fid = model.getFrameId(link)
        joint = model.frames[fid].parentJoint
        com_world = data.oMi[joint].act(model.inertias[joint].lever)
        rot = data.oMf[fid].rotation
        assert np.max(np.abs(coms[i] - com_world[[0, 2]])) < 1e-12
        assert math.remainder(pitch[i] - math.atan2(rot[0, 2], rot[2, 2]), 2 * math.pi) == pytest.approx(0, abs=1e-12)


def test_the_total_mass_is_27_kg_like_pinocchios(robot: pin.RobotWrapper) -> None:
    assert hand.total_mass() == pytest.approx(27.0, rel=0, abs=1e-12)
    assert pin.computeTotalMass(robot.model) == pytest.approx(27.0, rel=0, abs=1e-12)


@pytest.mark.parametrize("k", range(0, N_STATES, 20))
def test_a_static_pose_has_its_zmp_at_the_com_x(robot: pin.RobotWrapper, k: int) -> None:
    zero = np.zeros(11)
    com = hand.center_of_mass(P[k])
    com_pin = pin.centerOfMass(robot.model, robot.data, A_MAP @ P[k] + B_MAP)
    assert np.max(np.abs(com - com_pin[[0, 2]])) < 1e-12
    assert hand.zmp_eq9(P[k], zero, zero) == pytest.approx(com[0], rel=0, abs=1e-12)


@pytest.mark.parametrize("k", range(0, N_STATES, 10))
def test_the_mass_matrix_is_symmetric_positive_definite(k: int) -> None:
    m = hand.mass_matrix(P[k])
    assert np.max(np.abs(m - m.T)) < 1e-14
    assert np.min(np.linalg.eigvalsh(m)) > 1e-6


@pytest.mark.parametrize("k", range(0, N_STATES, 10))
def test_the_kinetic_energy_equals_the_one_from_finite_differenced_com_motion(k: int) -> None:
    """T = 1/2 pdot^T M pdot against sum m |rdot|^2 / 2 + I qdot^2 / 2 with rdot by central differences."""
    h = 1e-6
    r_plus, r_minus = hand.com_positions(P[k] + h * PDOT[k]), hand.com_positions(P[k] - h * PDOT[k])
    theta_plus, theta_minus = hand.link_pitch(P[k] + h * PDOT[k]), hand.link_pitch(P[k] - h * PDOT[k])
    r_dot = (r_plus - r_minus) / (2 * h)
    omega = (theta_plus - theta_minus) / (2 * h)
    model = hand.hand_model()
    expected = 0.5 * np.sum(model.masses_kg * np.sum(r_dot**2, axis=1)) + 0.5 * np.sum(model.inertias_kgm2 * omega**2)
    np.testing.assert_allclose(omega, -PDOT[k, 2:], rtol=0, atol=1e-8)
    assert hand.kinetic_energy(P[k], PDOT[k]) == pytest.approx(expected, rel=1e-8)


@pytest.mark.parametrize("k", range(0, N_STATES, 10))
def test_the_power_balance_dt_of_kinetic_energy_equals_pdot_dot_tau_minus_g(k: int) -> None:
    """dT/dt = pdot . (tau - G), with dT/dt by central differences along a trajectory p + t pdot + t^2 pddot / 2."""
    h = 1e-5

    def state(t: float) -> tuple[np.ndarray, np.ndarray]:
        return P[k] + t * PDOT[k] + 0.5 * t**2 * PDDOT[k], PDOT[k] + t * PDDOT[k]

    t_dot = (hand.kinetic_energy(*state(h)) - hand.kinetic_energy(*state(-h))) / (2 * h)
    tau = hand.inverse_dynamics(P[k], PDOT[k], PDDOT[k])
    power = float(PDOT[k] @ (tau - hand.gravity(P[k])))
    assert t_dot == pytest.approx(power, rel=1e-7, abs=1e-7)


@pytest.mark.parametrize("k", range(0, N_STATES, 10))
def test_gravity_is_the_gradient_of_the_potential_energy(k: int) -> None:
    h = 1e-6
    eye = np.eye(11)
    grad = np.array(
        [(hand.potential_energy(P[k] + h * e) - hand.potential_energy(P[k] - h * e)) / (2 * h) for e in eye]
    )
    np.testing.assert_allclose(hand.gravity(P[k]), grad, rtol=0, atol=1e-6)


def test_a_batch_of_states_gives_the_same_numbers_as_one_at_a_time() -> None:
    batch = hand.inverse_dynamics(P[:5], PDOT[:5], PDDOT[:5])
    single = np.stack([hand.inverse_dynamics(P[k], PDOT[k], PDDOT[k]) for k in range(5)])
    assert batch.shape == (5, 11)
    np.testing.assert_array_equal(batch, single)
    zmp = hand.zmp_eq9(P[:5], PDOT[:5], PDDOT[:5])
    assert np.asarray(zmp).shape == (5,)
    assert np.asarray(zmp)[3] == hand.zmp_eq9(P[3], PDOT[3], PDDOT[3])


def test_the_derivation_is_cached() -> None:
    first = hand.hand_model()
    assert hand.hand_model(HEUBR1) is first
    assert first.derivation_time_s > 0.0


@pytest.mark.slow
def test_other_parameters_are_derived_anew_and_still_match_pinocchio_on_their_own_urdf(tmp_path: Path) -> None:
    other = RobotParameters(
        l_toe=0.06,
        l_toe_com=0.02,
        l_foot=0.22,
        l_shank=0.45,
        l_shank_com=0.2,
        l_thigh=0.55,
        l_thigh_com=0.3,
        l_trunk=0.3,
        l_trunk_com=0.12,
        m_toe=0.4,
        m_foot=1.3,
        m_shank=3.5,
        m_thigh=5.5,
        m_trunk=7.0,
        alpha=0.5,
    )
    robot = load(write_urdf(tmp_path / "other.urdf", other))
    a_map, b_map = pinocchio_from_paper_matrix(other.alpha)
    assert hand.hand_model(other) is not hand.hand_model()
    assert hand.total_mass(other) == pytest.approx(other.total_mass, rel=0, abs=1e-12)
    for k in range(0, N_STATES, 25):
        q, v, a = a_map @ P[k] + b_map, a_map @ PDOT[k], a_map @ PDDOT[k]
        m_pin = pin.crba(robot.model, robot.data, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        assert _rel(hand.mass_matrix(P[k], other), a_map.T @ m_pin @ a_map) < 1e-9
        tau_pin = pin.rnea(robot.model, robot.data, q, v, a)
        assert _rel(hand.inverse_dynamics(P[k], PDOT[k], PDDOT[k], other), a_map.T @ tau_pin) < 1e-9
        pin.framesForwardKinematics(robot.model, robot.data, q)
        for name, xz in hand.contact_points(P[k], other).items():
            xyz = robot.data.oMf[robot.model.getFrameId(name)].translation
            assert np.max(np.abs(xz - xyz[[0, 2]])) < 1e-12


def test_a_wrong_contact_name_is_rejected_with_the_valid_names() -> None:
    with pytest.raises(InvalidParameter, match="left_heel"):
        hand.contact_jacobian(P[0], "left_knee")


def test_the_largest_errors_are_printed_for_the_record() -> None:
    for name, value in sorted(MAX_ERRORS.items()):
        print(f"max {name}: {value:.3e}")
    assert all(math.isfinite(v) for v in MAX_ERRORS.values())
