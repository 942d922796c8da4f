"""Unitree's G1, reduced automatically from ``g1_29dof_rev_1_0.urdf`` of example-robot-data.

The 29-DoF model without hands (the hands only add mass to the locked arms).
Its feet touch the ground through four collision spheres of radius 5 mm at
x = -0.05 m (heel) and x = +0.12 m (front), z = -0.03 m in
``{side}_ankle_roll_link``: the sole is their lowest points, z = -0.035 m. The
automatic sole reads the same points from the spheres (to the last bit of
-0.03 - 0.005); the spec writes them as these decimal numbers.
"""

from __future__ import annotations

from heubr_gait.robots.automatic import CatalogueMember
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()

SOURCE_FILE = "g1_description/urdf/g1_29dof_rev_1_0.urdf"
SPEC = RobotSpec(name="g1", heel_x_m=-0.05, front_x_m=0.12, z_m=-0.035)


MEMBER = CatalogueMember("g1", "G1", SOURCE_FILE, SPEC, DEFAULT_TOE)
reduce = MEMBER.reduce
"""Its sagittal model, its toe split as ``toe`` says (:meth:`~heubr_gait.robots.automatic.CatalogueMember.reduce`)."""
robot = MEMBER.robot
"""It as a :class:`~heubr_gait.robots.base.Robot` (:meth:`~heubr_gait.robots.automatic.CatalogueMember.robot`)."""
