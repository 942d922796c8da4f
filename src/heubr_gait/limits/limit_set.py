"""One set of limits that every gait must respect ("the same condition of joints").

:class:`Limits` holds, for each of the 8 joints, its position range, velocity limit and effort limit, read from
the URDF's ``<limit lower upper velocity effort>`` elements (:func:`limits_from_urdf`), plus a least ZMP margin
and the ground's friction coefficient. :func:`load_limits` reads a TOML or JSON file that overrides some of them::

    min_zmp_margin_m = 0.01      # [m]
    friction = 0.8               # Coulomb coefficient of the force split
    [joints.right_knee_joint]    # any of lower [rad], upper [rad], velocity [rad/s], effort [N m]
    effort = 120.0

:func:`check_limits` tells whether an analysed cycle (a :class:`~heubr_gait.analysis.comparison.CaseResult`)
is within them. A locked toe (gaits A and B) counts only its position: its torque is a structural reaction,
not a driving torque, and its velocity is zero.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.exceptions import HeubrGaitError, InvalidParameter, require_real, shown, value_or_type
from heubr_gait.robots.model import BASE_NAMES
from heubr_gait.robots.params import JOINT_NAMES, JointLimit

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

DEFAULT_MIN_ZMP_MARGIN_M = 0.01
DEFAULT_FRICTION = 0.8
MARGIN_SCALE_M = 0.01
"""A ZMP-margin deficit is normalised by this length [m] to rank it against the other limits."""
JOINT_FIELDS: dict[str, str] = {
    "lower": "lower_rad",
    "upper": "upper_rad",
    "velocity": "velocity_radps",
    "effort": "effort_nm",
}
"""Keys of a joint table in a limit file -> :class:`~heubr_gait.robots.params.JointLimit` fields."""
_JOINT_SLICE = slice(len(BASE_NAMES), len(BASE_NAMES) + len(JOINT_NAMES))  # the joints in q, v: after the base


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
        joints: joint name -> :class:`~heubr_gait.robots.params.JointLimit` (all 8 joints).
        min_zmp_margin_m: least distance of the ZMP inside the support over the cycle [m].
        friction: Coulomb friction coefficient of the ground (force split).
        source: where the limits come from (text, for reports).
        robot: the name of the robot whose URDF gave them (:func:`limits_from_urdf`; kept by
            :func:`load_limits` and :func:`scaled_limits`), or ``""`` for limits of no robot in particular
            (built by hand), which any robot's motion may be checked against. A motion of another robot is
            refused (:func:`check_same_robot`).
    """

    joints: Mapping[str, JointLimit]
    min_zmp_margin_m: float = DEFAULT_MIN_ZMP_MARGIN_M
    friction: float = DEFAULT_FRICTION
    source: str = ""
    robot: str = ""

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

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: ``{"joints": {name: {lower, upper, velocity, effort}}, "min_zmp_margin_m", "friction"}``."""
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
        }

    def fingerprint(self) -> str:
        """SHA-256 of the limit values (not the source text)."""
        data = self.to_dict()
        data.pop("source")
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()

    def replace(self, **changes: Any) -> Limits:
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)


def limits_from_urdf(
    path: str | Path | None = None,
    min_zmp_margin_m: float = DEFAULT_MIN_ZMP_MARGIN_M,
    friction: float = DEFAULT_FRICTION,
    robot: Robot | None = None,
) -> Limits:
    """The joint limits of a planar URDF of the 9-link family.

    Args:
        path: the URDF; default: the committed planar URDF of ``robot``.
        min_zmp_margin_m: least ZMP margin [m].
        friction: Coulomb coefficient.
        robot: a :class:`~heubr_gait.robots.Robot` (``hg.robot("g1")``; HEUBR_1 if None), whose URDF is
            read when ``path`` is None.

    Raises:
        ModelLoadError: the file is missing, malformed, or a joint has no complete ``<limit>``.
        InvalidParameter: ``robot`` is not a Robot (a name is refused, with the call that gives the robot).
    """
    from heubr_gait.exceptions import ModelLoadError
    from heubr_gait.robots import as_robot
    from heubr_gait.robots.urdf_file import parse_root

    robot = as_robot(robot)
    if path is None:
        path = robot.urdf_path()
    root = parse_root(path)  # through the one reader: a regular file, bounded in size, depth and elements
    p = Path(path)
    joints: dict[str, JointLimit] = {}
    for elem in root.findall("joint"):
        name = elem.get("name")
        if name not in JOINT_NAMES:
            continue
        lim = elem.find("limit")
        if lim is None:
            raise ModelLoadError(str(p), f"joint {name!r} has no <limit lower upper velocity effort>")
        try:
            joints[name] = JointLimit(
                float(lim.get("lower", "nan")),
                float(lim.get("upper", "nan")),
                float(lim.get("velocity", "nan")),
                float(lim.get("effort", "nan")),
            )
        except (ValueError, InvalidParameter) as e:
            raise ModelLoadError(str(p), f"joint {name!r} needs <limit lower upper velocity effort> ({e})") from e
    missing = [j for j in JOINT_NAMES if j not in joints]
    if missing:
        raise ModelLoadError(str(p), f"no limits for {missing}")
    return Limits(joints, min_zmp_margin_m, friction, source=str(p), robot=robot.name)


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
    top = {"joints", "min_zmp_margin_m", "friction"}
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
    from heubr_gait.io.inputs import FRICTION_RANGE, ZMP_MARGIN_RANGE

    (m_lo, m_hi), (f_lo, f_hi) = ZMP_MARGIN_RANGE, FRICTION_RANGE
    for key, ok, bound in (
        ("min_zmp_margin_m", lambda x: m_lo <= x <= m_hi, f"{m_lo:g} <= min_zmp_margin_m <= {m_hi:g} m"),
        ("friction", lambda x: f_lo < x <= f_hi, f"{f_lo:g} < friction <= {f_hi:g}"),
    ):
        if key in data:
            changes[key] = _number(path, key, data[key])
            if not ok(changes[key]):
                raise LimitFileError(path, f"{key} = {shown(data[key])} is out of bounds: {bound}; give one in range")
    try:
        return base.replace(**changes)
    except InvalidParameter as e:
        raise LimitFileError(path, str(e)) from e


def load_limits(path: str | Path | None = None, base: Limits | None = None, robot: Robot | None = None) -> Limits:
    """The URDF's limits (or ``base``) overridden by a TOML (``.toml``) or JSON (``.json``) file.

    ``robot`` (a :class:`~heubr_gait.robots.Robot`; HEUBR_1 if None): whose
    URDF gives the limits when ``base`` is None.

    Raises:
        LimitFileError: the file is missing, not TOML/JSON, or its content is invalid.
        InvalidParameter: ``base`` is not a :class:`Limits`, or the limits of another robot than ``robot``.
    """
    if base is not None:
        from heubr_gait.robots import as_robot

        check_same_robot(base, base if robot is None else as_robot(robot), "robot=")
    base = base or limits_from_urdf(robot=robot)
    if path is None:
        return base
    from heubr_gait.io.inputs import read_input_file

    text = read_input_file(path, LimitFileError)  # a regular UTF-8 file of bounded size and depth
    p = Path(path)
    suffix = p.suffix.lower()
    try:
        if suffix == ".toml":
            data: Any = tomllib.loads(text)
        elif suffix == ".json":
            data = json.loads(text)
        else:
            raise LimitFileError(str(p), f"unknown format {suffix or '(no suffix)'!r}; use .toml or .json")
    except tomllib.TOMLDecodeError as e:
        raise LimitFileError(str(p), f"not valid TOML ({e})") from e
    except json.JSONDecodeError as e:
        raise LimitFileError(str(p), f"not valid JSON ({e})") from e
    except RecursionError as e:
        raise LimitFileError(str(p), "nested too deeply") from e
    except ValueError as e:  # for example an integer of more than 4300 digits
        raise LimitFileError(str(p), f"not valid ({shown(str(e))})") from e
    if not isinstance(data, Mapping):
        raise LimitFileError(str(p), "must hold a table (TOML) or an object (JSON)")
    return apply_overrides(base, data, str(p))


@dataclass(frozen=True)
class LimitCheck:
    """How much of every limit an analysed cycle uses.

    ``usage`` maps a limit's name to a ratio that is at most 1 when the limit
    holds: ``"<joint> effort"`` |tau|/effort, ``"<joint> velocity"``
    |v|/velocity limit, ``"<joint> position"`` the distance from the middle of
    the range over half the range; ``"zmp margin"`` ``1 + (required - least
    margin) / MARGIN_SCALE_M``; ``"friction"`` ``1 +`` the fraction of samples
    with no force split inside the friction cone (the ZMP outside the support
    also leaves none: that sample counts under "zmp margin" only).

    Attributes:
        usage: limit name -> ratio (<= 1 holds).
        peak_load: max over driving joints of |tau|/effort and |v|/velocity limit.
        min_zmp_margin_m: least ZMP margin over the cycle [m].
        invalid_samples: samples with no valid force split.
    """

    usage: dict[str, float] = field(default_factory=dict)
    peak_load: float = math.nan
    min_zmp_margin_m: float = math.nan
    invalid_samples: int = 0

    @property
    def feasible(self) -> bool:
        """Every limit holds."""
        return all(u <= 1.0 for u in self.usage.values())

    @property
    def binding(self) -> str | None:
        """The most violated limit's name, or None when every limit holds."""
        if self.feasible:
            return None
        return max(self.usage, key=lambda k: self.usage[k])

    def worst(self, n: int = 3) -> list[tuple[str, float]]:
        """The ``n`` most used limits, largest first."""
        return sorted(self.usage.items(), key=lambda kv: -kv[1])[:n]


