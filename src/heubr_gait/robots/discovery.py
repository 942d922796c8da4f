"""The two legs of a 3D biped found in its model: the walking frame, the leg chains, the pitch joints.

At the nominal pose (every joint at 0, the root body unrotated):

- **Legs**: the joint chains that reach lowest (at least half as low as the lowest point of the robot,
  along "up"), grouped by the branch of the kinematic tree they leave from; exactly two are needed.
- **Up**: the root body's axis opposite to the legs (or the spec's ``up``); **lateral**: the root axis
  from one hip to the other; **forward**: the way the knees do not bend (flexion, the larger side of the
  knee's range, moves the foot backward), both knees agreeing (or the spec's ``forward``). The walking
  frame is x forward, y left, z up; the left leg is the one at +y.
- **Pitch joints**: the revolute joints of a leg whose axis is the lateral axis to
  :data:`PITCH_AXIS_TOLERANCE_RAD`, from the hip down: hip, knee, ankle (exactly three, or the spec's
  names). A joint about -y is kept with its angle negated (``sign`` -1): the planar joint turns about +y
  as the family's, its limits mirrored.

Everything else is locked at 0. Refused, one line each (:class:`~heubr_gait.exceptions.ReductionError`):
no two legs, a leg without three pitch joints (no ankle pitch: a point foot), a pitch joint without
position, velocity or effort limits, a coupled (``<mimic>``) leg joint, knees that do not say which
way is forward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from heubr_gait.exceptions import ReductionError
from heubr_gait.robots.params import JOINT_KINDS, SIDES, JointLimit
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.urdf_file import UrdfDocument

PITCH_AXIS_TOLERANCE_RAD = 1e-4
"""A joint is a pitch joint when its axis is within this angle of the lateral axis [rad] (iCub's URDF writes
pi/2 as 1.5708: its axes are 7e-6 rad off)."""
LEG_REACH_FRACTION = 0.5
"""A chain is a leg when it reaches at least this fraction of the robot's lowest depth below the root."""
_AXES = {
    "+x": (1.0, 0.0, 0.0),
    "-x": (-1.0, 0.0, 0.0),
    "+y": (0.0, 1.0, 0.0),
    "-y": (0.0, -1.0, 0.0),
    "+z": (0.0, 0.0, 1.0),
    "-z": (0.0, 0.0, -1.0),
}


@dataclass(frozen=True)
class Leg:
    """One leg of the 3D model.

    Attributes:
        joints: Pinocchio joint ids of the hip, knee and ankle pitch.
        signs: +1 for a joint about +y of the walking frame, -1 about -y.
        end: the joint id at the end of the leg's chain (the foot's last joint).
        deviation_rad: the largest angle between a pitch axis and the lateral axis [rad].
    """

    joints: tuple[int, int, int]
    signs: tuple[int, int, int]
    end: int
    deviation_rad: float


@dataclass(frozen=True)
class Legs:
    """The walking frame and the two legs.

    Attributes:
        rotation: 3 x 3, the walking frame's axes (rows: forward, left, up) in the root body's frame.
        legs: ``"left"`` / ``"right"`` -> :class:`Leg`.
    """

    rotation: np.ndarray
    legs: dict[str, Leg]


def joint_axis(model: pin.Model, data: pin.Data, j: int) -> np.ndarray | None:
    """Unit world axis of revolute joint ``j`` at the current placement, None if it is not a bounded revolute."""
    short = model.joints[j].shortname()
    local = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}.get(
        short
    )
    if local is None and short == "JointModelRevoluteUnaligned":
        local = tuple(model.joints[j].extract().axis)
    if local is None:
        return None
    axis = data.oMi[j].rotation @ np.array(local)
    return axis / np.linalg.norm(axis)


def _children(model: pin.Model) -> dict[int, list[int]]:
    out: dict[int, list[int]] = {j: [] for j in range(model.njoints)}
    for j in range(1, model.njoints):
        out[model.parents[j]].append(j)
    return out


