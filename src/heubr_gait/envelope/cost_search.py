"""The search of one (gait, speed): the least cost of transport and the least peak knee torque.

At speed ``v`` [m/s] a box point ``z`` in ``[0, 1]^(1 + n)`` is the cycle time ``Tc`` [s] (``z[0]``, linear
over the speed's admissible range, so that ``D = v Tc`` [m] stays in the envelope's D range) and the
gait's ``n`` free parameters at that ``(D, Tc)`` (:class:`~heubr_gait.envelope.space.SearchSpace`).
:func:`search_speed` minimises each objective by differential evolution (batched, :func:`measure_batch`)
with a penalty for violated limits, polishes the best by a bounded Nelder-Mead, and confirms the best
distinct candidates of both at ``confirm_dt`` through ``run_case`` (:func:`measure_case`); module
:mod:`heubr_gait.envelope.cost` walks the speeds.
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import differential_evolution, minimize
from scipy.stats import qmc

from heubr_gait.analysis.comparison import Case, check_case_result, run_case
from heubr_gait.dynamics.distributions import DEFAULT_FORCE_DISTRIBUTION
from heubr_gait.dynamics.energy import energy
from heubr_gait.dynamics.inverse import cycle_dynamics_batch
from heubr_gait.envelope.evaluation import SCREENED, Evaluation, _plan_each, _ranked, _screen, _unplanned
from heubr_gait.envelope.space import SearchSettings, SearchSpace, same_hip_positions, tightened
from heubr_gait.exceptions import GroundPenetration, InvalidParameter, UnreachableStance
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.limits import Limits, check_limits
from heubr_gait.robots.params import JOINT_NAMES

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

KNEES: tuple[str, ...] = ("left_knee_joint", "right_knee_joint")
_KNEE_COLUMNS = [JOINT_NAMES.index(j) for j in KNEES]
PENALTY = 1000.0
"""A candidate that fails a (tightened) limit scores ``PENALTY +`` its merit: above every feasible one
(a cost of transport and a knee torque over its effort limit are both far below it)."""
NEAR_MERIT = 2.0
"""When no candidate holds the tightened limits, the best one is still confirmed if its merit is below
this (a summed violation of about 2 % or less), as the envelope's point search does."""
NEAR_SPREAD = 0.08
"""Standard deviation, in the unit box, of the first population's members drawn about the best start."""
OBJECTIVES: tuple[str, ...] = ("cot", "knee")


@dataclass(frozen=True)
class CostSettings:
    """How hard the search of one speed searches (every field enters a cache key).

    Attributes:
        search: sampling steps, safety factors, seed, force split and H range (the envelope's
            :class:`~heubr_gait.envelope.space.SearchSettings`; its population and generations are not used).
        population: members of each differential-evolution population.
        generations: generations of each differential evolution.
        polish_maxfev: evaluations of each Nelder-Mead polish at most (0: no polish).
        n_confirm: best distinct candidates of each objective confirmed at ``confirm_dt``.
        retry_factor: a speed where nothing is confirmed is searched once more with this many times the
            population (another seed) before it ends the frontier (0: no second search).
        repair_generations: generations of the repair pass, which searches each speed again from both
            neighbours' optima, the faster first, walking down (another seed; 0: no repair pass).
    """

    search: SearchSettings = SearchSettings()
    population: int = 16
    generations: int = 10
    polish_maxfev: int = 60
    n_confirm: int = 2
    retry_factor: int = 2
    repair_generations: int = 5

    def __post_init__(self) -> None:
        if not isinstance(self.search, SearchSettings):
            raise InvalidParameter("search", self.search, "must be a SearchSettings")
        if self.population < 5:
            raise InvalidParameter("population", self.population, "must be >= 5 (differential evolution)")
        for name in ("generations", "polish_maxfev", "retry_factor", "repair_generations"):
            if getattr(self, name) < 0:
                raise InvalidParameter(name, getattr(self, name), "must be >= 0")
        if self.n_confirm < 1:
            raise InvalidParameter("n_confirm", self.n_confirm, "must be >= 1")

    @property
    def max_evaluations(self) -> int:
        """The most coarse evaluations one speed can take (both objectives)."""
        f = self.retry_factor
        one = self.population * (self.generations + 1) + self.polish_maxfev + 8
        retry = f * self.population * (self.generations + 1) + self.polish_maxfev + 8
        repair = self.population * (self.repair_generations + 1) + self.polish_maxfev + 8
        return len(OBJECTIVES) * (one + retry + (repair if self.repair_generations else 0))

    def retry(self) -> CostSettings:
        """The settings of the second search of a speed where nothing was confirmed (another seed)."""
        f = self.retry_factor
        search = dataclasses.replace(self.search, seed=self.search.seed + 1)
        return dataclasses.replace(self, search=search, population=f * self.population, retry_factor=0)

    def repair(self) -> CostSettings:
        """The settings of the repair pass (another seed, ``repair_generations`` generations)."""
        search = dataclasses.replace(self.search, seed=self.search.seed + 2)
        return dataclasses.replace(self, search=search, generations=self.repair_generations, retry_factor=0,
                                   repair_generations=0)  # fmt: skip

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return dataclasses.asdict(self)


