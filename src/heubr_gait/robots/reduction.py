"""The sagittal reduction of a 3D biped to the 9-link model of HEUBR_1 (:func:`reduce_legs`).

- **Sagittal joints**: each leg's hip, knee and ankle pitch, found by :mod:`heubr_gait.robots.discovery`
  (:func:`heubr_gait.robots.automatic.reduce_urdf` calls both); a joint about -y of the walking frame
  is kept with its angle negated and its limits mirrored. Every other joint is locked at 0.
- **Lumping**: each body goes to the sagittal link of the nearest sagittal joint above it, a body below
  none to the trunk; masses [kg], COMs [m] and inertia tensors [kg m^2] are summed in the world at the
  nominal pose, so the planar model's dynamics equal the 3D model's with the other joints locked.
- **Frames**: x forward, z up, link frames unrotated at the nominal pose at their parent joint's axis,
  the trunk's at the hip point; COMs keep x and z, inertias keep the diagonal about the COM.
- **The toe** (Talos and G1 have none): the sole is split at a ball point and the front part hinged as
  the toe, by a :class:`~heubr_gait.robots.toe.ToeSplit` (HEUBR_1's proportions by default).

Every rule and assumption in full: ``docs/robots.md``.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from heubr_gait.exceptions import ModelLoadError, ReductionError
from heubr_gait.robots.params import JOINT_KINDS, LINK_NAMES, SIDES, JointLimit, RobotParameters
from heubr_gait.robots.toe import HEUBR1_TOE_LENGTH_FRACTION, ToeSplit
from heubr_gait.robots.urdf_file import native_reason, read_urdf

TOE_FRACTION: float = HEUBR1_TOE_LENGTH_FRACTION
"""Length of the toe over the length of the whole sole by default, HEUBR_1's ratio (0.1226)."""
_THIN = 0.01  # toe rod: axial over transverse inertia (as HEUBR_1's rods)


def example_robot_data_dir() -> Path:
    """The ``robots`` folder that the ``example-robot-data`` wheel installs (``cmeel.prefix/share``).

    Raises:
        ModelLoadError: the folder is on no ``sys.path`` entry (install ``example-robot-data``).
    """
    tail = Path("cmeel.prefix") / "share" / "example-robot-data" / "robots"
    for entry in sys.path:
        candidate = Path(entry or ".") / tail
        if candidate.is_dir():
            return candidate
    raise ModelLoadError(str(tail), "not found on sys.path; pip install example-robot-data")


@dataclass(frozen=True)
class LinkInertial:
    """Mass properties of one sagittal link in its own (unrotated) frame.

    Attributes:
        mass: [kg].
        com: (x, y, z) of the COM in the link frame [m] (y is 0: the lateral position is dropped).
        inertia: 3 x 3 tensor about the COM, world axes at the nominal pose, products of inertia dropped
            (they do not enter the sagittal dynamics; the foot left by the toe split may not be a physical
            body with them, and MuJoCo checks its principal moments) [kg m^2], rows as tuples.
    """

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[tuple[float, float, float], ...]

    @property
    def iyy(self) -> float:
        """Inertia about the lateral axis through the COM [kg m^2]."""
        return self.inertia[1][1]


@dataclass(frozen=True)
class SagittalModel:
    """A humanoid reduced to the 9-link sagittal model, ready to be written as a planar URDF.

    Attributes:
        name: short robot name (``"talos"``).
        source_urdf: the 3D URDF it was reduced from.
        links: :data:`~heubr_gait.robots.params.LINK_NAMES` -> mass properties in the link frame.
        joint_origins: joint name -> origin (x, y, z) of the child frame in the parent frame [m].
        contacts: contact name (``left_heel`` ...) -> (x, z) in its parent link frame (foot or toe) [m].
        joint_limits: joint name -> limits (the robot's own, or assumed for the toes).
        limits_source: joint name -> ``"urdf"`` or ``"assumed"``.
        source_joints: sagittal joint name -> the 3D joint it is (toes: absent).
        hip_point: (x, z) of the trunk frame's origin in the 3D root body's frame [m] (its axes turned to the
            walking frame's by ``root_rotation``).
        locked_joints: names of the 3D joints locked at 0.
        toe: the toe split it was made with.
        joint_signs: sagittal joint name -> -1 where the 3D joint turns about -y (its angle negated), else absent.
        root_rotation: rows: the walking frame's x (forward), y (left), z (up) in the 3D root body's frame.
        sole_source: what the sole comes from (``"collision"``, ``"visual"``, ``"spec"``, a mix).
        axis_deviation_rad: the largest angle between a 3D pitch axis and the lateral axis [rad].
    """

    name: str
    source_urdf: Path
    links: Mapping[str, LinkInertial]
    joint_origins: Mapping[str, tuple[float, float, float]]
    contacts: Mapping[str, tuple[float, float]]
    joint_limits: Mapping[str, JointLimit]
    limits_source: Mapping[str, str]
    source_joints: Mapping[str, str]
    hip_point: tuple[float, float]
    locked_joints: tuple[str, ...]
    toe: ToeSplit = ToeSplit()
    joint_signs: Mapping[str, int] = field(default_factory=dict)
    root_rotation: tuple[tuple[float, float, float], ...] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    sole_source: str = "spec"
    axis_deviation_rad: float = 0.0

    @property
    def total_mass(self) -> float:
        """Sum of the link masses [kg]."""
        return float(sum(link.mass for link in self.links.values()))


