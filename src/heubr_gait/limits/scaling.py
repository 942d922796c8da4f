"""Scaled limits for the sensitivity study: one limit of a set scaled by a factor.

A scaled limit is named ``"<kind>_joint <quantity>"`` (both sides' joints of a joint kind: hip, knee, ankle,
toe; the quantity a joint limit kind's name) or by a motion limit's name (``"zmp margin"``, ``"friction"``);
each limit kind scales itself (:meth:`heubr_gait.limits.base.LimitKind.scaled`) and says which way is the
stricter one (:meth:`~heubr_gait.limits.base.LimitKind.is_tighter`).
"""

from __future__ import annotations

import math

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.limits.base import LimitKind
from heubr_gait.limits.joints import JOINT_KINDS, SIDES
from heubr_gait.limits.limit_set import DEFAULT_KINDS, Limits

JOINT_QUANTITIES: tuple[str, ...] = tuple(k.name for k in DEFAULT_KINDS if k.per_joint and k.scalable)
"""``("position", "velocity", "effort")``: the joint limit kinds scaled."""
OTHER_LIMITS: tuple[str, ...] = tuple(k.name for k in DEFAULT_KINDS if not k.per_joint and k.scalable)
"""``("zmp margin", "friction")``: the limits of the whole motion scaled."""
_KIND = {k.name: k for k in DEFAULT_KINDS}


def limit_names(kinds: tuple[str, ...] = JOINT_KINDS) -> tuple[str, ...]:
    """Names of the limits :func:`scaled_limits` scales.

    ``"<kind>_joint <quantity>"`` for each joint kind of ``kinds`` and each quantity, then ``"zmp margin"`` and
    ``"friction"``.
    """
    return tuple(f"{k}_joint {q}" for k in kinds for q in JOINT_QUANTITIES) + OTHER_LIMITS


def _split(name: str) -> tuple[LimitKind, tuple[str, ...]]:
    """The limit kind a scaled limit ``name`` scales and the joints it scales it at."""
    if name in OTHER_LIMITS:
        return _KIND[name], ()
    kind, quantity = name.split(" ")
    return _KIND[quantity], tuple(f"{side}_{kind}" for side in SIDES)


def limit_group(name: str) -> tuple[str, ...]:
    """The :class:`~heubr_gait.limits.check.LimitCheck` usage keys a scaled limit ``name`` covers (both sides)."""
    kind, joints = _split(name)
    return tuple(kind.key(j) for j in joints) if joints else (kind.key(None),)


def is_tighter(name: str, scale: float) -> bool:
    """True when scaling limit ``name`` by ``scale`` makes it stricter.

    Stricter: a smaller range, velocity, effort or friction; a larger ZMP margin.
    """
    kind = _KIND.get(name if name in OTHER_LIMITS else name.split(" ")[-1])
    return kind.is_tighter(scale) if kind is not None else scale < 1.0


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
    kind, joints = _split(name)
    return limits.replace(**kind.scaled(limits, scale, joints), source=limits.source + note)
