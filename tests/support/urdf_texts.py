"""Small biped URDFs written as text for the tests of the reduction and of the readers.

:func:`tiny_biped` varies the structure (legs, ankle, knee joint, an extra element), :func:`tiny_biped_values`
the values a hostile file gets wrong (a knee axis, the left shank's mass, the foot's geometry); both give
``Tiny Biped``: a pelvis and, per leg, hip pitch, knee, ankle pitch, ankle roll and a box foot. Lengths [m],
masses [kg].
"""

from __future__ import annotations

INERTIA = '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>'
BOX_FOOT = '<collision><origin xyz="0.03 0 -0.06"/><geometry><box size="0.2 0.08 0.02"/></geometry></collision>'
"""A box sole 0.2 m long centred 0.03 m ahead of the ankle, its bottom at -0.07 m."""
JOINT_LIMIT = 'lower="-1" upper="2" effort="100" velocity="5"'
KNEE_LIMIT = 'lower="0" upper="2.5" effort="100" velocity="5"'


def link(name: str, mass: float | str = 1.0, collision: str = "") -> str:
    """A link of ``mass`` (a number, or any text for a hostile value), its COM 0.05 m below its frame."""
    return (
        f'<link name="{name}"><inertial><origin xyz="0 0 -0.05"/><mass value="{mass}"/>{INERTIA}</inertial>'
        f"{collision}</link>\n"
    )


def joint(
    name: str,
    parent: str,
    child: str,
    xyz: str,
    axis: str = "0 1 0",
    kind: str = "revolute",
    limit: str = JOINT_LIMIT,
    extra: str = "",
) -> str:
    """A joint (its ``<limit>`` for a revolute or prismatic one) placed at ``xyz`` in its parent."""
    lim = f"<limit {limit}/>" if kind in ("revolute", "prismatic") else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>{lim}{extra}</joint>\n'
    )


def tiny_biped(
    legs: tuple[str, ...] = ("l", "r"),
    ankle: bool = True,
    foot: str = BOX_FOOT,
    knee: dict | None = None,
    extra: str = "",
    left_shank_mass: float | str = 1.0,
) -> str:
    """A small biped: pelvis, per leg hip pitch, knee (:func:`joint` arguments ``knee``), ankle pitch (fixed
    without ``ankle``), ankle roll, a foot of collision ``foot``; ``extra`` inside the robot element."""
    out = ['<?xml version="1.0"?>\n<robot name="Tiny Biped">\n', link("pelvis", 5.0)]
    for s in legs:
        y = "0.1" if s == "l" else "-0.1"
        shank = left_shank_mass if s == "l" else 1.0
        out += [link(f"{s}_thigh"), link(f"{s}_shank", shank), link(f"{s}_ankle"), link(f"{s}_foot", 1.0, foot)]
        out.append(joint(f"{s}_hip", "pelvis", f"{s}_thigh", f"0 {y} -0.1"))
        out.append(joint(f"{s}_knee", f"{s}_thigh", f"{s}_shank", "0 0 -0.4", **(knee or {"limit": KNEE_LIMIT})))
        kind = "revolute" if ankle else "fixed"
        out.append(joint(f"{s}_ankle_pitch", f"{s}_shank", f"{s}_ankle", "0 0 -0.4", kind=kind))
        out.append(joint(f"{s}_ankle_roll", f"{s}_ankle", f"{s}_foot", "0 0 0", axis="1 0 0"))
    out += [extra, "</robot>\n"]
    return "".join(out)


def tiny_biped_values(knee_axis: str = "0 1 0", shank_mass: str = "1.0", foot: str = BOX_FOOT) -> str:
    """:func:`tiny_biped` with the knees' axis ``knee_axis``, the left shank's mass ``shank_mass`` (text, for a
    hostile value) and the feet's collision ``foot``; it reduces with the defaults."""
    return tiny_biped(foot=foot, knee={"axis": knee_axis, "limit": KNEE_LIMIT}, left_shank_mass=shank_mass)
