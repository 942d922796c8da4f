"""Aldebaran's Romeo, reduced automatically from ``romeo.urdf`` of example-robot-data.

Everything from the URDF: the pitch joints ``{L,R}{HipPitch,KneePitch,AnklePitch}``, the sole from the
collision mesh of ``{l,r}_ankle`` (its points within 1 cm of the lowest).
"""

from __future__ import annotations

from heubr_gait.robots.automatic import CatalogueMember
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit()
SOURCE_FILE = "romeo_description/urdf/romeo.urdf"
SPEC = RobotSpec(name="romeo")


MEMBER = CatalogueMember("romeo", "Romeo", SOURCE_FILE, SPEC, DEFAULT_TOE)
reduce = MEMBER.reduce
"""Its sagittal model, its toe split as ``toe`` says (:meth:`~heubr_gait.robots.automatic.CatalogueMember.reduce`)."""
robot = MEMBER.robot
"""It as a :class:`~heubr_gait.robots.base.Robot` (:meth:`~heubr_gait.robots.automatic.CatalogueMember.robot`)."""
