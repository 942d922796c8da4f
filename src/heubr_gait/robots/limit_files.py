"""A robot's limit set: read from its planar URDF (``Robot.limits``), overridden by a limit file.

The limit set, its kinds and the check are :mod:`heubr_gait.limits` (below the robots); this module reads the
files: the URDF's ``<limit lower upper velocity effort>`` through the one URDF reader
(:func:`heubr_gait.robots.urdf_file.parse_root`), and a TOML or JSON limit file through the package's one
reader of outside files (:func:`heubr_gait.io.reading.read_input_file`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from heubr_gait.io.reading import read_input_file
from heubr_gait.limits import (
    DEFAULT_FRICTION,
    DEFAULT_MIN_ZMP_MARGIN_M,
    LimitFileError,
    Limits,
    apply_overrides,
    check_same_robot,
    parse_overrides,
    urdf_joint_limits,
)
from heubr_gait.robots.urdf_file import parse_root

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot


def limits_from_urdf(
    path: str | Path | None = None,
    min_zmp_margin_m: float = DEFAULT_MIN_ZMP_MARGIN_M,
    friction: float = DEFAULT_FRICTION,
    robot: Robot | None = None,
) -> Limits:
    """The joint limits of a planar URDF of the 9-link family.

    ``limits_from_urdf(robot=r)`` is ``r.limits`` (:attr:`heubr_gait.robots.Robot.limits`).

    Args:
        path: the URDF; default: the committed planar URDF of ``robot``.
        min_zmp_margin_m: least ZMP margin [m].
        friction: Coulomb coefficient.
        robot: a :class:`~heubr_gait.robots.Robot` (``hg.robot("g1")``; HEUBR_1 if None), whose URDF is
            read when ``path`` is None.

    Raises:
        ModelLoadError: the file is missing, malformed, or a joint has no complete ``<limit>``.
        InvalidParameter: ``robot`` is not a Robot (a name is refused, with the call that gives the robot).
    """
    # at call time: robots' __init__ imports this module (through base), a circle
    from heubr_gait.robots import as_robot

    robot = as_robot(robot)
    if path is None:
        path = robot.urdf_path()
    root = parse_root(path)  # through the one reader: a regular file, bounded in size, depth and elements
    p = Path(path)
    joints = urdf_joint_limits(root, str(p))
    return Limits(joints, min_zmp_margin_m, friction, source=str(p), robot=robot.name)


def load_limits(path: str | Path | None = None, base: Limits | None = None, robot: Robot | None = None) -> Limits:
    """The URDF's limits (or ``base``) overridden by a TOML (``.toml``) or JSON (``.json``) file.

    ``robot`` (a :class:`~heubr_gait.robots.Robot`; HEUBR_1 if None): whose limits (:attr:`Robot.limits`) are
    overridden when ``base`` is None.

    Raises:
        LimitFileError: the file is missing, not TOML/JSON, or its content is invalid.
        InvalidParameter: ``base`` is not a :class:`~heubr_gait.limits.Limits`, or the limits of another robot
            than ``robot``.
    """
    # at call time: robots' __init__ imports this module (through base), a circle
    from heubr_gait.robots import as_robot

    if base is not None:
        check_same_robot(base, base if robot is None else as_robot(robot), "robot=")
    base = base or as_robot(robot).limits
    if path is None:
        return base
    text = read_input_file(path, LimitFileError)  # a regular UTF-8 file of bounded size and depth
    p = Path(path)
    return apply_overrides(base, parse_overrides(text, str(p)), str(p))
