"""The sole of a 3D foot, from its geometry: the lowest points, the heel behind, the front ahead.

All in the walking frame (x forward, z up) at the nominal pose. The foot is every link carried by the
ankle pitch (the locked ankle roll and fixed links included). Its collision geometry (boxes, spheres,
cylinders, meshes; its visual geometry if it has no collision geometry) gives the *footprint*: the points
of the geometry within :data:`FLAT_TOLERANCE_M` of the lowest one. The sole is at the lowest z, from the
rearmost footprint point (heel) to the foremost (front). Meshes are read with the loader Pinocchio's
collision models use (coal, through assimp: STL, OBJ, COLLADA), bounded in size.

A robot spec's ``[sole]`` numbers (``heel_x_m``, ``length_m`` or ``front_x_m``, ``z_m``), offsets from the
foot body's origin along the walking axes, replace what they give.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from heubr_gait.exceptions import ModelLoadError, ReductionError
from heubr_gait.robots.reduction import example_robot_data_dir
from heubr_gait.robots.spec import RobotSpec
from heubr_gait.robots.urdf_file import Geometry, UrdfDocument, native_reason

FLAT_TOLERANCE_M = 0.01
"""Points of the foot's geometry this close above its lowest point are on the sole [m]."""
MIN_SOLE_LENGTH_M = 0.02
"""A footprint shorter than this is a point foot [m], not a sole the foot rolls over."""
MAX_MESH_BYTES = 64 * 1024 * 1024
"""Largest mesh file read [bytes]."""
MESH_SUFFIXES = (".stl", ".obj", ".dae")
MAX_FOOT_MESH_FILES = 32
"""Most distinct mesh files (file and scale) one foot's geometry may name: each is read once, at most this many."""


@dataclass(frozen=True)
class Sole:
    """One sole in the walking frame at the nominal pose.

    Attributes:
        heel: world point of the heel (x, y, z) [m].
        front: world point of the front, at the heel's z [m].
        source: what it comes from: ``"collision"``, ``"visual"``, ``"spec"`` or a mix (``"collision+spec"``).
        body: the URDF link the spec's numbers are offsets from.
    """

    heel: np.ndarray
    front: np.ndarray
    source: str
    body: str

    @property
    def length_m(self) -> float:
        """Heel to front [m]."""
        return float(self.front[0] - self.heel[0])


def resolve_mesh(filename: str, urdf: Path) -> Path:
    """The file a URDF mesh name points to.

    ``package://PKG/REST`` is searched in the URDF's parent folders, ``ROS_PACKAGE_PATH`` and the
    example-robot-data installation; a plain path is relative to the URDF.

    Raises:
        ModelLoadError: not found, not a regular file, not STL/OBJ/COLLADA, or larger than :data:`MAX_MESH_BYTES`.
    """
    candidates: list[Path] = []
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://") :].partition("/")
        roots = list(urdf.resolve().parents)[:8]
        roots += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
        try:
            roots.append(example_robot_data_dir().parent.parent)
        except ModelLoadError:
            pass
        for root in roots:
            candidates += [root / package / rest] + ([root / rest] if root.name == package else [])
    else:
        plain = filename[len("file://") :] if filename.startswith("file://") else filename
        candidates.append(urdf.parent / plain)
    found = next((c for c in candidates if c.is_file()), None)
    if found is None:
        raise ModelLoadError(
            filename[:120],
            f"mesh of {urdf.name} not found beside it, in ROS_PACKAGE_PATH or "
            "example-robot-data; give the sole in a --robot-spec [sole] table",
        )
    if found.suffix.lower() not in MESH_SUFFIXES or found.stat().st_size > MAX_MESH_BYTES:
        raise ModelLoadError(str(found), f"a foot mesh must be STL, OBJ or COLLADA of at most {MAX_MESH_BYTES} bytes")
    return found


def mesh_vertices(path: Path, scale: tuple[float, ...]) -> np.ndarray:
    """The vertices (n x 3) of the mesh file ``path``, scaled, in the mesh's frame [m] (read-only).

    A file named again with the same scale (a foot whose geometry repeats one mesh) is read once: the result
    is kept per file, size, modification time and scale.

    Raises:
        ModelLoadError: the loader rejects the file, or it has no vertices.
    """
    info = os.stat(path)
    return _mesh_vertices(str(path), tuple(float(x) for x in scale), info.st_size, info.st_mtime_ns)


@functools.lru_cache(maxsize=MAX_FOOT_MESH_FILES)
def _mesh_vertices(path: str, scale: tuple[float, ...], size: int, mtime_ns: int) -> np.ndarray:

    try:
        mesh = coal.MeshLoader().load(str(path), np.array(scale, dtype=float))
        vertices = np.asarray(mesh.vertices(), dtype=float)
    except Exception as e:  # the loader's errors are its own types

        raise ModelLoadError(str(path), f"the mesh could not be read ({native_reason(e)})") from None
    if vertices.ndim != 2 or vertices.shape[0] == 0 or not np.isfinite(vertices).all():
        raise ModelLoadError(str(path), "the mesh has no (finite) vertices")
    vertices.setflags(write=False)
    return vertices