QUICK_COST_SETTINGS = CostSettings(
    population=10, generations=4, polish_maxfev=20, n_confirm=1, retry_factor=0, repair_generations=0
)
"""A lighter search for ``--quick``."""


@dataclass(frozen=True)
class CostPoint:
    """One confirmed cycle at one speed (``confirm_dt``, the limits as stated).

    Attributes:
        speed_mps: walking speed ``D / Tc`` [m/s]; D_m: step [m]; Tc_s: cycle time [s].
        cot: cost of transport ``absolute_work_J / (m g D)``; absolute_work_J, positive_work_J: [J].
        peak_knee_torque_nm: ``max |tau|`` of both knees over the cycle [N m].
        peak_load: max over driving joints of |tau|/effort and |v|/velocity limit.
        min_zmp_margin_m: least ZMP margin [m].
        params: the gait parameters (``dt`` = ``confirm_dt``).
        z: the box point (``Tc`` first; a warm start of the next speed).
    """

    speed_mps: float
    D_m: float
    Tc_s: float
    cot: float
    absolute_work_J: float
    positive_work_J: float
    peak_knee_torque_nm: float
    peak_load: float
    min_zmp_margin_m: float
    params: GaitParameters
    z: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (an entry of ``cot_frontier`` / ``knee_frontier``)."""
        d = dataclasses.asdict(self)
        d["params"] = dataclasses.asdict(self.params)
        d["z"] = list(self.z)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> CostPoint:
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        d["params"] = GaitParameters(**d["params"])
        d["z"] = tuple(d["z"])
        return cls(**d)


@dataclass(frozen=True)
class SpeedResult:
    """The search of one (gait, speed).

    Attributes:
        speed_mps: the speed [m/s].
        cot_point: the confirmed point of least cost of transport, or None (nothing confirmed).
        knee_point: the confirmed point of least peak knee torque, or None.
        binding: None when a point was confirmed, else the limit the best candidate violates most
            (``"<joint> position|velocity|effort"``, ``"zmp margin"``, ``"friction"``, ``"reach"``,
            ``"ground clearance"``, or ``"D range"`` when no step of the envelope's range fits the speed).
        evaluations: coarse evaluations; confirmations: runs at ``confirm_dt``.
    """

    speed_mps: float
    cot_point: CostPoint | None
    knee_point: CostPoint | None
    binding: str | None
    evaluations: int
    confirmations: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "speed_mps": self.speed_mps,
            "cot_point": None if self.cot_point is None else self.cot_point.to_dict(),
            "knee_point": None if self.knee_point is None else self.knee_point.to_dict(),
            "binding": self.binding,
            "evaluations": self.evaluations,
            "confirmations": self.confirmations,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SpeedResult:
        """Inverse of :meth:`to_dict`."""
        cot, knee = d["cot_point"], d["knee_point"]
        return cls(
            d["speed_mps"],
            None if cot is None else CostPoint.from_dict(cot),
            None if knee is None else CostPoint.from_dict(knee),
            d["binding"],
            d["evaluations"],
            d["confirmations"],
        )


@dataclass(frozen=True)
class Measure:
    """One candidate at ``search_dt``: its limit check (merit) and, when analysed, its two objectives."""

    evaluation: Evaluation
    cot: float = math.nan
    knee_nm: float = math.nan


@dataclass(frozen=True)
class _Analysed:
    """The three fields :func:`~heubr_gait.dynamics.energy.energy` reads of a case result."""

    case: Any
    cycle: Any
    dynamics: Any


@dataclass(frozen=True)
class _CaseParams:
    """The field of a case :func:`~heubr_gait.dynamics.energy.energy` reads (``params.D``)."""

    params: GaitParameters


def peak_knee_torque_nm(tau: np.ndarray) -> float:
    """``max |tau|`` over both knees and every sample of an (N, 8) torque array [N m]."""
    return float(np.max(np.abs(np.asarray(tau)[:, _KNEE_COLUMNS])))


def measure_batch(
    robot: Robot,
    gait: str,
    params_list: Sequence[GaitParameters],
    limits: Limits,
    dt: float,
    force_split: str = DEFAULT_FORCE_DISTRIBUTION,
) -> list[Measure]:
    """Rank many candidates at once, with the cost of transport and peak knee torque of those analysed in full.

    As :func:`~heubr_gait.envelope.evaluation.evaluate_batch` does (the screen first, then one batched
    ``cycle_dynamics_batch`` call); a screened or unplanned candidate has no objectives (NaN).
    """
    out: list[Measure | None] = [None] * len(params_list)
    planned = []
    for i, r in enumerate(_plan_each(gait, params_list, dt, robot)):
        if isinstance(r, (UnreachableStance, GroundPenetration)):
            out[i] = Measure(_unplanned(r))
        elif isinstance(r, Exception):
            raise r
        else:
            planned.append((i, r))
    kept = []
    if planned:
        for (i, cyc), check in zip(planned, _screen([c for _, c in planned], limits, robot), strict=True):
            if check.feasible:
                kept.append((i, cyc))
            else:
                out[i] = Measure(Evaluation(_ranked(check).merit, check, None, SCREENED))
    if kept:
        cycles = [c for _, c in kept]
        dyns = cycle_dynamics_batch(cycles, friction=limits.friction, robot=robot, force_split=force_split)
        for (i, cyc), dyn in zip(kept, dyns, strict=True):
            check = check_limits(cyc.q, cyc.v, dyn.tau, dyn.margin_m, dyn.valid, tuple(dyn.locked_joints), limits)
            work = energy(_Analysed(_CaseParams(params_list[i]), cyc, dyn), robot.total_mass)
            out[i] = Measure(_ranked(check), work["cost_of_transport"], peak_knee_torque_nm(dyn.tau))
    return [m for m in out if m is not None]


def measure_case(
    robot: Robot, gait: str, params: GaitParameters, limits: Limits, dt: float, force_split: str
) -> tuple[Evaluation, CostPoint | None]:
    """One candidate through ``run_case`` (the comparison's code path) at ``dt``: its check, and its point.

    The point (None unless every limit holds) has the cost of transport as report.json computes it.
    """
    try:
        result = run_case(Case(f"{gait}_cost", gait, params), dt=dt, friction=limits.friction, robot=robot,
                          force_split=force_split)  # fmt: skip
    except (UnreachableStance, GroundPenetration) as e:
        return _unplanned(e), None
    check = check_case_result(result, limits)
    ev = _ranked(check)
    if not check.feasible:
        return ev, None
    work = energy(result, result.robot.total_mass)
    p = result.case.params
    point = CostPoint(
        speed_mps=p.D / p.Tc,
        D_m=p.D,
        Tc_s=p.Tc,
        cot=work["cost_of_transport"],
        absolute_work_J=work["absolute_work_J"],
        positive_work_J=work["positive_work_J"],
        peak_knee_torque_nm=peak_knee_torque_nm(result.dynamics.tau),
        peak_load=check.peak_load,
        min_zmp_margin_m=check.min_zmp_margin_m,
        params=p,
        z=(),
    )
    return ev, point


class SpeedSpace:
    """The box of one (gait, speed): the cycle time, then the gait's free parameters.

    ``z[0]`` maps to the cycle time over ``[Tc_lo, Tc_hi]`` [s] in whole ``confirm_dt`` steps (the range
    holds at least one), ``z[1:]`` to the free parameters at ``(D = v Tc, Tc)``
    (:class:`~heubr_gait.envelope.space.SearchSpace`).
    """

    def __init__(
        self, gait: str, speed_mps: float, Tc_range: tuple[float, float], settings: SearchSettings, robot: Robot
    ) -> None:
        self.gait, self.v, self.settings, self.robot = gait, float(speed_mps), settings, robot
        self.Tc_lo, self.Tc_hi = Tc_range
        self.dim = 1 + SearchSpace(gait, self.v * self.Tc_hi, self.Tc_hi, settings, robot).dim
        self._spaces: dict[float, SearchSpace] = {}

    def Tc(self, z: np.ndarray) -> float:
        """The cycle time of box point ``z`` [s], a whole number of ``confirm_dt`` inside ``[Tc_lo, Tc_hi]``."""
        dt = self.settings.confirm_dt
        Tc = self.Tc_lo + float(np.clip(z[0], 0.0, 1.0)) * (self.Tc_hi - self.Tc_lo)
        k = min(max(round(Tc / dt), math.ceil(self.Tc_lo / dt - 1e-9)), math.floor(self.Tc_hi / dt + 1e-9))
        return round(k * dt, 12)

    def space(self, z: np.ndarray) -> SearchSpace:
        """The free parameters' box at ``z``'s ``(D, Tc)``."""
        Tc = self.Tc(z)
        if Tc not in self._spaces:
            self._spaces[Tc] = SearchSpace(self.gait, self.v * Tc, Tc, self.settings, self.robot)
        return self._spaces[Tc]

    def params(self, z: np.ndarray) -> GaitParameters:
        """The gait parameters at box point ``z``."""
        return self.space(z).params(np.asarray(z[1:], float))

    def t_of(self, Tc: float) -> float:
        """``z[0]`` of cycle time ``Tc`` (clipped into the box)."""
        span = self.Tc_hi - self.Tc_lo
        return float(np.clip((Tc - self.Tc_lo) / span, 0.0, 1.0)) if span > 0 else 0.0

    def point(self, params: GaitParameters, Tc: float) -> np.ndarray:
        """A box point with cycle time ``Tc`` (clipped) and ``params``' free parameters.

        The hip positions are kept in metres (:func:`~heubr_gait.envelope.space.same_hip_positions`).
        """
        t = self.t_of(Tc)
        Tc = self.Tc(np.array([t]))
        u = SearchSpace(self.gait, params.D, params.Tc, self.settings, self.robot).point(params)
        return np.array([t, *same_hip_positions(self.gait, u.tolist(), params.D, self.v * Tc)])

    def starts(self, warm: Sequence[GaitParameters]) -> list[np.ndarray]:
        """Box points to start from.

        Each warm cycle at its own Tc and at its own D, then the gait's defaults at the middle, low and
        high cycle times.
        """
        out = []
        for p in warm:
            out += [self.point(p, p.Tc), self.point(p, p.D / self.v)]
        for t in (0.5, 0.0, 1.0):
            z = np.array([t, *np.zeros(self.dim - 1)])
            out.append(np.array([t, *self.space(z).default_point()]))
        return out


def _seed(gait: str, v: float, kind: str, seed: int) -> int:
    return zlib.crc32(f"cost:{gait}:{v:.6f}:{kind}:{seed}".encode())


class _Archive:
    """Every candidate measured at one speed, by box point; the scores of both objectives."""

    def __init__(self, space: SpeedSpace, limits: Limits, settings: SearchSettings, knee_effort_nm: float) -> None:
        self.space, self.settings, self.knee_effort_nm = space, settings, knee_effort_nm
        self.strict = tightened(limits, settings.safety, settings.margin_safety_m)
        self.items: dict[bytes, tuple[np.ndarray, Measure]] = {}

    def score(self, kind: str, m: Measure) -> float:
        """The objective (``"cot"``, or ``"knee"`` over the knee's effort limit) or ``PENALTY +`` the merit."""
        if not m.evaluation.feasible:
            return PENALTY + m.evaluation.merit
        return m.cot if kind == "cot" else m.knee_nm / self.knee_effort_nm

    def values(self, kind: str, Z: np.ndarray) -> np.ndarray:
        """The scores of the rows of ``Z`` (new ones measured in one batch)."""
        Z = np.clip(np.atleast_2d(np.asarray(Z, float)), 0.0, 1.0)
        keys = [np.round(z, 12).tobytes() for z in Z]
        new = {k: z for k, z in zip(keys, Z, strict=True) if k not in self.items}
        if new:
            s = self.settings
            params = [self.space.params(z) for z in new.values()]
            measures = measure_batch(self.space.robot, self.space.gait, params, self.strict, s.search_dt, s.force_split)
            for (k, z), m in zip(new.items(), measures, strict=True):
                self.items[k] = (z, m)
        return np.array([self.score(kind, self.items[k][1]) for k in keys])

    def ranked(self, kind: str) -> list[tuple[np.ndarray, Measure]]:
        """Every candidate, best score first (ties in the order measured)."""
        return sorted(self.items.values(), key=lambda item: self.score(kind, item[1]))


def _evolve(archive: _Archive, kind: str, starts: Sequence[np.ndarray], cs: CostSettings, seed: int) -> None:
    """Differential evolution of one objective from ``starts``, then a bounded Nelder-Mead polish.

    The first population: the best third of ``starts``, the rest drawn about the best one and over the box
    (scrambled Sobol). The polish starts from the best candidate if it holds the limits.
    """
    n = archive.space.dim
    starts = [np.clip(np.asarray(z, float), 0.0, 1.0) for z in starts]
    first = archive.values(kind, np.array(starts))
    keep = [starts[i] for i in np.argsort(first, kind="stable")[: max(1, cs.population // 3)]]
    n_fill = cs.population - len(keep)
    rng = np.random.default_rng(seed)
    near = np.clip(keep[0] + rng.normal(0.0, NEAR_SPREAD, (n_fill // 2, n)), 0.0, 1.0)
    n_far = n_fill - n_fill // 2
    far = qmc.Sobol(n, scramble=True, seed=seed + 1).random(1 << max(0, math.ceil(math.log2(max(n_far, 1)))))
    init = np.vstack([np.array(keep), near, far[:n_far]])
    score: Callable[[np.ndarray], np.ndarray] = lambda X: archive.values(kind, X.T)  # noqa: E731
    if cs.generations > 0:
        differential_evolution(score, [(0.0, 1.0)] * n, init=init, maxiter=cs.generations, vectorized=True,
                               updating="deferred", polish=False, tol=0.0, rng=seed + 2)  # fmt: skip
    else:
        archive.values(kind, init)
    z_best, m_best = archive.ranked(kind)[0]
    if cs.polish_maxfev > 0 and archive.score(kind, m_best) < PENALTY:
        options = {"maxfev": cs.polish_maxfev, "xatol": 1e-4, "fatol": 1e-9}
        minimize(lambda z: float(archive.values(kind, z[None, :])[0]), z_best, method="Nelder-Mead",
                 bounds=[(0.0, 1.0)] * n, options=options)  # fmt: skip


def _distinct(points: Sequence[np.ndarray], n: int, taken: Sequence[np.ndarray] = ()) -> list[np.ndarray]:
    """Up to ``n`` of ``points``, in order, at least 0.02 apart in the box from each other and from ``taken``."""
    out: list[np.ndarray] = []
    for z in points:
        if len(out) == n:
            break
        if all(np.max(np.abs(z - w)) > 0.02 for w in [*taken, *out]):
            out.append(z)
    return out


def search_speed(
    robot: Robot,
    gait: str,
    speed_mps: float,
    Tc_range: tuple[float, float],
    limits: Limits,
    cs: CostSettings,
    warm: Sequence[GaitParameters] = (),
) -> SpeedResult:
    """The least cost of transport and the least peak knee torque of ``gait`` at ``speed_mps`` (module docstring).

    ``Tc_range`` [s]: the admissible cycle times (``D = v Tc`` in the envelope's D range); ``warm``: cycles to
    start from (the neighbouring speed's optima first). Both reported points are confirmed at ``confirm_dt``
    against ``limits``; each is the best confirmed point in its own metric.
    """
    s = cs.search
    dt = s.confirm_dt
    if math.ceil(Tc_range[0] / dt - 1e-9) > math.floor(Tc_range[1] / dt + 1e-9):
        return SpeedResult(speed_mps, None, None, "D range", 0, 0)
    space = SpeedSpace(gait, speed_mps, Tc_range, s, robot)
    knee_effort = min(limits.joints[j].effort_nm for j in KNEES)
    archive = _Archive(space, limits, s, knee_effort)
    starts = space.starts(warm)
    _evolve(archive, "cot", starts, cs, _seed(gait, speed_mps, "cot", s.seed))
    best_knee = [z for z, _ in archive.ranked("knee")[: max(1, cs.population // 3)]]
    _evolve(archive, "knee", best_knee + starts, cs, _seed(gait, speed_mps, "knee", s.seed))
    chosen: list[np.ndarray] = []
    for kind in OBJECTIVES:
        holding = [z for z, m in archive.ranked(kind) if m.evaluation.feasible]
        chosen += _distinct(holding, cs.n_confirm, chosen)
    z0, m0 = min(archive.items.values(), key=lambda item: item[1].evaluation.merit)
    if not chosen and m0.evaluation.check is not None and m0.evaluation.merit < NEAR_MERIT:
        chosen = [z0]
    points, evs = [], []
    for z in chosen:
        ev, point = measure_case(robot, gait, space.params(z), limits, s.confirm_dt, s.force_split)
        evs.append(ev)
        if point is not None:
            points.append(dataclasses.replace(point, speed_mps=speed_mps, z=tuple(map(float, z))))
    n = len(archive.items)
    if not points:
        binding = evs[0].binding if evs else m0.evaluation.binding
        return SpeedResult(speed_mps, None, None, binding, n, len(chosen))
    cot_point = min(points, key=lambda p: p.cot)
    knee_point = min(points, key=lambda p: p.peak_knee_torque_nm)
    return SpeedResult(speed_mps, cot_point, knee_point, None, n, len(chosen))
