"""The one interface of a limit kind, and the motion a limit is checked against.

A limit kind (:class:`LimitKind`) says

- its name (``"effort"``; a limit of every joint is named ``"<joint> <name>"`` in a check's usage, a limit of
  the whole motion ``"<name>"``) and its unit;
- how it is read from the URDF and from a limit file (:attr:`LimitKind.file_keys`: the ``<limit>``
  attributes / joint-table keys of a joint kind, the top-level key of a motion kind);
- how it is checked against a cycle's motion (:meth:`LimitKind.usage`: a ratio, at most 1 when the limit
  holds; :meth:`LimitKind.violations`: the records of where a joint leaves it);
- whether it counts at a locked toe (:attr:`LimitKind.locked_toe`; gaits A and B lock it: its torque is a
  structural reaction, its velocity zero) and in the check's ``peak_load``;
- how it is scaled in the sensitivity study (:meth:`LimitKind.scaled`, :meth:`LimitKind.is_tighter`).

The kinds of every limit set are :data:`heubr_gait.limits.DEFAULT_KINDS`; a set may add its own
(``Limits(..., extra_kinds=(MyKind(...),))``), whose bound the kind itself holds.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from heubr_gait.limits.joints import JOINT_NAMES, JOINT_SLICE

if TYPE_CHECKING:
    from heubr_gait.limits.joints import JointLimit
    from heubr_gait.limits.limit_set import Limits

_COLUMN = {name: i for i, name in enumerate(JOINT_NAMES)}


@dataclass(frozen=True, eq=False)
class Motion:
    """A sampled motion as the limits see it: arrays only (no cycle, no robot).

    Attributes:
        q: (N, 8) joint positions [rad], in :data:`~heubr_gait.limits.joints.JOINT_NAMES` order.
        v: (N, 8) joint velocities [rad/s].
        tau: (N, 8) joint torques [N m].
        margin_m: (N,) ZMP margin: distance of the ZMP inside the support [m] (negative: outside).
        valid: (N,) bool, a valid force split exists.
        locked_joints: joints whose torque is a reaction (a locked toe).
    """

    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    margin_m: np.ndarray
    valid: np.ndarray
    locked_joints: tuple[str, ...]

    @classmethod
    def sampled(
        cls,
        q: np.ndarray,
        v: np.ndarray,
        tau: np.ndarray,
        margin_m: np.ndarray,
        valid: np.ndarray,
        locked_joints: tuple[str, ...],
    ) -> Motion:
        """The motion of planar-base arrays: ``q``, ``v`` (N, 11) [m, rad], [m/s, rad/s] (the base is cut off)."""
        return cls(
            np.asarray(q)[:, JOINT_SLICE],
            np.asarray(v)[:, JOINT_SLICE],
            np.asarray(tau),
            np.asarray(margin_m),
            np.asarray(valid, bool),
            tuple(locked_joints),
        )

    def position(self, joint: str) -> np.ndarray:
        """(N,) positions of ``joint`` [rad]."""
        return self.q[:, _COLUMN[joint]]

    def velocity(self, joint: str) -> np.ndarray:
        """(N,) velocities of ``joint`` [rad/s]."""
        return self.v[:, _COLUMN[joint]]

    def torque(self, joint: str) -> np.ndarray:
        """(N,) torques of ``joint`` [N m]."""
        return self.tau[:, _COLUMN[joint]]

    @cached_property
    def least_margin_m(self) -> float:
        """Least ZMP margin over the motion [m]."""
        return float(np.min(self.margin_m))


class LimitKind(ABC):
    """One kind of limit (module docstring): a joint kind (:attr:`per_joint`) or a limit of the whole motion.

    Class attributes:
        name: the kind's name (``"position"``, ``"zmp margin"``).
        unit: the unit of its values in a violation record (``"rad"``, ``"N m"``).
        per_joint: checked at each joint (usage key ``"<joint> <name>"``), else once (key ``"<name>"``).
        locked_toe: counted at a locked joint too (only the position is).
        peak_load: counted in :attr:`~heubr_gait.limits.check.LimitCheck.peak_load`.
        file_keys: key in the URDF's ``<limit>`` / a limit file -> the field it sets (a
            :class:`~heubr_gait.limits.joints.JointLimit` field for a joint kind, a
            :class:`~heubr_gait.limits.limit_set.Limits` field for a motion kind); empty: not read from a file.
        scalable: scaled in the sensitivity study (:func:`~heubr_gait.limits.scaling.scaled_limits`).
    """

    name: ClassVar[str]
    unit: ClassVar[str]
    per_joint: ClassVar[bool] = True
    locked_toe: ClassVar[bool] = False
    peak_load: ClassVar[bool] = False
    file_keys: ClassVar[Mapping[str, str]] = {}
    scalable: ClassVar[bool] = False

    def key(self, joint: str | None) -> str:
        """Its name in a check's usage: ``"<joint> <name>"`` for a joint, ``"<name>"`` for the motion."""
        return f"{joint} {self.name}" if joint is not None else self.name

    def applies(self, joint: str, motion: Motion) -> bool:
        """Whether it counts at ``joint`` of ``motion`` (a locked joint counts only kinds with :attr:`locked_toe`)."""
        return self.locked_toe or joint not in motion.locked_joints

    @abstractmethod
    def usage(self, motion: Motion, limits: Limits, joint: str | None) -> float:
        """The ratio of the limit ``motion`` uses at ``joint`` (None for a motion kind): at most 1 when it holds."""

    def violations(self, motion: Motion, limits: Limits, joint: str | None) -> list[dict[str, Any]]:
        """Where ``motion`` leaves the limit at ``joint``: records ``{joint, quantity, value, limit, unit}``.

        None by default (a motion kind's shortfall is its usage only).
        """
        return []

    def scaled(self, limits: Limits, scale: float, joints: tuple[str, ...]) -> dict[str, Any]:
        """The fields of ``limits`` that scaling this kind by ``scale`` at ``joints`` changes (``Limits.replace``).

        Raises:
            NotImplementedError: a kind that is not :attr:`scalable`.
        """
        raise NotImplementedError(f"the limit kind {self.name!r} is not scaled")

    def is_tighter(self, scale: float) -> bool:
        """True when scaling it by ``scale`` makes it stricter (by default: a smaller bound, ``scale < 1``)."""
        return scale < 1.0

    def record(self) -> dict[str, Any]:
        """JSON-ready values the kind holds itself (an added kind's bound; for ``Limits.to_dict``)."""
        values: dict[str, Any] = dataclasses.asdict(self) if dataclasses.is_dataclass(self) else {}
        return {"kind": self.name, "unit": self.unit, **values}


