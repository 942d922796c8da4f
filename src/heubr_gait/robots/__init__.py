"""The robots of the 9-link sagittal family: HEUBR_1 and bipeds reduced to it (Talos, G1, Romeo, ...).

``robot(name)`` gives a :class:`~heubr_gait.robots.base.Robot`, ``robot(urdf=PATH)`` one reduced from any
biped URDF (:mod:`heubr_gait.robots.automatic`); the lumping is :mod:`heubr_gait.robots.reduction`
(``docs/robots.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from pathlib import Path

from heubr_gait.exceptions import InvalidParameter, UnknownRobot, value_or_type
from heubr_gait.robots.automatic import urdf_robot
from heubr_gait.robots.base import Robot
from heubr_gait.robots.catalogue import MEMBERS, g1, heubr1, talos
from heubr_gait.robots.limit_files import limits_from_urdf, load_limits
from heubr_gait.robots.params import RobotParameters
from heubr_gait.robots.toe import ToeSplit

_TOE_FACTORIES: dict[str, Callable[[ToeSplit], Robot]] = {
    "talos": talos.robot,
    "g1": g1.robot,
    **{name: module.robot for name, module in MEMBERS.items()},
}
"""The robots without a toe of their own, whose toe split is a parameter (:mod:`heubr_gait.robots.toe`)."""
_FACTORIES: dict[str, Callable[..., Robot]] = {"heubr1": heubr1.robot, **_TOE_FACTORIES}
_COMMITTED_TOE: dict[str, ToeSplit] = {
    name: getattr(module, "DEFAULT_TOE", ToeSplit()) for name, module in MEMBERS.items()
}
DEFAULT_ROBOT = "heubr1"


_REGISTERED: dict[str, Robot] = {}
"""Robots of ``urdf=`` or a toe split registered by name (:func:`register`) for worker processes."""


def register(r: Robot) -> Robot:
    """Make ``robot(r.name)`` give ``r`` in this process and the processes forked from it.

    For the envelope's worker processes, which rebuild their robot by name.

    Raises:
        InvalidParameter: ``r.name`` is a name of :func:`robot_names` and ``r`` is not that robot.
    """
    if r.name in _FACTORIES and r.origin is not None:
        raise InvalidParameter(
            "robot name",
            r.name,
            f"is the name of a robot of the package ({', '.join(_FACTORIES)})",
            fix='give another name (name = "..." in a --robot-spec)',
        )
    _REGISTERED[r.name] = r
    return r


def robot_names() -> tuple[str, ...]:
    """The names ``robot`` and ``--robot`` accept, HEUBR_1 first."""
    return tuple(_FACTORIES)


@cache
def _robot(name: str) -> Robot:
    return _FACTORIES[name]()


def robot(
    name: str = DEFAULT_ROBOT,
    toe: ToeSplit | None = None,
    *,
    urdf: str | Path | None = None,
    spec: str | Path | None = None,
) -> Robot:
    """The robot called ``name`` (one instance per name), or the biped of the URDF ``urdf`` reduced automatically.

    A named robot's Pinocchio model is loaded once.

    Args:
        name: one of :func:`robot_names` (ignored with ``urdf``).
        toe: for a robot without a toe of its own (Talos, G1, ...), where its sole is split and what the toe
            weighs and may do (:class:`~heubr_gait.robots.toe.ToeSplit`); None or the committed one: the split
            of the committed URDF. A split other than that has no committed URDF: write it with
            :meth:`Robot.with_urdf_in` before loading the model.
        urdf: a 3D biped URDF to reduce (:func:`heubr_gait.robots.automatic.urdf_robot`); its planar URDF is
            written by :meth:`Robot.with_urdf_in`, else into a private temporary folder when first loaded.
        spec: with ``urdf``, a robot spec TOML file for what the URDF does not say (docs/robots.md).

    Raises:
        UnknownRobot: ``name`` is not in :func:`robot_names`.
        InvalidParameter: a toe split for HEUBR_1 (its toe is its own), or a toe mass rule that leaves the
            toe or the foot without a positive mass; a bad robot spec; ``spec`` without ``urdf``.
        ReductionError: the foot without its toe would not be a physical body; ``urdf`` is not a biped of
            this model (the message names what is missing).
        ModelLoadError: ``urdf`` or ``spec`` cannot be read.
    """
    if toe is not None and not isinstance(toe, ToeSplit):
        raise InvalidParameter(
            "toe", toe, "is not a ToeSplit", fix="pass heubr_gait.robots.toe.ToeSplit(...) or None"
        )
    if urdf is not None:
        return urdf_robot(urdf, spec, toe)
    if spec is not None:
        raise InvalidParameter("spec", str(spec), "applies to a robot of urdf=PATH only", fix="give urdf=PATH too")
    if isinstance(name, str) and name in _REGISTERED and (toe is None or toe == _REGISTERED[name].toe):
        return _REGISTERED[name]
    if not isinstance(name, str) or name not in _FACTORIES:
        raise UnknownRobot(name, robot_names())
    if toe is None or (name in _TOE_FACTORIES and toe == _COMMITTED_TOE.get(name, ToeSplit())):
        return _robot(name)
    if name not in _TOE_FACTORIES:
        raise InvalidParameter(
            "toe split",
            name,
            f"applies to robots without a toe of their own ({', '.join(_TOE_FACTORIES)})",
            fix=f"drop the toe options for {name}, whose toe and its limits are its own",
        )
    return _TOE_FACTORIES[name](toe)


def as_robot(value: object = None) -> Robot:
    """``value`` if it is a :class:`Robot`, HEUBR_1's if None.

    Raises:
        InvalidParameter: anything else: a robot's name, its ``RobotParameters`` or a bare Pinocchio wrapper
            (which has neither limits nor foot geometry), each with the call that gives the robot.
    """
    if value is None:
        return robot()
    if isinstance(value, Robot):
        return value
    if isinstance(value, str):
        known = value in _FACTORIES
        fix = f'pass robot=hg.robot("{value}")' if known else f"pass robot=hg.robot(name), name in {list(_FACTORIES)}"
        raise InvalidParameter("robot", value, "must be a heubr_gait.robots.Robot, not a name", fix=fix)
    if isinstance(value, RobotParameters):
        raise InvalidParameter(
            "robot",
            value,
            "must be a heubr_gait.robots.Robot, not its parameters",
            fix='pass the Robot itself, robot=hg.robot("talos") for example, not its .params',
        )
    raise InvalidParameter(
        "robot",
        value_or_type(value, (int, float)),
        "must be a heubr_gait.robots.Robot",
        fix='pass robot=hg.robot("talos") for example; a URDF of your own: hg.robot(name).with_urdf(path)',
    )


__all__ = [
    "DEFAULT_ROBOT",
    "Robot",
    "ToeSplit",
    "as_robot",
    "limits_from_urdf",
    "load_limits",
    "register",
    "robot",
    "robot_names",
]
