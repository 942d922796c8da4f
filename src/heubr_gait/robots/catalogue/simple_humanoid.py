"""The simple humanoid of example-robot-data (an HRP-2-like placeholder model), from ``simple_humanoid.urdf``.

Its knees' ranges disagree on which way it faces (left [-2.095, 0.7] rad, right [0, 2.618] rad about +y):
forward is given, +x (REP 103, the feet's COMs ahead of the ankles). Its feet have no geometry at all:
the sole is assumed, HRP-2's (0.24 m long, heel 0.10 m behind the ankle, 0.105 m below it).
"""

from __future__ import annotations

from heubr_gait.robots.automatic import CatalogueMember
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()
SOURCE_FILE = "simple_humanoid_description/urdf/simple_humanoid.urdf"
SPEC = RobotSpec(name="simple_humanoid", forward="+x", up="+z", heel_x_m=-0.10, length_m=0.24, z_m=-0.105)


MEMBER = CatalogueMember("simple_humanoid", "Simple humanoid", SOURCE_FILE, SPEC, DEFAULT_TOE)
reduce = MEMBER.reduce
"""Its sagittal model, its toe split as ``toe`` says (:meth:`~heubr_gait.robots.automatic.CatalogueMember.reduce`)."""
robot = MEMBER.robot
"""It as a :class:`~heubr_gait.robots.base.Robot` (:meth:`~heubr_gait.robots.automatic.CatalogueMember.robot`)."""
