"""Any biped URDF reduced to the 9-link sagittal model, automatically (:func:`reduce_urdf`, :func:`urdf_robot`).

The legs and their pitch joints are found by :mod:`heubr_gait.robots.discovery`, the soles by
:mod:`heubr_gait.robots.sole`, what the URDF does not say comes from a robot spec
(:mod:`heubr_gait.robots.spec`); the lumping is :func:`heubr_gait.robots.reduction.reduce_legs`'s.
"""

from __future__ import annotations

import errno
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache, partial
from pathlib import Path

import numpy as np
import pinocchio as pin

from heubr_gait.exceptions import InvalidParameter, ModelLoadError, value_or_type
from heubr_gait.robots.base import Robot
from heubr_gait.robots.discovery import find_legs
from heubr_gait.robots.params import JOINT_KINDS, SIDES
from heubr_gait.robots.reduction import (
    SagittalModel,
    example_robot_data_dir,
    load_3d,
    planar_parameters,
    reduce_legs,
)
from heubr_gait.robots.sole import find_sole
from heubr_gait.robots.spec import ROBOT_NAME, RobotSpec, read_spec
from heubr_gait.robots.toe import ToeSplit
from heubr_gait.robots.urdf_file import read_urdf


def robot_name_of(text: str) -> str:
    """A robot name (:data:`~heubr_gait.robots.spec.ROBOT_NAME`) made from a URDF's ``<robot name>``."""
    name = re.sub(r"[^a-z0-9_]+", "_", text.lower()).strip("_")[:40] or "robot"
    return name if ROBOT_NAME.match(name) else f"r_{name}"[:40]


def _subtree(model: pin.Model, top: int) -> set[int]:
    out = {top}
    for j in range(top + 1, model.njoints):
        if model.parents[j] in out:
            out.add(j)
    return out


def _foot_body(model: pin.Model, end: int) -> str:
    """The URDF link the leg's last joint carries."""
    return next(f.name for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == end)


def reduce_urdf(
    path: str | Path, spec: RobotSpec | None = None, toe: ToeSplit | None = None, name: str | None = None
) -> SagittalModel:
    """The sagittal model of the biped URDF ``path`` (the module's docstring).

    Args:
        path: the 3D URDF.
        spec: what the URDF does not say (default: nothing).
        toe: the toe split; None: the spec's, else the default.
        name: the robot's name; None: the spec's, else the URDF's cleaned.

    Raises:
        ModelLoadError: the file is missing, too large, not a URDF, or a foot mesh cannot be read.
        ReductionError: what is not this model (its message names what is missing).
        InvalidParameter: a toe split given twice, or one that leaves the toe or the foot without mass.
    """
    path = Path(path)
    spec = spec or RobotSpec()
    if toe is not None and spec.toe is not None and toe != spec.toe:
        raise InvalidParameter(
            "toe split",
            toe,
            f"is given twice: also in the robot spec ({spec.toe})",
            fix="give the toe split in the spec or as options, not both",
        )
    toe = toe or spec.toe or ToeSplit()
    document = read_urdf(path)
    model = load_3d(path, text=document.text)
    legs = find_legs(model, document, spec)
    data = model.createData()
    q0 = pin.neutral(model)
    q0[3:7] = pin.Quaternion(legs.rotation).coeffs()
    pin.forwardKinematics(model, data, q0)
    pin.updateFramePlacements(model, data)
    sagittal, signs, soles, sources = {}, {}, {}, set()
    for side in SIDES:
        leg = legs.legs[side]
        for kind, j, sign in zip(JOINT_KINDS[:3], leg.joints, leg.signs, strict=True):
            sagittal[f"{side}_{kind}_joint"] = j
            signs[f"{side}_{kind}_joint"] = sign
        body = spec.legs[side].foot or _foot_body(model, leg.end)
        sole = find_sole(model, data, document, _subtree(model, leg.joints[2]), body, spec, side)
        soles[side] = (sole.heel, sole.front)
        sources.add(sole.source)
    rotation = None if np.array_equal(legs.rotation, np.eye(3)) else legs.rotation
    deviation = max(leg.deviation_rad for leg in legs.legs.values())
    return reduce_legs(
        name or spec.name or robot_name_of(document.name),
        path,
        model,
        sagittal,
        soles,
        toe,
        signs,
        rotation,
        "/".join(sorted(sources)),
        deviation,
    )


def catalogue_robot(
    name: str,
    title: str,
    source_file: str,
    reduce: Callable[[ToeSplit], SagittalModel],
    toe: ToeSplit,
    committed_toe: ToeSplit | None = None,
) -> Robot:
    """A named robot of example-robot-data reduced automatically (``robots/catalogue``), its toe split ``toe``."""
    model = reduce(toe)
    return Robot(
        name=name,
        title=title,
        urdf_file=f"{name}_sagittal.urdf",
        source=f"example-robot-data {source_file}",
        params=planar_parameters(model),
        limits_source=model.limits_source,
        reduce=partial(reduce, toe),
        toe=toe,
        committed_toe=committed_toe or ToeSplit(),
    )


