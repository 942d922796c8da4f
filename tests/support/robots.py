"""The named robots the tests iterate, all from the package's registry (``heubr_gait.robots.robot_names()``).

A new module in ``src/heubr_gait/robots/catalogue/`` is tested by every test that iterates these without a
test being edited; a test that needs a number per robot keeps it in a table checked by :func:`expected`,
which fails naming the robots the table lacks (or has beyond the registry).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import pytest

from heubr_gait.robots import robot_names
from heubr_gait.robots.catalogue import MEMBERS, REDUCED

T = TypeVar("T")

NAMED = robot_names()
"""Every named robot, HEUBR_1 first."""
REDUCED_NAMES = tuple(n for n in NAMED if n in REDUCED or n in MEMBERS)
"""The robots reduced automatically from a 3D URDF: without a toe of their own (their toe split is a parameter)."""
SLOW_ROBOTS = frozenset({"human", "romeo", "simple_humanoid"})
"""The robots whose compare-gaits run takes over about 1.5 s on a loaded 2-core machine (pytest -m slow)."""
URDF_MASS_KG = {
    "talos": 90.272192,
    "g1": 33.34114202,
    "romeo": 40.52937,
    "alexander": 49.08069742972,
    "simple_humanoid": 130.8,
    "human": 74.712,
}
"""The sums of ``<mass>`` over the links of each reduced robot's 3D URDF [kg]."""


def urdf_mass_sum(path: str | Path) -> float:
    """The sum of ``<mass>`` over the links of the URDF at ``path`` [kg], read from its XML (no Pinocchio)."""
    root = ET.parse(path).getroot()
    return sum(
        float(link.find("inertial/mass").get("value"))  # type: ignore[union-attr]
        for link in root.findall("link")
        if link.find("inertial") is not None
    )


def with_slow_marks(names: Iterable[str] = NAMED) -> list[Any]:
    """``names`` as pytest parameters, those of :data:`SLOW_ROBOTS` marked slow."""
    return [pytest.param(n, marks=pytest.mark.slow) if n in SLOW_ROBOTS else n for n in names]


def expected(table: Mapping[str, T], name: str, what: str, names: Iterable[str] = REDUCED_NAMES) -> T:
    """``table[name]``, after checking that ``table`` has a number for every robot of ``names`` and no other.

    ``what`` says what the number is, for the message that names the robots to add or to drop.
    """
    names = tuple(names)
    missing = [n for n in names if n not in table]
    extra = sorted(set(table) - set(names))
    assert not missing and not extra, (
        f"{what}: no number for {missing} (add one per new robot of the registry)" if missing else ""
    ) + (f"; numbers for robots the registry does not have: {extra}" if extra else "")
    return table[name]


def urdf_mass_kg(name: str) -> float:
    """:data:`URDF_MASS_KG` of the reduced robot ``name`` [kg], the table checked against the registry."""
    return expected(URDF_MASS_KG, name, "URDF_MASS_KG (tests/support/robots.py), the 3D URDF's summed <mass>")
