"""Vectorised sagittal forward kinematics on Pinocchio's model tree, for many samples at once.

Pinocchio's Python calls cost about a microsecond each, so per-sample loops over
frames dominate the inverse dynamics of a cycle. Here the tree of the planar
model (composite base PX+PZ+RY, revolute joints about +y, fixed contact frames)
is read once from the ``pin.Model`` (joint placements, frame placements,
supports, inertias) and evaluated with numpy over all samples: joint origins,
contact points, their Jacobians (x and z rows, local world aligned) and the
centre of mass. ``tests/test_planar_kinematics.py`` checks every output against
Pinocchio's own ``oMf``, ``getFrameJacobian`` and ``centerOfMass`` to 1e-12.

A rotation of ``theta`` about +y maps a body vector (bx, bz) to the world as
``x = bx cos(theta) + bz sin(theta)``, ``z = -bx sin(theta) + bz cos(theta)``; the
Jacobian column of a revolute joint about +y at origin ``o`` for a point ``p`` is
``(p_z - o_z, -(p_x - o_x))``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from heubr_gait.exceptions import InvalidConfiguration


@dataclass(frozen=True)
class PlanarTree:
    """The planar model's tree, read once from a Pinocchio model with the planar base."""

    parents: tuple[int, ...]  # parent joint of each joint (index 0 = universe)
    offsets: np.ndarray  # (njoints, 2) joint origin in its parent's frame (x, z) [m]
    idx_v: tuple[int, ...]  # velocity index of each revolute joint (base: 0)
    frame_joint: tuple[int, ...]  # parent joint of each requested frame
    frame_offsets: np.ndarray  # (nframes, 2) frame origin in its joint's frame [m]
    supports: tuple[tuple[int, ...], ...]  # joints supporting each requested frame (without universe)
    masses: np.ndarray  # (njoints,) [kg]
    levers: np.ndarray  # (njoints, 2) COM of each joint's body in its frame [m]
    nv: int


def planar_tree(model: pin.Model, frame_names: tuple[str, ...]) -> PlanarTree:
    """Read the tree of ``model`` (planar base first, then revolute joints about +y)."""
    if model.nv != model.nq or model.joints[1].nv != 3:
        raise InvalidConfiguration("planar_tree needs the planar-base model of heubr_gait.load()")
    for j in range(1, model.njoints):
        if not np.allclose(model.jointPlacements[j].rotation, np.eye(3), atol=1e-12):
            raise InvalidConfiguration(f"joint {model.names[j]} has a rotated placement; planar_tree needs none")
    fids = [model.getFrameId(n) for n in frame_names]
    for fid, name in zip(fids, frame_names, strict=True):
        if not np.allclose(model.frames[fid].placement.rotation, np.eye(3), atol=1e-12):
            raise InvalidConfiguration(f"frame {name} is rotated; planar_tree needs none")
    return PlanarTree(
        parents=tuple(int(p) for p in model.parents),
        offsets=np.array([[p.translation[0], p.translation[2]] for p in model.jointPlacements]),
        idx_v=tuple(int(model.joints[j].idx_v) for j in range(model.njoints)),
        frame_joint=tuple(int(model.frames[f].parentJoint) for f in fids),
        frame_offsets=np.array([[model.frames[f].placement.translation[i] for i in (0, 2)] for f in fids]),
        supports=tuple(tuple(int(j) for j in model.supports[model.frames[f].parentJoint] if j > 0) for f in fids),
        masses=np.array([inertia.mass for inertia in model.inertias]),
        levers=np.array([[inertia.lever[0], inertia.lever[2]] for inertia in model.inertias]),
        nv=model.nv,
    )


def _rotate(theta: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, 2) world vectors of the body vector ``b`` (2,) rotated by ``theta`` (N,) about +y."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([b[0] * c + b[1] * s, -b[0] * s + b[1] * c], axis=-1)


@dataclass(frozen=True)
class PlanarKinematics:
    """Kinematics of N samples: frame points (N, F, 2), Jacobians (N, F, 2, nv), COM (N, 2) [m]."""

    points: np.ndarray
    jacobians: np.ndarray
    com: np.ndarray


def planar_kinematics(tree: PlanarTree, q: np.ndarray) -> PlanarKinematics:
    """Frame points, their Jacobians and the COM at every row of ``q`` (N, 11)."""
    q = np.asarray(q, dtype=float)
    n = len(q)
    nj = len(tree.parents)
    origin = np.zeros((nj, n, 2))
    pitch = np.zeros((nj, n))
    origin[1] = q[:, 0:2]  # base: PX, PZ, then RY at the trunk origin
    pitch[1] = q[:, 2]
    for j in range(2, nj):
        p = tree.parents[j]
        origin[j] = origin[p] + _rotate(pitch[p], tree.offsets[j])
        pitch[j] = pitch[p] + q[:, tree.idx_v[j]]
    nf = len(tree.frame_joint)
    points = np.zeros((n, nf, 2))
    jac = np.zeros((n, nf, 2, tree.nv))
    jac[:, :, 0, 0] = 1.0
    jac[:, :, 1, 1] = 1.0
    for f, (j, offset) in enumerate(zip(tree.frame_joint, tree.frame_offsets, strict=True)):
        p = origin[j] + _rotate(pitch[j], offset)
        points[:, f] = p
        supports = list(tree.supports[f])
        if supports:
            cols = [2 if s == 1 else tree.idx_v[s] for s in supports]
            rel = p[:, None, :] - origin[supports].transpose(1, 0, 2)  # (N, supports, 2)
            jac[:, f, 0, cols] = rel[:, :, 1]
            jac[:, f, 1, cols] = -rel[:, :, 0]
    com = np.zeros((n, 2))
    for j in range(1, nj):
        com += tree.masses[j] * (origin[j] + _rotate(pitch[j], tree.levers[j]))
    com /= tree.masses[1:].sum()
    return PlanarKinematics(points=points, jacobians=jac, com=com)