@dataclass(frozen=True, eq=False)
class CatalogueMember:
    """A named robot of example-robot-data reduced automatically (one module of ``robots/catalogue``).

    Attributes:
        name: the name ``robot()`` takes (``"romeo"``).
        title: how the docs write it (``"Romeo"``).
        source_file: its 3D URDF, relative to example-robot-data's ``robots`` folder.
        spec: what the URDF does not say (or leaves wrong), :class:`~heubr_gait.robots.spec.RobotSpec`.
        default_toe: the toe split of its committed planar URDF.
    """

    name: str
    title: str
    source_file: str
    spec: RobotSpec
    default_toe: ToeSplit = ToeSplit()
    _models: dict[ToeSplit, SagittalModel] = field(default_factory=dict, init=False, repr=False)

    def reduce(self, toe: ToeSplit | None = None) -> SagittalModel:
        """Its sagittal model with the toe split ``toe`` (None: the committed one); reduced once per split.

        Raises:
            InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
            ReductionError: the foot without its toe is not a physical body.
        """
        toe = self.default_toe if toe is None else toe
        if toe not in self._models:
            self._models[toe] = reduce_urdf(example_robot_data_dir() / self.source_file, self.spec, toe)
        return self._models[toe]

    def robot(self, toe: ToeSplit | None = None) -> Robot:
        """It as a :class:`~heubr_gait.robots.base.Robot`, its toe split ``toe`` (None: the committed one).

        Raises:
            InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
            ReductionError: the foot without its toe is not a physical body.
        """
        toe = self.default_toe if toe is None else toe
        return catalogue_robot(self.name, self.title, self.source_file, self.reduce, toe, self.default_toe)


@cache
def _reduced(path: Path, spec: RobotSpec, toe: ToeSplit | None, name: str | None) -> SagittalModel:
    return reduce_urdf(path, spec, toe, name)


def urdf_location(urdf: object, option: str = "urdf") -> Path:
    """The absolute path of the URDF ``urdf`` names, refused in one line if it is not a path or cannot be resolved.

    Raises:
        InvalidParameter: ``urdf`` is not a ``str`` or ``os.PathLike`` (or is empty).
        ModelLoadError: the path cannot be resolved (a symlink loop).
    """
    if isinstance(urdf, bool) or not isinstance(urdf, (str, os.PathLike)) or not os.fspath(urdf):
        raise InvalidParameter(
            option,
            value_or_type(urdf, (int, float, str)),
            "must be the path of a URDF file (a str or os.PathLike)",
            fix=f'pass {option}="path/to/robot.urdf"',
        )
    try:
        return Path(urdf).resolve()
    except (OSError, RuntimeError) as e:  # RuntimeError: a symlink loop (Python < 3.13)
        loop = isinstance(e, RuntimeError) or getattr(e, "errno", None) == errno.ELOOP
        reason = "is a symlink loop" if loop else f"cannot be resolved ({e})"
        raise ModelLoadError(str(urdf), f"{reason}; name the URDF file itself") from None


def urdf_robot(urdf: str | Path, spec: str | Path | RobotSpec | None = None, toe: ToeSplit | None = None) -> Robot:
    """The :class:`Robot` reduced from the biped URDF ``urdf`` (``heubr_gait.robot(urdf=...)``).

    Its planar URDF is written by :meth:`Robot.with_urdf_in` (the command-line tools write it into their
    output folder), else into a private temporary folder of the process when it is first loaded.

    Raises:
        ModelLoadError, ReductionError, InvalidParameter: as :func:`reduce_urdf` and
            :func:`~heubr_gait.robots.spec.read_spec`.
    """
    # at call time: robots imports this module at its top (a circle)
    from heubr_gait.robots import robot_names

    path = urdf_location(urdf)
    robot_spec = spec if isinstance(spec, RobotSpec) else read_spec(spec) if spec is not None else RobotSpec()
    name = robot_spec.name
    if name is None:  # the URDF's own name, unless it is one of the package's robots
        name = robot_name_of(read_urdf(path).name)
        name = f"{name}_urdf" if name in robot_names() else name
    elif name in robot_names():
        raise InvalidParameter(
            "name",
            name,
            f"is the name of a robot of the package ({', '.join(robot_names())})",
            fix="give the robot another name in its spec",
        )
    model = reduce_urdf(path, robot_spec, toe, name)
    return Robot(
        name=model.name,
        title=model.name,
        urdf_file=f"{model.name}_sagittal.urdf",
        source=f"{path.name}, reduced automatically" + (f" with {robot_spec.source.name}" if robot_spec.source else ""),
        params=planar_parameters(model),
        limits_source=model.limits_source,
        reduce=partial(_reduced, path, robot_spec, model.toe, model.name),
        toe=model.toe,
        origin=path,
    )
