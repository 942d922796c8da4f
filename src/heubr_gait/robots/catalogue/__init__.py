"""The package's named robots, one module each: HEUBR_1 and the bipeds of example-robot-data.

:mod:`~heubr_gait.robots.catalogue.heubr1` is the paper's robot, written from its parameters; every other
module names its 3D URDF, the robot spec for what the URDF does not say (or leaves wrong), and gives
``reduce(toe)`` and ``robot(toe)`` (the automatic reduction, :mod:`heubr_gait.robots.automatic`). Why each
spec: ``docs/robots.md``.
"""

from heubr_gait.robots.catalogue import alexander, g1, heubr1, human, romeo, simple_humanoid, talos

REDUCED = {"talos": talos, "g1": g1}
"""The reduced robots the package had first (Talos, G1), name -> module."""
MEMBERS = {"romeo": romeo, "alexander": alexander, "simple_humanoid": simple_humanoid, "human": human}
"""The other reduced robots, name -> module, in the order ``robot_names()`` lists them."""

__all__ = ["MEMBERS", "REDUCED", "heubr1"]
