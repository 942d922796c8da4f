"""The step and speed envelope of gaits A, B and C under one set of limits.

For one gait, step length ``D`` and cycle time ``Tc``, :func:`search_point`
looks for gait parameters that give a cycle that is reachable, clear of the
ground, ZMP-stable with the required margin and within every joint limit
(:mod:`heubr_gait.limits`); among those it keeps the one with the lowest peak
normalised load (max over driving joints of |tau|/effort and |v|/velocity
limit).

The search (multi-start local search, all deterministic):

1. the free parameters of the gait (:data:`FREE_PARAMETERS`) are mapped from a
   unit box (:class:`SearchSpace`), so every point of the box satisfies the
   paper's restrictions (``|x_h| <= D/2``, ``phi1 < psi1 < pi/2 - alpha``, ...);
2. a merit function ranks candidates: the peak load if every (tightened) limit
   holds, else ``1 + 10 x`` the summed normalised violations, else (no plan:
   the leg cannot reach or a foot enters the ground) ``100 +`` the shortfall;
   it is evaluated by :func:`heubr_gait.comparison.run_case` at a coarse step
   (``search_dt``, 10 ms) with the limits tightened by a safety factor, since
   a coarse grid misses the peaks between its samples;
3. starts: the best parameters of the neighbouring grid point (a warm start,
   when the sweep gives one), the gait's defaults, and a fixed scrambled-Sobol
   sample of the box (``scipy.stats.qmc``, seed fixed); the best few are
   refined by Nelder-Mead (``scipy.optimize.minimize``, bounded);
4. the best candidates are confirmed, in merit order, by ``run_case`` at the
   default 1 ms step and the untightened limits: the first that holds is the
   reported point; if none holds, the point is infeasible and its binding limit
   is the most violated limit of the best candidate at 1 ms (or ``"reach"`` /
   ``"ground clearance"`` when no candidate could even be planned).

A point reported infeasible means the search found nothing: it is a lower
bound of the true envelope, not a proof.
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from heubr_gait.comparison import Case, run_case
from heubr_gait.exceptions import InvalidParameter, UnreachableStance
from heubr_gait.force_distributions import DEFAULT_FORCE_DISTRIBUTION, force_distribution
from heubr_gait.gait_params import GaitParameters, check_gait, defaults_for
from heubr_gait.limits import LimitCheck, Limits, check_case_result
from heubr_gait.planning import GroundPenetration

FREE_PARAMETERS: dict[str, tuple[str, ...]] = {
    "A": ("H", "mu", "x_h1", "x_h3", "beta"),
    "B": ("H", "mu", "x_h1", "x_h3", "beta", "varphi1", "psi1", "phi1"),
    "C": ("H", "mu", "x_h1", "x_h3", "beta", "varphi1", "psi1", "phi1", "gamma"),
}
"""The parameters the search varies, per gait; every other parameter keeps the gait's default."""

_EDGE = 0.01  # [rad] distance kept from the open bounds of the paper's angle restrictions


@dataclass(frozen=True)
class SearchSettings:
    """How hard :func:`search_point` searches (every field enters the cache key).

    Attributes:
        search_dt: sampling step of the search [s].
        confirm_dt: sampling step of the confirmation, the reported verdict [s].
        safety: the search asks at most ``1 - safety`` of every velocity and effort
            limit and of every joint's half range.
        margin_safety_m: the search asks this much more ZMP margin [m].
        n_sobol: scrambled-Sobol starts (a power of 2).
        n_refine: how many of the best starts Nelder-Mead refines.
        maxfev: evaluations per local run.
        local_method: ``"Nelder-Mead"`` or ``"Powell"`` (``scipy.optimize.minimize``, bounded).
        n_confirm: candidates confirmed at ``confirm_dt`` at most.
        H_range: bounds of the hip height H [m].
        mu_range: bounds of mu (the hip's dip at Th).
        beta_range: bounds of beta = Td / Tc.
        seed: seed of the Sobol sample.
        force_split: the force distribution of every evaluation (``heubr_gait.force_distributions``).
    """

    search_dt: float = 0.01
    confirm_dt: float = 1e-3
    safety: float = 0.02
    margin_safety_m: float = 0.006
    n_sobol: int = 16
    n_refine: int = 2
    maxfev: int = 120
    local_method: str = "Nelder-Mead"
    n_confirm: int = 3
    H_range: tuple[float, float] = (0.70, 1.08)
    mu_range: tuple[float, float] = (0.85, 1.0)
    beta_range: tuple[float, float] = (0.15, 0.85)
    seed: int = 20240611
    force_split: str = DEFAULT_FORCE_DISTRIBUTION

    def __post_init__(self) -> None:
        force_distribution(self.force_split)  # a known name
        if not 0 < self.search_dt < 1 or not 0 < self.confirm_dt < 1:
            raise InvalidParameter("search_dt/confirm_dt", (self.search_dt, self.confirm_dt), "must be in (0, 1) s")
        if not 0 <= self.safety < 0.5:
            raise InvalidParameter("safety", self.safety, "0 <= safety < 0.5")
        for name in ("n_sobol", "n_refine", "maxfev", "n_confirm"):
            if getattr(self, name) < 0:
                raise InvalidParameter(name, getattr(self, name), "must be >= 0")
        if self.local_method not in ("Nelder-Mead", "Powell"):
            raise InvalidParameter("local_method", self.local_method, "must be 'Nelder-Mead' or 'Powell'")
        if self.n_sobol and self.n_sobol & (self.n_sobol - 1):
            raise InvalidParameter("n_sobol", self.n_sobol, "must be 0 or a power of 2")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return dataclasses.asdict(self)


QUICK_SETTINGS = SearchSettings(n_sobol=8, n_refine=1, maxfev=80, n_confirm=2)
"""A lighter search for ``--quick``."""


