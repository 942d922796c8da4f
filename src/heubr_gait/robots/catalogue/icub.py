"""IIT's iCub, reduced automatically from ``icub_reduced.urdf`` of example-robot-data.

Its root frame has x backward: the knees' flexion gives forward as -x, and its hip and knee pitch axes
are -y there (their angles negated, limits mirrored). The foot meshes of this URDF lie across the
walking direction (0.156 m along y, 0.06 m along x), so the sole is given: at the robot's own
``{l,r}_sole`` frame (the meshes' lowest plane), the meshes' long extent along x, heel 0.048 m behind
and front 0.109 m ahead of the sole frame.
"""

from __future__ import annotations

from functools import cache

from heubr_gait.robots.automatic import catalogue_robot, reduce_urdf
from heubr_gait.robots.base import Robot
from heubr_gait.robots.reduction import SagittalModel, example_robot_data_dir
from heubr_gait.robots.spec import LegSpec, RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()
SOURCE_FILE = "icub_description/robots/icub_reduced.urdf"
SPEC = RobotSpec(
    name="icub",
    legs={"left": LegSpec(foot="l_sole"), "right": LegSpec(foot="r_sole")},
    heel_x_m=-0.048,
    front_x_m=0.109,
    z_m=0.0,
)


@cache
def reduce(toe: ToeSplit = DEFAULT_TOE) -> SagittalModel:
    """The sagittal iCub, its toe split as ``toe`` says."""
    return reduce_urdf(example_robot_data_dir() / SOURCE_FILE, SPEC, toe)


def robot(toe: ToeSplit = DEFAULT_TOE) -> Robot:
    """iCub as a :class:`~heubr_gait.robots.base.Robot`, its toe split as ``toe`` says.

    Raises:
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
        ReductionError: the foot without its toe is not a physical body.
    """
    return catalogue_robot("icub", "iCub", SOURCE_FILE, reduce, toe)
