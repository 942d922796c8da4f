"""Boardwalk Robotics' Alexander (lower body), reduced automatically from ``alexander_v1.lowerBodyOnly.urdf``.

Everything from the URDF; its feet have no collision geometry, so the sole comes from the visual mesh
``Foot.obj`` of ``{LEFT,RIGHT}_FOOT`` (its points within 1 cm of the lowest).
"""

from __future__ import annotations

from functools import cache

from heubr_gait.robots.automatic import catalogue_robot, reduce_urdf
from heubr_gait.robots.base import Robot
from heubr_gait.robots.reduction import SagittalModel, example_robot_data_dir
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()
SOURCE_FILE = "alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf"
SPEC = RobotSpec(name="alexander")


@cache
def reduce(toe: ToeSplit = DEFAULT_TOE) -> SagittalModel:
    """The sagittal Alexander, its toe split as ``toe`` says."""
    return reduce_urdf(example_robot_data_dir() / SOURCE_FILE, SPEC, toe)


def robot(toe: ToeSplit = DEFAULT_TOE) -> Robot:
    """Alexander as a :class:`~heubr_gait.robots.base.Robot`, its toe split as ``toe`` says.

    Raises:
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
        ReductionError: the foot without its toe is not a physical body.
    """
    return catalogue_robot("alexander", "Alexander", SOURCE_FILE, reduce, toe)