def check_limits(
    q: np.ndarray,
    v: np.ndarray,
    tau: np.ndarray,
    margin_m: np.ndarray,
    valid: np.ndarray,
    locked_joints: tuple[str, ...],
    limits: Limits,
) -> LimitCheck:
    """Usage of every limit by a sampled motion.

    Args:
        q: (N, 11) planar-base configuration [m, rad].
        v: (N, 11) planar-base velocity [m/s, rad/s].
        tau: (N, 8) joint torques [N m].
        margin_m: (N,) ZMP margin [m].
        valid: (N,) bool, a valid force split exists.
        locked_joints: joints whose torque is a reaction (not counted).
        limits: the limits the motion is checked against.
    """
    q, v, tau = np.asarray(q)[:, _JOINT_SLICE], np.asarray(v)[:, _JOINT_SLICE], np.asarray(tau)
    usage: dict[str, float] = {}
    loads = []
    for i, name in enumerate(JOINT_NAMES):
        lim = limits.joints[name]
        mid, half = 0.5 * (lim.upper_rad + lim.lower_rad), 0.5 * (lim.upper_rad - lim.lower_rad)
        usage[f"{name} position"] = float(np.max(np.abs(q[:, i] - mid)) / half)
        if name in locked_joints:
            continue
        usage[f"{name} velocity"] = float(np.max(np.abs(v[:, i])) / lim.velocity_radps)
        usage[f"{name} effort"] = float(np.max(np.abs(tau[:, i])) / lim.effort_nm)
        loads += [usage[f"{name} velocity"], usage[f"{name} effort"]]
    margin = np.asarray(margin_m)
    valid = np.asarray(valid, bool)
    least = float(np.min(margin))
    usage["zmp margin"] = 1.0 + (limits.min_zmp_margin_m - least) / MARGIN_SCALE_M
    outside = margin < 0.0
    n_bad = int(np.count_nonzero(~valid & ~outside))
    usage["friction"] = 1.0 + n_bad / len(valid) if n_bad else 0.0
    return LimitCheck(usage, float(max(loads)), least, int(np.count_nonzero(~valid)))


