"""Unitree's G1, reduced automatically from ``g1_29dof_rev_1_0.urdf`` of example-robot-data.

The 29-DoF model without hands (the hands only add mass to the locked arms).
Its feet touch the ground through four collision spheres of radius 5 mm at
x = -0.05 m (heel) and x = +0.12 m (front), z = -0.03 m in
``{side}_ankle_roll_link``: the sole is their lowest points, z = -0.035 m. The
automatic sole reads the same points from the spheres (to the last bit of
-0.03 - 0.005); the spec writes them as these decimal numbers.
"""

from __future__ import annotations

from functools import cache

from heubr_gait.robots.automatic import catalogue_robot, reduce_urdf
from heubr_gait.robots.base import Robot
from heubr_gait.robots.reduction import SagittalModel, example_robot_data_dir
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()

SOURCE_FILE = "g1_description/urdf/g1_29dof_rev_1_0.urdf"
SPEC = RobotSpec(name="g1", heel_x_m=-0.05, front_x_m=0.12, z_m=-0.035)


@cache
def reduce(toe: ToeSplit = DEFAULT_TOE) -> SagittalModel:
    """The sagittal G1, its toe split as ``toe`` says."""
    return reduce_urdf(example_robot_data_dir() / SOURCE_FILE, SPEC, toe)


def robot(toe: ToeSplit = DEFAULT_TOE) -> Robot:
    """G1 as a :class:`~heubr_gait.robots.base.Robot`, its toe split as ``toe`` says.

    Raises:
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
        ReductionError: the foot without its toe is not a physical body.
    """
    return catalogue_robot("g1", "G1", SOURCE_FILE, reduce, toe)
