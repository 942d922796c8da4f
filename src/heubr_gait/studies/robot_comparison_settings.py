"""What the robots' comparison runs (:class:`ComparisonSettings`) and the per-robot plan of it.

The settings, each robot's identity, its frontier plan under its own URDF's limits and its Froude-scaled
cost-of-transport speeds: read by the comparison's units (:mod:`heubr_gait.studies.robot_comparison`) and by
its summary (:mod:`heubr_gait.studies.robot_comparison_summary`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from heubr_gait.analysis.cases import leg_ratio
from heubr_gait.dynamics.distributions import DEFAULT_FORCE_DISTRIBUTION
from heubr_gait.envelope import (
    QUICK_BRACKET,
    QUICK_FRONTIER_TC,
    QUICK_SETTINGS,
    BracketSettings,
    FrontierPlan,
    FrontierSearch,
    search_box,
)
from heubr_gait.envelope.cost import QUICK_COST_SETTINGS, CostSettings
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import gait_letters
from heubr_gait.inputs.validation import ENVELOPE_TC_RANGE, check_samples_per_cycle
from heubr_gait.limits import DEFAULT_FRICTION
from heubr_gait.robots import robot

CASE_DT_S = 1e-3
"""Sampling step of the paper cases [s] (``compare_gaits``' default)."""
QUICK_TC: tuple[float, ...] = (1.0, 2.0)
"""``--quick``'s frontier cycle times [s], HEUBR_1's (times ``sqrt(k)`` per robot); 2 s is the reference one."""
FULL_TC: tuple[float, ...] = QUICK_FRONTIER_TC
"""The default frontier cycle times [s], HEUBR_1's: ``heubr-envelope --quick``'s."""
COT_SPEEDS: tuple[float, ...] = (0.15, 0.25, 0.35)
"""HEUBR_1's cost-of-transport speeds [m/s] (times ``sqrt(k)`` per robot: the same Froude numbers)."""
COMMON_SPEED_MPS = 0.25
"""HEUBR_1's common speed [m/s] of the CoT comparison: the paper's cases' D / Tc = 0.5 m / 2 s, Froude-scaled."""
FULL_COST_SETTINGS = CostSettings(retry_factor=0, repair_generations=0)
"""The default run's CoT search: ``CostSettings``' population and generations, no retry, no repair pass."""
DEFAULT_JOBS = 2
"""Worker processes by default (this machine's cores)."""
GRAVITY = 9.81


@dataclass(frozen=True)
class ComparisonSettings:
    """What :func:`compare_robots` runs (every field is in ``robots.json``).

    Attributes:
        robots: robot names, in order.
        dt: sampling step of the paper cases [s].
        friction: Coulomb coefficient of the force split.
        force_split: the force distribution (``heubr_gait.dynamics.distributions``).
        envelope_Tc: HEUBR_1's frontier cycle times [s], scaled by ``sqrt(k)`` per robot.
        gaits: the frontier's and the CoT's gaits.
        bracket: the frontier's settings (HEUBR_1's; scaled by ``k`` per robot).
        cot_speeds: HEUBR_1's CoT speeds [m/s], scaled by ``sqrt(k)`` per robot.
        common_speed: HEUBR_1's common CoT speed [m/s] (one of ``cot_speeds``), scaled the same way.
        cot: the CoT search's settings (HEUBR_1's: ``cost_frontier`` scales them to the robot).
        quick: the ``--quick`` settings (a label; the fields above are what runs).
    """

    robots: tuple[str, ...]
    dt: float = CASE_DT_S
    friction: float = DEFAULT_FRICTION
    force_split: str = DEFAULT_FORCE_DISTRIBUTION
    envelope_Tc: tuple[float, ...] = FULL_TC
    gaits: tuple[str, ...] = field(default_factory=gait_letters)
    bracket: BracketSettings = QUICK_BRACKET
    cot_speeds: tuple[float, ...] = COT_SPEEDS
    common_speed: float = COMMON_SPEED_MPS
    cot: CostSettings = FULL_COST_SETTINGS
    quick: bool = False

    @classmethod
    def preset(cls, robots: tuple[str, ...], quick: bool, **fields: Any) -> ComparisonSettings:
        """The ``--quick`` (``QUICK_TC``, ``QUICK_COST_SETTINGS``) or default settings, ``fields`` overriding."""
        base: dict[str, Any] = {"envelope_Tc": QUICK_TC, "cot": QUICK_COST_SETTINGS} if quick else {}
        given = {k: v for k, v in fields.items() if v is not None}
        return cls(robots=robots, quick=quick, **(base | given))

    def to_dict(self) -> dict[str, Any]:
        """robots.json's ``"settings"``."""
        return {
            "robots": list(self.robots),
            "quick": self.quick,
            "case_dt_s": self.dt,
            "friction": self.friction,
            "force_split": self.force_split,
            "envelope_Tc_heubr1_s": list(self.envelope_Tc),
            "envelope_gaits": list(self.gaits),
            "envelope_search": QUICK_SETTINGS.to_dict() | {"force_split": self.force_split},
            "envelope_bracket_heubr1": dataclasses.asdict(self.bracket),
            "cot_speeds_heubr1_mps": list(self.cot_speeds),
            "cot_common_speed_heubr1_mps": self.common_speed,
            "cot_search": self.cot.to_dict(),
        }


def froude_scaled(v: float, k: float) -> float:
    """HEUBR_1's speed ``v`` [m/s] on a robot of leg ratio ``k``: the same Froude number ``v^2 / (g L)``."""
    return round(v * math.sqrt(k), 4)


def pct(new: float | None, old: float | None) -> float | None:
    """``100 (new / old - 1)`` [%], None where either is missing or ``old`` is 0."""
    return None if new is None or not old else 100.0 * (new / old - 1.0)


def robot_identity(name: str) -> dict[str, Any]:
    """The robot's name, title, model record, leg length [m] and leg ratio ``k``."""
    r = robot(name)
    return {"name": name, "title": r.title, "model": r.report_model(), "leg_length_m": r.params.leg_length,
            "scale_k": leg_ratio(r)}  # fmt: skip


def envelope_plan(name: str, settings: ComparisonSettings) -> tuple[Any, Any]:
    """One robot's frontier (no sensitivity) under its own URDF's limits: the plan and the search.

    Its cycle times, H range and bracket are scaled by its leg (:func:`heubr_gait.envelope.search_box`).

    Raises:
        InvalidParameter: a cycle time out of range or with too few samples at the confirmation step.
    """
    r = robot(name)
    quick = dataclasses.replace(QUICK_SETTINGS, force_split=settings.force_split)
    box = search_box(r, (), settings.envelope_Tc, quick)
    plan = FrontierPlan(box.Tc, settings.gaits, (), reference_Tc=box.reference_Tc)  # validated
    lo, hi = ENVELOPE_TC_RANGE
    for tc in plan.Tc:
        if not lo <= tc <= hi:
            raise InvalidParameter("--envelope-Tc", tc, f"{lo:g} <= Tc <= {hi:g} s on {r.title}", fix="drop it")
        check_samples_per_cycle(tc, box.settings.confirm_dt, field="confirm_dt")
    limits = r.limits.replace(friction=settings.friction)
    return plan, FrontierSearch(limits, box.settings, settings.bracket.scaled(box.scale_k), name)


def cot_speeds(name: str, settings: ComparisonSettings) -> tuple[tuple[float, ...], float]:
    """One robot's CoT speeds and common speed [m/s]: HEUBR_1's, Froude-scaled (:func:`froude_scaled`)."""
    k = robot_identity(name)["scale_k"]
    return tuple(froude_scaled(v, k) for v in settings.cot_speeds), froude_scaled(settings.common_speed, k)
