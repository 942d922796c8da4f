"""The limits every gait is checked against: one module per limit kind, the limit set, the one check.

Floor 2 of the package (below :mod:`heubr_gait.robots`, which owns a robot's set: ``robot.limits``); it imports
only :mod:`heubr_gait.exceptions` and numpy.

- :mod:`~heubr_gait.limits.base`: the interface of a limit kind (:class:`LimitKind`) and the motion it is
  checked against (:class:`Motion`, arrays only);
- the kinds: :mod:`~heubr_gait.limits.joint_position`, :mod:`~heubr_gait.limits.joint_velocity`,
  :mod:`~heubr_gait.limits.joint_effort` (each joint), :mod:`~heubr_gait.limits.zmp_margin`,
  :mod:`~heubr_gait.limits.friction` (the whole motion);
- :mod:`~heubr_gait.limits.limit_set`: :class:`Limits` (the values, :data:`DEFAULT_KINDS` plus the kinds a set
  adds), a limit file's overrides, the URDF's ``<limit>`` elements;
- :mod:`~heubr_gait.limits.check`: :func:`check_limits`, the one check, and its :class:`LimitCheck`;
- :mod:`~heubr_gait.limits.scaling`: one limit scaled, for the sensitivity study.

A new kind: a subclass of :class:`LimitKind` (or :class:`JointBoundKind`: ``peak / bound``) that holds its bound,
added to a set as ``limits.replace(extra_kinds=(MyKind(...),))``; ``docs/architecture.md`` shows one.
"""

from __future__ import annotations

from heubr_gait.limits.base import JointBoundKind, JointFieldKind, LimitKind, Motion, MotionLimitKind
from heubr_gait.limits.check import LimitCheck, check_limits
from heubr_gait.limits.friction import DEFAULT_FRICTION, FRICTION_RANGE, Friction
from heubr_gait.limits.joint_effort import JointEffort
from heubr_gait.limits.joint_position import JointPosition
from heubr_gait.limits.joint_velocity import JointVelocity
from heubr_gait.limits.joints import JOINT_KINDS, JOINT_NAMES, JointLimit
from heubr_gait.limits.limit_set import (
    DEFAULT_KINDS,
    JOINT_FIELDS,
    LimitFileError,
    Limits,
    apply_overrides,
    check_same_robot,
    parse_overrides,
    urdf_joint_limits,
)
from heubr_gait.limits.scaling import (
    JOINT_QUANTITIES,
    OTHER_LIMITS,
    is_tighter,
    limit_group,
    limit_names,
    scaled_limits,
)
from heubr_gait.limits.zmp_margin import DEFAULT_MIN_ZMP_MARGIN_M, MARGIN_SCALE_M, ZMP_MARGIN_RANGE, ZmpMargin

__all__ = [
    "DEFAULT_FRICTION",
    "DEFAULT_KINDS",
    "DEFAULT_MIN_ZMP_MARGIN_M",
    "FRICTION_RANGE",
    "JOINT_FIELDS",
    "JOINT_KINDS",
    "JOINT_NAMES",
    "JOINT_QUANTITIES",
    "MARGIN_SCALE_M",
    "OTHER_LIMITS",
    "ZMP_MARGIN_RANGE",
    "Friction",
    "JointBoundKind",
    "JointEffort",
    "JointFieldKind",
    "JointLimit",
    "JointPosition",
    "JointVelocity",
    "LimitCheck",
    "LimitFileError",
    "LimitKind",
    "Limits",
    "Motion",
    "MotionLimitKind",
    "ZmpMargin",
    "apply_overrides",
    "check_limits",
    "check_same_robot",
    "is_tighter",
    "limit_group",
    "limit_names",
    "parse_overrides",
    "scaled_limits",
    "urdf_joint_limits",
]
