"""The human model of example-robot-data, reduced automatically from ``human.urdf``.

Its root frame has y up and z to the right: found from the legs and the knees. Its hip and ankle pitch
axes turn about -y of the walking frame (their angles negated, limits mirrored). The feet have no
collision geometry: the sole comes from the visual mesh ``foot_mesh.STL`` (its points within 1 cm of
the lowest). The default toe split's foot would not be a physical body (triangle inequality): the toe
takes 10 % of the foot's mass instead of 12.26 %.
"""

from __future__ import annotations

from heubr_gait.robots.automatic import CatalogueMember
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.toe import ToeSplit

DEFAULT_TOE = ToeSplit(toe_mass_fraction=0.1)
"""Its committed split: the toe takes 10 % of the foot's mass (the uniform rule's 12.26 % leaves no physical foot)."""
SOURCE_FILE = "human_description/robots/human.urdf"
SPEC = RobotSpec(name="human")


MEMBER = CatalogueMember("human", "Human", SOURCE_FILE, SPEC, DEFAULT_TOE)
reduce = MEMBER.reduce
"""Its sagittal model, its toe split as ``toe`` says (:meth:`~heubr_gait.robots.automatic.CatalogueMember.reduce`)."""
robot = MEMBER.robot
"""It as a :class:`~heubr_gait.robots.base.Robot` (:meth:`~heubr_gait.robots.automatic.CatalogueMember.robot`)."""
