"""Floating-base inverse dynamics, contact forces and the ZMP along a planned cycle.

At every sample the full equations of motion hold::

    M(q) a + h(q, v) = S^T tau + sum_c J_c(q)^T f_c

(11 rows: the three unactuated base rows included), with ``f_c`` the world
(x, z) ground reaction on the robot at each contact point on the ground and
``J_c`` the x and z rows of that frame's Jacobian (Pinocchio, local world
aligned). ``M a + h`` is Pinocchio's RNEA; the split of the contact forces is
:mod:`heubr_gait.dynamics.force_split`.

The ZMP is computed two ways: the centre of pressure of the contact forces, and
from the motion alone (Pinocchio's centroidal momentum rate, eq. (9) of the
paper). They agree wherever the split is valid.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from heubr_gait.arrays import readonly
from heubr_gait.compiled.stretch import gather_points, gather_stretch, joint_torques, points_on_ground, scatter_forces
from heubr_gait.dynamics.distributions import DEFAULT_FORCE_DISTRIBUTION, ForceDistribution, Stretch, force_distribution
from heubr_gait.dynamics.force_split import METHOD_NAME
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.inputs.arguments import contact_timing as check_contact_timing
from heubr_gait.inputs.arguments import friction as check_friction
from heubr_gait.inputs.arguments import motion, same_robot
from heubr_gait.inputs.validation import check_batch_samples, check_batch_size, check_call_samples
from heubr_gait.limits import LimitCheck, Limits, check_limits, check_same_robot
from heubr_gait.planning.contacts import contact_timing, event_key
from heubr_gait.planning.contacts import contact_timing as contact_timing_of
from heubr_gait.planning.cycle import PlannedCycle, check_planned_cycle
from heubr_gait.robots import Robot, as_robot
from heubr_gait.robots import robot as robot_named
from heubr_gait.robots.params import CONTACT_NAMES, GRAVITY_MPS2, JOINT_NAMES
from heubr_gait.robots.planar_kinematics import PlanarTree, planar_kinematics, planar_tree

DEFAULT_FRICTION = 0.8
_SPLIT_CHUNK = 2048
"""Samples split together at most (a 1 kHz cycle's groups are smaller; a batch's are cut)."""
_BATCH_SAMPLES = 4096
"""Samples of a batch analysed together at most (whole cycles; their Jacobians stay in the processor's caches
and their memory is reused from one run to the next)."""


@dataclass(frozen=True)
class CycleDynamics:
    """Inverse dynamics of one planned cycle (all arrays read-only, N samples).

    Attributes:
        t: (N,) time [s].
        q, v, a: (N, 11) configuration, velocity, acceleration [m, rad, /s, /s^2].
        tau: (N, 8) joint torques, parent on child about +y [N m] (locked joints: reaction).
        contact_forces: (N, 6, 2) ground reaction on the robot (f_x, f_z) per contact, world axes [N].
        contacts: (N, 6) bool, points on the ground.
        zmp_x: (N,) ZMP from the motion (centroidal momentum rate) [m].
        cop_x: (N,) centre of pressure of the contact forces [m] (NaN where no normal force).
        com: (N, 2) centre of mass (x, z) [m].
        support_min_x, support_max_x: (N,) support interval [m].
        margin_m: (N,) distance of the ZMP to the nearer support edge, negative outside [m].
        valid: (N,) True where a split inside the friction cone exists.
        locked_joints: joints whose torque is a structural reaction.
        friction: Coulomb coefficient used.
        method: description of the force-split method.
        force_distribution: its name (:data:`heubr_gait.dynamics.distributions.FORCE_DISTRIBUTIONS`).
        robot: the robot whose model gave these numbers (its limits are the default of :meth:`limit_check`).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    contact_forces: np.ndarray
    contacts: np.ndarray
    zmp_x: np.ndarray
    cop_x: np.ndarray
    com: np.ndarray
    support_min_x: np.ndarray
    support_max_x: np.ndarray
    margin_m: np.ndarray
    valid: np.ndarray
    locked_joints: tuple[str, ...]
    friction: float
    method: str = field(default=METHOD_NAME)
    force_distribution: str = DEFAULT_FORCE_DISTRIBUTION
    robot: Robot = field(default_factory=robot_named)

    @property
    def n_invalid(self) -> int:
        """Number of samples with no valid force split."""
        return int(np.count_nonzero(~self.valid))

    @property
    def stable(self) -> bool:
        """True when the ZMP stays inside the support at every sample and every split is valid."""
        return bool(np.all(self.valid) and np.all(self.margin_m >= 0.0))

    @property
    def min_margin_m(self) -> float:
        """Smallest ZMP margin over the cycle [m] (negative: outside)."""
        return float(np.min(self.margin_m))

    @property
    def t_min_margin_s(self) -> float:
        """Time of the smallest margin [s]."""
        return float(self.t[int(np.argmin(self.margin_m))])

    @property
    def unstable_times_s(self) -> np.ndarray:
        """Times at which the ZMP is outside the support or the split is invalid [s]."""
        return self.t[(self.margin_m < 0.0) | ~self.valid]

    @property
    def driving_joints(self) -> tuple[str, ...]:
        """Joints whose torque is a driving torque."""
        return tuple(j for j in JOINT_NAMES if j not in self.locked_joints)

    def limit_check(self, limits: Limits | Robot | None = None) -> LimitCheck:
        """How much of every limit the motion uses: a :class:`heubr_gait.limits.LimitCheck`.

        The check has ``feasible``, ``binding``, ``usage`` by limit and ``worst()``.

        ``limits``: a :class:`heubr_gait.limits.Limits`, or None (or :attr:`robot` itself) for the
        limits of its robot's URDF. The friction limit counts the samples this result found without a valid
        split (at its own ``friction``).

        Raises:
            InvalidParameter: ``limits`` is neither, or a robot other than :attr:`robot`.
        """
        if limits is None or isinstance(limits, Robot):
            limits = same_robot(self.robot, limits, "the motion was analysed").limits
        elif not isinstance(limits, Limits):
            raise InvalidParameter(
                "limits", limits, "must be a Limits or None (the limits of its robot's URDF)", fix="drop the argument"
            )
        check_same_robot(limits, self.robot, "the motion")
        return check_limits(self.q, self.v, self.tau, self.margin_m, self.valid, self.locked_joints, limits)

    def eom_residual(self, robot: Robot | None = None) -> np.ndarray:
        """(N, 11) residual ``M a + h - S^T tau - sum J^T f`` recomputed from scratch with its robot's model [N, N m].

        Raises:
            InvalidParameter: ``robot`` is given and is not :attr:`robot`.
        """
        wrapper = same_robot(self.robot, robot, "the motion was analysed").wrapper
        model, data = wrapper.model, wrapper.data
        fids = [model.getFrameId(n) for n in CONTACT_NAMES]
        out = np.zeros((len(self.t), model.nv))
        for k in range(len(self.t)):
            rhs = pin.rnea(model, data, self.q[k], self.v[k], self.a[k]).copy()
            rhs[3:] -= self.tau[k]
            pin.computeJointJacobians(model, data, self.q[k])
            pin.updateFramePlacements(model, data)
            for c, fid in enumerate(fids):
                if self.contacts[k, c]:
                    J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 2], :]
                    rhs -= J.T @ self.contact_forces[k, c]
            out[k] = rhs
        return out


