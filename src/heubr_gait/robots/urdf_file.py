"""A 3D robot's URDF read as untrusted input: bounded in size, parsed once, its tree checked.

What the sagittal reduction needs from the XML beyond Pinocchio's model: each link's collision and visual
geometry (for the sole, :mod:`heubr_gait.robots.sole`), the ``<mimic>`` couplings, and the refusal of what
the 9-link open chain is not: an SDF file, a closed kinematic chain (a link that is the child of two joints).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from heubr_gait.exceptions import ModelLoadError, ReductionError

MAX_URDF_BYTES = 16 * 1024 * 1024
"""Largest 3D URDF (or SDF) read [bytes]; the largest of example-robot-data is under 1 MB."""
MAX_ELEMENTS = 200_000
"""Most XML elements in one file: beyond it a robot description is a hostile file."""


@dataclass(frozen=True)
class Geometry:
    """One ``<collision>`` or ``<visual>`` of a link, in the link's frame.

    Attributes:
        kind: ``"box"``, ``"sphere"``, ``"cylinder"`` or ``"mesh"``.
        xyz: origin of the geometry in the link frame [m].
        rpy: its roll, pitch, yaw [rad].
        size: box sides (x, y, z) [m]; sphere (radius,); cylinder (radius, length); mesh its scale (x, y, z).
        filename: the mesh's file name as the URDF writes it (``package://...``), ``""`` for a primitive.
    """

    kind: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    size: tuple[float, ...]
    filename: str = ""


@dataclass(frozen=True)
class UrdfDocument:
    """What the reduction reads from a 3D URDF's XML.

    Attributes:
        path: the file.
        name: the ``<robot name>``.
        collisions: link name -> its collision geometries.
        visuals: link name -> its visual geometries.
        mimic: joint name -> the joint it mimics.
    """

    path: Path
    name: str
    collisions: dict[str, tuple[Geometry, ...]]
    visuals: dict[str, tuple[Geometry, ...]]
    mimic: dict[str, str]


def _floats(text: str | None, count: int, what: str, path: Path) -> tuple[float, ...]:
    if text is None:
        return (0.0,) * count if count == 3 else (1.0,) * count
    try:
        values = tuple(float(t) for t in text.split())
    except ValueError:
        values = ()
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise ModelLoadError(str(path), f"{what} = {text[:60]!r} is not {count} finite numbers; fix the URDF")
    return values


def _geometry(element: ET.Element, where: str, path: Path) -> Geometry | None:
    origin = element.find("origin")
    xyz = _floats(origin.get("xyz") if origin is not None else None, 3, f"{where} origin xyz", path)
    rpy = _floats(origin.get("rpy") if origin is not None else None, 3, f"{where} origin rpy", path)
    shape = element.find("geometry")
    if shape is None or len(shape) == 0:
        return None
    body = shape[0]
    if body.tag == "box":
        size = _floats(body.get("size"), 3, f"{where} box size", path)
    elif body.tag == "sphere":
        size = _floats(body.get("radius"), 1, f"{where} sphere radius", path)
    elif body.tag == "cylinder":
        size = _floats(body.get("radius"), 1, f"{where} cylinder radius", path) + _floats(
            body.get("length"), 1, f"{where} cylinder length", path
        )
    elif body.tag == "mesh":
        scale = body.get("scale")
        size = _floats(scale, 3, f"{where} mesh scale", path) if scale is not None else (1.0, 1.0, 1.0)
        return Geometry("mesh", xyz, rpy, size, body.get("filename") or "")  # type: ignore[arg-type]
    else:
        return None
    if any(s < 0 for s in size):
        raise ModelLoadError(str(path), f"{where} {body.tag} has a negative size {size}; fix the URDF")
    return Geometry(body.tag, xyz, rpy, size)  # type: ignore[arg-type]


def parse_root(path: Path) -> ET.Element:
    """The root element of the XML file ``path``, refused if missing, too large or not XML.

    Raises:
        ModelLoadError: not a regular file, larger than :data:`MAX_URDF_BYTES`, with more than
            :data:`MAX_ELEMENTS` elements, or not well-formed XML.
    """
    path = Path(path)
    if not path.is_file():
        raise ModelLoadError(str(path), "file not found (a regular file is needed)")
    size = path.stat().st_size
    if size > MAX_URDF_BYTES:
        raise ModelLoadError(str(path), f"{size} bytes, more than the {MAX_URDF_BYTES} a robot description may have")
    try:
        root = ET.fromstring(path.read_bytes())
    except ET.ParseError as e:
        raise ModelLoadError(str(path), f"not well-formed XML ({e})") from None
    if sum(1 for _ in root.iter()) > MAX_ELEMENTS:
        raise ModelLoadError(str(path), f"more than {MAX_ELEMENTS} XML elements; not a robot description")
    return root


def _closed_chain(pairs: list[tuple[str, str, str]], path: Path, kind: str) -> None:
    """Refuse a link that is the child of two joints (a closed kinematic chain)."""
    parents: dict[str, list[str]] = {}
    for joint, _, child in pairs:
        parents.setdefault(child, []).append(joint)
    for child, joints in parents.items():
        if len(joints) > 1:
            raise ReductionError(
                path.name,
                f"its legs are closed kinematic chains ({kind}: link {child!r} is the child of {len(joints)} joints, "
                f"{', '.join(repr(j) for j in joints[:3])})",
                "the 9-link model is an open chain of rigid links; reduce a URDF without loops",
            )


def _refuse_sdf(root: ET.Element, path: Path) -> None:
    pairs = [
        (j.get("name") or "?", (j.findtext("parent") or "").strip(), (j.findtext("child") or "").strip())
        for j in root.iter("joint")
    ]
    _closed_chain(pairs, path, "SDF")
    raise ReductionError(path.name, "is an SDF file, not a URDF", "give the robot's URDF")


def read_urdf(path: Path) -> UrdfDocument:
    """Read the 3D URDF ``path`` (bounded, checked) for the reduction.

    Raises:
        ModelLoadError: as :func:`parse_root`, a root element other than ``<robot>``, or a bad number.
        ReductionError: an SDF file (its closed chains named, if any), or a closed chain in the URDF.
    """
    path = Path(path)
    root = parse_root(path)
    if root.tag == "sdf":
        _refuse_sdf(root, path)
    if root.tag != "robot":
        raise ModelLoadError(str(path), f"root element <{root.tag[:40]}>, not <robot>: not a URDF")
    pairs = []
    mimic: dict[str, str] = {}
    for j in root.findall("joint"):
        parent, child = j.find("parent"), j.find("child")
        name = j.get("name") or "?"
        pairs.append(
            (
                name,
                parent.get("link", "") if parent is not None else "",
                child.get("link", "") if child is not None else "",
            )
        )
        m = j.find("mimic")
        if m is not None:
            mimic[name] = m.get("joint") or "?"
    _closed_chain(pairs, path, "URDF")
    collisions: dict[str, tuple[Geometry, ...]] = {}
    visuals: dict[str, tuple[Geometry, ...]] = {}
    for link in root.findall("link"):
        name = link.get("name") or ""
        for tag, table in (("collision", collisions), ("visual", visuals)):
            found = [_geometry(e, f"link {name!r} {tag}", path) for e in link.findall(tag)]
            table[name] = tuple(g for g in found if g is not None)
    return UrdfDocument(path, root.get("name") or path.stem, collisions, visuals, mimic)