class SearchSpace:
    """The free parameters of one gait at one ``(D, Tc)``, mapped from the unit box ``[0, 1]^n``.

    ``x_h1, x_h3`` span ``[-D/2, D/2]``; ``varphi1`` ``(alpha - pi/2, 0)``;
    ``psi1`` ``(-alpha, pi/2 - alpha)`` and ``phi1`` a fraction of the way from
    ``-alpha`` to ``psi1``; ``gamma`` ``(-pi, -pi/2)``; H, mu, beta the
    settings' ranges. Every point of the box is a valid :class:`GaitParameters`.

    On another robot (``robot``, a :class:`~heubr_gait.robots.Robot`) the fixed parameters are
    the gait's defaults scaled to it (:func:`heubr_gait.cases.scaled_parameters`), ``alpha`` is
    its heel bar's angle and the rear foot's bounds (``psi1``, ``phi1``) use its ball bar's
    (``alpha_ball``); the H range is the settings' (scaled by :func:`search_box`).
    """

    def __init__(self, gait: str, D: float, Tc: float, settings: SearchSettings, robot: Any = None) -> None:
        self.gait = check_gait(gait)
        self.D, self.Tc = float(D), float(Tc)
        self.names = FREE_PARAMETERS[self.gait]
        self._defaults = _robot_defaults(self.gait, robot)
        self.base = self._defaults.replace(D=self.D, Tc=self.Tc, dt=settings.confirm_dt, x_h1=0.0, x_h3=0.0)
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
        }
        self._alpha = self.base.ball_alpha  # phi1's lower bound: the rear foot turns about its ball

    @property
    def dim(self) -> int:
        """Number of free parameters."""
        return len(self.names)

    def values(self, u: np.ndarray) -> dict[str, float]:
        """Parameter values at box point ``u``."""
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        out: dict[str, float] = {}
        for name, ui in zip(self.names, u, strict=True):
            if name == "phi1":
                continue
            lo, hi = self._linear[name]
            out[name] = float(lo + ui * (hi - lo))
        if "phi1" in self.names:
            lo = -self._alpha + _EDGE
            w = float(u[self.names.index("phi1")])
            out["phi1"] = lo + w * (out["psi1"] - _EDGE - lo)
        return out

    def params(self, u: np.ndarray) -> GaitParameters:
        """The gait parameters at box point ``u``."""
        return self.base.replace(**self.values(u))

    def point(self, params: GaitParameters) -> np.ndarray:
        """The box point of ``params`` (clipped into the box)."""
        u = np.empty(self.dim)
        for i, name in enumerate(self.names):
            value = getattr(params, name)
            if name == "phi1":
                lo = -self._alpha + _EDGE
                span = params.psi1 - _EDGE - lo
                u[i] = (value - lo) / span if span > 0 else 0.0
            else:
                lo, hi = self._linear[name]
                u[i] = (value - lo) / (hi - lo)
        return np.clip(u, 0.0, 1.0)

    def default_point(self) -> np.ndarray:
        """The gait's defaults (``x_h`` scaled to this D) as a box point."""
        d = self._defaults
        scale = self.D / d.D
        return self.point(d.replace(D=self.D, x_h1=d.x_h1 * scale, x_h3=d.x_h3 * scale))


def _robot_defaults(gait: str, robot: Any) -> GaitParameters:
    """The gait's defaults on ``robot`` (HEUBR_1's if None; scaled by :func:`heubr_gait.cases.scaled_parameters`)."""
    if robot is None or robot.name == "heubr1":
        return defaults_for(gait)
    from heubr_gait.cases import scaled_parameters

    return scaled_parameters(defaults_for(gait), robot)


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


@dataclass(frozen=True)
class Evaluation:
    """One candidate evaluated: its merit, and its limit check (None when it could not be planned)."""

    merit: float
    check: LimitCheck | None
    failure: str | None = None
    detail: str = ""

    @property
    def binding(self) -> str | None:
        """The limit that fails: ``"reach"``, ``"ground clearance"``, a limit name, or None."""
        if self.failure is not None:
            return self.failure
        return self.check.binding if self.check is not None else None


def evaluate(
    gait: str,
    params: GaitParameters,
    limits: Limits,
    dt: float,
    robot: Any = None,
    force_split: str = DEFAULT_FORCE_DISTRIBUTION,
) -> Evaluation:
    """Plan and analyse one candidate (``run_case``, the comparison's code path) and rank it."""
    try:
        case = Case(f"{gait}_candidate", gait, params)
        result = run_case(case, dt=dt, friction=limits.friction, robot=robot, force_split=force_split)
    except UnreachableStance as e:
        return Evaluation(100.0 + max(e.required_m - e.available_m, 0.0) / 0.01, None, "reach", str(e))
    except GroundPenetration as e:
        return Evaluation(100.0 + max(-e.z_m, 0.0) / 0.01, None, "ground clearance", str(e))
    check = check_case_result(result, limits)
    violation = sum(max(0.0, u - 1.0) for u in check.usage.values())
    merit = check.peak_load if violation == 0.0 else 1.0 + 49.0 * violation / (1.0 + violation)
    return Evaluation(float(merit), check)


