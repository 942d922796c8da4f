"""Sagittal forward kinematics of a planar tree, per sample: frame points, their Jacobians, the COM.

The tree (:class:`heubr_gait.robots.planar_kinematics.PlanarTree`) is a composite base PX+PZ+RY (joint 1) followed
by revolute joints about +y with unrotated placements. A rotation of ``theta`` about +y maps a body vector
``(bx, bz)`` to ``(bx cos theta + bz sin theta, -bx sin theta + bz cos theta)``; the Jacobian column of a
revolute joint about +y at origin ``o`` for a point ``p`` is ``(p_z - o_z, -(p_x - o_x))``.
"""

from __future__ import annotations

import numpy as np

from heubr_gait.compiled.cache import njit


@njit(cache=True, error_model="numpy")
def planar_points(
    q: np.ndarray,
    parents: np.ndarray,
    offsets: np.ndarray,
    idx_v: np.ndarray,
    frame_joint: np.ndarray,
    frame_offsets: np.ndarray,
    supported: np.ndarray,
    masses: np.ndarray,
    levers: np.ndarray,
    nv: int,
    jac: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Points (N, F, 2) [m] and COM (N, 2) [m]; the Jacobians into ``jac`` (N, F, 2, nv).

    Jacobian rows x and z, local world aligned, every entry written (zero where a joint does not support the
    frame).

    Args: q (N, nv) configurations; parents (nj,) parent joint of each joint (0: universe); offsets (nj, 2)
        joint origins in the parent's frame [m]; idx_v (nj,) velocity index of each joint; frame_joint (F,)
        and frame_offsets (F, 2) [m] each frame's joint and origin in it; supported (F, nj) True where a
        joint (> 0) supports the frame; masses (nj,) [kg] and levers (nj, 2) [m] each body's mass and COM.
    """
    n = q.shape[0]
    nj = parents.shape[0]
    nf = frame_joint.shape[0]
    points = np.zeros((n, nf, 2))
    com = np.zeros((n, 2))
    origin = np.zeros((nj, 2))
    pitch = np.zeros(nj)
    cos_p = np.zeros(nj)
    sin_p = np.zeros(nj)
    total = 0.0
    for j in range(1, nj):
        total += masses[j]
    for k in range(n):
        origin[1, 0] = q[k, 0]
        origin[1, 1] = q[k, 1]
        pitch[1] = q[k, 2]
        cos_p[1] = np.cos(pitch[1])
        sin_p[1] = np.sin(pitch[1])
        for j in range(2, nj):
            p = parents[j]
            c, s = cos_p[p], sin_p[p]
            bx, bz = offsets[j, 0], offsets[j, 1]
            origin[j, 0] = origin[p, 0] + (bx * c + bz * s)
            origin[j, 1] = origin[p, 1] + (-bx * s + bz * c)
            pitch[j] = pitch[p] + q[k, idx_v[j]]
            cos_p[j] = np.cos(pitch[j])
            sin_p[j] = np.sin(pitch[j])
        for f in range(nf):
            j = frame_joint[f]
            c, s = cos_p[j], sin_p[j]
            bx, bz = frame_offsets[f, 0], frame_offsets[f, 1]
            px = origin[j, 0] + (bx * c + bz * s)
            pz = origin[j, 1] + (-bx * s + bz * c)
            points[k, f, 0] = px
            points[k, f, 1] = pz
            for col in range(nv):
                jac[k, f, 0, col] = 0.0
                jac[k, f, 1, col] = 0.0
            jac[k, f, 0, 0] = 1.0
            jac[k, f, 1, 1] = 1.0
            for sj in range(1, nj):
                if supported[f, sj]:
                    col = 2 if sj == 1 else idx_v[sj]
                    jac[k, f, 0, col] = pz - origin[sj, 1]
                    jac[k, f, 1, col] = -(px - origin[sj, 0])
        cx = 0.0
        cz = 0.0
        for j in range(1, nj):
            c, s = cos_p[j], sin_p[j]
            bx, bz = levers[j, 0], levers[j, 1]
            cx += masses[j] * (origin[j, 0] + (bx * c + bz * s))
            cz += masses[j] * (origin[j, 1] + (-bx * s + bz * c))
        com[k, 0] = cx / total
        com[k, 1] = cz / total
    return points, com
