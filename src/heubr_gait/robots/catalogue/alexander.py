"""Boardwalk Robotics' Alexander (lower body), reduced automatically from ``alexander_v1.lowerBodyOnly.urdf``.

Everything from the URDF; its feet have no collision geometry, so the sole comes from the visual mesh
``Foot.obj`` of ``{LEFT,RIGHT}_FOOT`` (its points within 1 cm of the lowest).
"""

from __future__ import annotations

from heubr_gait.robots.automatic import CatalogueMember
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()
SOURCE_FILE = "alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf"
SPEC = RobotSpec(name="alexander")


MEMBER = CatalogueMember("alexander", "Alexander", SOURCE_FILE, SPEC, DEFAULT_TOE)
reduce = MEMBER.reduce
"""Its sagittal model, its toe split as ``toe`` says (:meth:`~heubr_gait.robots.automatic.CatalogueMember.reduce`)."""
robot = MEMBER.robot
"""It as a :class:`~heubr_gait.robots.base.Robot` (:meth:`~heubr_gait.robots.automatic.CatalogueMember.robot`)."""
