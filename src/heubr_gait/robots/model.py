"""Load HEUBR_1 into Pinocchio with a planar floating base.

The base is a composite joint PX + PZ + RY on the trunk (origin at the hip
point): ``q[0:3] = (base_x [m], base_z [m], base_pitch [rad])`` in the world,
then the 8 revolute joints in :data:`~heubr_gait.robots.params.JOINT_NAMES` order.
``nq = nv = 11`` and ``v`` is the plain time derivative of ``q``.
"""

from __future__ import annotations

import importlib.resources
import os
from pathlib import Path

import numpy as np
import pinocchio as pin
from pinocchio.robot_wrapper import RobotWrapper

from heubr_gait.exceptions import InvalidParameter, ModelLoadError
from heubr_gait.limits.joints import BASE_NAMES
from heubr_gait.robots.params import CONTACT_NAMES, JOINT_NAMES
from heubr_gait.robots.urdf_file import check_robot_tree, native_reason, read_xml

NQ = 11
_SHARED: dict[tuple[str, bool], tuple[tuple[int, int], RobotWrapper]] = {}


def packaged_urdf_path(file_name: str) -> Path:
    """Path of a planar URDF the package ships (``heubr_gait/data/robots/<file_name>``).

    The same bytes as the repository's ``robots/<file_name>``.

    Raises:
        ModelLoadError: the file is not there, or the package is not installed as files on disk.
    """
    resource = importlib.resources.files("heubr_gait") / "data" / "robots" / file_name
    if not isinstance(resource, Path):
        raise ModelLoadError(str(resource), "the package is not installed as files on disk; install it with pip")
    if not resource.is_file():
        raise ModelLoadError(str(resource), "file not found; reinstall heubr_gait (its wheel ships the planar URDFs)")
    return resource


def default_urdf_path() -> Path:
    """Path of HEUBR_1's planar URDF, ``heubr1_sagittal.urdf``, as the package ships it."""
    return packaged_urdf_path("heubr1_sagittal.urdf")


def _check_urdf_file(path: Path) -> None:
    """Refuse a planar URDF that is not a bounded, well-formed HEUBR_1-family file before Pinocchio reads it."""
    if not path.exists() and not path.is_symlink():
        raise ModelLoadError(str(path), "file not found; pass the path of an existing URDF file")
    root, _ = read_xml(path)  # a regular file, bounded in size, depth and elements
    if root.tag != "robot":
        raise ModelLoadError(str(path), f"root element is <{root.tag[:40]}>, a URDF needs <robot>")
    check_robot_tree(root, path)
    joints = {j.get("name") for j in root.findall("joint")}
    links = {link.get("name") for link in root.findall("link")}
    missing = [n for n in JOINT_NAMES if n not in joints] + [n for n in CONTACT_NAMES if n not in links]
    if missing:
        raise ModelLoadError(str(path), f"not a HEUBR_1 model: missing {missing}")


def planar_root_joint() -> pin.JointModelComposite:
    """The planar floating base: translation x, translation z, rotation about y."""
    jc = pin.JointModelComposite(3)
    jc.addJoint(pin.JointModelPX())
    jc.addJoint(pin.JointModelPZ())
    jc.addJoint(pin.JointModelRY())
    return jc


def load(urdf_path: str | Path | None = None, fixed_base: bool = False) -> RobotWrapper:
    """Load HEUBR_1 as a Pinocchio ``RobotWrapper``.

    Args:
        urdf_path: the URDF file; HEUBR_1's planar URDF (:func:`default_urdf_path`) by default.
        fixed_base: if True the trunk is fixed to the world (nq = 8); otherwise a
            planar floating base PX+PZ+RY comes first (nq = 11).

    Raises:
        ModelLoadError: the file is missing, not XML, or not a HEUBR_1 URDF.
    """
    if urdf_path is not None and not isinstance(urdf_path, (str, os.PathLike)):
        raise InvalidParameter("urdf_path", urdf_path, "must be a path (str or os.PathLike) or None")
    if not isinstance(fixed_base, (bool, np.bool_)):
        raise InvalidParameter("fixed_base", fixed_base, "must be True or False")
    path = Path(urdf_path) if urdf_path is not None else default_urdf_path()
    _check_urdf_file(path)
    try:
        if fixed_base:
            robot = RobotWrapper.BuildFromURDF(str(path), package_dirs=[str(path.parent)])
        else:
            robot = RobotWrapper.BuildFromURDF(
                str(path), package_dirs=[str(path.parent)], root_joint=planar_root_joint()
            )
    except (RuntimeError, ValueError) as e:
        raise ModelLoadError(str(path), f"Pinocchio rejected it: {native_reason(e)}") from None
    names = list(robot.model.names)[1:]
    expected = list(JOINT_NAMES) if fixed_base else ["root_joint", *JOINT_NAMES]
    if names != expected:
        raise ModelLoadError(str(path), f"joint order {names} differs from the expected {expected}")
    return robot


def shared(urdf_path: str | Path | None = None, fixed_base: bool = False) -> RobotWrapper:
    """:func:`load`'s wrapper of ``urdf_path``, loaded once per process and shared by every later call.

    The cache is keyed on the file's resolved path (and ``fixed_base``): another path gives another model,
    and a file rewritten since (new modification time or size) is loaded again. This is what the analysis
    functions use when no robot is passed (``heubr_gait.cycle_dynamics(cycle)``), so a process loads
    HEUBR_1 once; treat the shared wrapper as read-only (``load`` gives a private one to modify).

    Raises:
        ModelLoadError: as :func:`load`.
    """
    path = Path(urdf_path) if urdf_path is not None else default_urdf_path()
    try:
        resolved = path.resolve()
        stat = resolved.stat()
    except (OSError, RuntimeError):  # RuntimeError: a symlink loop (Python < 3.13)
        return load(path, fixed_base)  # raises ModelLoadError with the reason
    key, stamp = (str(resolved), bool(fixed_base)), (stat.st_mtime_ns, stat.st_size)
    hit = _SHARED.get(key)
    if hit is not None and hit[0] == stamp:
        return hit[1]
    robot = load(resolved, fixed_base)
    _SHARED[key] = (stamp, robot)
    return robot


def neutral() -> np.ndarray:
    """The zero configuration with the hip at the origin, shape (11,)."""
    return np.zeros(NQ)


def coordinate_names() -> tuple[str, ...]:
    """Names of the 11 configuration coordinates, in order."""
    return BASE_NAMES + JOINT_NAMES


def joint_index(name: str) -> int:
    """Index of a joint (or a base coordinate) in ``q`` and ``v``."""
    names = coordinate_names()
    if name not in names:
        raise InvalidParameter("joint", name, f"must be one of {list(names)}")
    return names.index(name)
