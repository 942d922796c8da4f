"""heubr_gait: gait analysis of biped robots with actively driven toe joints (HEUBR_1)."""

from heubr_gait.exceptions import (
    HeubrGaitError,
    InvalidConfiguration,
    InvalidParameter,
    ModelLoadError,
    UnreachableStance,
)
from heubr_gait.model import default_urdf_path, load, planar_root_joint
from heubr_gait.params import CONTACT_NAMES, HEUBR1, JOINT_NAMES, LINK_NAMES, JointLimit, RobotParameters

__all__ = [
    "CONTACT_NAMES",
    "HEUBR1",
    "HeubrGaitError",
    "InvalidConfiguration",
    "InvalidParameter",
    "JOINT_NAMES",
    "JointLimit",
    "LINK_NAMES",
    "ModelLoadError",
    "RobotParameters",
    "UnreachableStance",
    "default_urdf_path",
    "load",
    "planar_root_joint",
]