@dataclass(frozen=True)
class PointResult:
    """The verdict at one ``(gait, D, Tc)``.

    Attributes:
        gait, D [m], Tc [s]: the point.
        feasible: the confirmed (``confirm_dt``) verdict.
        params: the chosen parameters (feasible: the confirmed ones; else the best candidate), or None.
        peak_load: their peak normalised load at ``confirm_dt`` (NaN if not planned).
        binding: None when feasible, else the limit that binds.
        usage: the limits most used at the reported point (name -> ratio).
        min_zmp_margin_m: least ZMP margin at the reported point [m].
        evaluations: coarse evaluations spent; confirmations: runs at ``confirm_dt``.
        u: the box point of ``params`` (warm start of the neighbour).
    """

    gait: str
    D: float
    Tc: float
    feasible: bool
    params: dict[str, Any] | None
    peak_load: float
    binding: str | None
    usage: dict[str, float] = field(default_factory=dict)
    min_zmp_margin_m: float = math.nan
    evaluations: int = 0
    confirmations: int = 0
    u: tuple[float, ...] | None = None
    detail: str = ""

    @property
    def speed_mps(self) -> float:
        """Walking speed D / Tc [m/s]."""
        return self.D / self.Tc

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (a point of envelope.json)."""
        return {
            "D": self.D,
            "Tc": self.Tc,
            "speed_mps": self.speed_mps,
            "feasible": self.feasible,
            "params": self.params,
            "peak_load": None if not math.isfinite(self.peak_load) else self.peak_load,
            "binding": self.binding,
            "usage": self.usage,
            "min_zmp_margin_m": None if not math.isfinite(self.min_zmp_margin_m) else self.min_zmp_margin_m,
            "evaluations": self.evaluations,
            "confirmations": self.confirmations,
            "u": list(self.u) if self.u is not None else None,
            "detail": self.detail,
        }

    @classmethod
    def from_dict(cls, gait: str, d: dict[str, Any]) -> PointResult:
        """Inverse of :meth:`to_dict`."""
        return cls(
            gait=gait,
            D=d["D"],
            Tc=d["Tc"],
            feasible=d["feasible"],
            params=d["params"],
            peak_load=math.nan if d["peak_load"] is None else d["peak_load"],
            binding=d["binding"],
            usage=d["usage"],
            min_zmp_margin_m=math.nan if d["min_zmp_margin_m"] is None else d["min_zmp_margin_m"],
            evaluations=d["evaluations"],
            confirmations=d["confirmations"],
            u=None if d["u"] is None else tuple(d["u"]),
            detail=d.get("detail", ""),
        )


def params_record(params: GaitParameters) -> dict[str, Any]:
    """The gait parameters as a JSON-ready dict (every field; ``Th`` None means Td / 2)."""
    return dataclasses.asdict(params)


def _point_seed(gait: str, D: float, Tc: float, seed: int) -> int:
    return zlib.crc32(f"{gait}:{D:.6f}:{Tc:.6f}:{seed}".encode())


def search_point(
    gait: str,
    D: float,
    Tc: float,
    limits: Limits,
    settings: SearchSettings = SearchSettings(),  # noqa: B008 - frozen, immutable
    warm: Sequence[Sequence[float]] = (),
    robot: Any = None,
) -> PointResult:
    """Search the gait's free parameters at ``(D, Tc)`` and confirm the best at ``confirm_dt``.

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        D: step length [m]; Tc: cycle time [s].
        limits: the limits every gait must respect.
        settings: search effort and safety factors.
        warm: box points to start from as well (e.g. the neighbour's best).
        robot: the :class:`~heubr_gait.robots.Robot` (HEUBR_1 if None).
    """
    from heubr_gait.robots import robot as robot_named

    robot = robot or robot_named()
    space = SearchSpace(gait, D, Tc, settings, robot)
    strict = tightened(limits, settings.safety, settings.margin_safety_m)
    seen: dict[bytes, tuple[np.ndarray, Evaluation]] = {}

    def coarse(u: np.ndarray) -> float:
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        key = np.round(u, 12).tobytes()
        if key not in seen:
            seen[key] = (u, evaluate(gait, space.params(u), strict, settings.search_dt, robot, settings.force_split))
        return seen[key][1].merit

    starts = [np.asarray(w, float) for w in warm if len(w) == space.dim] + [space.default_point()]
    if settings.n_sobol:
        sobol = qmc.Sobol(space.dim, scramble=True, seed=_point_seed(gait, D, Tc, settings.seed))
        starts += list(sobol.random(settings.n_sobol))
    ranked = sorted(starts, key=coarse)
    for u0 in ranked[: settings.n_refine]:
        if settings.local_method == "Powell":
            options: dict[str, Any] = {"maxfev": settings.maxfev, "xtol": 1e-3, "ftol": 1e-4}
        else:
            options = {"maxfev": settings.maxfev, "xatol": 1e-3, "fatol": 1e-4, "initial_simplex": _simplex(u0)}
        minimize(coarse, u0, method=settings.local_method, bounds=[(0.0, 1.0)] * space.dim, options=options)
    candidates = sorted(seen.values(), key=lambda item: item[1].merit)
    n_coarse = len(seen)
    planned = [c for c in candidates if c[1].check is not None]
    if not planned:
        best_u, best = candidates[0]
        return PointResult(
            gait,
            space.D,
            space.Tc,
            False,
            params_record(space.params(best_u)),
            math.nan,
            best.binding,
            {},
            math.nan,
            n_coarse,
            0,
            tuple(map(float, best_u)),
            best.detail,
        )
    first: tuple[np.ndarray, Evaluation] | None = None
    n_confirm = 0
    for u, _ in _distinct(planned, settings.n_confirm):
        n_confirm += 1
        ev = evaluate(gait, space.params(u), limits, settings.confirm_dt, robot, settings.force_split)
        first = first or (u, ev)
        if ev.check is not None and ev.check.feasible:
            return _result(gait, space, u, ev, True, n_coarse, n_confirm)
    assert first is not None
    return _result(gait, space, first[0], first[1], False, n_coarse, n_confirm)


def _result(
    gait: str, space: SearchSpace, u: np.ndarray, ev: Evaluation, feasible: bool, n: int, n_confirm: int
) -> PointResult:
    check = ev.check
    usage = dict(check.worst(4)) if check is not None else {}
    return PointResult(
        gait,
        space.D,
        space.Tc,
        feasible,
        params_record(space.params(u)),
        check.peak_load if check is not None else math.nan,
        None if feasible else ev.binding,
        usage,
        check.min_zmp_margin_m if check is not None else math.nan,
        n,
        n_confirm,
        tuple(map(float, u)),
        ev.detail,
    )


def _distinct(cands: list[tuple[np.ndarray, Evaluation]], n: int) -> list[tuple[np.ndarray, Evaluation]]:
    """Up to ``n`` candidates, best first, at least 0.02 apart in the box."""
    out: list[tuple[np.ndarray, Evaluation]] = []
    for u, ev in cands:
        if all(np.max(np.abs(u - w)) > 0.02 for w, _ in out):
            out.append((u, ev))
        if len(out) == n:
            break
    return out


def _simplex(u0: np.ndarray, step: float = 0.08) -> np.ndarray:
    """A Nelder-Mead start simplex around ``u0`` that stays in the unit box."""
    n = len(u0)
    simplex = np.tile(u0, (n + 1, 1))
    for i in range(n):
        simplex[i + 1, i] = u0[i] + step if u0[i] + step <= 1.0 else u0[i] - step
    return simplex


def sweep_row(
    gait: str,
    Tc: float,
    Ds: Sequence[float],
    limits: Limits,
    settings: SearchSettings = SearchSettings(),  # noqa: B008
    on_point: Callable[[PointResult], None] | None = None,
    robot_name: str = "heubr1",
) -> list[PointResult]:
    """Every ``D`` of one ``(gait, Tc)`` row, in order, each warm-started from the previous one's best.

    A row is the unit of parallel work and of caching: its results depend on
    its inputs only, so any scheduler gives the same numbers. ``robot_name``: the
    robot (:func:`heubr_gait.robots.robot`), built here, in the worker, from its name.
    """
    from heubr_gait.robots import robot as robot_named

    robot = robot_named(robot_name)
    out: list[PointResult] = []
    for D in Ds:
        warm = [out[-1].u] if out and out[-1].u is not None and out[-1].params is not None else []
        point = search_point(gait, D, Tc, limits, settings, warm=warm, robot=robot)
        out.append(point)
        if on_point is not None:
            on_point(point)
    return out


# ---------------------------------------------------------------- the sweep
DEFAULT_D: tuple[float, ...] = tuple(round(0.2 + 0.05 * i, 10) for i in range(13))
"""Default step lengths [m]: 0.20, 0.25, ..., 0.80."""
DEFAULT_TC: tuple[float, ...] = (0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
"""Default cycle times [s]."""
QUICK_D: tuple[float, ...] = (0.2, 0.4, 0.6, 0.8)
QUICK_TC: tuple[float, ...] = (1.0, 2.0, 3.0)
REFERENCE_TC = 2.0
"""The cycle time of the paper's cases [s]: ``max_D_at_Tc2_m`` is taken there (HEUBR_1)."""
GRID_DIGITS = 4
"""Scaled grid values and H bounds are rounded to this many decimals (0.1 mm, 0.1 ms)."""


@dataclass(frozen=True)
class SearchBox:
    """The default grid and H range of one robot, scaled from HEUBR_1's by its leg length.

    With ``k`` = the robot's hip-to-ankle leg length over HEUBR_1's
    (:func:`heubr_gait.cases.leg_ratio`; Talos 0.705, G1 0.637): step lengths ``D`` and the
    hip height range ``H_range`` times ``k``, cycle times ``Tc`` and the reference cycle time
    times ``sqrt(k)`` (the same Froude number, as the scaled paper cases), each rounded to
    :data:`GRID_DIGITS` decimals; ``mu`` and ``beta`` (ratios) and the angle bounds (from the
    robot's own foot, :class:`SearchSpace`) are not scaled. HEUBR_1's box is the unscaled one.

    Attributes:
        D: step lengths [m]; Tc: cycle times [s]; settings: the settings with ``H_range`` [m]
        scaled; reference_Tc: the paper's 2 s scaled [s].
    """

    D: tuple[float, ...]
    Tc: tuple[float, ...]
    settings: SearchSettings
    reference_Tc: float


def search_box(robot: Any, D: Sequence[float], Tc: Sequence[float], settings: SearchSettings) -> SearchBox:
    """HEUBR_1's grid ``D`` [m], ``Tc`` [s] and ``settings.H_range`` [m] scaled to ``robot`` (:class:`SearchBox`)."""
    from heubr_gait.cases import leg_ratio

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
    )


