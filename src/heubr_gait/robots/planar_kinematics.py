"""Vectorised sagittal forward kinematics on Pinocchio's model tree, for many samples at once.

The tree of the planar model (composite base PX+PZ+RY, revolute joints about +y, fixed contact frames)
is read once from the ``pin.Model`` (:func:`planar_tree`: joint placements, frame placements, supports,
inertias) and evaluated over all samples in one compiled loop (:func:`planar_kinematics`, through
:mod:`heubr_gait.compiled.planar`): joint origins and contact points [m], their Jacobians (x and z
rows, local world aligned) and the centre of mass [m], equal to Pinocchio's ``oMf``,
``getFrameJacobian`` and ``centerOfMass`` to rounding.

A rotation of ``theta`` about +y maps a body vector (bx, bz) to the world as
``x = bx cos(theta) + bz sin(theta)``, ``z = -bx sin(theta) + bz cos(theta)``; the
Jacobian column of a revolute joint about +y at origin ``o`` for a point ``p`` is
``(p_z - o_z, -(p_x - o_x))``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from heubr_gait.compiled.planar import planar_points
from heubr_gait.exceptions import InvalidConfiguration, InvalidParameter


@dataclass(frozen=True)
class PlanarTree:
    """The planar model's tree, read once from a Pinocchio model with the planar base.

    As the compiled kernel (:func:`heubr_gait.compiled.planar.planar_points`) takes it.
    """

    parents: np.ndarray  # (njoints,) int64 parent joint of each joint (index 0 = universe)
    offsets: np.ndarray  # (njoints, 2) joint origin in its parent's frame (x, z) [m]
    idx_v: np.ndarray  # (njoints,) int64 velocity index of each revolute joint (base: 0)
    frame_joint: np.ndarray  # (nframes,) int64 parent joint of each requested frame
    frame_offsets: np.ndarray  # (nframes, 2) frame origin in its joint's frame [m]
    supported: np.ndarray  # (nframes, njoints) bool: the joint (> 0) supports the frame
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
    nf = len(fids)
    return PlanarTree(
        parents=np.array([int(p) for p in model.parents], dtype=np.int64),
        offsets=np.array([[p.translation[0], p.translation[2]] for p in model.jointPlacements]),
        idx_v=np.array([int(model.joints[j].idx_v) for j in range(model.njoints)], dtype=np.int64),
        frame_joint=np.array([int(model.frames[f].parentJoint) for f in fids], dtype=np.int64),
        frame_offsets=np.array([[model.frames[f].placement.translation[i] for i in (0, 2)] for f in fids]).reshape(
            nf, 2
        ),
        supported=np.array(
            [[j in model.supports[model.frames[f].parentJoint] and j > 0 for j in range(model.njoints)] for f in fids],
            dtype=bool,
        ).reshape(nf, model.njoints),
        masses=np.array([inertia.mass for inertia in model.inertias]),
        levers=np.array([[inertia.lever[0], inertia.lever[2]] for inertia in model.inertias]),
        nv=model.nv,
    )


@dataclass(frozen=True)
class PlanarKinematics:
    """Kinematics of N samples: frame points (N, F, 2), Jacobians (N, F, 2, nv), COM (N, 2) [m]."""

    points: np.ndarray
    jacobians: np.ndarray
    com: np.ndarray


def planar_kinematics(tree: PlanarTree, q: np.ndarray, jacobians: np.ndarray | None = None) -> PlanarKinematics:
    """Frame points, their Jacobians and the COM at every row of ``q`` (N, 11).

    ``jacobians``: an (N, F, 2, nv) float array to write the Jacobians into (every entry is written), or None
    for a new one.
    """
    t = tree
    q = np.ascontiguousarray(q, dtype=float).reshape(-1, t.nv).view()
    q.flags.writeable = False  # one compiled signature whether the caller's array is writable or not (a view)
    shape = (len(q), len(t.frame_joint), 2, t.nv)
    if jacobians is None:
        jacobians = np.empty(shape)
    elif jacobians.shape != shape or jacobians.dtype != np.float64 or not jacobians.flags.c_contiguous:
        raise InvalidParameter(
            "jacobians", f"{jacobians.dtype} {jacobians.shape}", f"must be C-contiguous float64 of shape {shape}"
        )
    points, com = planar_points(
        q,
        t.parents,
        t.offsets,
        t.idx_v,
        t.frame_joint,
        t.frame_offsets,
        t.supported,
        t.masses,
        t.levers,
        t.nv,
        jacobians,
    )
    return PlanarKinematics(points=points, jacobians=jacobians, com=com)
