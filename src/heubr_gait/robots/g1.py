"""Unitree's G1, reduced from ``g1_29dof_rev_1_0.urdf`` of example-robot-data.

The 29-DoF model without hands (the hands only add mass to the locked arms).
Its feet touch the ground through four collision spheres of radius 5 mm at
x = -0.05 m (heel) and x = +0.12 m (front), z = -0.03 m in
``{side}_ankle_roll_link``: the sole is their lowest points, z = -0.035 m.
"""

from __future__ import annotations

from functools import cache, partial

from heubr_gait.robots.base import Robot
from heubr_gait.robots.reduction import (
    SagittalModel,
    SoleSpec,
    example_robot_data_dir,
    planar_parameters,
    reduce_humanoid,
)
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()

SOURCE_FILE = "g1_description/urdf/g1_29dof_rev_1_0.urdf"
FEET = {side: SoleSpec(f"{side}_ankle_roll_link", -0.05, 0.12, -0.035) for side in ("left", "right")}


@cache
def reduce(toe: ToeSplit = DEFAULT_TOE) -> SagittalModel:
    """The sagittal G1, its toe split as ``toe`` says."""
    return reduce_humanoid("g1", example_robot_data_dir() / SOURCE_FILE, FEET, toe)


def robot(toe: ToeSplit = DEFAULT_TOE) -> Robot:
    """G1 as a :class:`~heubr_gait.robots.base.Robot`, its toe split as ``toe`` says.

    Raises:
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
        ReductionError: the foot without its toe is not a physical body.
    """
    model = reduce(toe)
    return Robot(
        name="g1",
        title="G1",
        urdf_file="g1_sagittal.urdf",
        source=f"example-robot-data {SOURCE_FILE}",
        params=planar_parameters(model),
        limits_source=model.limits_source,
        reduce=partial(reduce, toe),
        toe=toe,
    )