def _robot_title(name: str) -> str:
    from heubr_gait.robots import robot

    return robot(name).title


@dataclass(frozen=True)
class Grid:
    """The sweep's grid: step lengths ``D`` [m] and cycle times ``Tc`` [s], validated."""

    D: tuple[float, ...]
    Tc: tuple[float, ...]
    gaits: tuple[str, ...] = ("A", "B", "C")

    def __post_init__(self) -> None:
        for name, values, unit in (("D", self.D, "m"), ("Tc", self.Tc, "s")):
            if len(values) == 0:
                raise InvalidParameter(name, list(values), f"the grid needs at least one {name} value [{unit}]")
            for x in values:
                if isinstance(x, bool) or not isinstance(x, (int, float)) or not (math.isfinite(x) and x > 0):
                    raise InvalidParameter(name, x, f"every {name} must be a finite number > 0 {unit}")
            if len(set(values)) != len(values):
                raise InvalidParameter(name, list(values), f"{name} values must be distinct")
        if not self.gaits:
            raise InvalidParameter("gaits", [], "at least one of ['A', 'B', 'C']")
        for g in self.gaits:
            check_gait(g)
        object.__setattr__(self, "D", tuple(sorted(float(x) for x in self.D)))
        object.__setattr__(self, "Tc", tuple(sorted(float(x) for x in self.Tc)))

    @property
    def rows(self) -> list[tuple[str, float]]:
        """The units of work: one ``(gait, Tc)`` per row."""
        return [(g, tc) for g in self.gaits for tc in self.Tc]

    @property
    def n_points(self) -> int:
        """Number of (gait, D, Tc) points."""
        return len(self.gaits) * len(self.D) * len(self.Tc)


