"""The limit set: one set of limits that every gait must respect ("the same condition of joints").

:class:`Limits` holds, for each of the 8 joints, its position range, velocity limit and effort limit (a robot's
are read from its URDF's ``<limit lower upper velocity effort>`` elements: ``Robot.limits``,
:func:`heubr_gait.robots.limits_from_urdf`), plus a least ZMP margin and the ground's friction coefficient,
and the limit kinds that check them (:attr:`Limits.kinds`). :func:`apply_overrides` applies a parsed TOML or
JSON limit file (:func:`parse_overrides`; :func:`heubr_gait.robots.load_limits` reads one) that overrides some
of them::

    min_zmp_margin_m = 0.01      # [m]
    friction = 0.8               # Coulomb coefficient of the force split
    [joints.right_knee_joint]    # any of lower [rad], upper [rad], velocity [rad/s], effort [N m]
    effort = 120.0

:func:`heubr_gait.limits.check.check_limits` tells whether a sampled motion is within them. A locked toe
(gaits A and B) counts only its position: its torque is a structural reaction, not a driving torque, and its
velocity is zero.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import PurePath
from typing import Any, Protocol

from heubr_gait.exceptions import (
    HeubrGaitError,
    InvalidParameter,
    ModelLoadError,
    require_real,
    shown,
    value_or_type,
)
from heubr_gait.limits.base import LimitKind, MotionLimitKind
from heubr_gait.limits.friction import DEFAULT_FRICTION, Friction
from heubr_gait.limits.joint_effort import JointEffort
from heubr_gait.limits.joint_position import JointPosition
from heubr_gait.limits.joint_velocity import JointVelocity
from heubr_gait.limits.joints import JOINT_NAMES, JointLimit
from heubr_gait.limits.zmp_margin import DEFAULT_MIN_ZMP_MARGIN_M, ZmpMargin

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

DEFAULT_KINDS: tuple[LimitKind, ...] = (JointPosition(), JointVelocity(), JointEffort(), ZmpMargin(), Friction())
"""The limit kinds of every limit set, in check order: the joint kinds, then the limits of the whole motion."""
JOINT_FIELDS: dict[str, str] = {
    key: attr for kind in DEFAULT_KINDS if kind.per_joint for key, attr in kind.file_keys.items()
}
"""Keys of a joint table in a limit file -> :class:`~heubr_gait.limits.joints.JointLimit` fields (``lower``,
``upper``, ``velocity``, ``effort``: the joint kinds' :attr:`~heubr_gait.limits.base.LimitKind.file_keys`)."""
_MOTION_KINDS: tuple[MotionLimitKind, ...] = tuple(k for k in DEFAULT_KINDS if isinstance(k, MotionLimitKind))


class Named(Protocol):
    """Anything with a name: a :class:`heubr_gait.robots.Robot` as :func:`check_same_robot` sees it."""

    @property
    def name(self) -> str:
        """Its name (``"talos"``)."""
        ...


class LimitFileError(HeubrGaitError):
    """A limit file is missing, unreadable, malformed or names something unknown."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"limit file {path!r}: {reason}")


@dataclass(frozen=True)
class Limits:
    """Joint limits, least ZMP margin and friction shared by every gait.

    Attributes:
        joints: joint name -> :class:`~heubr_gait.limits.joints.JointLimit` (all 8 joints).
        min_zmp_margin_m: least distance of the ZMP inside the support over the cycle [m].
        friction: Coulomb friction coefficient of the ground (force split).
        source: where the limits come from (text, for reports).
        robot: the name of the robot whose URDF gave them (``Robot.limits``,
            :func:`heubr_gait.robots.limits_from_urdf`; kept by :func:`heubr_gait.robots.load_limits` and
            :func:`~heubr_gait.limits.scaling.scaled_limits`), or ``""`` for limits of no robot in particular
            (built by hand), which any robot's motion may be checked against. A motion of another robot is
            refused (:func:`check_same_robot`).
        extra_kinds: limit kinds this set adds to :data:`DEFAULT_KINDS` (each holds its own bound, e.g. a
            peak joint power); checked after them by :func:`~heubr_gait.limits.check.check_limits`.
    """

    joints: Mapping[str, JointLimit]
    min_zmp_margin_m: float = DEFAULT_MIN_ZMP_MARGIN_M
    friction: float = DEFAULT_FRICTION
    source: str = ""
    robot: str = ""
    extra_kinds: tuple[LimitKind, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.joints, Mapping):
            raise InvalidParameter(
                "joints",
                value_or_type(self.joints),
                f"must be a mapping of {list(JOINT_NAMES)} to JointLimit",
            )
        bad = [j for j, lim in self.joints.items() if not isinstance(lim, JointLimit)]
        if bad:
            raise InvalidParameter(f"joints[{bad[0]!r}]", self.joints[bad[0]], "must be a JointLimit")
        for key in ("min_zmp_margin_m", "friction"):
            require_real(key, getattr(self, key))
        if not isinstance(self.source, str) or not isinstance(self.robot, str):
            raise InvalidParameter("source / robot", (self.source, self.robot), "must be strings")
        unknown = sorted(set(self.joints) - set(JOINT_NAMES))
        missing = sorted(set(JOINT_NAMES) - set(self.joints))
        if unknown or missing:
            raise InvalidParameter("joints", unknown or missing, f"keys must be exactly {list(JOINT_NAMES)}")
        object.__setattr__(self, "joints", {j: self.joints[j] for j in JOINT_NAMES})
        if not (math.isfinite(self.min_zmp_margin_m) and self.min_zmp_margin_m >= 0):
            raise InvalidParameter("min_zmp_margin_m", self.min_zmp_margin_m, "must be a finite number >= 0 m")
        if not (math.isfinite(self.friction) and self.friction > 0):
            raise InvalidParameter("friction", self.friction, "must be a finite number > 0")
        if not isinstance(self.extra_kinds, tuple) or not all(isinstance(k, LimitKind) for k in self.extra_kinds):
            raise InvalidParameter(
                "extra_kinds", value_or_type(self.extra_kinds), "must be a tuple of heubr_gait.limits.LimitKind"
            )
        names = [k.name for k in self.kinds]
        if len(set(names)) < len(names):
            raise InvalidParameter("extra_kinds", names, "must not repeat a limit kind's name")

    @property
    def kinds(self) -> tuple[LimitKind, ...]:
        """The kinds that check it: :data:`DEFAULT_KINDS`, then :attr:`extra_kinds`."""
        return DEFAULT_KINDS + self.extra_kinds

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: ``{"joints": {name: {lower, upper, velocity, effort}}, "min_zmp_margin_m", "friction"}``.

        An added kind's values are under ``"extra_kinds"`` (absent when it adds none: the fingerprint of a set
        of the default kinds is what it always was).
        """
        return {
            "joints": {
                name: {key: getattr(lim, attr) for key, attr in JOINT_FIELDS.items()}
                for name, lim in self.joints.items()
            },
            "units": {"lower": "rad", "upper": "rad", "velocity": "rad/s", "effort": "N m", "min_zmp_margin": "m"},
            "min_zmp_margin_m": self.min_zmp_margin_m,
            "friction": self.friction,
            "source": self.source,
            "locked_toe": "a locked toe (gaits A, B) counts only its position; its torque is a reaction",
            **({"extra_kinds": [k.record() for k in self.extra_kinds]} if self.extra_kinds else {}),
        }

    def fingerprint(self) -> str:
        """SHA-256 of the limit values (not the source text)."""
        data = self.to_dict()
        data.pop("source")
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()

    def replace(self, **changes: Any) -> Limits:
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)