def check_same_robot(limits: object, robot: Robot | Limits, what: str = "the motion") -> Limits:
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


def check_case_result(result: Any, limits: Limits) -> LimitCheck:
    """:func:`check_limits` of a :class:`~heubr_gait.analysis.comparison.CaseResult` against its robot's limits.

    Raises:
        InvalidParameter: ``result`` is not a ``CaseResult``, ``limits`` not a :class:`Limits`, or the limits
            of another robot than the result's (:func:`check_same_robot`).
    """
    from heubr_gait.analysis.comparison import CaseResult

    if not isinstance(result, CaseResult):
        raise InvalidParameter(
            "result",
            value_or_type(result),
            "must be a heubr_gait.CaseResult",
            fix="pass what hg.run_case(...) returns",
        )
    check_same_robot(limits, result.robot, f"case {result.case.name}")
    cyc, dyn = result.cycle, result.dynamics
    return check_limits(cyc.q, cyc.v, dyn.tau, dyn.margin_m, dyn.valid, tuple(dyn.locked_joints), limits)


# ---------------------------------------------------------------- scaled limits (sensitivity)
JOINT_KINDS: tuple[str, ...] = ("hip", "knee", "ankle", "toe")
"""The joint kinds; a scaled limit applies to both sides' joints of a kind."""
JOINT_QUANTITIES: tuple[str, ...] = ("position", "velocity", "effort")
OTHER_LIMITS: tuple[str, ...] = ("zmp margin", "friction")


