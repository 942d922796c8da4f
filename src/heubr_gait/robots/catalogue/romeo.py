"""Aldebaran's Romeo, reduced automatically from ``romeo.urdf`` of example-robot-data.

Everything from the URDF: the pitch joints ``{L,R}{HipPitch,KneePitch,AnklePitch}``, the sole from the
collision mesh of ``{l,r}_ankle`` (its points within 1 cm of the lowest).
"""

from __future__ import annotations

from functools import cache

from heubr_gait.robots.automatic import catalogue_robot, reduce_urdf
from heubr_gait.robots.base import Robot
from heubr_gait.robots.reduction import SagittalModel, example_robot_data_dir
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()
SOURCE_FILE = "romeo_description/urdf/romeo.urdf"
SPEC = RobotSpec(name="romeo")


@cache
def reduce(toe: ToeSplit = DEFAULT_TOE) -> SagittalModel:
    """The sagittal Romeo, its toe split as ``toe`` says."""
    return reduce_urdf(example_robot_data_dir() / SOURCE_FILE, SPEC, toe)


def robot(toe: ToeSplit = DEFAULT_TOE) -> Robot:
    """Romeo as a :class:`~heubr_gait.robots.base.Robot`, its toe split as ``toe`` says.

    Raises:
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
        ReductionError: the foot without its toe is not a physical body.
    """
    return catalogue_robot("romeo", "Romeo", SOURCE_FILE, reduce, toe)
