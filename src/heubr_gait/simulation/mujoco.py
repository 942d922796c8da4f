"""Walking the plan in MuJoCo: planned torques as feedforward, a small joint PD loop, contacts found by the engine.

The model is the committed URDF read by ``mujoco.MjSpec.from_file`` with a planar base added to the trunk
(slide x, slide z, hinge y: ``qpos = (base_x, base_z, base_pitch, 8 joints)`` is Pinocchio's ``q``), a sphere of
radius ``contact_radius_m`` on each contact point (its bottom the sole point when the foot is flat; the URDF's
boxes do not collide), a ground plane at ``z = 0`` with the plan's friction, contacts stiffened to
``contact_solref``, locked toes (gaits A and B) held by an equality constraint, and one motor per driving joint
limited to the URDF's effort. The URDF's position limits stay in force: the report says which joint hit one.

The control at every step ``t_k`` (zero-order hold) is ``tau = tau_plan(t_k) + kp (q_plan - q) + kd (v_plan - v)``
on the driving joints, ``tau_plan`` [N m] the plan's inverse-dynamics torque; later cycles continue the plan
periodically (:func:`heubr_gait.planning.cycle.plan_state`). Per case (:class:`MujocoRun`): tracking error,
base drift, the feedforward share of the torque, ground reactions and centre of pressure against the plan,
slips, joint-limit hits, saturations, and whether and why the robot fell. Details: ``docs/simulation.md``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from heubr_gait.arrays import readonly_copy
from heubr_gait.dynamics.distributions import (
    DEFAULT_FORCE_DISTRIBUTION,
    DEFAULT_TRANSITION_S,
    ForceDistribution,
    force_distribution,
)
from heubr_gait.dynamics.inverse import DEFAULT_FRICTION, cycle_dynamics
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import check_gait, in_words, toe_driven_letters
from heubr_gait.gaits import gait as gait_named
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.planning.cycle import plan_cycle, plan_state
from heubr_gait.robots import Robot, as_robot
from heubr_gait.robots import robot as robot_named
from heubr_gait.robots.params import CONTACT_NAMES, JOINT_NAMES

BASE_JOINTS: tuple[str, str, str] = ("base_x", "base_z", "base_pitch")


@dataclass(frozen=True)
class SimulationSettings:
    """Settings of the MuJoCo walk (validated).

    Attributes:
        timestep_s: MuJoCo step [s]; the plan is sampled at the same step.
        cycles: number of whole cycles ``Tc`` to walk.
        kp: joint PD stiffness [N m / rad] (the same on every driving joint).
        kd: joint PD damping [N m s / rad].
        toe_gain_scale: the toe joints (gait C) get ``toe_gain_scale * (kp, kd)``: the toe's inertia about
            its joint is 4e-4 kg m^2, and a PD computed once per step (zero-order hold) with ``kd`` above
            ``2 I / timestep`` (1.7 N m s/rad at 0.5 ms) is unstable.
        contact_radius_m: radius of the contact spheres [m].
        friction: Coulomb coefficient of feet and ground.
        contact_solref: MuJoCo ``solref`` (time constant [s], damping ratio) of the foot contacts.
        contact_solimp: MuJoCo ``solimp`` of the foot contacts.
        fall_height_fraction: the robot has fallen when the hip is below this fraction of the planned hip height.
        fall_pitch_rad: ... or when the trunk pitch exceeds this [rad].
        slip_speed_mps: a loaded contact sphere sliding faster than this counts as slipping [m/s].
        slip_min_normal_n: ... loaded: normal force above this [N] (a foot lifting off or landing is not a slip).
        enforce_joint_limits: keep the URDF's position limits as MuJoCo joint limits (default); False
            only to diagnose whether a limit is what stops a case.
        force_split: the force distribution of the planned torques (``"min-torque"`` or ``"smooth"``).
        transition_s: the smooth split's transition time [s] (ignored by ``"min-torque"``, which has none).
    """

    timestep_s: float = 5e-4
    cycles: int = 3
    kp: float = 200.0
    kd: float = 8.0
    toe_gain_scale: float = 0.05
    contact_radius_m: float = 0.005
    friction: float = DEFAULT_FRICTION
    contact_solref: tuple[float, float] = (0.004, 1.0)
    contact_solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    fall_height_fraction: float = 0.7
    fall_pitch_rad: float = 0.6
    slip_speed_mps: float = 0.02
    slip_min_normal_n: float = 5.0
    enforce_joint_limits: bool = True
    force_split: str = DEFAULT_FORCE_DISTRIBUTION
    transition_s: float = DEFAULT_TRANSITION_S

    def __post_init__(self) -> None:
        self.distribution()  # validates force_split and transition_s
        if not 0.0 < self.timestep_s <= 2e-3:
            raise InvalidParameter("timestep_s", self.timestep_s, "0 < timestep_s <= 0.002 s")
        if isinstance(self.cycles, bool) or not isinstance(self.cycles, int) or not 1 <= self.cycles <= 50:
            raise InvalidParameter("cycles", self.cycles, "an integer in [1, 50]")
        for name in ("kp", "kd"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise InvalidParameter(name, value, "must be a finite number >= 0")
        if not 0.0 < self.contact_radius_m <= 0.05:
            raise InvalidParameter("contact_radius_m", self.contact_radius_m, "0 < radius <= 0.05 m")
        if not (math.isfinite(self.friction) and self.friction > 0.0):
            raise InvalidParameter("friction", self.friction, "must be a finite number > 0")
        if not self.contact_solref[0] >= 2 * self.timestep_s:
            raise InvalidParameter(
                "contact_solref",
                self.contact_solref,
                f"time constant must be >= 2 timestep_s = {2 * self.timestep_s} s (MuJoCo's stability rule)",
            )
        if not 0.0 < self.fall_height_fraction < 1.0:
            raise InvalidParameter("fall_height_fraction", self.fall_height_fraction, "in (0, 1)")

    def distribution(self) -> ForceDistribution:
        """The force distribution object (validated)."""
        options = {"transition_s": self.transition_s} if self.force_split == "smooth" else {}
        return force_distribution(self.force_split, **options)


def build_mujoco_model(
    gait: str,
    settings: SimulationSettings | None = None,
    urdf_path: str | Path | None = None,
    robot: Robot | None = None,
) -> mujoco.MjModel:
    """The robot's planar URDF with a planar base, contact spheres, a floor, motors and (A, B) locked toes.

    ``robot``: a :class:`~heubr_gait.robots.Robot` (HEUBR_1 if None): its URDF (unless ``urdf_path``
    is given) and its effort limits (the motors' torque range) [N m].

    Raises:
        InvalidParameter: unknown gait; ``robot`` not a Robot.
    """
    check_gait(gait)
    s = settings or SimulationSettings()
    robot = as_robot(robot)
    spec = mujoco.MjSpec.from_file(str(urdf_path or robot.urdf_path()))
    spec.option.timestep = s.timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    if not s.enforce_joint_limits:
        for joint in spec.joints:
            joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    for geom in spec.geoms:  # the URDF's boxes are for looks only
        geom.contype = 0
        geom.conaffinity = 0
    trunk = spec.body("trunk")
    for name, jtype, axis in (
        ("base_x", mujoco.mjtJoint.mjJNT_SLIDE, (1.0, 0.0, 0.0)),
        ("base_z", mujoco.mjtJoint.mjJNT_SLIDE, (0.0, 0.0, 1.0)),
        ("base_pitch", mujoco.mjtJoint.mjJNT_HINGE, (0.0, 1.0, 0.0)),
    ):
        trunk.add_joint(name=name, type=jtype, axis=list(axis))
    floor = spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05])
    floor.friction = [s.friction, 0.0, 0.0]
    floor.condim = 3
    for name in CONTACT_NAMES:
        g = spec.body(name).add_geom(
            name=f"{name}_contact", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[s.contact_radius_m, 0.0, 0.0]
        )
        g.pos = [0.0, 0.0, s.contact_radius_m]
        g.friction = [s.friction, 0.0, 0.0]
        g.condim = 3
        g.solref = list(s.contact_solref)
        g.solimp = [*s.contact_solimp, 0.5, 2.0]  # midpoint and power: MuJoCo defaults
        g.mass = 0.0
        g.contype = 1
        g.conaffinity = 1
    locked = gait_named(gait).locked_joints
    for jname in JOINT_NAMES:
        if jname in locked:
            eq = spec.add_equality(name=f"lock_{jname}", type=mujoco.mjtEq.mjEQ_JOINT, name1=jname)
            eq.data[:5] = [0.0, 0.0, 0.0, 0.0, 0.0]
            eq.solref = [0.004, 1.0]
            continue
        effort = robot.joint_limits[jname].effort_nm
        act = spec.add_actuator(name=f"{jname}_motor", target=jname, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_motor()
        act.ctrllimited = True
        act.ctrlrange = [-effort, effort]
    return spec.compile()


@dataclass(frozen=True)
class SlipEvent:
    """The first instant a contact slipped in one cycle: ``point`` (CONTACT_NAMES), ``time_s``, ``speed_mps``."""

    point: str
    time_s: float
    speed_mps: float


@dataclass(frozen=True)
class MujocoRun:
    """One case walked in MuJoCo (arrays read-only; ``N`` samples at the simulation step, up to the fall).

    Attributes:
        name, gait: the case.
        settings: the settings used.
        t: (N,) time [s].
        q_sim, q_plan: (N, 11) simulated and planned configuration.
        tau_ff, tau_pd: (N, 8) feedforward and PD torque [N m] (0 on locked toes).
        tau_applied: (N, 8) torque applied after the effort limit [N m].
        driving: (8,) bool, joints driven by a motor.
        foot_force_sim, foot_force_plan: (N, 2, 2) ground reaction per foot (left, right) (f_x, f_z) [N].
        cop_sim: (N,) centre of pressure of the simulated contacts [m] (NaN without contact).
        zmp_plan: (N,) the plan's ZMP [m].
        fell: the robot fell; fall_time_s, fall_reason: when and why (else NaN, "").
        slips: first slip per (point, cycle).
        limit_hits: joint name -> time [s] of the first contact with its position limit.
        saturated: joint name -> number of samples at the effort limit.
        toe_gain_scale: the toe gains' scale applied (``settings.toe_gain_scale`` for HEUBR_1, times
            the robot's toe inertia over HEUBR_1's for another robot: :func:`toe_gain_scale`).
    """

    name: str
    gait: str
    settings: SimulationSettings
    t: np.ndarray
    q_sim: np.ndarray
    q_plan: np.ndarray
    tau_ff: np.ndarray
    tau_pd: np.ndarray
    tau_applied: np.ndarray
    driving: np.ndarray
    foot_force_sim: np.ndarray
    foot_force_plan: np.ndarray
    cop_sim: np.ndarray
    zmp_plan: np.ndarray
    fell: bool
    fall_time_s: float
    fall_reason: str
    tc_s: float
    slips: tuple[SlipEvent, ...] = ()
    limit_hits: dict[str, float] = field(default_factory=dict)
    saturated: dict[str, int] = field(default_factory=dict)
    toe_gain_scale: float = math.nan

    @property
    def joint_error_rad(self) -> np.ndarray:
        """(N, 8) ``q_sim - q_plan`` of the joints [rad]."""
        return self.q_sim[:, 3:] - self.q_plan[:, 3:]

    @property
    def cycles_walked(self) -> int:
        """Whole cycles completed without a fall."""
        horizon = (self.fall_time_s if self.fell else float(self.t[-1]) + self.settings.timestep_s) + 1e-9
        return int(math.floor(horizon / self.tc_s))

    @property
    def rms_joint_error_rad(self) -> float:
        """RMS of the driving joints' error over the run [rad]."""
        return float(np.sqrt(np.mean(self.joint_error_rad[:, self.driving] ** 2)))

    @property
    def max_abs_joint_error_rad(self) -> float:
        """Largest driving-joint error [rad]."""
        return float(np.abs(self.joint_error_rad[:, self.driving]).max())

    @property
    def max_base_drift_m(self) -> float:
        """Largest distance of the simulated hip from the planned one [m]."""
        d = self.q_sim[:, :2] - self.q_plan[:, :2]
        return float(np.hypot(d[:, 0], d[:, 1]).max())

    @property
    def final_base_drift_m(self) -> tuple[float, float]:
        """(x, z) hip error at the end [m]."""
        d = self.q_sim[-1, :2] - self.q_plan[-1, :2]
        return float(d[0]), float(d[1])

    @property
    def feedforward_share(self) -> float:
        """``rms(ff) / (rms(ff) + rms(pd))`` over the driving joints and all samples."""
        ff = float(np.sqrt(np.mean(self.tau_ff[:, self.driving] ** 2)))
        pd = float(np.sqrt(np.mean(self.tau_pd[:, self.driving] ** 2)))
        return ff / (ff + pd) if ff + pd > 0 else math.nan

    @property
    def rms_vertical_force_error_n(self) -> float:
        """RMS over samples and feet of the simulated minus planned vertical ground reaction [N]."""
        return float(np.sqrt(np.mean((self.foot_force_sim[..., 1] - self.foot_force_plan[..., 1]) ** 2)))

    @property
    def rms_horizontal_force_error_n(self) -> float:
        """Same for the horizontal reaction [N]."""
        return float(np.sqrt(np.mean((self.foot_force_sim[..., 0] - self.foot_force_plan[..., 0]) ** 2)))

    @property
    def rms_cop_minus_zmp_m(self) -> float:
        """RMS of the simulated centre of pressure minus the plan's ZMP [m] (where defined)."""
        ok = np.isfinite(self.cop_sim)
        return float(np.sqrt(np.mean((self.cop_sim[ok] - self.zmp_plan[ok]) ** 2))) if ok.any() else math.nan

    def to_dict(self) -> dict[str, Any]:
        """The ``mujoco`` record of simulation.json."""
        s = self.settings
        fx, fz = self.final_base_drift_m
        return {
            "cycles": self.cycles_walked,
            "cycles_requested": s.cycles,
            "fell": self.fell,
            "fall_time_s": None if not self.fell else self.fall_time_s,
            "fall_reason": self.fall_reason,
            "rms_joint_error_rad": self.rms_joint_error_rad,
            "max_abs_joint_error_rad": self.max_abs_joint_error_rad,
            "max_base_drift_m": self.max_base_drift_m,
            "final_base_drift_x_m": fx,
            "final_base_drift_z_m": fz,
            "pd_gains": {
                "kp": s.kp,
                "kd": s.kd,
                "units": "N m/rad, N m s/rad",
                "joints": f"hip, knee, ankle; the toe joints (gait {in_words(toe_driven_letters())}) get "
                "toe_gain_scale times these",
                "toe_gain_scale": s.toe_gain_scale,
                "toe_gain_scale_applied": self.toe_gain_scale,
            },
            "feedforward_share": self.feedforward_share,
            "feedforward_share_definition": "rms(ff) / (rms(ff) + rms(pd)), driving joints, all samples",
            "rms_vertical_force_error_n": self.rms_vertical_force_error_n,
            "rms_horizontal_force_error_n": self.rms_horizontal_force_error_n,
            "rms_cop_minus_plan_zmp_m": self.rms_cop_minus_zmp_m,
            "slips": [asdict(e) for e in self.slips],
            "joint_limit_hits": self.limit_hits,
            "saturated_samples": self.saturated,
            "settings": {
                "timestep_s": s.timestep_s,
                "integrator": "implicitfast",
                "contact_radius_m": s.contact_radius_m,
                "friction": s.friction,
                "contact_solref": list(s.contact_solref),
                "contact_solimp": list(s.contact_solimp),
                "joint_limits_enforced": s.enforce_joint_limits,
                "fall_rule": f"hip below {s.fall_height_fraction} of the planned height or |pitch| > "
                f"{s.fall_pitch_rad} rad",
                "slip_rule": f"contact with normal force > {s.slip_min_normal_n} N sliding faster than "
                f"{s.slip_speed_mps} m/s",
            },
        }


