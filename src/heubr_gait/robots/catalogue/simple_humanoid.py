"""The simple humanoid of example-robot-data (an HRP-2-like placeholder model), from ``simple_humanoid.urdf``.

Its knees' ranges disagree on which way it faces (left [-2.095, 0.7] rad, right [0, 2.618] rad about +y):
forward is given, +x (REP 103, the feet's COMs ahead of the ankles). Its feet have no geometry at all:
the sole is assumed, HRP-2's (0.24 m long, heel 0.10 m behind the ankle, 0.105 m below it).
"""

from __future__ import annotations

from functools import cache

from heubr_gait.robots.automatic import catalogue_robot, reduce_urdf
from heubr_gait.robots.base import Robot
from heubr_gait.robots.reduction import SagittalModel, example_robot_data_dir
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()
SOURCE_FILE = "simple_humanoid_description/urdf/simple_humanoid.urdf"
SPEC = RobotSpec(name="simple_humanoid", forward="+x", up="+z", heel_x_m=-0.10, length_m=0.24, z_m=-0.105)


@cache
def reduce(toe: ToeSplit = DEFAULT_TOE) -> SagittalModel:
    """The sagittal Simple humanoid, its toe split as ``toe`` says."""
    return reduce_urdf(example_robot_data_dir() / SOURCE_FILE, SPEC, toe)


def robot(toe: ToeSplit = DEFAULT_TOE) -> Robot:
    """Simple humanoid as a :class:`~heubr_gait.robots.base.Robot`, its toe split as ``toe`` says.

    Raises:
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
        ReductionError: the foot without its toe is not a physical body.
    """
    return catalogue_robot("simple_humanoid", "Simple humanoid", SOURCE_FILE, reduce, toe)