def urdf_joint_limits(root: Any, source: str) -> dict[str, JointLimit]:
    """The 8 joints' limits of a parsed planar URDF (``root``: its ``<robot>`` element) [rad, rad/s, N m].

    Each joint's ``<limit>`` attributes are the joint kinds' :attr:`~heubr_gait.limits.base.LimitKind.file_keys`
    (``lower upper velocity effort``). ``source``: the file, for the message.

    Raises:
        ModelLoadError: a joint has no complete ``<limit>``, or one of the 8 joints none at all.
    """
    joints: dict[str, JointLimit] = {}
    for elem in root.findall("joint"):
        name = elem.get("name")
        if name not in JOINT_NAMES:
            continue
        lim = elem.find("limit")
        if lim is None:
            raise ModelLoadError(source, f"joint {name!r} has no <limit lower upper velocity effort>")
        try:
            joints[name] = JointLimit(**{attr: float(lim.get(key, "nan")) for key, attr in JOINT_FIELDS.items()})
        except (ValueError, InvalidParameter) as e:
            raise ModelLoadError(source, f"joint {name!r} needs <limit lower upper velocity effort> ({e})") from e
    missing = [j for j in JOINT_NAMES if j not in joints]
    if missing:
        raise ModelLoadError(source, f"no limits for {missing}")
    return joints


def _number(path: str, where: str, value: object) -> float:
    error = LimitFileError(path, f"{where} = {shown(value)} must be a finite number")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise error
    try:
        x = float(value)
    except OverflowError as e:  # an integer too large for a float
        raise error from e
    if not math.isfinite(x):
        raise error
    return x


