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
        maxfev: evaluations per Nelder-Mead run.
        n_confirm: candidates confirmed at ``confirm_dt`` at most.
        H_range: bounds of the hip height H [m].
        mu_range: bounds of mu (the hip's dip at Th).
        beta_range: bounds of beta = Td / Tc.
        seed: seed of the Sobol sample.
    """

    search_dt: float = 0.01
    confirm_dt: float = 1e-3
    safety: float = 0.02
    margin_safety_m: float = 0.006
    n_sobol: int = 16
    n_refine: int = 2
    maxfev: int = 120
    n_confirm: int = 3
    H_range: tuple[float, float] = (0.70, 1.08)
    mu_range: tuple[float, float] = (0.85, 1.0)
    beta_range: tuple[float, float] = (0.15, 0.85)
    seed: int = 20240611

    def __post_init__(self) -> None:
        if not 0 < self.search_dt < 1 or not 0 < self.confirm_dt < 1:
            raise InvalidParameter("search_dt/confirm_dt", (self.search_dt, self.confirm_dt), "must be in (0, 1) s")
        if not 0 <= self.safety < 0.5:
            raise InvalidParameter("safety", self.safety, "0 <= safety < 0.5")
        for name in ("n_sobol", "n_refine", "maxfev", "n_confirm"):
            if getattr(self, name) < 0:
                raise InvalidParameter(name, getattr(self, name), "must be >= 0")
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
    """

    def __init__(self, gait: str, D: float, Tc: float, settings: SearchSettings) -> None:
        self.gait = check_gait(gait)
        self.D, self.Tc = float(D), float(Tc)
        self.names = FREE_PARAMETERS[self.gait]
        self.base = defaults_for(self.gait).replace(D=self.D, Tc=self.Tc, dt=settings.confirm_dt,
                                                    x_h1=0.0, x_h3=0.0)
        a = self.base.alpha
        half = 0.5 * self.D * (1 - 1e-9)
        self._linear: dict[str, tuple[float, float]] = {
            "H": settings.H_range,
            "mu": settings.mu_range,
            "beta": settings.beta_range,
            "x_h1": (-half, half),
            "x_h3": (-half, half),
            "varphi1": (a - math.pi / 2 + _EDGE, -_EDGE),
            "psi1": (-a + 2 * _EDGE, math.pi / 2 - a - _EDGE),
            "gamma": (-math.pi + _EDGE, -math.pi / 2 - _EDGE),
        }
        self._alpha = a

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
                u[i] = (value - lo) / (params.psi1 - _EDGE - lo)
            else:
                lo, hi = self._linear[name]
                u[i] = (value - lo) / (hi - lo)
        return np.clip(u, 0.0, 1.0)

    def default_point(self) -> np.ndarray:
        """The gait's defaults (``x_h`` scaled to this D) as a box point."""
        d = defaults_for(self.gait)
        scale = self.D / d.D
        return self.point(d.replace(D=self.D, x_h1=d.x_h1 * scale, x_h3=d.x_h3 * scale))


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


def evaluate(gait: str, params: GaitParameters, limits: Limits, dt: float, robot: Any = None) -> Evaluation:
    """Plan and analyse one candidate (``run_case``, the comparison's code path) and rank it."""
    try:
        result = run_case(Case(f"{gait}_candidate", gait, params), dt=dt, friction=limits.friction, robot=robot)
    except UnreachableStance as e:
        return Evaluation(100.0 + max(e.required_m - e.available_m, 0.0) / 0.01, None, "reach", str(e))
    except GroundPenetration as e:
        return Evaluation(100.0 + max(-e.z_m, 0.0) / 0.01, None, "ground clearance", str(e))
    check = check_case_result(result, limits)
    violation = sum(max(0.0, u - 1.0) for u in check.usage.values())
    merit = check.peak_load if violation == 0.0 else 1.0 + 10.0 * violation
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
        robot: a loaded Pinocchio robot (loaded if None).
    """
    from heubr_gait.model import load

    robot = robot or load()
    space = SearchSpace(gait, D, Tc, settings)
    strict = tightened(limits, settings.safety, settings.margin_safety_m)
    seen: dict[bytes, tuple[np.ndarray, Evaluation]] = {}

    def coarse(u: np.ndarray) -> float:
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        key = np.round(u, 12).tobytes()
        if key not in seen:
            seen[key] = (u, evaluate(gait, space.params(u), strict, settings.search_dt, robot))
        return seen[key][1].merit

    starts = [np.asarray(w, float) for w in warm if len(w) == space.dim] + [space.default_point()]
    if settings.n_sobol:
        sobol = qmc.Sobol(space.dim, scramble=True, seed=_point_seed(gait, D, Tc, settings.seed))
        starts += list(sobol.random(settings.n_sobol))
    ranked = sorted(starts, key=coarse)
    for u0 in ranked[: settings.n_refine]:
        minimize(
            coarse,
            u0,
            method="Nelder-Mead",
            bounds=[(0.0, 1.0)] * space.dim,
            options={"maxfev": settings.maxfev, "xatol": 1e-3, "fatol": 1e-4, "initial_simplex": _simplex(u0)},
        )
    candidates = sorted(seen.values(), key=lambda item: item[1].merit)
    n_coarse = len(seen)
    planned = [c for c in candidates if c[1].check is not None]
    if not planned:
        best_u, best = candidates[0]
        return PointResult(gait, space.D, space.Tc, False, params_record(space.params(best_u)), math.nan,
                           best.binding, {}, math.nan, n_coarse, 0, tuple(map(float, best_u)), best.detail)
    first: tuple[np.ndarray, Evaluation] | None = None
    n_confirm = 0
    for u, _ in _distinct(planned, settings.n_confirm):
        n_confirm += 1
        ev = evaluate(gait, space.params(u), limits, settings.confirm_dt, robot)
        first = first or (u, ev)
        if ev.check is not None and ev.check.feasible:
            return _result(gait, space, u, ev, True, n_coarse, n_confirm)
    assert first is not None
    return _result(gait, space, first[0], first[1], False, n_coarse, n_confirm)


def _result(gait: str, space: SearchSpace, u: np.ndarray, ev: Evaluation, feasible: bool, n: int,
            n_confirm: int) -> PointResult:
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
) -> list[PointResult]:
    """Every ``D`` of one ``(gait, Tc)`` row, in order, each warm-started from the previous one's best.

    A row is the unit of parallel work and of caching: its results depend on
    its inputs only, so any scheduler gives the same numbers.
    """
    from heubr_gait.model import load

    robot = load()
    out: list[PointResult] = []
    for D in Ds:
        warm = [out[-1].u] if out and out[-1].u is not None and out[-1].params is not None else []
        point = search_point(gait, D, Tc, limits, settings, warm=warm, robot=robot)
        out.append(point)
        if on_point is not None:
            on_point(point)
    return out
