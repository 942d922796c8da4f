"""The robots of the 9-link sagittal family: HEUBR_1 and humanoids reduced to it (Talos, G1).

``robot(name)`` gives a :class:`~heubr_gait.robots.base.Robot`; the reduction
of a 3D humanoid is :mod:`heubr_gait.robots.reduction` (``docs/robots.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

from heubr_gait.exceptions import UnknownRobot
from heubr_gait.robots import g1, heubr1, talos
from heubr_gait.robots.base import Robot

_FACTORIES: dict[str, Callable[[], Robot]] = {"heubr1": heubr1.robot, "talos": talos.robot, "g1": g1.robot}
DEFAULT_ROBOT = "heubr1"


def robot_names() -> tuple[str, ...]:
    """The names ``robot`` and ``--robot`` accept, HEUBR_1 first."""
    return tuple(_FACTORIES)


@cache
def _robot(name: str) -> Robot:
    return _FACTORIES[name]()


def robot(name: str = DEFAULT_ROBOT) -> Robot:
    """The robot called ``name`` (one instance per name: its Pinocchio model is loaded once).

    Raises:
        UnknownRobot: ``name`` is not in :func:`robot_names`.
    """
    if not isinstance(name, str) or name not in _FACTORIES:
        raise UnknownRobot(name, robot_names())
    return _robot(name)


def as_robot(value: object = None) -> Robot:
    """``value`` if it is a :class:`Robot`, HEUBR_1's if None.

    Raises:
        InvalidParameter: anything else (a bare Pinocchio wrapper has neither limits nor foot geometry).
    """
    from heubr_gait.exceptions import InvalidParameter

    if value is None:
        return robot()
    if not isinstance(value, Robot):
        raise InvalidParameter(
            "robot", type(value).__name__, "must be a heubr_gait.robots.Robot", fix="use heubr_gait.robots.robot(name)"
        )
    return value


__all__ = ["DEFAULT_ROBOT", "Robot", "as_robot", "robot", "robot_names"]
