"""The robot spec: a small TOML file giving what a biped's URDF does not say (``--robot-spec FILE``).

Every table and field is optional; what is absent is found in the URDF (docs/robots.md)::

    name = "mybiped"          # the robot's name (file names, report.json); default: the URDF's, cleaned
    forward = "+x"            # the root body's axis the robot faces; default: from the knees' flexion
    up = "+z"                 # the root body's axis pointing up; default: from the legs

    [left]                    # and [right]: the leg's joints and foot body (URDF names)
    hip = "LHipPitch"
    knee = "LKneePitch"
    ankle = "LAnklePitch"
    foot = "l_sole"           # the body the [sole] numbers are given in

    [sole]                    # both feet, from the foot body's origin at the nominal pose, x forward, z up [m]
    heel_x_m = -0.10
    length_m = 0.25          # or front_x_m, the front's x
    z_m = -0.07

    [toe]                     # the toe split (heubr_gait.robots.toe.ToeSplit), its fields by name
    ball_fraction = 0.88

The file is untrusted: at most :data:`MAX_SPEC_BYTES`, every key known, every value typed and bounded;
a bad one is one line (:class:`~heubr_gait.exceptions.InvalidParameter` naming the field, the bound, the fix).
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from heubr_gait.exceptions import InvalidParameter, RobotSpecError, shown
from heubr_gait.io.reading import read_input_file
from heubr_gait.robots.params import SIDES
from heubr_gait.robots.toe import ToeSplit

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

MAX_SPEC_BYTES = 64 * 1024
"""Largest robot spec file read [bytes]."""
MAX_NAME_CHARS = 200
"""Longest joint or body name accepted."""
MAX_SOLE_M = 2.0
"""Bound on any sole number [m]: a foot two metres long is a typo."""
AXES = ("+x", "-x", "+y", "-y", "+z", "-z")
ROBOT_NAME = re.compile(r"^[a-z][a-z0-9_]{0,39}$")
"""A robot's name: it names files (``NAME_sagittal.urdf``)."""

_TOP = ("name", "forward", "up", "left", "right", "sole", "toe")
_SIDE = ("hip", "knee", "ankle", "foot")
_SOLE = ("heel_x_m", "length_m", "front_x_m", "z_m")
_TOE = ("ball_fraction", "toe_mass_fraction", "toe_range_rad", "toe_velocity_radps", "toe_effort_nm")


@dataclass(frozen=True)
class LegSpec:
    """One leg's URDF names (None: found from the URDF)."""

    hip: str | None = None
    knee: str | None = None
    ankle: str | None = None
    foot: str | None = None


@dataclass(frozen=True)
class RobotSpec:
    """What a robot spec file says (:mod:`heubr_gait.robots.spec`); the default says nothing.

    Attributes:
        name: the robot's name, or None (the URDF's, cleaned).
        forward: the root body's axis the robot faces (``"+x"`` ...), or None (from the knees).
        up: the root body's axis pointing up, or None (from the legs).
        legs: ``"left"`` / ``"right"`` -> :class:`LegSpec`.
        heel_x_m: the heel's x from the foot body's origin [m], or None (the foot's geometry).
        length_m: the sole's length [m], or None.
        front_x_m: the front's x from the foot body's origin [m], or None (heel and length, or the geometry).
        z_m: the sole's z from the foot body's origin [m], or None.
        toe: the toe split, or None (the default, or the caller's).
        source: the file it was read from, or None.
    """

    name: str | None = None
    forward: str | None = None
    up: str | None = None
    legs: Mapping[str, LegSpec] = field(default_factory=lambda: {s: LegSpec() for s in SIDES})
    heel_x_m: float | None = None
    length_m: float | None = None
    z_m: float | None = None
    toe: ToeSplit | None = None
    source: Path | None = None
    front_x_m: float | None = None

    def __hash__(self) -> int:
        return hash(
            (
                self.name,
                self.forward,
                self.up,
                tuple(self.legs.items()),
                self.heel_x_m,
                self.length_m,
                self.z_m,
                self.toe,
                self.source,
                self.front_x_m,
            )
        )


