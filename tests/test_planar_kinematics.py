"""The vectorised planar kinematics equal Pinocchio's frames, frame Jacobians and COM."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import heubr_gait as hg
from heubr_gait.exceptions import InvalidConfiguration
from heubr_gait.planar_kinematics import planar_kinematics, planar_tree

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