def limit_names(kinds: tuple[str, ...] = JOINT_KINDS) -> tuple[str, ...]:
    """Names of the limits :func:`scaled_limits` scales.

    ``"<kind>_joint <quantity>"`` for each joint kind of ``kinds`` and each quantity, then ``"zmp margin"`` and
    ``"friction"``.
    """
    return tuple(f"{k}_joint {q}" for k in kinds for q in JOINT_QUANTITIES) + OTHER_LIMITS


def limit_group(name: str) -> tuple[str, ...]:
    """The :class:`LimitCheck` usage keys a scaled limit ``name`` covers (both sides of a joint kind)."""
    if name in OTHER_LIMITS:
        return (name,)
    kind, quantity = name.split(" ")
    return (f"left_{kind} {quantity}", f"right_{kind} {quantity}")


def is_tighter(name: str, scale: float) -> bool:
    """True when scaling limit ``name`` by ``scale`` makes it stricter.

    Stricter: a smaller range, velocity, effort or friction; a larger ZMP margin.
    """
    return scale > 1.0 if name == "zmp margin" else scale < 1.0


def scaled_limits(limits: Limits, name: str, scale: float) -> Limits:
    """``limits`` with one limit scaled by ``scale``.

    ``name``: ``"<kind>_joint position"`` (the range of both joints of that kind about its middle),
    ``"<kind>_joint velocity"``, ``"<kind>_joint effort"``, ``"zmp margin"`` (the least margin) or
    ``"friction"`` (:func:`limit_names`).

    Raises:
        InvalidParameter: an unknown name (the message lists them) or a scale that is not a finite
            number > 0.
    """
    if name not in limit_names():
        raise InvalidParameter("limit", name, f"must be one of {list(limit_names())}")
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not (math.isfinite(scale) and scale > 0):
        raise InvalidParameter("scale", scale, "must be a finite number > 0")
    note = f" with {name} x {scale:g}"
    if name == "zmp margin":
        return limits.replace(min_zmp_margin_m=limits.min_zmp_margin_m * scale, source=limits.source + note)
    if name == "friction":
        return limits.replace(friction=limits.friction * scale, source=limits.source + note)
    kind, quantity = name.split(" ")
    joints = dict(limits.joints)
    for side in ("left", "right"):
        j = f"{side}_{kind}"
        lim = joints[j]
        if quantity == "position":
            mid, half = 0.5 * (lim.upper_rad + lim.lower_rad), 0.5 * (lim.upper_rad - lim.lower_rad)
            joints[j] = dataclasses.replace(lim, lower_rad=mid - half * scale, upper_rad=mid + half * scale)
        elif quantity == "velocity":
            joints[j] = dataclasses.replace(lim, velocity_radps=lim.velocity_radps * scale)
        else:
            joints[j] = dataclasses.replace(lim, effort_nm=lim.effort_nm * scale)
    return limits.replace(joints=joints, source=limits.source + note)