class MotionLimitKind(LimitKind):
    """A limit of the whole motion (the ZMP margin, friction), set by a top-level key of a limit file.

    Subclasses say which values a limit file may give (:meth:`in_range`, in words :meth:`range_text`).
    """

    per_joint = False

    @abstractmethod
    def in_range(self, value: float) -> bool:
        """Whether a limit file's ``value`` is admissible."""

    @abstractmethod
    def range_text(self) -> str:
        """The admissible range, in words (for the one-line error)."""


class JointBoundKind(LimitKind):
    """A joint kind whose usage is the peak of one quantity over a bound: ``peak / bound``.

    Subclasses give :meth:`peak` and :meth:`bound`; the violation is ``peak > bound``.
    """

    @abstractmethod
    def peak(self, motion: Motion, joint: str) -> float:
        """The peak of the quantity at ``joint`` over ``motion``."""

    @abstractmethod
    def bound(self, limits: Limits, joint: str) -> float:
        """The limit of the quantity at ``joint`` (> 0)."""

    def usage(self, motion: Motion, limits: Limits, joint: str | None) -> float:
        """``peak / bound``."""
        assert joint is not None
        return self.peak(motion, joint) / self.bound(limits, joint)

    def violations(self, motion: Motion, limits: Limits, joint: str | None) -> list[dict[str, Any]]:
        """One record when the peak exceeds the bound."""
        assert joint is not None
        peak, bound = self.peak(motion, joint), self.bound(limits, joint)
        if peak > bound:
            return [{"joint": joint, "quantity": self.name, "value": peak, "limit": bound, "unit": self.unit}]
        return []


class JointFieldKind(JointBoundKind):
    """A joint kind whose bound is one :class:`~heubr_gait.limits.joints.JointLimit` field (velocity, effort)."""

    field_name: ClassVar[str]
    scalable = True

    def bound(self, limits: Limits, joint: str) -> float:
        """The joint's field :attr:`field_name`."""
        value: float = getattr(limits.joints[joint], self.field_name)  # as given: a record shows it unchanged
        return value

    def scaled(self, limits: Limits, scale: float, joints: tuple[str, ...]) -> dict[str, Any]:
        """The field times ``scale`` at ``joints``."""
        out = dict(limits.joints)
        for j in joints:
            out[j] = self.scaled_joint(out[j], scale)
        return {"joints": out}

    def scaled_joint(self, lim: JointLimit, scale: float) -> JointLimit:
        """``lim`` with :attr:`field_name` times ``scale``."""
        return dataclasses.replace(lim, **{self.field_name: getattr(lim, self.field_name) * scale})