def code_version() -> str:
    """SHA-256 of every other module of the package, of the URDF and of this module's search code.

    The cache is stale when it changes; the report writers are left out, so
    rewording a report keeps the cache.
    """
    import hashlib
    from pathlib import Path

    from heubr_gait.model import default_urdf_path

    h = hashlib.sha256()
    here = Path(__file__).resolve().parent
    for path in sorted([*here.glob("*.py"), *here.glob("robots/*.py")]):
        if path.name != "envelope.py":
            h.update(path.name.encode())
            h.update(path.read_bytes())
    h.update(default_urdf_path().read_bytes())
    import inspect

    for obj in (
        SearchSettings,
        SearchSpace,
        tightened,
        Evaluation,
        evaluate,
        PointResult,
        search_point,
        _result,
        _distinct,
        _simplex,
        sweep_row,
        _row_task,
    ):
        h.update(inspect.getsource(obj).encode())
    return h.hexdigest()


def robot_fingerprint(robot_name: str) -> str:
    """SHA-256 of the robot's name and planar URDF (a row of another robot is another row)."""
    import hashlib

    from heubr_gait.robots import robot

    return hashlib.sha256(robot_name.encode() + b"\0" + robot(robot_name).urdf_path().read_bytes()).hexdigest()


def row_key(
    gait: str,
    Tc: float,
    Ds: Sequence[float],
    limits: Limits,
    settings: SearchSettings,
    version: str,
    robot_name: str = "heubr1",
) -> str:
    """Cache key of one row: a hash of every input (the robot's name and URDF too) and of the code version."""
    import hashlib
    import json

    text = json.dumps(
        {
            "robot": robot_fingerprint(robot_name),
            "gait": gait,
            "Tc": Tc,
            "D": list(Ds),
            "limits": limits.fingerprint(),
            "settings": settings.to_dict(),
            "code": version,
        },
        sort_keys=True,
    )
    return hashlib.sha256(text.encode()).hexdigest()


def _row_task(
    gait: str, Tc: float, Ds: Sequence[float], limits: Limits, settings: SearchSettings, robot_name: str = "heubr1"
) -> list[dict]:
    """A row as JSON-ready dicts (what workers send back and the cache stores); the robot travels by name."""
    return [p.to_dict() for p in sweep_row(gait, Tc, Ds, limits, settings, robot_name=robot_name)]


@dataclass(frozen=True)
class Envelope:
    """Results of a sweep: every point of every gait, and what follows from them.

    ``robot``: the robot's name; ``reference_Tc``: the cycle time [s] at which the longest
    step is compared (the paper's 2 s, scaled by ``sqrt(k)`` for another robot).
    """

    grid: Grid
    limits: Limits
    settings: SearchSettings
    points: dict[str, list[PointResult]]
    robot: str = "heubr1"
    reference_Tc: float = REFERENCE_TC

    def feasible(self, gait: str) -> list[PointResult]:
        """The feasible points of a gait."""
        return [p for p in self.points[gait] if p.feasible]

    def max_D_at(self, gait: str, Tc: float | None = None) -> float | None:
        """Largest feasible D [m] at cycle time ``Tc`` (default :attr:`reference_Tc`; None: none feasible,
        or Tc not in the grid)."""
        Tc = self.reference_Tc if Tc is None else Tc
        ds = [p.D for p in self.feasible(gait) if abs(p.Tc - Tc) < 1e-9]
        return max(ds) if ds else None

    def max_speed(self, gait: str) -> PointResult | None:
        """The feasible point with the highest walking speed D / Tc (ties: the longer step)."""
        pts = self.feasible(gait)
        return max(pts, key=lambda p: (round(p.speed_mps, 12), p.D)) if pts else None

    def max_D(self, gait: str) -> float | None:
        """Largest feasible D at any Tc [m]."""
        pts = self.feasible(gait)
        return max(p.D for p in pts) if pts else None

    def binding_counts(self, gait: str) -> dict[str, int]:
        """How many infeasible points each limit binds."""
        out: dict[str, int] = {}
        for p in self.points[gait]:
            if not p.feasible:
                key = p.binding or "?"
                out[key] = out.get(key, 0) + 1
        return dict(sorted(out.items(), key=lambda kv: (-kv[1], kv[0])))

    def verdict(self) -> dict[str, Any]:
        """Gait C against A and B: step at Tc = 2 s and top speed, as numbers (None where undefined)."""
        out: dict[str, Any] = {}
        for other in ("A", "B"):
            if "C" not in self.points or other not in self.points:
                continue
            dc, do = self.max_D_at("C"), self.max_D_at(other)
            sc, so = self.max_speed("C"), self.max_speed(other)
            out[f"C_vs_{other}"] = {
                "max_D_at_Tc2_m": {"C": dc, other: do},
                "step_gain_m": None if dc is None or do is None else dc - do,
                "step_gain_pct": None if dc is None or not do else 100.0 * (dc / do - 1.0),
                "max_speed_mps": {"C": sc.speed_mps if sc else None, other: so.speed_mps if so else None},
                "speed_gain_mps": None if sc is None or so is None else sc.speed_mps - so.speed_mps,
                "speed_gain_pct": None if sc is None or so is None else 100.0 * (sc.speed_mps / so.speed_mps - 1.0),
            }
        return out

    def to_dict(self) -> dict[str, Any]:
        """envelope.json as a dict (deterministic: no timings)."""
        gaits: dict[str, Any] = {}
        for g, pts in self.points.items():
            best = self.max_speed(g)
            gaits[g] = {
                "free_parameters": list(FREE_PARAMETERS[g]),
                "max_D_at_Tc2_m": self.max_D_at(g),
                "max_D_m": self.max_D(g),
                "max_speed_mps": best.speed_mps if best else None,
                "max_speed_point": {"D": best.D, "Tc": best.Tc} if best else None,
                "n_feasible": len(self.feasible(g)),
                "binding_counts": self.binding_counts(g),
                "points": [p.to_dict() for p in pts],
            }
        return {
            "robot": self.robot,
            "reference_Tc_s": self.reference_Tc,
            "limits": self.limits.to_dict(),
            "grid": {"D": list(self.grid.D), "Tc": list(self.grid.Tc), "gaits": list(self.grid.gaits)},
            "search": {
                **self.settings.to_dict(),
                "method": "multi-start local search: gait defaults, the neighbour's best (warm start) and a "
                "scrambled Sobol sample ranked by a merit at search_dt with tightened limits; Nelder-Mead "
                "(scipy.optimize.minimize) refines the best; candidates confirmed by run_case at confirm_dt; "
                "one repair pass re-searches infeasible points from their feasible grid neighbours",
                "verdict_dt": self.settings.confirm_dt,
            },
            "gaits": gaits,
            "verdict": self.verdict(),
        }


