"""The one limit check: how much of every limit of a set a sampled motion uses, and where it leaves one.

:func:`check_limits` walks the kinds of the limit set (:attr:`~heubr_gait.limits.limit_set.Limits.kinds`):
each joint kind at every joint it applies to (a locked toe counts only its position), joint by joint, then
each limit of the whole motion. Every caller (the envelope, the cost search, ``CycleDynamics.limit_check``,
``check_case_result``, ``CaseResult.limit_violations``) asks it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.limits.base import Motion
from heubr_gait.limits.joints import JOINT_NAMES

if TYPE_CHECKING:
    from heubr_gait.limits.limit_set import Limits


@dataclass(frozen=True)
class LimitCheck:
    """How much of every limit an analysed cycle uses.

    ``usage`` maps a limit's name to a ratio that is at most 1 when the limit
    holds: ``"<joint> effort"`` |tau|/effort, ``"<joint> velocity"``
    |v|/velocity limit, ``"<joint> position"`` the distance from the middle of
    the range over half the range; ``"zmp margin"`` ``1 + (required - least
    margin) / MARGIN_SCALE_M``; ``"friction"`` ``1 +`` the fraction of samples
    with no force split inside the friction cone (the ZMP outside the support
    also leaves none: that sample counts under "zmp margin" only). A kind a
    limit set adds has its own key (:meth:`heubr_gait.limits.base.LimitKind.key`).

    Attributes:
        usage: limit name -> ratio (<= 1 holds).
        peak_load: max over driving joints of |tau|/effort and |v|/velocity limit.
        min_zmp_margin_m: least ZMP margin over the cycle [m].
        invalid_samples: samples with no valid force split.
        violations: where a joint leaves a limit, in check order: records ``{"joint", "quantity", "value",
            "limit", "unit"}`` (a position below ``lower`` and above ``upper`` are two; the ZMP margin and
            friction have none: their shortfall is in ``usage``).
    """

    usage: dict[str, float] = field(default_factory=dict)
    peak_load: float = math.nan
    min_zmp_margin_m: float = math.nan
    invalid_samples: int = 0
    violations: tuple[dict[str, Any], ...] = ()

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
    """Usage of every limit of ``limits`` by a sampled motion, and where it leaves them: the one check.

    Args:
        q: (N, 11) planar-base configuration [m, rad].
        v: (N, 11) planar-base velocity [m/s, rad/s].
        tau: (N, 8) joint torques [N m].
        margin_m: (N,) ZMP margin [m].
        valid: (N,) bool, a valid force split exists.
        locked_joints: joints whose torque is a reaction (not counted).
        limits: the limits the motion is checked against.
    """
    motion = Motion.sampled(q, v, tau, margin_m, valid, locked_joints)
    kinds = limits.kinds
    usage: dict[str, float] = {}
    loads: list[float] = []
    records: list[dict[str, Any]] = []
    for joint in JOINT_NAMES:
        for kind in kinds:
            if not kind.per_joint or not kind.applies(joint, motion):
                continue
            key = kind.key(joint)
            usage[key] = kind.usage(motion, limits, joint)
            if kind.peak_load:
                loads.append(usage[key])
            records += kind.violations(motion, limits, joint)
    for kind in kinds:
        if not kind.per_joint:
            usage[kind.key(None)] = kind.usage(motion, limits, None)
            records += kind.violations(motion, limits, None)
    return LimitCheck(
        usage, float(max(loads)), motion.least_margin_m, int(np.count_nonzero(~motion.valid)), tuple(records)
    )