def _swap(x: np.ndarray, half: int) -> np.ndarray:
    out = x.copy()
    out[..., :half], out[..., half:] = x[..., half:], x[..., :half]
    return out


def toe_inertia_kgm2(robot: Robot) -> float:
    """The left toe link's inertia about its joint axis [kg m^2] (Pinocchio, parallel-axis theorem)."""
    model = robot.model
    inertia = model.inertias[model.getJointId("left_toe_joint")]
    c = inertia.lever
    return float(inertia.inertia[1, 1] + inertia.mass * (c[0] ** 2 + c[2] ** 2))


def toe_gain_scale(robot: Robot, scale: float) -> float:
    """The toe PD's share of ``(kp, kd)`` on ``robot``: ``scale`` (HEUBR_1's) times its toe inertia over HEUBR_1's.

    The zero-order-hold PD is unstable for ``kd > 2 I / timestep`` (``SimulationSettings.toe_gain_scale``);
    the toes cut out of Talos and G1 are 5 and 33 times lighter in rotation than HEUBR_1's, so their
    gains shrink in proportion (the same stability margin). HEUBR_1: ``scale`` itself.
    """
    if robot.name == "heubr1":
        return scale

    return scale * toe_inertia_kgm2(robot) / toe_inertia_kgm2(robot_named("heubr1"))