def run_envelope(
    grid: Grid,
    limits: Limits,
    settings: SearchSettings = SearchSettings(),  # noqa: B008
    jobs: int | None = None,
    scheduler: str | None = None,
    cache_dir: Any = None,
    on_row: Callable[[int], None] | None = None,
    robot_name: str = "heubr1",
    reference_Tc: float = REFERENCE_TC,
) -> Envelope:
    """Sweep every row of ``grid``, in parallel, with a per-row cache.

    Args:
        grid: the points.
        limits: the limits every gait must respect.
        settings: search effort.
        jobs: local worker processes (default: the machine's cores); 1 runs in this process.
        scheduler: address of a Dask distributed scheduler; if given the rows run there.
        cache_dir: folder of the per-row cache (None: no cache).
        on_row: called with the number of points of each finished row (progress).
        robot_name: the robot (:func:`heubr_gait.robots.robot`); workers get the name and build it.
        reference_Tc: cycle time [s] of the longest-step comparison (:attr:`Envelope.reference_Tc`).

    Raises:
        SchedulerUnavailable: the scheduler cannot be reached.
    """
    import json
    import os
    from pathlib import Path

    from heubr_gait.files import write_atomic

    version = code_version()
    rows = grid.rows
    results: dict[tuple[str, float], list[dict]] = {}
    cache = Path(cache_dir) if cache_dir is not None else None
    todo = []
    for gait, tc in rows:
        key = row_key(gait, tc, grid.D, limits, settings, version, robot_name)
        path = cache / f"row-{key}.json" if cache else None
        if path is not None and path.is_file():
            try:
                results[(gait, tc)] = json.loads(path.read_text())["points"]
                if on_row:
                    on_row(len(grid.D))
                continue
            except (OSError, ValueError, KeyError):
                pass  # a damaged cache entry is recomputed
        todo.append((gait, tc, path))

    def store(gait: str, tc: float, path: Any, points: list[dict]) -> None:
        results[(gait, tc)] = points
        if path is not None:
            write_atomic(path, json.dumps({"gait": gait, "Tc": tc, "points": points}) + "\n")
        if on_row:
            on_row(len(points))

    if todo and scheduler is not None:
        _run_dask(scheduler, todo, grid, limits, settings, store, robot_name)
    elif todo:
        n_jobs = jobs or os.cpu_count() or 1
        if n_jobs == 1 or len(todo) == 1:
            for gait, tc, path in todo:
                store(gait, tc, path, _row_task(gait, tc, grid.D, limits, settings, robot_name))
        else:
            from concurrent.futures import ProcessPoolExecutor, as_completed

            with ProcessPoolExecutor(max_workers=min(n_jobs, len(todo))) as pool:
                futures = {
                    pool.submit(_row_task, g, tc, grid.D, limits, settings, robot_name): (g, tc, p) for g, tc, p in todo
                }
                for fut in as_completed(futures):
                    g, tc, p = futures[fut]
                    store(g, tc, p, fut.result())
    points = {
        g: sorted((PointResult.from_dict(g, d) for tc in grid.Tc for d in results[(g, tc)]), key=lambda p: (p.D, p.Tc))
        for g in grid.gaits
    }
    points = repair_holes(points, grid, limits, settings, version, jobs=jobs, cache_dir=cache, robot_name=robot_name)
    return Envelope(grid, limits, settings, points, robot_name, reference_Tc)


def _grid_neighbours(grid: Grid, D: float, Tc: float) -> list[tuple[float, float]]:
    """The grid points next to ``(D, Tc)`` along D and along Tc."""
    iD = min(range(len(grid.D)), key=lambda i: abs(grid.D[i] - D))
    iT = min(range(len(grid.Tc)), key=lambda i: abs(grid.Tc[i] - Tc))
    out = []
    for dj, dk in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        j, k = iD + dj, iT + dk
        if 0 <= j < len(grid.D) and 0 <= k < len(grid.Tc):
            out.append((grid.D[j], grid.Tc[k]))
    return out


def _repair_task(
    gait: str,
    D: float,
    Tc: float,
    warm: list[list[float]],
    limits: Limits,
    settings: SearchSettings,
    robot_name: str = "heubr1",
) -> dict[str, Any]:
    from heubr_gait.robots import robot

    return search_point(gait, D, Tc, limits, settings, warm=warm, robot=robot(robot_name)).to_dict()