def _points(g: Geometry, placement: pin.SE3, urdf: Path) -> np.ndarray:
    """Points of ``g`` (placed in the world) among which its lowest, rearmost and foremost ones are."""
    world = placement * pin.SE3(pin.rpy.rpyToMatrix(*g.rpy), np.array(g.xyz))
    rot, centre = world.rotation, world.translation
    down = np.array([0.0, 0.0, -1.0])
    if g.kind == "box":
        half = 0.5 * np.array(g.size)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
        return corners @ rot.T + centre
    if g.kind == "sphere":
        r = g.size[0]
        return np.array([centre + r * down])  # a sphere touches flat ground at its lowest point only
    if g.kind == "cylinder":
        r, length = g.size
        axis = rot[:, 2]
        out = []
        for end in (centre + 0.5 * length * axis, centre - 0.5 * length * axis):
            w = down - (down @ axis) * axis  # the rim's lowest point; an upright cylinder: its bottom disc's x extremes
            if np.linalg.norm(w) > 1e-9:
                out.append(end + r * w / np.linalg.norm(w))
            else:
                sideways = np.array([1.0, 0.0, 0.0]) - axis[0] * axis
                sideways /= np.linalg.norm(sideways)
                out += [end + r * sideways, end - r * sideways]
        return np.array(out)
    vertices = mesh_vertices(resolve_mesh(g.filename, urdf), g.size)
    return vertices @ rot.T + centre


def foot_links(model: pin.Model, foot_joints: set[int]) -> list[str]:
    """The URDF links rigidly carried by the foot's joints (BODY frames of those joints)."""
    return [f.name for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint in foot_joints]


def _geometry_sole(
    model: pin.Model, data: pin.Data, document: UrdfDocument, links: list[str], side: str
) -> tuple[np.ndarray, np.ndarray, str]:
    source, shapes = "collision", [(link, g) for link in links for g in document.collisions.get(link, ())]
    if not shapes:
        source, shapes = "visual", [(link, g) for link in links for g in document.visuals.get(link, ())]
    if not shapes:
        raise ReductionError(
            f"the {side} foot ({', '.join(links[:4])})",
            "has no collision or visual geometry",
            "give its sole in a --robot-spec [sole] table (heel_x_m, length_m, z_m)",
        )
    files = {(g.filename, tuple(g.size)) for _, g in shapes if g.kind == "mesh"}
    if len(files) > MAX_FOOT_MESH_FILES:
        raise ModelLoadError(
            str(document.path),
            f"the {side} foot's {source} geometry names {len(files)} mesh files, more than the bound "
            f"{MAX_FOOT_MESH_FILES}; give its sole in a --robot-spec [sole] table (heel_x_m, length_m, z_m)",
        )
    points = np.vstack(
        [_points(g, data.oMf[model.getFrameId(link, pin.FrameType.BODY)], document.path) for link, g in shapes]
    )
    z_min = float(points[:, 2].min())
    flat = points[points[:, 2] <= z_min + FLAT_TOLERANCE_M]
    heel, front = flat[int(np.argmin(flat[:, 0]))].copy(), flat[int(np.argmax(flat[:, 0]))].copy()
    heel[2] = front[2] = z_min
    return heel, front, source


def find_sole(
    model: pin.Model,
    data: pin.Data,
    document: UrdfDocument,
    foot_joints: set[int],
    body: str,
    spec: RobotSpec,
    side: str,
) -> Sole:
    """The sole of one foot (module docstring); ``data`` holds the nominal pose's frame placements.

    Raises:
        ReductionError: no geometry and no spec numbers, a footprint shorter than :data:`MIN_SOLE_LENGTH_M`
            (a point foot), the spec's foot body not a link of the foot.
        ModelLoadError: a mesh that cannot be found or read.
    """
    links = foot_links(model, foot_joints)
    if body not in links:
        raise ReductionError(
            f"the {side} foot body {body!r}",
            f"is not a link of the foot ({', '.join(links[:6])})",
            "name a link below the ankle pitch",
        )
    origin = data.oMf[model.getFrameId(body, pin.FrameType.BODY)].translation
    given = {"heel": spec.heel_x_m, "front": spec.front_x_m, "length": spec.length_m, "z": spec.z_m}
    complete = (
        given["heel"] is not None
        and given["z"] is not None
        and (given["front"] is not None or given["length"] is not None)
    )
    if complete:
        heel, front, source = origin.copy(), origin.copy(), "spec"
    else:
        heel, front, source = _geometry_sole(model, data, document, links, side)
        source += "+spec" if any(v is not None for v in given.values()) else ""
    if given["heel"] is not None:
        heel[0] = origin[0] + given["heel"]
    if given["z"] is not None:
        heel[2] = front[2] = origin[2] + given["z"]
    if given["front"] is not None:
        front[0] = origin[0] + given["front"]
    elif given["length"] is not None:
        front[0] = heel[0] + given["length"]
    sole = Sole(heel, front, source, body)
    if sole.length_m < MIN_SOLE_LENGTH_M:
        raise ReductionError(
            f"the {side} foot",
            f"touches the ground over {sole.length_m:.4f} m (a point foot; a sole is at least {MIN_SOLE_LENGTH_M} m)",
            "the toe-joint model needs a sole; give one in a --robot-spec [sole] table",
        )
    return sole