def assumed_toe_limit(ankle: JointLimit, toe: ToeSplit | None = None) -> JointLimit:
    """The toe limits we assume (default: +-1.2 rad, the ankle's velocity, half the ankle's effort)."""
    return (toe or ToeSplit()).limit(ankle)


def load_3d(urdf_path: Path, root_joint: pin.JointModel | None = None, text: str | None = None) -> pin.Model:
    """The 3D model with a floating base (free flyer unless ``root_joint`` is given).

    ``text``: the URDF's text as :func:`heubr_gait.robots.urdf_file.read_urdf` read and checked it (bounded in
    size, links and moving joints, its numbers finite); Pinocchio builds the model from it and the file is not
    opened again. Without it the file is read and checked here first.

    Raises:
        ModelLoadError: the file is missing, refused by :func:`~heubr_gait.robots.urdf_file.read_urdf`, or
            Pinocchio rejects it (its reason on one line).
    """
    if text is None:
        if not Path(urdf_path).exists():
            raise ModelLoadError(str(urdf_path), "file not found; pip install example-robot-data")
        text = read_urdf(Path(urdf_path)).text
    try:
        return pin.buildModelFromXML(text, root_joint if root_joint is not None else pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as e:
        raise ModelLoadError(str(urdf_path), f"Pinocchio rejected it: {native_reason(e)}") from None


def _urdf_limit(model: pin.Model, j: int) -> JointLimit:
    iq, iv = model.idx_qs[j], model.idx_vs[j]
    return JointLimit(
        float(model.lowerPositionLimit[iq]),
        float(model.upperPositionLimit[iq]),
        float(model.velocityLimit[iv]),
        float(model.effortLimit[iv]),
    )


def _world_inertia(model: pin.Model, data: pin.Data, j: int) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, world COM and world tensor about the COM of body ``j``."""
    inertia = model.inertias[j]
    rot, pos = data.oMi[j].rotation, data.oMi[j].translation
    return float(inertia.mass), rot @ inertia.lever + pos, rot @ inertia.inertia @ rot.T


def _lump(parts: list[tuple[float, np.ndarray, np.ndarray]]) -> tuple[float, np.ndarray, np.ndarray]:
    """Sum of bodies (mass, COM, tensor about the COM): mass, COM and tensor about the common COM."""
    mass = sum(m for m, _, _ in parts)
    com = sum((m * c for m, c, _ in parts), np.zeros(3)) / mass
    tensor = np.zeros((3, 3))
    for m, c, i in parts:
        r = c - com
        tensor += i + m * (float(r @ r) * np.eye(3) - np.outer(r, r))
    return mass, com, tensor


def _shift(mass: float, com: np.ndarray, tensor_about_com: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Tensor about ``point`` of a body given about its COM."""
    r = com - point
    return tensor_about_com + mass * (float(r @ r) * np.eye(3) - np.outer(r, r))


def _split_toe(
    mass: float, com: np.ndarray, tensor: np.ndarray, ball: np.ndarray, l_toe: float, toe: ToeSplit
) -> tuple[tuple[float, np.ndarray, np.ndarray], tuple[float, np.ndarray, np.ndarray]]:
    """Split a foot into foot and toe (mass, world COM, tensor about the COM), the two summing to the input.

    The toe is a thin rod of length ``l_toe`` along +x from ``ball`` (on the sole) with
    the mass ``toe.toe_mass(mass)``; the foot is what remains.

    Raises:
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
        ReductionError: what remains of the foot is not a physical body (moments of inertia).
    """
    m_toe = toe.toe_mass(mass)
    c_toe = ball + np.array([0.5 * l_toe, 0.0, 0.0])
    c_toe[1] = com[1]  # the toe strip is centred laterally on the foot
    i_rod = m_toe * l_toe**2 / 12.0
    i_toe = np.diag([_THIN * i_rod, i_rod, i_rod])
    m_foot = mass - m_toe
    c_foot = (mass * com - m_toe * c_toe) / m_foot
    i_foot = tensor - _shift(m_toe, c_toe, i_toe, com) - _shift(m_foot, c_foot, np.zeros((3, 3)), com)
    d = np.diag(i_foot)
    if d.min() <= 0 or d[0] + d[1] < d[2] or d[1] + d[2] < d[0] or d[0] + d[2] < d[1]:
        raise ReductionError(
            "the foot without its toe",
            f"its moments of inertia {np.array2string(d, precision=4)} kg m^2 would have to be positive and "
            "obey the triangle inequality",
            "move the ball point (--ball-fraction) or give the toe less mass (--toe-mass-fraction)",
        )
    return (m_foot, c_foot, i_foot), (m_toe, c_toe, i_toe)


def _tuple3(x: np.ndarray) -> tuple[float, float, float]:
    return (float(x[0]), float(x[1]), float(x[2]))


def _inertial(mass: float, com_world: np.ndarray, tensor: np.ndarray, origin_world: np.ndarray) -> LinkInertial:
    rel = com_world - origin_world
    diagonal = np.diag(np.diag(tensor))  # the products of inertia do not enter the sagittal dynamics
    rows = tuple(_tuple3(diagonal[i]) for i in range(3))
    return LinkInertial(float(mass), (float(rel[0]), 0.0, float(rel[2])), rows)


def reduce_legs(
    name: str,
    urdf_path: Path,
    model: pin.Model,
    sagittal: Mapping[str, int],
    soles: Mapping[str, tuple[np.ndarray, np.ndarray]],
    toe: ToeSplit | None = None,
    signs: Mapping[str, int] | None = None,
    rotation: np.ndarray | None = None,
    sole_source: str = "spec",
    axis_deviation_rad: float = 0.0,
) -> SagittalModel:
    """The 9-link sagittal model of ``model`` from its legs' pitch joints and soles (the module's docstring).

    Args:
        name: short robot name.
        urdf_path: the 3D URDF ``model`` was read from.
        model: the 3D model with a free-flyer root.
        sagittal: ``{side}_{hip,knee,ankle}_joint`` -> joint id in ``model``.
        soles: side -> (heel, front), world points of the sole at the nominal pose [m] (walking frame).
        toe: the toe split (default ``ToeSplit()``).
        signs: sagittal joint name -> -1 for a 3D joint about -y (its angle and limits negated); default +1.
        rotation: the walking frame's axes (rows) in the root body's frame; default the identity.
        sole_source: what the soles come from, recorded in the model.
        axis_deviation_rad: the largest pitch axis deviation, recorded in the model.

    Raises:
        ReductionError: a sole that is not flat with its heel behind, or the toe split fails.
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
    """
    toe = toe or ToeSplit()
    signs = dict(signs or {})
    data = model.createData()
    q0 = pin.neutral(model)
    if rotation is not None:
        q0[3:7] = pin.Quaternion(np.asarray(rotation, dtype=float)).coeffs()
    pin.forwardKinematics(model, data, q0)
    groups, bodies = _groups(model, data, sagittal)

    pos = {key: data.oMi[j].translation.copy() for key, j in sagittal.items()}
    hips = [pos[f"{s}_hip_joint"] for s in SIDES]
    hip_point = 0.5 * (hips[0] + hips[1])
    hip_point[1] = 0.0
    origins_world: dict[str, np.ndarray] = {"trunk": hip_point}
    contacts: dict[str, tuple[float, float]] = {}
    joint_origins: dict[str, tuple[float, float, float]] = {}
    limits: dict[str, JointLimit] = {}
    source: dict[str, str] = {}
    links: dict[str, LinkInertial] = {}
    out = (origins_world, contacts, joint_origins, limits, source, links)
    for side in SIDES:
        _leg_links(model, side, soles[side], toe, pos, groups, sagittal, signs, out)
    for link in ("trunk",) + tuple(f"{s}_{p}" for s in SIDES for p in ("thigh", "shank")):
        lumped = _lump(groups[link])
        _check_physical(name, link, lumped[2], bodies[link])
        links[link] = _inertial(*lumped, origins_world[link])
    limits_source = {j: ("assumed" if j.endswith("_toe_joint") else "urdf") for j in joint_origins}
    locked = tuple(model.names[j] for j in range(2, model.njoints) if j not in set(sagittal.values()))
    rot = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    return SagittalModel(
        name=name,
        source_urdf=urdf_path,
        links={n: links[n] for n in LINK_NAMES},
        joint_origins=joint_origins,
        contacts=contacts,
        joint_limits=limits,
        limits_source=limits_source,
        source_joints=source,
        hip_point=(float(hip_point[0]), float(hip_point[2])),
        locked_joints=locked,
        toe=toe,
        joint_signs={j: -1 for j, sg in signs.items() if sg < 0},
        root_rotation=tuple(_tuple3(r) for r in rot),
        sole_source=sole_source,
        axis_deviation_rad=float(axis_deviation_rad),
    )


def _leg_links(
    model: pin.Model,
    side: str,
    sole: tuple[np.ndarray, np.ndarray],
    toe: ToeSplit,
    pos: Mapping[str, np.ndarray],
    groups: Mapping[str, list[tuple[float, np.ndarray, np.ndarray]]],
    sagittal: Mapping[str, int],
    signs: Mapping[str, int],
    out: tuple[dict, dict, dict, dict, dict, dict],
) -> None:
    """One leg's frames, contacts, joint origins and limits, foot and toe into ``out``.

    ``out``: (link origins in the world, contacts, joint origins, limits, source joints, link inertials).
    """
    origins_world, contacts, joint_origins, limits, source, links = out
    heel, front = sole
    if abs(heel[2] - front[2]) > 1e-12 or not front[0] > heel[0]:
        raise ReductionError(f"the {side} sole", f"heel {heel}, front {front}", "give a flat sole, heel behind")
    l_toe = toe.toe_length_fraction * float(front[0] - heel[0])
    ball = front - np.array([l_toe, 0.0, 0.0])
    for kind, link in (("hip", "thigh"), ("knee", "shank"), ("ankle", "foot")):
        origins_world[f"{side}_{link}"] = pos[f"{side}_{kind}_joint"]
    ankle = pos[f"{side}_ankle_joint"]
    origins_world[f"{side}_toe"] = np.array([ball[0], ankle[1], ball[2]])
    foot_part, toe_part = _split_toe(*_lump(groups[f"{side}_foot"]), ball, l_toe, toe)
    links[f"{side}_foot"] = _inertial(*foot_part, origins_world[f"{side}_foot"])
    links[f"{side}_toe"] = _inertial(*toe_part, origins_world[f"{side}_toe"])
    contacts[f"{side}_heel"] = (float(heel[0] - ankle[0]), float(heel[2] - ankle[2]))
    contacts[f"{side}_ball"] = (float(ball[0] - ankle[0]), float(ball[2] - ankle[2]))
    contacts[f"{side}_tip"] = (l_toe, 0.0)
    parents = {"hip": "trunk", "knee": f"{side}_thigh", "ankle": f"{side}_shank", "toe": f"{side}_foot"}
    children = {"hip": f"{side}_thigh", "knee": f"{side}_shank", "ankle": f"{side}_foot", "toe": f"{side}_toe"}
    for kind in JOINT_KINDS:
        jname = f"{side}_{kind}_joint"
        joint_origins[jname] = _tuple3(origins_world[children[kind]] - origins_world[parents[kind]])
        if kind == "toe":
            continue
        limits[jname] = _signed_limit(_urdf_limit(model, sagittal[jname]), signs.get(jname, 1))
        source[jname] = model.names[sagittal[jname]]
    limits[f"{side}_toe_joint"] = assumed_toe_limit(limits[f"{side}_ankle_joint"], toe)


def _groups(
    model: pin.Model, data: pin.Data, sagittal: Mapping[str, int]
) -> tuple[dict[str, list[tuple[float, np.ndarray, np.ndarray]]], dict[str, list[str]]]:
    """Per sagittal link, the world mass properties of the 3D bodies it lumps, and their joints' names.

    A body goes to the link of the nearest sagittal joint above it, the trunk if there is none.
    """
    by_joint = {j: key for key, j in sagittal.items()}
    link_of_kind = {"hip": "thigh", "knee": "shank", "ankle": "foot"}

    def owner(j: int) -> str:
        while j > 0:
            if j in by_joint:
                side, kind = by_joint[j].split("_")[:2]
                return f"{side}_{link_of_kind[kind]}"
            j = model.parents[j]
        return "trunk"

    groups: dict[str, list[tuple[float, np.ndarray, np.ndarray]]] = {n: [] for n in LINK_NAMES}
    bodies: dict[str, list[str]] = {n: [] for n in LINK_NAMES}
    for j in range(1, model.njoints):
        if model.inertias[j].mass > 0:
            groups[owner(j)].append(_world_inertia(model, data, j))
            bodies[owner(j)].append(model.names[j])
    if model.inertias[0].mass > 0:
        raise ReductionError("the universe body", f"has mass {model.inertias[0].mass} kg", "load with a root joint")
    return groups, bodies


def _check_physical(robot: str, link: str, tensor: np.ndarray, bodies: list[str]) -> None:
    """Refuse a sagittal link whose moments of inertia (the diagonal kept) are not a physical body's."""
    d = np.diag(tensor)
    scale = max(float(d.max()), 1e-300)
    if d.min() <= 1e-9 * scale or d.min() <= 1e-12 or d[0] + d[1] < d[2] or d[1] + d[2] < d[0] or d[0] + d[2] < d[1]:
        raise ReductionError(
            f"{robot}'s {link} (3D bodies after the joints {', '.join(bodies[:4])})",
            f"its moments of inertia {np.array2string(d, precision=4)} kg m^2 are not a physical body's (positive, "
            "triangle inequality): the URDF gives these bodies (almost) no rotational inertia",
            "fix their <inertia> in the URDF",
        )


def _signed_limit(lim: JointLimit, sign: int) -> JointLimit:
    """``lim`` for the joint turned about +y: mirrored when the 3D joint turns about -y (``sign`` -1)."""
    return lim if sign > 0 else JointLimit(-lim.upper_rad, -lim.lower_rad, lim.velocity_radps, lim.effort_nm)


def planar_frame_offsets(model: SagittalModel) -> dict[str, float]:
    """Lengths along the leg at the nominal pose: thigh, shank (hip-knee, knee-ankle distances in x-z) [m]."""
    out = {}
    for kind, joint in (("thigh", "knee"), ("shank", "ankle")):
        x, _, z = model.joint_origins[f"left_{joint}_joint"]
        out[kind] = math.hypot(x, z)
    return out


def planar_parameters(model: SagittalModel) -> RobotParameters:
    """The planner's view of a reduced humanoid: leg segments, masses, foot geometry and limits.

    The thigh and shank are the knee's and the ankle's joint origins (x, z) in the thigh and shank frames
    (``knee_origin``, ``ankle_origin``, exactly as in the planar URDF; G1's knee sits 2.3 um behind its
    hip, a constant offset of its hip and knee angles); the foot is given by ``heel_setback``,
    ``ball_reach``, ``sole_depth``. The planner takes both legs as the left one.

    Raises:
        ReductionError: the hip joints are not at the trunk frame's origin in x-z, or the toe joint is
            not at the ball (the planner's foot needs both).
    """
    o, links, contacts = model.joint_origins, model.links, model.contacts
    hip, knee, ankle, toe = (o[f"left_{kind}_joint"] for kind in JOINT_KINDS)
    if abs(hip[0]) > 1e-12 or abs(hip[2]) > 1e-12:
        raise ReductionError(
            "left_hip_joint", f"origin {hip} in the trunk frame", "put the trunk frame at the hip point"
        )
    if max(abs(toe[0] - contacts["left_ball"][0]), abs(toe[2] - contacts["left_ball"][1])) > 1e-12:
        raise ReductionError(
            "left_toe_joint", f"origin {toe} is not the ball {contacts['left_ball']}", "hinge the toe at the ball"
        )
    heel_x, heel_z = contacts["left_heel"]
    ball_x, _ = contacts["left_ball"]
    l_toe = contacts["left_tip"][0]
    heel_back, depth = -heel_x, -heel_z
    return RobotParameters(
        l_toe=l_toe,
        l_toe_com=links["left_toe"].com[0],
        l_foot=math.hypot(heel_back, depth),
        l_shank=math.hypot(ankle[0], ankle[2]),
        l_shank_com=-links["left_shank"].com[2],
        l_thigh=math.hypot(knee[0], knee[2]),
        l_thigh_com=-links["left_thigh"].com[2],
        l_trunk=max(2.0 * links["trunk"].com[2], 1e-3),
        l_trunk_com=links["trunk"].com[2],
        m_toe=links["left_toe"].mass,
        m_foot=links["left_foot"].mass,
        m_shank=links["left_shank"].mass,
        m_thigh=links["left_thigh"].mass,
        m_trunk=links["trunk"].mass,
        alpha=math.atan2(depth, heel_back),
        hip_offset_y=abs(hip[1]),
        joint_limits=dict(model.joint_limits),
        heel_setback=heel_back,
        ball_reach=ball_x,
        sole_depth=depth,
        knee_origin=(knee[0], knee[2]),
        ankle_origin=(ankle[0], ankle[2]),
    )
