"""The vectorised planar kinematics equal Pinocchio's frames, frame Jacobians and COM."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import heubr_gait as hg
from heubr_gait.exceptions import InvalidConfiguration
from heubr_gait.robots.planar_kinematics import planar_kinematics, planar_tree

ROBOT = hg.load()
FRAMES = hg.CONTACT_NAMES + ("left_ankle_joint", "right_knee_joint", "trunk")


def test_points_jacobians_and_com_equal_pinocchio_at_random_configurations():
    rng = np.random.default_rng(11)
    q = np.column_stack([rng.uniform(-1, 1, (200, 2)), rng.uniform(-0.5, 0.5, 200), rng.uniform(-1.2, 1.2, (200, 8))])
    kin = planar_kinematics(planar_tree(ROBOT.model, FRAMES), q)
    model, data = ROBOT.model, ROBOT.data
    for k in range(len(q)):
        pin.computeJointJacobians(model, data, q[k])
        pin.updateFramePlacements(model, data)
        for f, name in enumerate(FRAMES):
            fid = model.getFrameId(name)
            assert np.allclose(kin.points[k, f], data.oMf[fid].translation[[0, 2]], atol=1e-12)
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
            assert np.allclose(kin.jacobians[k, f], J, atol=1e-12)
        assert np.allclose(kin.com[k], pin.centerOfMass(model, data, q[k])[[0, 2]], atol=1e-12)


def test_a_model_without_the_planar_base_is_rejected():
    with pytest.raises(InvalidConfiguration, match="planar-base"):
        planar_tree(hg.load(fixed_base=True).model, FRAMES)


def test_the_jacobians_written_into_a_given_array_equal_a_new_one_and_a_bad_one_is_refused():
    import heubr_gait as hg
    from heubr_gait.dynamics.inverse import _model_constants
    from heubr_gait.exceptions import InvalidParameter
    from heubr_gait.planning.gait_params import PRESETS
    from heubr_gait.robots.planar_kinematics import planar_kinematics

    gait, params = PRESETS["C_D0.5"]
    cycle = hg.plan_cycle(gait, params, dt=0.01)
    tree = _model_constants(hg.robots.model.shared().model).tree
    fresh = planar_kinematics(tree, cycle.q)
    out = np.full_like(fresh.jacobians, np.nan)  # every entry must be written, zeros included
    given = planar_kinematics(tree, cycle.q, out)
    assert given.jacobians is out
    np.testing.assert_array_equal(out, fresh.jacobians)
    with pytest.raises(InvalidParameter, match="jacobians"):
        planar_kinematics(tree, cycle.q, out[:, :, :, :5])


def test_the_dynamics_reusable_jacobian_buffer_leaves_earlier_results_intact():
    import heubr_gait as hg
    from heubr_gait.dynamics.inverse import sample_terms
    from heubr_gait.planning.gait_params import PRESETS

    robot = hg.robot()
    gait, params = PRESETS["C_D0.5"]
    c1 = hg.plan_cycle(gait, params, dt=0.01)
    c2 = hg.plan_cycle("A", PRESETS["A_D0.5"][1], dt=0.005)
    d1 = hg.cycle_dynamics(c1, robot=robot)
    tau1 = d1.tau.copy()
    hg.cycle_dynamics(c2, robot=robot)  # reuses the buffer with other samples
    np.testing.assert_array_equal(d1.tau, tau1)
    np.testing.assert_array_equal(hg.cycle_dynamics(c1, robot=robot).tau, tau1)
    fresh = sample_terms(robot, c1.q, c1.v, c1.a)
    scratch = sample_terms(robot, c1.q, c1.v, c1.a, _scratch=True)
    np.testing.assert_array_equal(scratch.jacobians, fresh.jacobians)