@dataclass(frozen=True)
class PlannedWalk:
    """The plan continued periodically over the walk, sampled at the simulation step (``N`` samples).

    Attributes:
        t: (N,) time [s].
        q, v: (N, 11) planned configuration and velocity (:func:`heubr_gait.planning.cycle.plan_state`).
        tau: (N, 8) planned joint torque [N m]; foot_force: (N, 2, 2) planned ground reaction per foot
            (left, right) (f_x, f_z) [N]; zmp: (N,) planned ZMP [m] (legs swapped in odd cycles).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    foot_force: np.ndarray
    zmp: np.ndarray


def planned_walk(robot: Robot, gait: str, params: GaitParameters, s: SimulationSettings) -> PlannedWalk:
    """Plan one cycle at ``s.timestep_s``, its dynamics with ``s``'s split, and continue it over ``s.cycles``.

    Cycle ``k`` is cycle 0 shifted by ``k D``, with the legs' torques and forces swapped for odd ``k``.
    """
    dt = s.timestep_s
    cycle = plan_cycle(gait, params, dt=dt, robot=robot)
    dyn = cycle_dynamics(cycle, friction=s.friction, robot=robot, force_split=s.distribution())
    t = np.arange(cycle.n_samples * s.cycles) * dt
    q_plan, v_plan, _ = plan_state(gait, params, t, robot=robot)
    foot_f = np.stack([dyn.contact_forces[:, 0:3].sum(1), dyn.contact_forces[:, 3:6].sum(1)], axis=1)  # (n, 2, 2)
    tau_c, f_c, z_c = [], [], []
    for k in range(s.cycles):
        odd = k % 2 == 1
        tau_c.append(_swap(dyn.tau, 4) if odd else dyn.tau)
        f_c.append(foot_f[:, ::-1] if odd else foot_f)
        z_c.append(dyn.zmp_x + k * params.D)
    return PlannedWalk(t, q_plan, v_plan, np.concatenate(tau_c), np.concatenate(f_c), np.concatenate(z_c))


@dataclass(frozen=True)
class JointControl:
    """The joint PD and the limits it meets, per joint (JOINT_NAMES order, (8,) arrays).

    Attributes:
        driving: bool, joints driven by a motor (not the locked toes of gaits A and B).
        actuated: indices of the driving joints (MuJoCo's actuator order).
        kp, kd: PD gains [N m/rad], [N m s/rad] (the toes' scaled by ``toe_scale``).
        effort: torque limit [N m]; lower, upper: position limits [rad].
        toe_scale: the toe gains' scale applied (:func:`toe_gain_scale`).
    """

    driving: np.ndarray
    actuated: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    effort: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    toe_scale: float


def joint_control(robot: Robot, gait: str, s: SimulationSettings) -> JointControl:
    """The PD gains of ``s`` and ``robot``'s limits for ``gait``."""
    locked = gait_named(gait).locked_joints
    driving = np.array([j not in locked for j in JOINT_NAMES])
    toe = np.array([j.endswith("toe_joint") for j in JOINT_NAMES])
    toe_scale = toe_gain_scale(robot, s.toe_gain_scale)
    limits = robot.joint_limits
    return JointControl(
        driving=driving,
        actuated=np.flatnonzero(driving),
        kp=np.where(toe, toe_scale * s.kp, s.kp),
        kd=np.where(toe, toe_scale * s.kd, s.kd),
        effort=np.array([limits[j].effort_nm for j in JOINT_NAMES]),
        lower=np.array([limits[j].lower_rad for j in JOINT_NAMES]),
        upper=np.array([limits[j].upper_rad for j in JOINT_NAMES]),
        toe_scale=toe_scale,
    )


@dataclass(frozen=True)
class _Trace:
    """What the walk records per step (``N`` rows, filled up to the end of the walk) and per event."""

    q_sim: np.ndarray
    tau_ff: np.ndarray
    tau_pd: np.ndarray
    tau_applied: np.ndarray
    foot_force: np.ndarray
    cop: np.ndarray
    slips: dict[tuple[str, int], SlipEvent] = field(default_factory=dict)
    limit_hits: dict[str, float] = field(default_factory=dict)
    saturated: dict[str, int] = field(default_factory=lambda: dict.fromkeys(JOINT_NAMES, 0))

    @classmethod
    def empty(cls, n: int) -> _Trace:
        """A trace of ``n`` steps (zeros; the centre of pressure NaN)."""
        z8 = np.zeros((n, 8))
        return cls(np.zeros((n, 11)), z8, z8.copy(), z8.copy(), np.zeros((n, 2, 2)), np.full(n, np.nan))


@dataclass(frozen=True)
class _WalkEnd:
    """How the walk ended: ``samples`` recorded; ``fell``, ``time_s`` [s] (NaN if not) and ``reason``."""

    samples: int
    fell: bool = False
    time_s: float = math.nan
    reason: str = ""


@dataclass(frozen=True)
class _ContactGeoms:
    """MuJoCo ids: ``point`` contact sphere's geom -> its index in CONTACT_NAMES; ``floor`` the ground's."""

    point: dict[int, int]
    floor: int

    @classmethod
    def of(cls, mj: mujoco.MjModel) -> _ContactGeoms:
        """The ids in ``mj`` (:func:`build_mujoco_model`'s names)."""
        return cls({mj.geom(f"{c}_contact").id: i for i, c in enumerate(CONTACT_NAMES)}, mj.geom("floor").id)


def _record_contacts(
    mj: mujoco.MjModel,
    data: mujoco.MjData,
    geoms: _ContactGeoms,
    s: SimulationSettings,
    k: int,
    t_k: float,
    cycle_k: int,
    trace: _Trace,
) -> None:
    """Step ``k``'s ground reaction per foot, centre of pressure and slips (the first per point and cycle).

    Step ``k`` is at time ``t_k`` [s], in cycle ``cycle_k``.
    """
    geom_point, floor_id = geoms.point, geoms.floor
    cforce = np.zeros(6)
    vel6 = np.zeros(6)
    fz_sum, fzx = 0.0, 0.0
    for i in range(data.ncon):
        con = data.contact[i]
        g = con.geom2 if con.geom1 == floor_id else con.geom1
        if g not in geom_point:
            continue
        mujoco.mj_contactForce(mj, data, i, cforce)
        frame = con.frame.reshape(3, 3)
        # mj_contactForce: the force of geom1 on geom2 in the contact frame (normal from geom1 to geom2)
        f_on_geom2 = frame.T @ cforce[:3]
        f_robot = f_on_geom2 if con.geom2 == g else -f_on_geom2
        c = geom_point[g]
        trace.foot_force[k, c // 3] += f_robot[[0, 2]]
        fz_sum += f_robot[2]
        fzx += f_robot[2] * con.pos[0]
        mujoco.mj_objectVelocity(mj, data, mujoco.mjtObj.mjOBJ_GEOM, g, vel6, 0)
        speed = float(abs(vel6[3]))
        if speed > s.slip_speed_mps and f_robot[2] > s.slip_min_normal_n:
            key = (CONTACT_NAMES[c], cycle_k)
            if key not in trace.slips:
                trace.slips[key] = SlipEvent(CONTACT_NAMES[c], t_k, speed)
    if fz_sum > 1e-6:
        trace.cop[k] = fzx / fz_sum


def _fall_reason(q: np.ndarray, q_plan: np.ndarray, s: SimulationSettings) -> str:
    """Why the robot at ``q`` has fallen by ``s``'s rule ("" if it has not)."""
    if q[1] < s.fall_height_fraction * q_plan[1]:
        return f"hip at z = {q[1]:.3f} m (plan {q_plan[1]:.3f} m)"
    if abs(q[2]) > s.fall_pitch_rad:
        return f"trunk pitch {q[2]:.3f} rad"
    return ""


def _command(data: mujoco.MjData, plan: PlannedWalk, control: JointControl, k: int, trace: _Trace) -> None:
    """Step ``k``'s torques [N m] into ``data.ctrl``: the plan's plus the PD on its error, clipped to the limit.

    Recorded in ``trace`` (saturations counted); the limit is the effort limit.
    """
    qj, vj = data.qpos[3:].copy(), data.qvel[3:].copy()
    driving, effort = control.driving, control.effort
    ff = plan.tau[k]
    pd = control.kp * (plan.q[k, 3:] - qj) + control.kd * (plan.v[k, 3:] - vj)
    cmd = np.where(driving, ff + pd, 0.0)
    applied = np.clip(cmd, -effort, effort)
    for j in np.flatnonzero(driving & (np.abs(cmd) > effort)):
        trace.saturated[JOINT_NAMES[j]] += 1
    trace.tau_ff[k] = np.where(driving, ff, 0.0)
    trace.tau_pd[k] = np.where(driving, pd, 0.0)
    trace.tau_applied[k] = applied
    data.ctrl[:] = applied[control.actuated]


def _walk(
    mj: mujoco.MjModel, plan: PlannedWalk, control: JointControl, s: SimulationSettings, tc_s: float
) -> tuple[_Trace, _WalkEnd]:
    """Step MuJoCo from the plan's first state along the plan until its end, a fall or a divergence."""
    data = mujoco.MjData(mj)
    geoms = _ContactGeoms.of(mj)
    n = len(plan.t)
    trace = _Trace.empty(n)
    data.qpos[:] = plan.q[0]
    data.qvel[:] = plan.v[0]
    mujoco.mj_forward(mj, data)
    for k in range(n):
        t_k = float(plan.t[k])
        q = data.qpos.copy()
        trace.q_sim[k] = q
        _record_contacts(mj, data, geoms, s, k, t_k, int(plan.t[k] // tc_s), trace)
        at_limit = (q[3:] <= control.lower + 1e-3) | (q[3:] >= control.upper - 1e-3)
        for j in np.flatnonzero(at_limit):
            trace.limit_hits.setdefault(JOINT_NAMES[j], t_k)
        reason = _fall_reason(q, plan.q[k], s)
        if reason:
            return trace, _WalkEnd(k + 1, True, t_k, reason)
        _command(data, plan, control, k, trace)
        mujoco.mj_step(mj, data)
        if not np.all(np.isfinite(data.qpos)):
            return trace, _WalkEnd(k + 1, True, t_k, "simulation diverged (non-finite state)")
    return trace, _WalkEnd(n)


def simulate_case(
    name: str,
    gait: str,
    params: GaitParameters,
    settings: SimulationSettings | None = None,
    robot: Robot | None = None,
    model: mujoco.MjModel | None = None,
) -> MujocoRun:
    """Walk ``settings.cycles`` cycles of a case in MuJoCo (see the module docstring).

    ``robot``: the :class:`~heubr_gait.robots.Robot` (HEUBR_1 if None), the one source of the plan's
    geometry, the dynamics model, the MuJoCo model (its planar URDF) and the limits.

    Raises:
        InvalidParameter: bad gait or settings; ``robot`` not a Robot; planning errors as in
            :func:`heubr_gait.planning.cycle.plan_cycle`.
    """
    check_gait(gait)
    s = settings or SimulationSettings()
    robot = as_robot(robot)
    mj = model if model is not None else build_mujoco_model(gait, s, robot=robot)
    plan = planned_walk(robot, gait, params, s)
    control = joint_control(robot, gait, s)
    trace, end = _walk(mj, plan, control, s, params.Tc)
    sl = slice(0, end.samples)
    return MujocoRun(
        name=name,
        gait=gait,
        settings=s,
        t=readonly_copy(plan.t[sl]),
        q_sim=readonly_copy(trace.q_sim[sl]),
        q_plan=readonly_copy(plan.q[sl]),
        tau_ff=readonly_copy(trace.tau_ff[sl]),
        tau_pd=readonly_copy(trace.tau_pd[sl]),
        tau_applied=readonly_copy(trace.tau_applied[sl]),
        driving=readonly_copy(control.driving),
        foot_force_sim=readonly_copy(trace.foot_force[sl]),
        foot_force_plan=readonly_copy(plan.foot_force[sl]),
        cop_sim=readonly_copy(trace.cop[sl]),
        zmp_plan=readonly_copy(plan.zmp[sl]),
        fell=end.fell,
        fall_time_s=end.time_s,
        fall_reason=end.reason,
        tc_s=params.Tc,
        slips=tuple(sorted(trace.slips.values(), key=lambda e: e.time_s)),
        limit_hits=trace.limit_hits,
        saturated={k: v for k, v in trace.saturated.items() if v},
        toe_gain_scale=control.toe_scale,
    )
