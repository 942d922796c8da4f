"""The search box of one gait at one ``(D, Tc)``: free parameters, their bounds, the settings.

Every point of the unit box ``[0, 1]^n`` maps to a valid :class:`~heubr_gait.gaits.parameters.GaitParameters`
inside the paper's restrictions (section III) and, for gaits B and C, inside the paper's event
order (``event_order == "paper"``: ``0 <= heel_off_fraction < foot_flat_fraction <= 1``, the
front foot flat no later than ``Th``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.analysis.cases import leg_ratio, scaled_parameters
from heubr_gait.dynamics.distributions import DEFAULT_FORCE_DISTRIBUTION, force_distribution
from heubr_gait.exceptions import InvalidParameter, require_real
from heubr_gait.gaits import ByLetter, check_gait, defaults_for
from heubr_gait.gaits import gait as gait_named
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.limits import Limits

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

FREE_PARAMETERS: ByLetter[tuple[str, ...]] = ByLetter(lambda g: g.search.free)
"""The parameters the search varies, per gait (each gait's :attr:`~heubr_gait.gaits.base.SearchBox.free`); every
other parameter keeps the gait's default or its box's fixed value (C: ``foot_flat_fraction`` 1, which the planner
needs in the paper's event order)."""

_EDGE = 0.01  # [rad] distance kept from the open bounds of the paper's angle restrictions
TH_FRACTION_RANGE = (0.2, 0.8)
"""Bounds of ``Th / Td`` (``Th`` in ``(0, Td)``; the default is 0.5)."""
FOOT_FLAT_RANGE = (0.3, 1.0)
"""Bounds of ``foot_flat_fraction`` (gait B; the front foot is flat at ``foot_flat_fraction * Th``)."""
_HEEL_OFF_TOP = 0.995  # heel_off_fraction <= this fraction of foot_flat_fraction (strictly before it)


@dataclass(frozen=True)
class SearchSettings:
    """How hard the searches search (every field enters the cache key).

    Attributes:
        search_dt: sampling step of the search [s].
        confirm_dt: sampling step of the confirmation, the reported verdict [s].
        safety: the search asks at most ``1 - safety`` of every velocity and effort
            limit and of every joint's half range.
        margin_safety_m: the search asks this much more ZMP margin [m].
        n_sobol, n_refine, maxfev, local_method: settings of a local search no search uses; kept
            because envelope.json's ``"search"`` lists them.
        n_confirm: candidates confirmed at ``confirm_dt`` at most.
        H_range: bounds of the hip height H [m].
        mu_range: bounds of mu (the hip's dip at Th).
        beta_range: bounds of beta = Td / Tc.
        seed: seed of the Sobol samples and of the optimiser.
        force_split: the force distribution of every evaluation (``heubr_gait.dynamics.distributions``).
        population: members of the differential-evolution population (frontier search).
        generations: generations of differential evolution at most, per step length (frontier search).
        stall_generations: differential evolution stops early when its best merit has not improved by
            ``stall_improvement`` (relative) for this many generations in a row and nothing holds yet
            (0: never, the default search; ``--quick`` 3); the search of an infeasible step costs less.
        stall_improvement: the relative improvement of the best merit that counts as progress.
    """

    search_dt: float = 0.01
    confirm_dt: float = 1e-3
    safety: float = 0.02
    margin_safety_m: float = 0.006
    n_sobol: int = 16
    n_refine: int = 2
    maxfev: int = 120
    local_method: str = "Nelder-Mead"
    n_confirm: int = 2
    H_range: tuple[float, float] = (0.70, 1.08)
    mu_range: tuple[float, float] = (0.85, 1.0)
    beta_range: tuple[float, float] = (0.15, 0.85)
    seed: int = 20240611
    force_split: str = DEFAULT_FORCE_DISTRIBUTION
    population: int = 16
    generations: int = 5
    stall_generations: int = 0
    stall_improvement: float = 0.01

    def __post_init__(self) -> None:
        for name in ("search_dt", "confirm_dt", "safety", "margin_safety_m", "stall_improvement"):
            require_real(name, getattr(self, name))
        for name in ("n_sobol", "n_refine", "maxfev", "n_confirm", "seed", "population", "generations"):
            require_real(name, getattr(self, name), integer=True)
        require_real("stall_generations", self.stall_generations, integer=True)
        for name in ("H_range", "mu_range", "beta_range"):
            pair = getattr(self, name)
            if not isinstance(pair, (tuple, list)) or len(pair) != 2:
                raise InvalidParameter(name, pair, "must be a pair (low, high)")
            for x in pair:
                require_real(name, x)
        force_distribution(self.force_split)  # a known name
        if not 0 < self.search_dt < 1 or not 0 < self.confirm_dt < 1:
            raise InvalidParameter("search_dt/confirm_dt", (self.search_dt, self.confirm_dt), "must be in (0, 1) s")
        if not 0 <= self.safety < 0.5:
            raise InvalidParameter("safety", self.safety, "0 <= safety < 0.5")
        for name in ("n_sobol", "n_refine", "maxfev", "n_confirm", "generations", "stall_generations"):
            if getattr(self, name) < 0:
                raise InvalidParameter(name, getattr(self, name), "must be >= 0")
        if self.population < 5:
            raise InvalidParameter("population", self.population, "must be >= 5 (differential evolution)")
        if self.local_method not in ("Nelder-Mead", "Powell"):
            raise InvalidParameter("local_method", self.local_method, "must be 'Nelder-Mead' or 'Powell'")
        if self.n_sobol and self.n_sobol & (self.n_sobol - 1):
            raise InvalidParameter("n_sobol", self.n_sobol, "must be 0 or a power of 2")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return dataclasses.asdict(self)


QUICK_SETTINGS = SearchSettings(
    n_sobol=8, n_refine=1, maxfev=80, n_confirm=2, population=10, generations=3, stall_generations=3
)
"""A lighter search for ``--quick``."""


class SearchSpace:
    """The free parameters of one gait at one ``(D, Tc)``, mapped from the unit box ``[0, 1]^n``.

    ``x_h1, x_h3`` span ``[-D/2, D/2]``; ``varphi1`` ``(alpha - pi/2, 0)``;
    ``psi1`` ``(-alpha, pi/2 - alpha)`` and ``phi1`` a fraction of the way from
    ``-alpha`` to ``psi1``; ``gamma`` ``(-pi, -pi/2)``; H, mu, beta the
    settings' ranges; ``Th`` from 0.2 to 0.8 of ``Td = beta Tc``; ``foot_flat_fraction``
    (B) 0.3 to 1; ``heel_off_fraction`` a fraction (0 to 0.995) of ``foot_flat_fraction``
    (1 for C), so the rear heel is off before the front foot is flat, which is flat by ``Th``
    (the paper's event order). Every point of the box is a valid :class:`GaitParameters`.

    On another robot (``robot``, a :class:`~heubr_gait.robots.Robot`) the fixed parameters are
    the gait's defaults scaled to it (:func:`heubr_gait.analysis.cases.scaled_parameters`), ``alpha`` is
    its heel bar's angle and the rear foot's bounds (``psi1``, ``phi1``) use its ball bar's
    (``alpha_ball``); the H range is the settings' (scaled by :func:`search_box`).
    """

    def __init__(self, gait: str, D: float, Tc: float, settings: SearchSettings, robot: Robot | None = None) -> None:
        box = gait_named(gait).search
        self.gait = check_gait(gait)
        self._fixed = box.fixed
        self.D, self.Tc = float(D), float(Tc)
        self.names = box.free
        self._defaults = _robot_defaults(self.gait, robot)
        base = self._defaults.replace(D=self.D, Tc=self.Tc, dt=settings.confirm_dt, x_h1=0.0, x_h3=0.0)
        if box.paper_order:
            base = base.replace(event_order="paper")
        self.base = base
        a = self.base.alpha
        half = 0.5 * self.D * (1 - 1e-9)
        self._linear: dict[str, tuple[float, float]] = {
            "H": settings.H_range,
            "mu": settings.mu_range,
            "beta": settings.beta_range,
            "x_h1": (-half, half),
            "x_h3": (-half, half),
            "varphi1": (a - math.pi / 2 + _EDGE, -_EDGE),
            "psi1": (-self.base.ball_alpha + 2 * _EDGE, math.pi / 2 - self.base.ball_alpha - _EDGE),
            "gamma": (-math.pi + _EDGE, -math.pi / 2 - _EDGE),
            "Th": TH_FRACTION_RANGE,  # a fraction of Td
            "foot_flat_fraction": FOOT_FLAT_RANGE,
            "heel_off_fraction": (0.0, _HEEL_OFF_TOP),  # a fraction of foot_flat_fraction
        }
        self._alpha = self.base.ball_alpha  # phi1's lower bound: the rear foot turns about its ball

    @property
    def dim(self) -> int:
        """Number of free parameters."""
        return len(self.names)

    def bounds(self) -> dict[str, tuple[float, float]]:
        """The box of each free parameter in its own unit, for the docs and envelope.json.

        ``Th`` as ``Th / Td``, ``heel_off_fraction`` and ``phi1`` as fractions of their moving bounds.
        """
        out = {n: self._linear[n] for n in self.names if n != "phi1"}
        if "phi1" in self.names:
            out["phi1"] = (0.0, 1.0)
        return out

    def values(self, u: np.ndarray) -> dict[str, float]:
        """Parameter values at box point ``u``."""
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        w = dict(zip(self.names, map(float, u), strict=True))
        out: dict[str, float] = {}
        for name in self.names:
            if name in ("phi1", "Th", "heel_off_fraction"):
                continue
            lo, hi = self._linear[name]
            out[name] = float(lo + w[name] * (hi - lo))
        if "phi1" in self.names:
            lo = -self._alpha + _EDGE
            out["phi1"] = lo + w["phi1"] * (out["psi1"] - _EDGE - lo)
        if "Th" in self.names:
            lo, hi = TH_FRACTION_RANGE
            out["Th"] = (lo + w["Th"] * (hi - lo)) * out.get("beta", self.base.beta) * self.Tc
        if "heel_off_fraction" in self.names:
            flat = out.get("foot_flat_fraction", self._fixed.get("foot_flat_fraction", self.base.foot_flat_fraction))
            out["heel_off_fraction"] = w["heel_off_fraction"] * _HEEL_OFF_TOP * flat
        return out

    def params(self, u: np.ndarray) -> GaitParameters:
        """The gait parameters at box point ``u``."""
        values = self.values(u)
        values.update(self._fixed)
        return self.base.replace(**values)

    def point(self, params: GaitParameters) -> np.ndarray:
        """The box point of ``params`` (clipped into the box)."""
        u = np.empty(self.dim)
        for i, name in enumerate(self.names):
            value = getattr(params, name)
            if name == "phi1":
                lo = -self._alpha + _EDGE
                span = params.psi1 - _EDGE - lo
                u[i] = (value - lo) / span if span > 0 else 0.0
            elif name == "Th":
                lo, hi = TH_FRACTION_RANGE
                u[i] = (params.th / params.Td - lo) / (hi - lo)
            elif name == "heel_off_fraction":
                u[i] = value / (_HEEL_OFF_TOP * params.foot_flat_fraction)
            else:
                lo, hi = self._linear[name]
                u[i] = (value - lo) / (hi - lo)
        return np.clip(u, 0.0, 1.0)

    def default_point(self) -> np.ndarray:
        """The gait's defaults (``x_h`` scaled to this D) as a box point."""
        d = self._defaults
        scale = self.D / d.D
        return self.point(d.replace(D=self.D, x_h1=d.x_h1 * scale, x_h3=d.x_h3 * scale))


def same_hip_positions(gait: str, u: Sequence[float], D_from: float, D_to: float) -> list[float]:
    """Box point ``u`` found at step ``D_from`` moved to step ``D_to`` with the same hip positions in metres.

    ``x_h1, x_h3`` span ``[-D/2, D/2]``, so the same box point at another ``D`` moves the hip by ``D``'s
    ratio; this start keeps ``x_h1, x_h3`` [m] (clipped into the new box) and every other coordinate
    (fractions and angles, which do not depend on ``D``).
    """
    out = [float(x) for x in u]
    for i, name in enumerate(FREE_PARAMETERS[check_gait(gait)]):
        if name in ("x_h1", "x_h3") and D_to > 0:
            out[i] = float(np.clip(0.5 + (out[i] - 0.5) * D_from / D_to, 0.0, 1.0))
    return out


def _robot_defaults(gait: str, robot: Robot | None) -> GaitParameters:
    """The gait's defaults on ``robot`` (HEUBR_1's if None).

    Scaled by :func:`heubr_gait.analysis.cases.scaled_parameters`.
    """
    if robot is None or robot.name == "heubr1":
        return defaults_for(gait)

    return scaled_parameters(robot, defaults_for(gait))


def tightened(limits: Limits, safety: float, margin_safety_m: float) -> Limits:
    """``limits`` with every velocity and effort limit and half range shrunk by ``safety``, margin raised."""
    joints = {}
    for name, lim in limits.joints.items():
        mid, half = 0.5 * (lim.upper_rad + lim.lower_rad), 0.5 * (lim.upper_rad - lim.lower_rad)
        joints[name] = dataclasses.replace(
            lim,
            lower_rad=mid - half * (1 - safety),
            upper_rad=mid + half * (1 - safety),
            velocity_radps=lim.velocity_radps * (1 - safety),
            effort_nm=lim.effort_nm * (1 - safety),
        )
    return limits.replace(joints=joints, min_zmp_margin_m=limits.min_zmp_margin_m + margin_safety_m)


REFERENCE_TC = 2.0
"""The cycle time of the paper's cases [s]: ``max_D_at_Tc2_m`` is taken there (HEUBR_1)."""
GRID_DIGITS = 4
"""Scaled grid values and H bounds are rounded to this many decimals (0.1 mm, 0.1 ms)."""


@dataclass(frozen=True)
class SearchBox:
    """The default grid and H range of one robot, scaled from HEUBR_1's by its leg length.

    With ``k`` = the robot's hip-to-ankle leg length over HEUBR_1's
    (:func:`heubr_gait.analysis.cases.leg_ratio`; Talos 0.705, G1 0.637): step lengths ``D`` and the
    hip height range ``H_range`` times ``k``, cycle times ``Tc`` and the reference cycle time
    times ``sqrt(k)`` (the same Froude number, as the scaled paper cases), each rounded to
    :data:`GRID_DIGITS` decimals; ``mu`` and ``beta`` (ratios) and the angle bounds (from the
    robot's own foot, :class:`SearchSpace`) are not scaled. HEUBR_1's box is the unscaled one.

    Attributes:
        D: step lengths [m]; Tc: cycle times [s]; settings: the settings with ``H_range`` [m]
        scaled; reference_Tc: the paper's 2 s scaled [s]; scale_k: the leg ratio ``k``.
    """

    D: tuple[float, ...]
    Tc: tuple[float, ...]
    settings: SearchSettings
    reference_Tc: float
    scale_k: float = 1.0


def search_box(robot: Robot, D: Sequence[float], Tc: Sequence[float], settings: SearchSettings) -> SearchBox:
    """HEUBR_1's grid ``D`` [m], ``Tc`` [s] and ``settings.H_range`` [m] scaled to ``robot`` (:class:`SearchBox`)."""
    if robot.name == "heubr1":
        return SearchBox(tuple(D), tuple(Tc), settings, REFERENCE_TC)
    k = leg_ratio(robot)

    def length(x: float) -> float:
        return round(x * k, GRID_DIGITS)

    def time_(x: float) -> float:
        return round(x * math.sqrt(k), GRID_DIGITS)

    lo, hi = settings.H_range
    return SearchBox(
        tuple(length(x) for x in D),
        tuple(time_(x) for x in Tc),
        dataclasses.replace(settings, H_range=(length(lo), length(hi))),
        time_(REFERENCE_TC),
        k,
    )
