"""Matplotlib drawings of the sagittal model. Functions take and return ``Axes``; none calls ``plt.show()``."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from matplotlib.axes import Axes

from heubr_gait.robots import Robot, as_robot

# Points of the stick figure, in drawing order, per leg.
_LEG_CHAIN = ("hip_joint", "knee_joint", "ankle_joint", "heel", "ball", "tip")


def stick_points(q: np.ndarray, robot: Robot | None = None) -> dict[str, np.ndarray]:
    """World (x, z) [m] of the joints and contact points of ``robot`` (HEUBR_1 if None) at configuration ``q``."""
    robot = as_robot(robot)
    model, data = robot.model, robot.data
    pin.framesForwardKinematics(model, data, q)
    out = {}
    for frame in model.frames:
        if frame.name == "universe":
            continue
        p = data.oMf[model.getFrameId(frame.name)].translation
        out[frame.name] = np.array([p[0], p[2]])
    trunk = data.oMf[model.getFrameId("trunk")]
    top = trunk.act(np.array([0.0, 0.0, 0.2]))
    out["trunk_top"] = np.array([top[0], top[2]])
    return out


LEG_COLOURS = {"left": (0.20, 0.40, 0.80), "right": (0.90, 0.50, 0.15)}
"""Each leg's colour in :func:`draw_stick_figure` (the URDF's materials left_blue and right_orange)."""
TRUNK_COLOUR = (0.45, 0.47, 0.52)
LEG_STYLES = {"left": "-", "right": "--"}
"""Each leg's line style when one colour draws the whole figure (``colour=``), as Figs. 8 and 9 draw the sides."""


def draw_stick_figure(
    ax: Axes,
    q: np.ndarray,
    robot: Robot | None = None,
    alpha: float = 1.0,
    lw: float = 2.0,
    colour: tuple[float, ...] | None = None,
) -> Axes:
    """Draw the robot at ``q`` as sticks: left leg blue, right leg orange, trunk grey.

    With ``colour`` (e.g. the time of the pose on a colour map) the whole figure takes it, the left leg
    solid and the right leg dashed (:data:`LEG_STYLES`).
    """
    pts = stick_points(q, robot)
    for side, own in LEG_COLOURS.items():
        chain = [pts[f"{side}_{n}"] for n in _LEG_CHAIN[:3]]
        foot = [pts[f"{side}_ankle_joint"], pts[f"{side}_heel"], pts[f"{side}_ball"], pts[f"{side}_ankle_joint"]]
        toe = [pts[f"{side}_ball"], pts[f"{side}_tip"]]
        style = "-" if colour is None else LEG_STYLES[side]
        for seq in (chain, foot, toe):
            xy = np.array(seq)
            ax.plot(xy[:, 0], xy[:, 1], color=own if colour is None else colour, ls=style, lw=lw, alpha=alpha,
                    solid_capstyle="round", dash_capstyle="round")  # fmt: skip
    trunk = np.array([pts["trunk"], pts["trunk_top"]])
    ax.plot(trunk[:, 0], trunk[:, 1], color=TRUNK_COLOUR if colour is None else colour, lw=lw * 2, alpha=alpha)
    return ax


def draw_ground(ax: Axes, x_min: float, x_max: float) -> Axes:
    """Draw the ground line z = 0 with hatching below it."""
    ax.axhline(0.0, color="k", lw=0.8)
    ax.fill_between([x_min, x_max], [-0.03, -0.03], [0.0, 0.0], color="0.85", zorder=0)
    return ax
