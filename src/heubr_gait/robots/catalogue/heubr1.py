"""HEUBR_1, the robot of the paper: its planar URDF is written from :data:`heubr_gait.robots.params.HEUBR1`."""

from __future__ import annotations

from heubr_gait.robots.base import Robot
from heubr_gait.robots.params import HEUBR1, JOINT_NAMES


def robot() -> Robot:
    """HEUBR_1 as a :class:`~heubr_gait.robots.base.Robot` (every limit assumed: the paper gives none)."""
    return Robot(
        name="heubr1",
        title="HEUBR_1",
        urdf_file="heubr1_sagittal.urdf",
        source="the paper's Tables II and III (heubr_gait.robots.params)",
        params=HEUBR1,
        limits_source={j: "assumed" for j in JOINT_NAMES},
    )
