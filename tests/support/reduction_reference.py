"""The reference of a reduction: the 3D model with every joint but the sagittal hip, knee and ankle locked.

Pinocchio's buildReducedModel of the 3D URDF, its planar base moved to the trunk frame (the hip point, the
walking axes), its coordinates mapped to the planar ones with the joints' signs; and the planar model's
largest errors against it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from heubr_gait.robots.model import planar_root_joint
from heubr_gait.robots.params import JOINT_NAMES
from heubr_gait.robots.reduction import SagittalModel, load_3d
from heubr_gait.robots.urdf import sagittal_urdf_text

SAGITTAL = tuple(j for j in JOINT_NAMES if not j.endswith("_toe_joint"))


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def reference_3d(sag: SagittalModel) -> tuple[pin.Model, np.ndarray]:
    """The 3D model, planar base at the trunk frame, non-sagittal joints locked; and S with v_ref = S v_planar."""
    model = load_3d(sag.source_urdf, planar_root_joint())
    rot = np.array(sag.root_rotation)  # rows: the walking axes in the root frame
    shift = pin.SE3(rot.T, rot.T @ np.array([sag.hip_point[0], 0.0, sag.hip_point[1]]))
    inv = shift.inverse()
    for j in range(2, model.njoints):
        if model.parents[j] == 1:
            model.jointPlacements[j] = inv * model.jointPlacements[j]
    model.inertias[1] = model.inertias[1].se3Action(inv)
    for frame in model.frames:
        if frame.parentJoint == 1:
            frame.placement = inv * frame.placement
    keep = set(sag.source_joints.values())
    lock = [j for j in range(2, model.njoints) if model.names[j] not in keep]
    reduced = pin.buildReducedModel(model, lock, pin.neutral(model))
    s = np.zeros((9, 9))
    s[:3, :3] = np.eye(3)
    for k, planar in enumerate(SAGITTAL):
        s[reduced.idx_vs[reduced.getJointId(sag.source_joints[planar])], 3 + k] = sag.joint_signs.get(planar, 1)
    return reduced, s


def planar_without_toes(sag: SagittalModel) -> pin.Model:
    """The planar model of ``sag``'s URDF with its toe joints locked at 0."""
    model = pin.buildModelFromXML(sagittal_urdf_text(sag), planar_root_joint())
    toes = [model.getJointId(j) for j in JOINT_NAMES if j.endswith("_toe_joint")]
    return pin.buildReducedModel(model, toes, pin.neutral(model))


def worst_errors(sag: SagittalModel, samples: int = 12, seed: int = 7) -> dict[str, float]:
    """The largest relative errors of the planar model's M, h, g and COM against :func:`reference_3d`'s over
    ``samples`` random states; also asserts the joint order and the total mass (to 1e-9 kg)."""
    ref, s = reference_3d(sag)
    planar = planar_without_toes(sag)
    assert list(planar.names)[2:] == list(SAGITTAL)
    d_ref, d_pl = ref.createData(), planar.createData()
    rng = np.random.default_rng(seed)
    worst = {"M": 0.0, "h": 0.0, "g": 0.0, "com": 0.0}
    for _ in range(samples):
        q = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(-0.5, 0.5, 1), rng.uniform(-1.0, 1.0, 6)])
        v = rng.uniform(-3, 3, 9)
        q_ref, v_ref = s @ q, s @ v  # the base is the same; each joint's angle times its sign
        m_ref = pin.crba(ref, d_ref, q_ref).copy()
        m_pl = pin.crba(planar, d_pl, q).copy()
        m_ref, m_pl = np.triu(m_ref) + np.triu(m_ref, 1).T, np.triu(m_pl) + np.triu(m_pl, 1).T
        worst["M"] = max(worst["M"], _rel(m_pl, s.T @ m_ref @ s))
        h_ref = s.T @ pin.nonLinearEffects(ref, d_ref, q_ref, v_ref)
        worst["h"] = max(worst["h"], _rel(pin.nonLinearEffects(planar, d_pl, q, v), h_ref))
        g_ref = s.T @ pin.computeGeneralizedGravity(ref, d_ref, q_ref)
        worst["g"] = max(worst["g"], _rel(pin.computeGeneralizedGravity(planar, d_pl, q), g_ref))
        worst["com"] = max(
            worst["com"], _rel(pin.centerOfMass(planar, d_pl, q)[[0, 2]], pin.centerOfMass(ref, d_ref, q_ref)[[0, 2]])
        )
    assert abs(pin.computeTotalMass(planar) - pin.computeTotalMass(ref)) < 1e-9
    return worst