def _path(model: pin.Model, j: int, stop: int) -> list[int]:
    """Joint ids from below ``stop`` down to ``j``."""
    out = []
    while j != stop and j > 0:
        out.append(j)
        j = model.parents[j]
    return out[::-1]


def _snap(v: np.ndarray, what: str, name: str) -> np.ndarray:
    """The root axis (signed unit vector) nearest ``v``, which must be within 30 degrees of it."""
    k = int(np.argmax(np.abs(v)))
    axis = np.zeros(3)
    axis[k] = math.copysign(1.0, v[k])
    if float(axis @ v) < math.cos(math.radians(30.0)) * float(np.linalg.norm(v)):
        raise ReductionError(
            name,
            f"its {what} is {np.round(v, 3)} in the root body, not along one of its axes",
            f"give '{'up' if what.startswith('leg') else 'forward'}' in a --robot-spec",
        )
    return axis


def _lowest_common(model: pin.Model, joints: list[int]) -> int:
    """The deepest joint that every joint of ``joints`` hangs from (or is)."""
    chains = [set(_path(model, j, 0)) | {j} for j in joints]
    common = set.intersection(*chains)
    return max(common, key=lambda j: len(_path(model, j, 0)))


def _leg_ends(model: pin.Model, data: pin.Data, up: np.ndarray | None, name: str) -> tuple[np.ndarray, list[list[int]]]:
    """Up and, per leg, the leaves of the kinematic tree that reach lowest, grouped by branch."""
    kids = _children(model)
    leaves = [j for j in range(2, model.njoints) if not kids[j]]
    if not leaves:
        raise ReductionError(name, "has no joints below its root", "a biped has two legs")
    pos = {j: data.oMi[j].translation for j in range(model.njoints)}
    if up is None:
        farthest = max(leaves, key=lambda j: float(np.linalg.norm(pos[j])))
        up = -_snap(pos[farthest], "legs' direction", name)
    lowest = min(float(up @ pos[j]) for j in leaves)
    ends = [j for j in leaves if float(up @ pos[j]) <= LEG_REACH_FRACTION * lowest]
    top = _lowest_common(model, ends) if len(ends) > 1 else 1
    top = 1 if top in ends else top
    branches: dict[int, list[int]] = {}
    for j in ends:  # grouped by the first joint below their common ancestor (the root, or a waist)
        branches.setdefault(_path(model, j, top)[0], []).append(j)
    return up, list(branches.values())


def _limit_checked(model: pin.Model, j: int) -> JointLimit:
    iq, iv = model.idx_qs[j], model.idx_vs[j]
    values = (
        float(model.lowerPositionLimit[iq]),
        float(model.upperPositionLimit[iq]),
        float(model.velocityLimit[iv]),
        float(model.effortLimit[iv]),
    )
    if not all(math.isfinite(x) for x in values) or not values[0] < values[1] or min(values[2:]) <= 0:
        raise ReductionError(
            f"joint {model.names[j]!r}",
            f"its limits (position [{values[0]:g}, {values[1]:g}] rad, velocity {values[2]:g} rad/s, "
            f"effort {values[3]:g} N m) are missing or empty",
            "give it a <limit lower upper velocity effort> in the URDF",
        )
    return JointLimit(*values)


def joint_limit(model: pin.Model, j: int, sign: int) -> JointLimit:
    """The limits of pitch joint ``j`` in the planar convention (about +y): mirrored when ``sign`` is -1."""
    lim = _limit_checked(model, j)
    if sign > 0:
        return lim
    return JointLimit(-lim.upper_rad, -lim.lower_rad, lim.velocity_radps, lim.effort_nm)


