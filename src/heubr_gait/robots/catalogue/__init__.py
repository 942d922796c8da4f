"""Bipeds of example-robot-data reduced automatically (:mod:`heubr_gait.robots.automatic`), one module each.

Each module names its 3D URDF, the robot spec for what the URDF does not say (or leaves wrong), and gives
``reduce(toe)`` and ``robot(toe)`` as :mod:`heubr_gait.robots.talos` does. Why each spec: ``docs/robots.md``.
"""

from heubr_gait.robots.catalogue import alexander, human, romeo, simple_humanoid

MEMBERS = {"romeo": romeo, "alexander": alexander, "simple_humanoid": simple_humanoid, "human": human}
"""Robot name -> its module, in the order ``robot_names()`` lists them."""