def zmp_from_momentum_rate(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
    """ZMP x on the ground z = 0 from the total momentum rate (eq. (9)) [m].

    The ground wrench about the world origin is ``F = dp/dt - m g`` and
    ``N_O = dL_G/dt + c x F``; on z = 0 the ZMP is ``x = -N_O,y / F_z``.
    """
    pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
    mass = data.mass[0]
    c = data.com[0]
    force = data.dhg.linear + np.array([0.0, 0.0, mass * GRAVITY_MPS2])
    moment_o = data.dhg.angular + np.cross(c, force)
    return float(-moment_o[1] / force[2])


@dataclass(frozen=True)
class SampleTerms:
    """Per-sample rigid-body terms of a motion (N samples).

    Attributes:
        tau_full: (N, 11) ``M a + h`` (RNEA) [N, N, N m].
        jacobians: (N, 6, 2, 11) x and z rows of each contact frame's Jacobian (local world aligned).
        points: (N, 6, 2) world (x, z) of each contact frame [m].
        com: (N, 2) centre of mass (x, z) [m].
    """

    tau_full: np.ndarray
    jacobians: np.ndarray
    points: np.ndarray
    com: np.ndarray


def contact_patterns(contacts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct rows of an (N, 6) bool contact array, (P, 6), and each sample's row index, (N,)."""
    contacts = np.asarray(contacts, dtype=bool)
    codes = contacts.astype(np.int64) @ (1 << np.arange(contacts.shape[1], dtype=np.int64))
    _, first, group = np.unique(codes, return_index=True, return_inverse=True)
    return contacts[first], np.asarray(group).reshape(-1)


@dataclass(frozen=True)
class _ModelConstants:
    """What the per-sample terms need of a model besides the samples, read once per model."""

    model: pin.Model  # held so that its id is not reused while the entry lives
    fingerprint: tuple[int, int, float]
    tree: PlanarTree
    pool: pin.ModelPool
    weight_n: float


_MODEL_CONSTANTS: dict[int, _ModelConstants] = {}
_MAX_CACHED_MODELS = 16


def _model_constants(model: pin.Model) -> _ModelConstants:
    """The model's planar tree, a one-thread model pool and its weight, cached per model object.

    The entry is re-read when the model's joint or frame count or its total mass changed since.
    """
    mass = float(pin.computeTotalMass(model))
    fingerprint = (int(model.njoints), int(model.nframes), mass)
    hit = _MODEL_CONSTANTS.get(id(model))
    if hit is not None and hit.model is model and hit.fingerprint == fingerprint:
        return hit
    if len(_MODEL_CONSTANTS) >= _MAX_CACHED_MODELS:
        _MODEL_CONSTANTS.pop(next(iter(_MODEL_CONSTANTS)))
    tree = planar_tree(model, CONTACT_NAMES)
    entry = _ModelConstants(model, fingerprint, tree, pin.ModelPool(model, 1), mass * GRAVITY_MPS2)
    _MODEL_CONSTANTS[id(model)] = entry
    return entry


def sample_terms(
    rigid_body: Robot | pin.RobotWrapper, q: np.ndarray, v: np.ndarray, a: np.ndarray, _scratch: bool = False
) -> SampleTerms:
    """RNEA, contact Jacobians, contact points and COM at every sample, with the model of ``rigid_body``.

    ``rigid_body`` is a Robot or a bare Pinocchio wrapper of the family: the rigid-body terms need only its
    ``model`` (a Pinocchio model has neither limits nor foot geometry, so it is not called ``robot`` here).

    RNEA runs in Pinocchio's C++ loop over the batch (``rneaInParallel`` with
    one thread: no per-sample Python call); points, Jacobians and COM come from
    :mod:`heubr_gait.robots.planar_kinematics`, vectorised over the samples on
    Pinocchio's model tree (tested equal to ``oMf``, ``getFrameJacobian`` and
    ``centerOfMass``). Every contact frame is evaluated; the force split uses
    those on the ground. (``_scratch``, internal: the Jacobians go into this thread's reusable buffer, valid
    until the next such call; :func:`inverse_dynamics` uses them only within its own call.)
    """
    model = rigid_body.model
    constants = _model_constants(model)
    q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (q, v, a))
    n = len(q)
    tau = np.zeros((model.nv, n), order="F")
    if n:
        pin.rneaInParallel(1, constants.pool, q.T, v.T, a.T, tau)
    kin = planar_kinematics(constants.tree, q, _jacobian_scratch(n, constants.tree) if _scratch else None)
    # tau is (nv, N) in column order: its transpose is the (N, nv) array in row order, no copy needed
    return SampleTerms(tau_full=tau.T, jacobians=kin.jacobians, points=kin.points, com=kin.com)


_SCRATCH = threading.local()


def _jacobian_scratch(n: int, tree: PlanarTree) -> np.ndarray | None:
    """This thread's reusable (n, F, 2, nv) buffer for the contact Jacobians of ``n`` samples.

    None beyond :data:`_BATCH_SAMPLES` samples (the caller makes a new array). Reused instead of a new array on
    every call: a large new array is fresh memory from the system each time (the allocator gives it back
    between calls).
    """
    if n > _BATCH_SAMPLES:
        return None
    shape = (len(tree.frame_joint), 2, tree.nv)
    buffer = getattr(_SCRATCH, "jacobians", None)
    if buffer is None or buffer.shape[1:] != shape or buffer.shape[0] < n:
        buffer = np.empty((n, *shape))  # grown to the most samples seen (at most _BATCH_SAMPLES)
        _SCRATCH.jacobians = buffer
    return buffer[:n]


def split_all(
    terms: SampleTerms,
    contacts: np.ndarray,
    driving: np.ndarray,
    friction: float,
    distribution: ForceDistribution | None = None,
    contact_timing: tuple[np.ndarray, np.ndarray] | None = None,
    weight_n: float = math.nan,
    instants: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Force split of every sample: (N, 6, 2) forces [N] and (N,) validity.

    Samples with the same number of contact points on the ground form a
    :class:`~heubr_gait.dynamics.distributions.Stretch` (their QPs have one shape), split at once by
    ``distribution`` (default: the minimum-torque split); each sample's split depends on that sample alone.
    ``contact_timing`` is ``(since_on, until_off)``, each (N, 6) [s]
    (:func:`heubr_gait.planning.contacts.contact_timing`),
    and ``weight_n`` the robot's weight [N]: a distribution that ramps forces needs both.

    ``instants`` (N,) int, for samples of several motions concatenated: each sample's index in its own
    motion; the samples of a stretch are then split instant by instant across the motions (the split starts
    each sample from the working set of the one before, and the same instant of nearby candidates mostly
    shares it). Each sample's split is its own QP's optimum whatever the order.
    """
    method = distribution or force_distribution("min-torque")
    n = len(contacts)
    if contact_timing is None:
        if method.needs_contact_timing:
            raise InvalidParameter(
                "contact_timing",
                None,
                f"the {method.name!r} force split needs each contact's touchdown and "
                "lift-off times: use cycle_dynamics, or pass contact_timing "
                "(heubr_gait.planning.contacts.contact_timing)",
            )
        contact_timing = (np.full((n, 6), np.inf), np.full((n, 6), np.inf))
    if method.needs_contact_timing and not weight_n > 0:
        raise InvalidParameter("weight_n", weight_n, f"the {method.name!r} force split needs the robot's weight > 0 N")
    since, until = (np.ascontiguousarray(x, dtype=float) for x in contact_timing)
    contacts = np.asarray(contacts, dtype=bool)
    forces = np.zeros((n, 6, 2))
    valid = np.zeros(n, dtype=bool)
    # points on the ground per sample (a small integer product: numpy's sum over six booleans is slower)
    counts = np.ascontiguousarray(contacts).view(np.uint8) @ np.ones(contacts.shape[1], dtype=np.uint8)
    # every sample with nc points on the ground, whatever they are, has a QP of the same shape; a batch of
    # many cycles is split in chunks that stay in the processor's caches
    chunks = [
        ks[i : i + _SPLIT_CHUNK]
        for nc in np.flatnonzero(np.bincount(counts))
        for ks in (_in_order(np.flatnonzero(counts == nc), instants),)
        for i in range(0, len(ks), _SPLIT_CHUNK)
    ]
    jacobians = np.ascontiguousarray(terms.jacobians, dtype=float)
    tau_full = np.ascontiguousarray(terms.tau_full, dtype=float)
    driving = np.ascontiguousarray(driving, dtype=np.int64)
    contacts = contacts.view()
    contacts.flags.writeable = False  # one compiled signature whether the caller's array is writable or not
    for ks in chunks:
        nc = int(counts[ks[0]])
        on = points_on_ground(contacts, ks, nc)  # (K, nc) the points on the ground, in order
        A, b, Jd, bd = gather_stretch(jacobians, tau_full, ks, on, driving)
        stretch = Stretch(
            base_jacobian_t=A,
            base_rhs=b,
            joint_jacobian_t=Jd,
            joint_rhs=bd,
            friction=friction,
            since_on=gather_points(since, ks, on),
            until_off=gather_points(until, ks, on),
            weight_n=weight_n,
        )
        f, ok = method.split(stretch)
        scatter_forces(forces, ks, on, np.ascontiguousarray(f, dtype=float))
        valid[ks] = ok
    return forces, valid


def _in_order(ks: np.ndarray, instants: np.ndarray | None) -> np.ndarray:
    """The samples ``ks`` by their instant in their own motion, or as they are if ``instants`` is None.

    Stable: motions in order within an instant. The same instant of nearby candidates is the best warm start of
    the split.
    """
    return ks if instants is None else ks[np.argsort(instants[ks], kind="stable")]


def zmp_from_base_wrench(q: np.ndarray, tau_full: np.ndarray) -> np.ndarray:
    """ZMP x on z = 0 from the base rows of ``M a + h`` (the motion alone) [m].

    With the planar base PX+PZ+RY the base rows are the total ground force
    ``(F_x, F_z)`` and its moment ``n_b`` about +y at the trunk origin
    ``(x_b, z_b)``; the point of zero moment on the ground is
    ``x = x_b - (z_b F_x + n_b) / F_z``. Equal to :func:`zmp_from_momentum_rate`
    (tested).
    """
    fx, fz, nb = tau_full[:, 0], tau_full[:, 1], tau_full[:, 2]
    return q[:, 0] - (q[:, 1] * fx + nb) / fz


def _length(t: object) -> int:
    """The number of samples of ``t`` without copying it (0 if it has no length: :func:`motion` refuses it)."""
    shape = getattr(t, "shape", None)
    if isinstance(shape, tuple):
        return int(shape[0]) if shape else 0
    try:
        return len(t)  # type: ignore[arg-type]
    except TypeError:
        return 0


def _check_motion(t: np.ndarray, contacts: np.ndarray, locked_joints: tuple[str, ...]) -> np.ndarray:
    """:func:`inverse_dynamics`'s checks of the joints and contacts; returns ``contacts``.

    The arrays' shapes and types are checked by :func:`heubr_gait.inputs.arguments.motion`.
    """
    if isinstance(locked_joints, str) or not all(isinstance(j, str) for j in locked_joints):
        raise InvalidParameter("locked_joints", locked_joints, f"must be a tuple of names among {list(JOINT_NAMES)}")
    unknown = set(locked_joints) - set(JOINT_NAMES)
    if unknown:
        raise InvalidParameter("locked_joints", sorted(unknown), f"must be among {list(JOINT_NAMES)}")
    no_contact = np.flatnonzero(~contacts.any(axis=1))
    if no_contact.size:
        raise InvalidParameter(
            "contacts", f"none at t = {float(t[no_contact[0]]):.4f} s", "at least one point must be on the ground"
        )
    return contacts


@dataclass(frozen=True)
class _Samples:
    """The arrays of :class:`CycleDynamics` for a run of samples (one motion, or several concatenated)."""

    tau: np.ndarray
    forces: np.ndarray
    zmp: np.ndarray
    cop: np.ndarray
    com: np.ndarray
    valid: np.ndarray


def _analyse(
    robot: pin.RobotWrapper,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    contacts: np.ndarray,
    locked_joints: tuple[str, ...],
    friction: float,
    method: ForceDistribution,
    contact_timing: tuple[np.ndarray, np.ndarray] | None,
    instants: np.ndarray | None = None,
) -> _Samples:
    """Torques, forces, ZMP, CoP and COM of every sample; each sample on its own (they may be many motions)."""
    terms = sample_terms(robot, q, v, a, _scratch=True)  # its Jacobians are used within this call only
    driving = np.array([3 + i for i, j in enumerate(JOINT_NAMES) if j not in locked_joints])
    weight = _model_constants(robot.model).weight_n
    forces, valid = split_all(terms, contacts, driving, friction, method, contact_timing, weight, instants)
    tau = joint_torques(
        np.ascontiguousarray(terms.tau_full, dtype=float), np.ascontiguousarray(terms.jacobians, dtype=float), forces, 3
    )
    zmp = zmp_from_base_wrench(np.asarray(q), terms.tau_full)
    fz = forces[:, :, 1].sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cop = np.where(
            fz > 0, (forces[:, :, 1] * terms.points[:, :, 0]).sum(axis=1) / np.where(fz > 0, fz, 1.0), np.nan
        )
    out = _Samples(tau=tau, forces=forces, zmp=zmp, cop=cop, com=terms.com, valid=valid)
    for x in (out.tau, out.forces, out.zmp, out.cop, out.com, out.valid):
        x.setflags(write=False)  # made here, referenced by nothing else: a result of all the samples takes them
    return out


def _result(
    robot: Robot,
    t: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    contacts: np.ndarray,
    support_min_x: np.ndarray,
    support_max_x: np.ndarray,
    samples: _Samples,
    rows: slice,
    locked_joints: tuple[str, ...],
    friction: float,
    method: ForceDistribution,
) -> CycleDynamics:
    smin, smax = np.asarray(support_min_x, float), np.asarray(support_max_x, float)
    zmp = samples.zmp[rows]
    margin = np.minimum(zmp - smin, smax - zmp)
    margin.setflags(write=False)
    return CycleDynamics(
        t=readonly(t),
        q=readonly(q),
        v=readonly(v),
        a=readonly(a),
        tau=readonly(samples.tau[rows]),
        contact_forces=readonly(samples.forces[rows]),
        contacts=readonly(contacts),
        zmp_x=readonly(zmp),
        cop_x=readonly(samples.cop[rows]),
        com=readonly(samples.com[rows]),
        support_min_x=readonly(smin),
        support_max_x=readonly(smax),
        margin_m=readonly(margin),
        valid=readonly(samples.valid[rows]),
        locked_joints=tuple(locked_joints),
        friction=friction,
        method=method.description,
        force_distribution=method.name,
        robot=robot,
    )


def inverse_dynamics(
    t: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    contacts: np.ndarray,
    support_min_x: np.ndarray,
    support_max_x: np.ndarray,
    locked_joints: tuple[str, ...] = (),
    friction: float = DEFAULT_FRICTION,
    robot: Robot | None = None,
    force_split: str | ForceDistribution = "min-torque",
    contact_timing: tuple[np.ndarray, np.ndarray] | None = None,
) -> CycleDynamics:
    """Torques, contact forces and ZMP at every sample of a motion.

    Args:
        t: (N,) times [s].
        q: (N, 11) planar-base configuration [m, rad].
        v: (N, 11) its velocity [m/s, rad/s].
        a: (N, 11) its acceleration [m/s^2, rad/s^2].
        contacts: (N, 6) bool, which of CONTACT_NAMES are on the ground.
        support_min_x: (N,) rear end of the support interval [m].
        support_max_x: (N,) front end of the support interval [m].
        locked_joints: joints left out of the torque objective (locked toes).
        friction: Coulomb coefficient, > 0.
        robot: the robot (``hg.robot("talos")``; HEUBR_1 if None), whose Pinocchio model is used.
        force_split: the force distribution, by name (``"min-torque"``, ``"smooth"``) or as an object.
            ``"min-torque"`` by default here: a bare motion has no contact schedule to ramp over
            (:func:`cycle_dynamics` of a planned cycle defaults to the package default, ``"smooth"``).
        contact_timing: ``(since_on, until_off)`` (N, 6) [s] of each contact (needed by ``"smooth"``;
            :func:`cycle_dynamics` computes it from the plan).

    Raises:
        TooMuchWork: more than :data:`~heubr_gait.inputs.validation.MAX_BATCH_SAMPLES` samples (the bound of a batch
            call; checked before anything is allocated).
        InvalidParameter: friction outside ``(0, 10]`` (as ``--friction``), a sample with no contact on the
            ground, an unknown force split, a force split that needs ``contact_timing`` without it, or a
            ``robot`` that is not a :class:`~heubr_gait.robots.base.Robot`.
        InvalidConfiguration: an array of the wrong shape or dtype, not finite, ``t`` negative or not
            increasing, ``contacts`` not bool of 6 columns, ``support_min_x > support_max_x``
            (:func:`heubr_gait.inputs.arguments.motion`).
    """
    friction = check_friction(friction)
    robot = as_robot(robot)
    check_call_samples("t", _length(t))
    if isinstance(locked_joints, str) or not isinstance(locked_joints, (tuple, list)):
        raise InvalidParameter("locked_joints", locked_joints, f"must be a tuple of names among {list(JOINT_NAMES)}")
    contacts = motion(t, q, v, a, contacts, support_min_x, support_max_x, robot.model.nq, robot.model.nv)
    contacts = _check_motion(t, contacts, tuple(locked_joints))
    method = force_distribution(force_split)
    if contact_timing is not None:
        check_contact_timing(contact_timing, contacts.shape)
    samples = _analyse(robot.wrapper, q, v, a, contacts, locked_joints, friction, method, contact_timing)
    return _result(
        robot, t, q, v, a, contacts, support_min_x, support_max_x, samples, slice(None), locked_joints, friction, method
    )


def cycle_dynamics(
    cycle: PlannedCycle,
    friction: float = DEFAULT_FRICTION,
    robot: Robot | None = None,
    force_split: str | ForceDistribution = DEFAULT_FORCE_DISTRIBUTION,
) -> CycleDynamics:
    """:func:`inverse_dynamics` of a :class:`~heubr_gait.planning.cycle.PlannedCycle` (with its contact timing).

    The cycle's robot (:attr:`~heubr_gait.planning.cycle.PlannedCycle.robot`) gives the model and the weight;
    ``robot`` may name it again, never another. The result's :meth:`CycleDynamics.limit_check` says how much of
    every joint limit of that robot the motion uses.

    Raises:
        InvalidParameter: ``cycle`` is not a PlannedCycle, a bad friction or force split, or ``robot`` is not
            the cycle's own (the message names both).
    """
    check_planned_cycle("cycle", cycle)
    robot = same_robot(cycle.robot, robot)
    method = force_distribution(force_split)
    timing = contact_timing(cycle.gait, cycle.params, cycle.t) if method.needs_contact_timing else None
    return inverse_dynamics(
        cycle.t,
        cycle.q,
        cycle.v,
        cycle.a,
        cycle.contacts,
        cycle.support_min_x,
        cycle.support_max_x,
        locked_joints=tuple(cycle.locked_joints),
        friction=friction,
        robot=robot,
        force_split=method,
        contact_timing=timing,
    )


def _timings(cycles: Sequence[PlannedCycle]) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`heubr_gait.planning.contacts.contact_timing` of each cycle, computed once per distinct timing.

    Cycles with the same gait, event times and sample times share it (a search's candidates that differ only
    in the hip or the swing).
    """
    done: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
    out = []
    for c in cycles:
        key = (c.gait, event_key(c.gait, c.params), c.t.tobytes())
        if key not in done:
            done[key] = contact_timing_of(c.gait, c.params, c.t)
        out.append(done[key])
    return out


def _batch_robot(cycles: Sequence[PlannedCycle], robot: Robot | None) -> Robot:
    """The one robot of ``cycles`` (``robot``, checked, if there are none), as :func:`cycle_dynamics_batch` takes it."""
    if not cycles:
        return as_robot(robot)
    own = same_robot(cycles[0].robot, robot)
    for k, c in enumerate(cycles):
        if c.robot != own:
            raise InvalidParameter(
                f"cycles[{k}].robot",
                c.robot,
                f"cycles[0] was planned for {own.described()}: a batch is of one robot",
                fix="call cycle_dynamics_batch once per robot",
            )
    return own


def cycle_dynamics_batch(
    cycles: Sequence[PlannedCycle],
    friction: float = DEFAULT_FRICTION,
    robot: Robot | None = None,
    force_split: str | ForceDistribution = DEFAULT_FORCE_DISTRIBUTION,
) -> list[CycleDynamics]:
    """:func:`cycle_dynamics` of many planned cycles, in order.

    Equal to ``[cycle_dynamics(c, friction, robot, force_split) for c in cycles]`` (tested: torques to
    1e-6 N m where the split is unique, ZMP to 1e-9 m), and faster for a search: the samples of all the
    cycles with the same locked joints are analysed together, as one motion (one RNEA pass, one planar
    kinematics pass, and one force split per contact pattern over all of them); each sample's split depends
    on that sample alone. The first cycle that :func:`cycle_dynamics` would refuse raises its error.

    Raises:
        InvalidParameter: the cycles were planned for different robots, or ``robot`` is not theirs.
        TooMuchWork: more than :data:`heubr_gait.inputs.validation.MAX_BATCH_CANDIDATES` cycles or
            :data:`heubr_gait.inputs.validation.MAX_BATCH_SAMPLES` samples in all (bounding a call's memory); call it on
            chunks of the list.
    """
    if isinstance(cycles, PlannedCycle) or not isinstance(cycles, Iterable):
        raise InvalidParameter("cycles", cycles, "must be a list of PlannedCycle")
    cycles = list(cycles)
    check_batch_size("cycles", len(cycles))
    for k, c in enumerate(cycles):
        check_planned_cycle(f"cycles[{k}]", c)
    check_batch_samples("cycles", sum(len(c.t) for c in cycles))
    friction = check_friction(friction)
    method = force_distribution(force_split)
    robot = _batch_robot(cycles, robot)
    nq, nv = robot.model.nq, robot.model.nv
    contacts = [
        _check_motion(
            c.t, motion(c.t, c.q, c.v, c.a, c.contacts, c.support_min_x, c.support_max_x, nq, nv), c.locked_joints
        )
        for c in cycles
    ]
    groups: dict[tuple[str, ...], list[int]] = {}
    for k, c in enumerate(cycles):
        groups.setdefault(tuple(c.locked_joints), []).append(k)
    out: list[CycleDynamics | None] = [None] * len(cycles)
    pieces = []  # cycles with the same locked joints, cut into runs of at most _BATCH_SAMPLES samples
    for locked, same in groups.items():
        run: list[int] = []
        size = 0
        for k in same:
            if run and size + len(cycles[k].t) > _BATCH_SAMPLES:
                pieces.append((locked, run))
                run, size = [], 0
            run.append(k)
            size += len(cycles[k].t)
        pieces.append((locked, run))
    pairs = _timings(cycles) if method.needs_contact_timing else []  # shared across the runs below
    for locked, members in pieces:
        part = [cycles[k] for k in members]
        timing = None
        if pairs:
            timing = (np.concatenate([pairs[k][0] for k in members]), np.concatenate([pairs[k][1] for k in members]))
        samples = _analyse(
            robot.wrapper,
            np.concatenate([c.q for c in part]),
            np.concatenate([c.v for c in part]),
            np.concatenate([c.a for c in part]),
            np.concatenate([contacts[k] for k in members]),
            locked,
            friction,
            method,
            timing,
            np.concatenate([np.arange(len(c.t)) for c in part]),
        )
        start = 0
        for k, c in zip(members, part, strict=True):
            rows = slice(start, start + len(c.t))
            start = rows.stop
            out[k] = _result(
                robot,
                c.t,
                c.q,
                c.v,
                c.a,
                contacts[k],
                c.support_min_x,
                c.support_max_x,
                samples,
                rows,
                locked,
                friction,
                method,
            )
    return [r for r in out if r is not None]
