"""PAL Robotics' Talos, reduced automatically from ``talos_reduced_box.urdf`` of example-robot-data.

``talos_reduced_box.urdf`` has the same links, joints, limits and inertials as
``talos_reduced.urdf`` (the file example-robot-data loads for ``"talos"``) and
gives each foot a box collision, 0.21 m long, centred under the ankle: the heel
and the front of the sole are at x = -0.105 and +0.105 m in ``leg_{side}_6_link``.
The box's bottom is 3 mm below the robot's own ``{side}_sole_link`` frame (0.107 m
below the ankle): the spec puts the sole at that frame, the robot's contact plane.
"""

from __future__ import annotations

from heubr_gait.robots.automatic import CatalogueMember
from heubr_gait.robots.spec import LegSpec, RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()

SOURCE_FILE = "talos_data/robots/talos_reduced_box.urdf"
HALF_SOLE_LENGTH_M = 0.105
SPEC = RobotSpec(
    name="talos",
    legs={side: LegSpec(foot=f"{side}_sole_link") for side in ("left", "right")},
    heel_x_m=-HALF_SOLE_LENGTH_M,
    front_x_m=HALF_SOLE_LENGTH_M,
    z_m=0.0,
)


MEMBER = CatalogueMember("talos", "Talos", SOURCE_FILE, SPEC, DEFAULT_TOE)
reduce = MEMBER.reduce
"""Its sagittal model, its toe split as ``toe`` says (:meth:`~heubr_gait.robots.automatic.CatalogueMember.reduce`)."""
robot = MEMBER.robot
"""It as a :class:`~heubr_gait.robots.base.Robot` (:meth:`~heubr_gait.robots.automatic.CatalogueMember.robot`)."""
