"""PAL Robotics' Talos, reduced from ``talos_reduced_box.urdf`` of example-robot-data.

``talos_reduced_box.urdf`` has the same links, joints, limits and inertials as
``talos_reduced.urdf`` (the file example-robot-data loads for ``"talos"``) and
gives each foot a box collision, 0.21 m long, centred under the ankle: the heel
and the front of the sole are at x = -0.105 and +0.105 m in ``leg_{side}_6_link``,
the sole at the robot's own ``{side}_sole_link`` frame, 0.107 m below the ankle.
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

SOURCE_FILE = "talos_data/robots/talos_reduced_box.urdf"
HALF_SOLE_LENGTH_M = 0.105
FEET = {side: SoleSpec(f"{side}_sole_link", -HALF_SOLE_LENGTH_M, HALF_SOLE_LENGTH_M, 0.0) for side in ("left", "right")}


@cache
def reduce(toe: ToeSplit = DEFAULT_TOE) -> SagittalModel:
    """The sagittal Talos, its toe split as ``toe`` says."""
    return reduce_humanoid("talos", example_robot_data_dir() / SOURCE_FILE, FEET, toe)


def robot(toe: ToeSplit = DEFAULT_TOE) -> Robot:
    """Talos as a :class:`~heubr_gait.robots.base.Robot`, its toe split as ``toe`` says.

    Raises:
        InvalidParameter: the toe mass rule leaves the toe or the foot without a positive mass.
        ReductionError: the foot without its toe is not a physical body.
    """
    model = reduce(toe)
    return Robot(
        name="talos",
        title="Talos",
        urdf_file="talos_sagittal.urdf",
        source=f"example-robot-data {SOURCE_FILE}",
        params=planar_parameters(model),
        limits_source=model.limits_source,
        reduce=partial(reduce, toe),
        toe=toe,
    )