def _unknown(table: Mapping[str, Any], known: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in known:
            raise InvalidParameter(
                f"{where}{key}",
                table[key],
                f"is not a field of a robot spec ({', '.join(known)})",
                fix="remove it or correct its name (docs/robots.md)",
            )


def _name(value: Any, field_name: str) -> str:
    if not isinstance(value, str) or not value or len(value) > MAX_NAME_CHARS or not value.isprintable():
        raise InvalidParameter(
            field_name,
            value,
            f"must be a URDF name, 1 to {MAX_NAME_CHARS} printable characters",
            fix="give the joint's or link's name as the URDF writes it",
        )
    return value


def _number(value: Any, field_name: str, low: float, high: float, bound: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidParameter(field_name, value, bound, fix="give a finite number")
    if not low <= float(value) <= high:
        raise InvalidParameter(field_name, value, bound, fix="give the number in metres")
    return float(value)


def _table(data: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise InvalidParameter(key, value, "must be a table ([" + key + "])", fix="write it as a TOML table")
    return value


def spec_from_mapping(data: Mapping[str, Any], source: Path | None = None) -> RobotSpec:
    """A :class:`RobotSpec` from the parsed TOML ``data``, every field checked.

    Raises:
        InvalidParameter: an unknown key, or a value of the wrong type or out of its bound.
    """
    _unknown(data, _TOP, "")
    name = data.get("name")
    if name is not None and (not isinstance(name, str) or not ROBOT_NAME.match(name)):
        raise InvalidParameter(
            "name",
            name,
            "must be 1 to 40 of a-z, 0-9, _ starting with a letter",
            fix='give a short name such as "mybiped"',
        )
    axes = {}
    for key in ("forward", "up"):
        value = data.get(key)
        if value is not None and value not in AXES:
            raise InvalidParameter(key, value, f"must be one of {', '.join(AXES)}", fix="name an axis of the root body")
        axes[key] = value
    if axes["forward"] is not None and axes["up"] is not None and axes["forward"][1] == axes["up"][1]:
        raise InvalidParameter(
            "up",
            axes["up"],
            f"must be another axis than forward ({axes['forward']})",
            fix="give two perpendicular axes",
        )
    legs = {}
    for side in SIDES:
        table = _table(data, side)
        _unknown(table, _SIDE, f"{side}.")
        legs[side] = LegSpec(**{k: _name(table[k], f"{side}.{k}") for k in _SIDE if k in table})
    sole = _table(data, "sole")
    _unknown(sole, _SOLE, "sole.")
    bound = f"must be in [-{MAX_SOLE_M:g}, {MAX_SOLE_M:g}] m"
    heel = _number(sole["heel_x_m"], "sole.heel_x_m", -MAX_SOLE_M, MAX_SOLE_M, bound) if "heel_x_m" in sole else None
    z = _number(sole["z_m"], "sole.z_m", -MAX_SOLE_M, MAX_SOLE_M, bound) if "z_m" in sole else None
    length = None
    if "length_m" in sole:
        length = _number(sole["length_m"], "sole.length_m", 0.0, MAX_SOLE_M, f"must be in (0, {MAX_SOLE_M:g}] m")
        if length <= 0.0:
            raise InvalidParameter(
                "sole.length_m",
                length,
                f"must be in (0, {MAX_SOLE_M:g}] m",
                fix="a foot has a sole of positive length (a point foot is not this model)",
            )
    front = (
        _number(sole["front_x_m"], "sole.front_x_m", -MAX_SOLE_M, MAX_SOLE_M, bound) if "front_x_m" in sole else None
    )
    if front is not None and length is not None:
        raise InvalidParameter(
            "sole.front_x_m",
            front,
            "is given with sole.length_m, which says the same",
            fix="give one of length_m and front_x_m",
        )
    if front is not None and heel is not None and not front > heel:
        raise InvalidParameter(
            "sole.front_x_m",
            front,
            f"must be ahead of sole.heel_x_m = {heel:g}",
            fix="the front of the sole is at a larger x than the heel",
        )
    toe_table = _table(data, "toe")
    _unknown(toe_table, _TOE, "toe.")
    toe = None
    if toe_table:
        try:
            toe = ToeSplit(**dict(toe_table))
        except InvalidParameter as e:
            raise InvalidParameter(f"toe.{e.field}", e.value, e.bound, e.where, e.fix) from None
    return RobotSpec(name, axes["forward"], axes["up"], legs, heel, length, z, toe, source, front)


def read_spec(path: str | Path) -> RobotSpec:
    """The robot spec in the TOML file ``path`` (bounded, every field checked).

    Read through the package's one reader (:func:`heubr_gait.io.reading.read_input_file`): a regular file of
    at most :data:`MAX_SPEC_BYTES`, nested at most :data:`~heubr_gait.inputs.validation.MAX_NESTING_DEPTH` levels
    (arrays, tables and dotted-key parts, counted on the text before the TOML parser runs).

    Raises:
        RobotSpecError: (a ``ModelLoadError``) not a path, not a regular file, larger than
            :data:`MAX_SPEC_BYTES`, nested too deeply, not UTF-8 or not TOML.
        InvalidParameter: as :func:`spec_from_mapping`.
    """
    text = read_input_file(
        path, RobotSpecError, syntax="toml", max_bytes=MAX_SPEC_BYTES, kind="a robot spec .toml file"
    )
    path = Path(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise RobotSpecError(str(path), f"not TOML ({e})") from None
    except (RecursionError, ValueError) as e:  # pragma: no cover - bounded by the shape check above
        raise RobotSpecError(str(path), f"not a robot spec ({shown(str(e))})") from None
    try:
        return spec_from_mapping(data, path)
    except InvalidParameter as e:
        raise e.at(f"robot spec {path.name}") from None