def _named_pitch(model: pin.Model, spec: RobotSpec, side: str) -> list[int] | None:
    names = [getattr(spec.legs[side], k) for k in JOINT_KINDS[:3]]
    if all(n is None for n in names):
        return None
    if any(n is None for n in names):
        raise ReductionError(
            f"the {side} leg of the spec",
            "names some of hip, knee, ankle but not all three",
            "name the three pitch joints, or none",
        )
    ids = []
    for kind, n in zip(JOINT_KINDS[:3], names, strict=True):
        if not model.existJointName(n):
            raise ReductionError(
                f"{side}.{kind} = {n!r}", "is not a moving joint of the URDF", "name a revolute joint of the leg"
            )
        ids.append(model.getJointId(n))
    if not all(model.parents[b] != 0 and a in _path(model, b, 0) for a, b in zip(ids, ids[1:], strict=False)):
        raise ReductionError(
            f"the {side} leg of the spec",
            f"{names} are not hip, knee, ankle down one leg",
            "name the joints of one leg, from the hip down",
        )
    return ids


def _pitch_joints(model: pin.Model, data: pin.Data, chain: list[int], lateral: np.ndarray) -> list[tuple[int, float]]:
    out = []
    for j in chain:
        axis = joint_axis(model, data, j)
        short = model.joints[j].shortname()
        if axis is None:
            if short.startswith("JointModelRUB") or "Unbounded" in short:
                raise ReductionError(
                    f"joint {model.names[j]!r}",
                    "is continuous (no position limits)",
                    "make it revolute with limits in the URDF, or it cannot be a leg joint",
                )
            continue
        angle = math.acos(min(1.0, abs(float(axis @ lateral))))
        if angle <= PITCH_AXIS_TOLERANCE_RAD:
            out.append((j, angle))
    return out


def _forward(model: pin.Model, data: pin.Data, knees: dict[int, int], up: np.ndarray, name: str) -> np.ndarray:
    """Forward from the knees: flexion (the larger side of the range) moves the ankle backward."""
    directions = []
    for knee, ankle in knees.items():
        axis = joint_axis(model, data, knee)
        lim = _limit_checked(model, knee)
        if abs(lim.upper_rad) == abs(lim.lower_rad):
            raise ReductionError(
                name,
                f"knee {model.names[knee]!r} bends as far both ways "
                f"([{lim.lower_rad:g}, {lim.upper_rad:g}] rad): which way it faces is not known",
                "give 'forward' in a --robot-spec",
            )
        flexion = 1.0 if abs(lim.upper_rad) > abs(lim.lower_rad) else -1.0
        assert axis is not None
        moved = np.cross(axis, data.oMi[ankle].translation - data.oMi[knee].translation) * flexion
        moved -= (moved @ up) * up
        directions.append(-_snap(moved, "knee's flexion direction", name))
    if not np.array_equal(directions[0], directions[1]):
        raise ReductionError(
            name,
            f"its knees bend opposite ways ({[model.names[k] for k in knees]}: their ranges "
            "disagree on which way is forward)",
            "give 'forward' in a --robot-spec",
        )
    return directions[0]