def repair_holes(
    points: dict[str, list[PointResult]],
    grid: Grid,
    limits: Limits,
    settings: SearchSettings,
    version: str,
    jobs: int | None = None,
    cache_dir: Any = None,
    robot_name: str = "heubr1",
) -> dict[str, list[PointResult]]:
    """One second pass over the infeasible points that have a feasible neighbour on the grid.

    The row sweep warm-starts only along D; a point can be missed although its
    neighbour in Tc (or the next D) is feasible with parameters that would do.
    Each such point is searched again with every feasible neighbour's parameters
    as extra starts (same search, same 1 ms confirmation); a point that becomes
    feasible replaces the first verdict, the others keep it. Deterministic (its
    inputs are the rows' results), so local and Dask sweeps stay identical; it
    runs on the local cores and is cached in ``cache_dir`` like the rows.
    """
    import hashlib
    import json
    import os
    from pathlib import Path

    from heubr_gait.files import write_atomic

    tasks: list[tuple[str, float, float, list[list[float]]]] = []
    for g, pts in points.items():
        by = {(round(p.D, 9), round(p.Tc, 9)): p for p in pts}
        for p in pts:
            if p.feasible:
                continue
            warm = []
            for nD, nT in _grid_neighbours(grid, p.D, p.Tc):
                n = by.get((round(nD, 9), round(nT, 9)))
                if n is not None and n.feasible and n.u is not None:
                    warm.append(list(n.u))
            if warm:
                tasks.append((g, p.D, p.Tc, warm))
    if not tasks:
        return points
    key = hashlib.sha256(
        json.dumps(
            {
                "tasks": tasks,
                "limits": limits.fingerprint(),
                "settings": settings.to_dict(),
                "code": version,
                "robot": robot_fingerprint(robot_name),
            },
            sort_keys=True,
        ).encode()
    ).hexdigest()
    path = Path(cache_dir) / f"repair-{key}.json" if cache_dir is not None else None
    repaired: list[dict[str, Any]] | None = None
    if path is not None and path.is_file():
        try:
            repaired = json.loads(path.read_text())["points"]
        except (OSError, ValueError, KeyError):
            repaired = None
    if repaired is None:
        n_jobs = jobs or os.cpu_count() or 1
        if n_jobs == 1:
            repaired = [_repair_task(g, D, Tc, w, limits, settings, robot_name) for g, D, Tc, w in tasks]
        else:
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(max_workers=min(n_jobs, len(tasks))) as pool:
                futures = [
                    pool.submit(_repair_task, g, D, Tc, w, limits, settings, robot_name) for g, D, Tc, w in tasks
                ]
                repaired = [f.result() for f in futures]
        if path is not None:
            write_atomic(path, json.dumps({"points": repaired}) + "\n")
    out = {g: list(pts) for g, pts in points.items()}
    for (g, D, Tc, _), record in zip(tasks, repaired, strict=True):
        if not record["feasible"]:
            continue
        index = next(i for i, p in enumerate(out[g]) if abs(p.D - D) < 1e-9 and abs(p.Tc - Tc) < 1e-9)
        out[g][index] = PointResult.from_dict(g, record)
    return out


class SchedulerUnavailable(Exception):
    """The Dask scheduler cannot be reached."""


def _run_dask(
    address: str,
    todo: list,
    grid: Grid,
    limits: Limits,
    settings: SearchSettings,
    store: Callable,
    robot_name: str = "heubr1",
) -> None:
    from distributed import Client, as_completed

    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as e:
        raise SchedulerUnavailable(f"cannot connect to the Dask scheduler at {address!r} ({e})") from e
    try:
        futures = {
            client.submit(
                _row_task, g, tc, grid.D, limits, settings, robot_name, pure=False, key=f"envelope-row-{g}-{tc}-{i}"
            ): (
                g,
                tc,
                p,
            )
            for i, (g, tc, p) in enumerate(todo)
        }
        for fut in as_completed(list(futures)):
            g, tc, p = futures[fut]
            store(g, tc, p, fut.result())
    finally:
        client.close()


# ---------------------------------------------------------------- reports
GAIT_STYLE: dict[str, tuple[str, str]] = {"A": ("tab:blue", "s"), "B": ("tab:orange", "^"), "C": ("tab:green", "o")}


def plot_envelope(envelope: Envelope, ax: Any) -> Any:
    """Feasible points of every gait, D [m] against walking speed D / Tc [m/s], on ``ax`` (returned).

    Each gait's feasible points are markers and the upper edge of its region
    (the highest feasible speed at each D) a line; infeasible points are grey dots.
    """
    shift = {"A": -0.008, "B": 0.0, "C": 0.008}
    everything = [p for pts in envelope.points.values() for p in pts]
    bad = [p for p in everything if not any(q.feasible for q in everything if q.D == p.D and q.Tc == p.Tc)]
    if bad:
        ax.scatter([p.D for p in bad], [p.speed_mps for p in bad], s=8, c="0.8", label="no gait feasible")
    for g, pts in envelope.points.items():
        color, marker = GAIT_STYLE.get(g, ("k", "x"))
        ok = [p for p in pts if p.feasible]
        ax.scatter(
            [p.D + shift.get(g, 0) for p in ok],
            [p.speed_mps for p in ok],
            s=28,
            c=color,
            marker=marker,
            alpha=0.8,
            label=f"gait {g} feasible ({len(ok)})",
        )
        ds = sorted({p.D for p in ok})
        ax.plot(ds, [max(p.speed_mps for p in ok if p.D == d) for d in ds], color=color, lw=1.5)
    ax.set_xlabel("step length D [m]")
    ax.set_ylabel("walking speed D / Tc [m/s]")
    ax.set_title("Feasible step and speed under the same joint limits")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    return ax


def write_figure(envelope: Envelope, path: Any) -> Any:
    """Write the envelope figure (PNG, Agg, no display) and return the path."""
    from pathlib import Path

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from heubr_gait.files import write_figure

    fig = Figure(figsize=(7.5, 5.0), dpi=120)
    FigureCanvasAgg(fig)
    plot_envelope(envelope, fig.add_subplot(1, 1, 1))
    fig.tight_layout()
    return write_figure(fig, Path(path))


def _fmt(x: float | None, unit: str, digits: int = 2) -> str:
    return "none feasible" if x is None else f"{x:.{digits}f} {unit}"


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{x:+.0f} %"


def limits_sentence(limits: Limits) -> str:
    """The limits in one sentence (for the verdict)."""
    kinds: dict[str, str] = {}
    for name, lim in limits.joints.items():
        kind = name.split("_", 1)[1].replace("_joint", "")
        text = f"{kind} [{lim.lower_rad:g}, {lim.upper_rad:g}] rad, {lim.velocity_radps:g} rad/s, {lim.effort_nm:g} N m"
        kinds.setdefault(kind, text)
        if kinds[kind] != text:
            kinds[kind] = f"{name}: {text}"  # the two sides differ
    return (
        "; ".join(kinds.values())
        + f"; ZMP at least {limits.min_zmp_margin_m * 1000:g} mm inside the support; friction {limits.friction:g}"
    )