def apply_overrides(base: Limits, data: Mapping[str, Any], path: str = "<overrides>") -> Limits:
    """``base`` with the overrides of a parsed limit file (see the module docstring).

    Raises:
        LimitFileError: an unknown key or joint (the message lists the valid ones), a value
            that is not a number, or limits that contradict each other.
    """
    top = {"joints", *(key for kind in _MOTION_KINDS for key in kind.file_keys)}
    unknown = sorted(set(data) - top)
    if unknown:
        raise LimitFileError(path, f"unknown key {unknown[0]!r}; valid keys are {sorted(top)}")
    joints = dict(base.joints)
    table = data.get("joints", {})
    if not isinstance(table, Mapping):
        raise LimitFileError(path, "'joints' must be a table of joint tables")
    for name, entry in table.items():
        if name not in JOINT_NAMES:
            raise LimitFileError(path, f"unknown joint {name!r}; valid joints are {list(JOINT_NAMES)}")
        if not isinstance(entry, Mapping):
            raise LimitFileError(path, f"joints.{name} must be a table with keys {list(JOINT_FIELDS)}")
        bad = sorted(set(entry) - set(JOINT_FIELDS))
        if bad:
            raise LimitFileError(path, f"joints.{name}: unknown key {bad[0]!r}; valid keys are {list(JOINT_FIELDS)}")
        fields = {JOINT_FIELDS[k]: _number(path, f"joints.{name}.{k}", v) for k, v in entry.items()}
        try:
            joints[name] = dataclasses.replace(joints[name], **fields)
        except InvalidParameter as e:
            raise LimitFileError(path, f"joints.{name}: {e}") from e
    changes: dict[str, Any] = {"joints": joints, "source": f"{base.source} + {path}"}
    for kind in _MOTION_KINDS:  # the ZMP margin, then friction
        for key, attr in kind.file_keys.items():
            if key in data:
                changes[attr] = _number(path, key, data[key])
                if not kind.in_range(changes[attr]):
                    raise LimitFileError(
                        path, f"{key} = {shown(data[key])} is out of bounds: {kind.range_text()}; give one in range"
                    )
    try:
        return base.replace(**changes)
    except InvalidParameter as e:
        raise LimitFileError(path, str(e)) from e


def parse_overrides(text: str, path: str) -> Mapping[str, Any]:
    """The table of a limit file's ``text``: TOML if ``path`` ends in ``.toml``, JSON if in ``.json``.

    Raises:
        LimitFileError: another suffix, text that is not valid TOML/JSON, or not a table.
    """
    suffix = PurePath(path).suffix.lower()
    try:
        if suffix == ".toml":
            data: Any = tomllib.loads(text)
        elif suffix == ".json":
            data = json.loads(text)
        else:
            raise LimitFileError(path, f"unknown format {suffix or '(no suffix)'!r}; use .toml or .json")
    except tomllib.TOMLDecodeError as e:
        raise LimitFileError(path, f"not valid TOML ({e})") from e
    except json.JSONDecodeError as e:
        raise LimitFileError(path, f"not valid JSON ({e})") from e
    except RecursionError as e:
        raise LimitFileError(path, "nested too deeply") from e
    except ValueError as e:  # for example an integer of more than 4300 digits
        raise LimitFileError(path, f"not valid ({shown(str(e))})") from e
    if not isinstance(data, Mapping):
        raise LimitFileError(path, "must hold a table (TOML) or an object (JSON)")
    return data


def check_same_robot(limits: object, robot: Named | Limits, what: str = "the motion") -> Limits:
    """``limits`` if it is a :class:`Limits` of ``robot`` (or of no robot in particular), else one line.

    Raises:
        InvalidParameter: ``limits`` is not a :class:`Limits`, or it holds another robot's limits (a motion of
            Talos checked against G1's limits says nothing about either).
    """
    if not isinstance(limits, Limits):
        raise InvalidParameter(
            "limits",
            value_or_type(limits),
            "must be a heubr_gait.Limits",
            fix="pass hg.limits_from_urdf(robot=...) or hg.load_limits(...)",
        )
    name = robot.robot if isinstance(robot, Limits) else robot.name
    if limits.robot and name and limits.robot != name:
        raise InvalidParameter(
            "limits",
            f"the limits of {limits.robot}",
            f"{what} is of {name}; a robot is checked against its own limits",
            fix=f"pass limits_from_urdf(robot=hg.robot({name!r})) (or load_limits(..., robot=...))",
        )
    return limits