def find_legs(model: pin.Model, document: UrdfDocument, spec: RobotSpec) -> Legs:
    """The walking frame and the hip, knee and ankle pitch of each leg (module docstring).

    Raises:
        ReductionError: not two legs, a leg without three pitch joints, a pitch joint without limits or
            coupled by ``<mimic>``, the way forward not known.
    """
    name = document.path.name
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    up = np.array(_AXES[spec.up]) if spec.up else None
    up, groups = _leg_ends(model, data, up, name)
    if len(groups) != 2:
        what = "no leg" if not groups else "one leg" if len(groups) == 1 else f"{len(groups)} legs"
        raise ReductionError(
            name,
            f"has {what} reaching the ground (chains at least {LEG_REACH_FRACTION:g} of its depth below the root)",
            "the 9-link model is a biped: two legs",
        )
    ends = [_lowest_common(model, g) for g in groups]
    chains = [_path(model, e, 1) for e in ends]
    centres = [np.mean([data.oMi[j].translation for j in c], axis=0) for c in chains]
    gap = centres[0] - centres[1]
    lateral = _snap(gap - (gap @ up) * up, "hip-to-hip direction", name)
    pitch = [_pitch_joints(model, data, c, lateral) for c in chains]
    ids = _leg_joints(model, chains, pitch, spec, name)
    forward = np.array(_AXES[spec.forward]) if spec.forward else None
    if forward is None:
        forward = _forward(model, data, {i[1]: i[2] for i in ids}, up, name)
    rotation = np.vstack([forward, np.cross(up, forward), up])
    legs: dict[str, Leg] = {}
    for chain, joints, p, centre in zip(chains, ids, pitch, centres, strict=True):
        side = "left" if float(rotation[1] @ centre) > 0 else "right"
        if side in legs:
            raise ReductionError(name, "both legs are on one side of the root", "give 'forward' and 'up' in a spec")
        named = [getattr(spec.legs[side], k) for k in JOINT_KINDS[:3]]
        if any(n is not None for n in named) and named != [model.names[j] for j in joints]:
            raise ReductionError(
                f"the spec's {side} leg {named}",
                f"is the {'right' if side == 'left' else 'left'} one (facing forward, its hip is on the other side)",
                "swap [left] and [right]",
            )
        legs[side] = _leg(model, data, document, side, chain, joints, dict(p), rotation)
    return Legs(rotation, {s: legs[s] for s in SIDES})


def _leg_joints(
    model: pin.Model, chains: list[list[int]], pitch: list[list[tuple[int, float]]], spec: RobotSpec, name: str
) -> list[list[int]]:
    """Per chain, the hip, knee and ankle pitch ids: the spec's names if it gives them, else the three found."""
    named = {side: ids for side in SIDES if (ids := _named_pitch(model, spec, side)) is not None}
    out = []
    for chain, p in zip(chains, pitch, strict=True):
        mine = [ids for ids in named.values() if ids[0] in chain]
        if mine:
            if not all(j in chain for j in mine[0]):
                raise ReductionError(
                    name,
                    f"the spec's joints {[model.names[j] for j in mine[0]]} are not on one leg",
                    "name the hip, knee and ankle of one leg",
                )
            out.append(mine[0])
            continue
        found = ", ".join(repr(model.names[j]) for j, _ in p) or "none"
        if len(p) < 3:
            raise ReductionError(
                name,
                f"the leg ending at {model.names[chain[-1]]!r} has {len(p)} pitch joints "
                f"({found}): no ankle pitch{' (a point foot)' if len(p) == 2 else ''}",
                "the toe-joint model needs a hip, knee and ankle pitch on each leg",
            )
        if len(p) > 3:
            raise ReductionError(
                name,
                f"the leg ending at {model.names[chain[-1]]!r} has {len(p)} pitch joints ({found})",
                "name its hip, knee and ankle in a --robot-spec [left]/[right] table",
            )
        out.append([j for j, _ in p])
    return out


def _leg(
    model: pin.Model,
    data: pin.Data,
    document: UrdfDocument,
    side: str,
    chain: list[int],
    ids: list[int],
    angles: dict[int, float],
    rotation: np.ndarray,
) -> Leg:
    signs = []
    for j in ids:
        if j not in angles:
            raise ReductionError(
                f"joint {model.names[j]!r}", "does not turn about the lateral axis", "name the leg's pitch joints"
            )
        axis = joint_axis(model, data, j)
        assert axis is not None
        signs.append(1 if float(rotation[1] @ axis) > 0 else -1)
        joint_limit(model, j, signs[-1])
    coupled = {model.names[j] for j in chain} & (set(document.mimic) | set(document.mimic.values()))
    if coupled:
        raise ReductionError(
            document.path.name,
            f"its {side} leg has coupled joints (<mimic>: {sorted(coupled)}), a closed chain",
            "the 9-link model's joints are independent",
        )
    deviation = max(angles[j] for j in ids)
    return Leg((ids[0], ids[1], ids[2]), (signs[0], signs[1], signs[2]), chain[-1], deviation)