def verdict_text(envelope: Envelope) -> str:
    """The verdict paragraph: how much longer a step and how much faster a walk gait C allows than A and B."""
    v = envelope.verdict()
    if not v:
        return "The verdict needs gait C and at least one of A, B in the sweep."
    parts = []
    for other in ("A", "B"):
        key = f"C_vs_{other}"
        if key not in v:
            continue
        r = v[key]
        dc, do = r["max_D_at_Tc2_m"]["C"], r["max_D_at_Tc2_m"][other]
        sc, so = r["max_speed_mps"]["C"], r["max_speed_mps"][other]
        parts.append(
            f"against gait {other}: longest step at Tc = {envelope.reference_Tc:g} s {_fmt(dc, 'm')} (C) vs "
            f"{_fmt(do, 'm')} ({other}), "
            f"{_pct(r['step_gain_pct'])}; top speed {_fmt(sc, 'm/s')} (C) vs {_fmt(so, 'm/s')} ({other}), "
            f"{_pct(r['speed_gain_pct'])}"
        )
    grid = envelope.grid
    return (
        "Under the same limits (" + limits_sentence(envelope.limits) + "), on the grid D "
        f"{grid.D[0]:g}-{grid.D[-1]:g} m ({len(grid.D)} values), Tc {grid.Tc[0]:g}-{grid.Tc[-1]:g} s "
        f"({len(grid.Tc)} values), gait C (driven toe) does "
        + "; ".join(parts)
        + ". For comparison, the toe-joint literature reports about 80 % faster walking with toe joints on the "
        "humanoid H6 (Nishiwaki et al. 2002). The envelope is what the search found (a lower bound) at the "
        "grid's resolution, every feasible point confirmed at 1 ms."
    )


def envelope_markdown(envelope: Envelope, figure: str | None = "envelope.png", wall_s: float | None = None) -> str:
    """envelope.md: limits, summary, verdict, and the grid of verdicts per gait."""
    g = envelope.grid
    out = [f"# Step and speed envelope of gaits A, B and C: {_robot_title(envelope.robot)}\n"]
    out.append("## Verdict\n")
    out.append(verdict_text(envelope) + "\n")
    out.append("## Summary\n")
    out.append(
        f"| gait | feasible points | longest step at Tc = {envelope.reference_Tc:g} s | longest step "
        "| top speed (D, Tc) |"
    )
    out.append("|---|---|---|---|---|")
    for gait in g.gaits:
        best = envelope.max_speed(gait)
        top = f"{best.speed_mps:.3f} m/s ({best.D:g} m, {best.Tc:g} s)" if best else "none feasible"
        out.append(
            f"| {gait} | {len(envelope.feasible(gait))} / {len(envelope.points[gait])} | "
            f"{_fmt(envelope.max_D_at(gait), 'm')} | {_fmt(envelope.max_D(gait), 'm')} | {top} |"
        )
    out.append("")
    if figure:
        out.append(f"![envelope]({figure})\n")
    out.append("## Limits (the same for every gait)\n")
    out.append("| joint | lower [rad] | upper [rad] | velocity [rad/s] | effort [N m] |")
    out.append("|---|---|---|---|---|")
    for name, lim in envelope.limits.joints.items():
        out.append(f"| `{name}` | {lim.lower_rad:g} | {lim.upper_rad:g} | {lim.velocity_radps:g} | {lim.effort_nm:g} |")
    out.append(
        f"\nLeast ZMP margin {envelope.limits.min_zmp_margin_m * 1000:g} mm; friction coefficient "
        f"{envelope.limits.friction:g}; source: {envelope.limits.source}. A locked toe (gaits A and B) counts "
        "only its position: its torque is a structural reaction.\n"
    )
    s = envelope.settings
    out.append("## Search\n")
    out.append(
        "Free parameters: " + "; ".join(f"{k}: {', '.join(FREE_PARAMETERS[k])}" for k in g.gaits) + ". "
        f"Multi-start local search (gait defaults, the neighbouring D's best, {s.n_sobol} scrambled-Sobol "
        f"starts; {s.local_method} from the best {s.n_refine}, {s.maxfev} evaluations each) at dt = "
        f"{s.search_dt * 1000:g} ms with every limit tightened by {s.safety * 100:g} % and "
        f"{s.margin_safety_m * 1000:g} mm more ZMP margin; the best {s.n_confirm} candidates confirmed in turn "
        "by `run_case` at "
        f"{s.confirm_dt * 1000:g} ms against the limits as stated; then one repair pass re-searches every "
        "infeasible point that has a feasible grid neighbour, starting from the neighbours' parameters. "
        "Peak load: max over driving joints of |tau|/effort and |v|/velocity limit.\n"
    )
    if wall_s is not None:
        out.append(f"Wall time of this run: {wall_s:.0f} s.\n")
    out.append("## Every point\n")
    out.append("Cell: peak load of the chosen feasible cycle, or the binding limit of an infeasible point.\n")
    for gait in g.gaits:
        counts = ", ".join(f"{k} {n}" for k, n in envelope.binding_counts(gait).items()) or "none"
        out.append(f"### Gait {gait}\n\nBinding limits of the infeasible points: {counts}.\n")
        out.append("| D [m] \\ Tc [s] | " + " | ".join(f"{tc:g}" for tc in g.Tc) + " |")
        out.append("|---" * (len(g.Tc) + 1) + "|")
        by = {(p.D, p.Tc): p for p in envelope.points[gait]}
        for d in g.D:
            cells = []
            for tc in g.Tc:
                p = by[(d, tc)]
                cells.append(f"**{p.peak_load:.2f}**" if p.feasible else str(p.binding))
            out.append(f"| {d:g} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out) + "\n"
