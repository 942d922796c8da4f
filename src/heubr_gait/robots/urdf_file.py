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
from heubr_gait.io.reading import read_input_file

MAX_URDF_BYTES = 16 * 1024 * 1024
"""Largest 3D URDF (or SDF) read [bytes]; the largest of example-robot-data is under 1 MB."""
MAX_ELEMENTS = 200_000
"""Most XML elements in one file: beyond it a robot description is a hostile file."""
MAX_XML_DEPTH = 64
"""Most levels of nested XML elements (a URDF's deepest, ``robot/link/visual/geometry/mesh``, is 5)."""
MAX_URDF_LINKS = 200
"""Most ``<link>`` (and most ``<joint>``) elements of a URDF, counted before Pinocchio builds a model.

The largest biped of example-robot-data, Romeo (``romeo_laas_small.urdf``), has 83 links and 82 joints;
the largest robot of it, TIAGo dual, 130."""
MAX_URDF_MOVING_JOINTS = 120
"""Most joints that move (not ``type="fixed"``) of a URDF, counted before Pinocchio builds a model.

Pinocchio's data of a chain of n moving joints grows with about n^3 (measured: 100 MB at 100, 640 MB at
200, 1.9 GB at 300; docs/cli.md); Romeo has 56, TIAGo dual 53."""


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
        text: the file's text as read (Pinocchio builds the model from it: the file is read once).
    """

    path: Path
    name: str
    collisions: dict[str, tuple[Geometry, ...]]
    visuals: dict[str, tuple[Geometry, ...]]
    mimic: dict[str, str]
    text: str = ""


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


def native_reason(error: BaseException, limit: int = 240) -> str:
    """The reason a C++ loader (coal, Pinocchio, urdfdom) gives, on one line, without its source location.

    Their messages read ``From file: ... in function: ... at line: ... message: REASON ... Hint: ...``: the
    location lines are dropped and the reason kept whole up to ``limit`` characters.
    """
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    keep = []
    for line in lines:
        if line.startswith(("From file:", "in function:", "at line:", "Hint:")):
            continue
        line = line.removeprefix("message:").strip()
        if line.startswith("Could not load resource"):
            continue
        keep.append(line.rstrip("."))
    text = "; ".join(keep) or type(error).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _scan(text: str, path: Path) -> ET.Element:
    """The root element of the XML ``text``, refused past :data:`MAX_XML_DEPTH` or :data:`MAX_ELEMENTS`.

    Counted while the parser reads (it never holds more than the bound), before any tree walk or model.
    """
    parser: ET.XMLPullParser[ET.Element] = ET.XMLPullParser(events=("start", "end"))
    depth = count = 0
    root: ET.Element | None = None
    step = 1 << 16
    try:
        for i in range(0, len(text), step):
            parser.feed(text[i : i + step])
            for event, element in parser.read_events():  # type: ignore[misc]
                if event == "end":
                    depth -= 1
                    continue
                depth += 1
                count += 1
                if root is None and isinstance(element, ET.Element):
                    root = element
                if depth > MAX_XML_DEPTH:
                    raise ModelLoadError(
                        str(path), f"XML nested more than {MAX_XML_DEPTH} levels deep; not a robot description"
                    )
                if count > MAX_ELEMENTS:
                    raise ModelLoadError(str(path), f"more than {MAX_ELEMENTS} XML elements; not a robot description")
        parser.close()
    except ET.ParseError as e:
        raise ModelLoadError(str(path), f"not well-formed XML ({e})") from None
    if root is None:  # pragma: no cover - close() refuses a text without an element
        raise ModelLoadError(str(path), "no XML element; not a robot description")
    return root


def read_xml(path: str | Path) -> tuple[ET.Element, str]:
    """The root element and the text of the XML file ``path``, read once through the package's one reader.

    Raises:
        ModelLoadError: not a path, not a regular file (a FIFO, a device, a folder, a symlink loop), larger than
            :data:`MAX_URDF_BYTES`, not UTF-8, nested deeper than :data:`MAX_XML_DEPTH`, with more than
            :data:`MAX_ELEMENTS` elements, or not well-formed XML.
    """
    text = read_input_file(path, ModelLoadError, syntax="xml", max_bytes=MAX_URDF_BYTES, kind="a URDF file")
    return _scan(text, Path(path)), text


def parse_root(path: str | Path) -> ET.Element:
    """The root element of the XML file ``path``, refused if missing, too large or not XML (:func:`read_xml`)."""
    return read_xml(path)[0]


def _number_attribute(element: ET.Element, key: str, where: str, path: Path, count: int) -> None:
    """Refuse an attribute ``key`` of ``element`` that is present and not ``count`` finite numbers."""
    text = element.get(key)
    if text is None:
        return
    try:
        values = [float(t) for t in text.split()]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        what = "a finite number" if count == 1 else f"{count} finite numbers"
        raise ModelLoadError(str(path), f"{where} {key} = {text[:60]!r} is not {what}; fix the URDF")


def _origin(element: ET.Element, where: str, path: Path) -> None:
    origin = element.find("origin")
    if origin is not None:
        _number_attribute(origin, "xyz", f"{where} origin", path, 3)
        _number_attribute(origin, "rpy", f"{where} origin", path, 3)


def check_robot_tree(root: ET.Element, path: Path) -> None:
    """Refuse what would make Pinocchio spend unbounded work or print to the terminal, before it builds a model.

    At most :data:`MAX_URDF_LINKS` links and joints and :data:`MAX_URDF_MOVING_JOINTS` moving joints; every
    inertial's mass, inertia and origin finite (the mass >= 0); every joint's origin and limits finite and the
    axis of a moving joint a direction (not ``0 0 0``). Each refusal is one line naming the link or joint.

    Raises:
        ModelLoadError: the first of these that fails.
    """
    links, joints = root.findall("link"), root.findall("joint")
    for what, found in (("<link>", links), ("<joint>", joints)):
        if len(found) > MAX_URDF_LINKS:
            raise ModelLoadError(
                str(path),
                f"{len(found)} {what} elements, more than the bound {MAX_URDF_LINKS} (the largest biped of "
                "example-robot-data has 83 links); reduce a URDF of one robot",
            )
    moving = [j for j in joints if (j.get("type") or "") != "fixed"]
    if len(moving) > MAX_URDF_MOVING_JOINTS:
        raise ModelLoadError(
            str(path),
            f"{len(moving)} moving joints, more than the bound {MAX_URDF_MOVING_JOINTS} (the largest biped of "
            "example-robot-data has 56); reduce a URDF of one robot",
        )
    for link in links:
        where = f"link {(link.get('name') or '?')[:60]!r}"
        for inertial in link.findall("inertial"):
            _origin(inertial, f"{where} inertial", path)
            mass = inertial.find("mass")
            if mass is not None:
                _number_attribute(mass, "value", f"{where} mass", path, 1)
                if float(mass.get("value") or 0.0) < 0.0:
                    raise ModelLoadError(str(path), f"{where} mass value = {mass.get('value')!r} is negative; fix it")
            inertia = inertial.find("inertia")
            if inertia is not None:
                for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                    _number_attribute(inertia, key, f"{where} inertia", path, 1)
    for joint in joints:
        where = f"joint {(joint.get('name') or '?')[:60]!r}"
        _origin(joint, where, path)
        limit = joint.find("limit")
        if limit is not None:
            for key in ("lower", "upper", "velocity", "effort"):
                _number_attribute(limit, key, f"{where} limit", path, 1)
        axis = joint.find("axis")
        if axis is None or (joint.get("type") or "") in ("fixed", "floating", "planar"):
            continue
        _number_attribute(axis, "xyz", f"{where} axis", path, 3)
        xyz = [float(t) for t in (axis.get("xyz") or "1 0 0").split()]
        if math.hypot(*xyz) < 1e-9:
            raise ModelLoadError(
                str(path), f"{where} axis xyz = {axis.get('xyz')!r} is not a direction (zero length); fix the URDF"
            )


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
        ModelLoadError: as :func:`read_xml` and :func:`check_robot_tree`, a root element other than ``<robot>``,
            or a bad number.
        ReductionError: an SDF file (its closed chains named, if any), or a closed chain in the URDF.
    """
    path = Path(path)
    root, text = read_xml(path)
    if root.tag == "sdf":
        _refuse_sdf(root, path)
    if root.tag != "robot":
        raise ModelLoadError(str(path), f"root element <{root.tag[:40]}>, not <robot>: not a URDF")
    check_robot_tree(root, path)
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
    return UrdfDocument(path, root.get("name") or path.stem, collisions, visuals, mimic, text)
