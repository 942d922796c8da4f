"""The human model of example-robot-data, reduced automatically from ``human.urdf``.

Its root frame has y up and z to the right: found from the legs and the knees. Its hip and ankle pitch
axes turn about -y of the walking frame (their angles negated, limits mirrored). The feet have no
collision geometry: the sole comes from the visual mesh ``foot_mesh.STL`` (its points within 1 cm of
the lowest). The default toe split's foot would not be a physical body (triangle inequality): the toe
takes 10 % of the foot's mass instead of 12.26 %.
"""

from __future__ import annotations

from functools import cache

from heubr_gait.robots.automatic import catalogue_robot, reduce_urdf
from heubr_gait.robots.base import Robot
from heubr_gait.robots.reduction import SagittalModel, example_robot_data_dir
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit(toe_mass_fraction=0.1)
"""Its committed split: the toe takes 10 % of the foot's mass (the uniform rule's 12.26 % leaves no physical foot)."""
SOURCE_FILE = "human_description/robots/human.urdf"
SPEC = RobotSpec(name="human")


@cache
def reduce(toe: ToeSplit = DEFAULT_TOE) -> SagittalModel:
    """The sagittal Human, its toe split as ``toe`` says."""
    return reduce_urdf(example_robot_data_dir() / SOURCE_FILE, SPEC, toe)


def robot(toe: ToeSplit = DEFAULT_TOE) -> Robot:
    """Human as a :class:`~heubr_gait.robots.base.Robot`, its toe split as ``toe`` says.

    Raises:
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
        ReductionError: the foot without its toe is not a physical body.
    """
    return catalogue_robot("human", "Human", SOURCE_FILE, reduce, toe, DEFAULT_TOE)
