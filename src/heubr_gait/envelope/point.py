"""The search of one point: is a step ``D`` feasible at cycle time ``Tc`` for a gait?

:func:`search_feasible` looks for free parameters (:mod:`heubr_gait.envelope.space`) giving a cycle that is
reachable, clear of the ground, ZMP-stable with the required margin and within every joint limit:

1. the warm starts and the gait's defaults are ranked first, in one batch; one that holds every tightened
   limit ends the search;
2. else ``scipy.optimize.differential_evolution`` (``vectorized=True``: each generation is one batched
   :func:`heubr_gait.envelope.evaluation.evaluate_batch`) runs from the best warm starts and a seeded
   scrambled-Sobol sample, until a candidate holds every tightened limit or after ``generations``;
3. the merit uses a coarse step (``search_dt``, 10 ms), every limit tightened by ``safety`` and the ZMP margin
   by ``margin_safety_m`` (a coarse grid misses peaks between samples);
4. the best candidates (a near miss too) are confirmed in turn at ``confirm_dt`` (1 ms) against the limits as
   stated by :func:`heubr_gait.analysis.comparison.run_case`: the first that holds makes the point feasible.

A point reported infeasible means the search found nothing: a lower bound, not a proof (``docs/envelope.md``).
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution
from scipy.stats import qmc

from heubr_gait.envelope.evaluation import Evaluation, evaluate, evaluate_batch
from heubr_gait.envelope.space import SearchSettings, SearchSpace, search_box, tightened
from heubr_gait.exceptions import SIMPLE_TYPES, InvalidParameter, require_real, value_or_type
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.limits import Limits, check_same_robot
from heubr_gait.robots import as_robot
from heubr_gait.robots.base import Robot

NEAR_MERIT = 2.0
"""An infeasible search's best candidate is still confirmed at 1 ms when its merit is below this
(its summed violation of the tightened limits is about 2 % or less)."""
NEAR_SPREAD = 0.08
"""Half the optimiser's first population that is not a warm start is the best warm start plus a normal
spread of this standard deviation in the unit box; the other half a scrambled-Sobol sample of the box."""
N_VIOLATED = 1
"""``PointResult.violated`` is the union of the limits the best this-many candidates violate (1: what stops
the best one)."""
DEFAULT_SEARCH = SearchSettings(population=30, generations=15)
"""The settings of :func:`search_feasible` when none are given: a larger population and more generations
than :class:`SearchSettings`' defaults (the envelope's per-step effort), so that a single search finds the
feasible points of the paper's step range, e.g. gait C at D = 0.45 m, Tc = 1.6 s."""


@dataclass(frozen=True)
class PointResult:
    """The verdict at one ``(gait, D, Tc)``.

    Attributes:
        gait, D [m], Tc [s]: the point.
        feasible: the confirmed (``confirm_dt``) verdict.
        params: the chosen :class:`~heubr_gait.gaits.parameters.GaitParameters` (feasible: the confirmed ones;
            else the best candidate), or None; ready for :class:`~heubr_gait.analysis.comparison.Case` and
            :func:`~heubr_gait.planning.cycle.plan_cycle` (``dt`` is ``confirm_dt``).
        peak_load: their peak normalised load at ``confirm_dt`` (NaN if not planned).
        binding: None when feasible, else the limit that binds.
        usage: the limits most used at the reported point (name -> ratio).
        min_zmp_margin_m: least ZMP margin at the reported point [m].
        evaluations: coarse evaluations spent; confirmations: runs at ``confirm_dt``.
        u: the box point of ``params`` (warm start of the neighbour).
        detail: why the best candidate could not be planned, if so.
        violated: the limits violated by the best few candidates of an infeasible search
            (what a looser limit could change; :mod:`heubr_gait.envelope.sensitivity`).
    """

    gait: str
    D: float
    Tc: float
    feasible: bool
    params: GaitParameters | None
    peak_load: float
    binding: str | None
    usage: dict[str, float] = field(default_factory=dict)
    min_zmp_margin_m: float = math.nan
    evaluations: int = 0
    confirmations: int = 0
    u: tuple[float, ...] | None = None
    detail: str = ""
    violated: tuple[str, ...] = ()

    @property
    def speed_mps(self) -> float:
        """Walking speed D / Tc [m/s]."""
        return self.D / self.Tc

    def params_dict(self) -> dict[str, Any] | None:
        """``params`` as a JSON-ready dict (every field; ``Th`` None means Td / 2), or None."""
        return None if self.params is None else params_record(self.params)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (a point of envelope.json)."""
        return {
            "D": self.D,
            "Tc": self.Tc,
            "speed_mps": self.speed_mps,
            "feasible": self.feasible,
            "params": self.params_dict(),
            "peak_load": None if not math.isfinite(self.peak_load) else self.peak_load,
            "binding": self.binding,
            "usage": self.usage,
            "min_zmp_margin_m": None if not math.isfinite(self.min_zmp_margin_m) else self.min_zmp_margin_m,
            "evaluations": self.evaluations,
            "confirmations": self.confirmations,
            "u": list(self.u) if self.u is not None else None,
            "detail": self.detail,
            "violated": list(self.violated),
        }

    @classmethod
    def from_dict(cls, gait: str, d: dict[str, Any]) -> PointResult:
        """Inverse of :meth:`to_dict`."""
        return cls(
            gait=gait,
            D=d["D"],
            Tc=d["Tc"],
            feasible=d["feasible"],
            params=None if d["params"] is None else GaitParameters(**d["params"]),
            peak_load=math.nan if d["peak_load"] is None else d["peak_load"],
            binding=d["binding"],
            usage=d["usage"],
            min_zmp_margin_m=math.nan if d["min_zmp_margin_m"] is None else d["min_zmp_margin_m"],
            evaluations=d["evaluations"],
            confirmations=d["confirmations"],
            u=None if d["u"] is None else tuple(d["u"]),
            detail=d.get("detail", ""),
            violated=tuple(d.get("violated", ())),
        )


def params_record(params: GaitParameters) -> dict[str, Any]:
    """The gait parameters as a JSON-ready dict (every field; ``Th`` None means Td / 2)."""
    return dataclasses.asdict(params)


def point_seed(gait: str, D: float, Tc: float, seed: int) -> int:
    """The seed of the Sobol sample and of the optimiser at one point (fixed by its inputs)."""
    return zlib.crc32(f"{gait}:{D:.6f}:{Tc:.6f}:{seed}".encode())


class _Found(Exception):
    """Raised inside the optimiser's objective to stop it: a candidate holds every tightened limit."""


def _check_search_arguments(D: object, Tc: object, settings: object, warm: object) -> None:
    """Refuse a wrong type among :func:`search_feasible`'s arguments in one line (before any work)."""
    require_real("D", D)
    require_real("Tc", Tc)
    if settings is not None and not isinstance(settings, SearchSettings):
        shown_value = value_or_type(settings, (int, float, str))
        raise InvalidParameter(
            "settings", shown_value, "must be a SearchSettings or None", fix="pass hg.SearchSettings(...)"
        )
    rows = warm if isinstance(warm, (list, tuple, np.ndarray)) else None
    if rows is None or not all(isinstance(w, (list, tuple, np.ndarray)) for w in rows):
        shown_warm = value_or_type(warm, (*SIMPLE_TYPES, list))
        raise InvalidParameter("warm", shown_warm, "must be a list of box points (lists of numbers in [0, 1])")
    for w in rows:
        for x in w:
            require_real("warm", x)


def search_feasible(
    gait: str,
    D: float,
    Tc: float,
    limits: Limits | None = None,
    settings: SearchSettings | None = None,
    warm: Sequence[Sequence[float]] = (),
    robot: Robot | None = None,
) -> PointResult:
    """Search the gait's free parameters at ``(D, Tc)`` for a cycle within every limit (module docstring).

    Args:
        gait: ``"A"``, ``"B"`` or ``"C"``.
        D: step length [m].
        Tc: cycle time [s].
        limits: the limits every gait must respect (None: the robot's URDF limits,
            :func:`heubr_gait.robots.limits_from_urdf`).
        settings: search effort and safety factors (``population``, ``generations``; None:
            :data:`DEFAULT_SEARCH`, its H range scaled to the robot's leg).
        warm: box points to start from (the neighbour's best first).
        robot: the :class:`~heubr_gait.robots.Robot` (HEUBR_1 if None; a name is refused: ``hg.robot(name)``).

    Returns:
        The verdict; ``params`` is a :class:`~heubr_gait.gaits.parameters.GaitParameters` at ``confirm_dt``.
    """
    robot = as_robot(robot)
    _check_search_arguments(D, Tc, settings, warm)
    limits = check_same_robot(limits, robot, "the search") if limits is not None else robot.limits
    settings = settings if settings is not None else search_box(robot, (), (), DEFAULT_SEARCH).settings
    space = SearchSpace(gait, D, Tc, settings, robot)
    strict = tightened(limits, settings.safety, settings.margin_safety_m)
    seen: dict[bytes, tuple[np.ndarray, Evaluation]] = {}

    def merits(U: np.ndarray) -> np.ndarray:
        U = np.clip(np.atleast_2d(np.asarray(U, float)), 0.0, 1.0)
        keys = [np.round(u, 12).tobytes() for u in U]
        new = {k: u for k, u in zip(keys, U, strict=True) if k not in seen}
        if new:
            evs = evaluate_batch(
                gait, [space.params(u) for u in new.values()], strict, settings.search_dt, robot, settings.force_split
            )
            for (k, u), ev in zip(new.items(), evs, strict=True):
                seen[k] = (u, ev)
        return np.array([seen[k][1].merit for k in keys])

    starts = [np.clip(np.asarray(w, float), 0, 1) for w in warm if len(w) == space.dim] + [space.default_point()]
    m0 = merits(np.array(starts))
    if not np.any(m0 < 1.0) and settings.generations > 0:
        order = np.argsort(m0, kind="stable")
        keep = [starts[i] for i in order[: max(1, settings.population // 3)]]
        n_fill = settings.population - len(keep)
        n_near = n_fill // 2
        rng = np.random.default_rng(point_seed(gait, D, Tc, settings.seed + 2))
        near = np.clip(keep[0] + rng.normal(0.0, NEAR_SPREAD, (n_near, space.dim)), 0.0, 1.0)
        sobol = qmc.Sobol(space.dim, scramble=True, seed=point_seed(gait, D, Tc, settings.seed))
        n_far = n_fill - n_near
        sample = sobol.random(1 << max(0, math.ceil(math.log2(max(n_far, 1)))))[:n_far]
        init = np.vstack([np.array(keep), near, sample])

        def objective(X: np.ndarray) -> np.ndarray:
            m = merits(X.T)
            if np.any(m < 1.0):
                raise _Found
            return m

        history = [float(np.min(m0))]

        def stalled(intermediate_result: Any) -> bool:
            """True (stop) when the best merit has not improved for ``stall_generations`` generations."""
            history.append(min(history[-1], float(intermediate_result.fun)))
            n = settings.stall_generations
            if n <= 0 or len(history) <= n:
                return False
            return history[-1] > history[-1 - n] * (1.0 - settings.stall_improvement)

        try:
            differential_evolution(
                objective,
                [(0.0, 1.0)] * space.dim,
                init=init,
                maxiter=settings.generations,
                vectorized=True,
                updating="deferred",
                polish=False,
                tol=0.0,
                rng=point_seed(gait, D, Tc, settings.seed + 1),
                callback=stalled,
            )
        except _Found:
            pass
    return _confirm(gait, space, limits, settings, robot, list(seen.values()))


def _confirm(
    gait: str,
    space: SearchSpace,
    limits: Limits,
    settings: SearchSettings,
    robot: Robot,
    evaluated: list[tuple[np.ndarray, Evaluation]],
) -> PointResult:
    """Confirm the best candidates at ``confirm_dt`` through ``run_case``; the verdict of the point."""
    candidates = sorted(evaluated, key=lambda item: item[1].merit)
    n = len(candidates)
    violated = tuple(sorted({name for _, ev in candidates[:N_VIOLATED] for name in ev.violated}))
    holding = [c for c in candidates if c[1].merit < 1.0 and c[1].check is not None]
    to_confirm = _distinct(holding, settings.n_confirm)
    if not to_confirm and candidates[0][1].check is not None and candidates[0][1].merit < NEAR_MERIT:
        to_confirm = candidates[:1]
    first: tuple[np.ndarray, Evaluation] | None = None
    for k, (u, _) in enumerate(to_confirm, start=1):
        ev = evaluate(gait, space.params(u), limits, settings.confirm_dt, robot, settings.force_split)
        first = first or (u, ev)
        if ev.feasible:
            return result_of(space, u, ev, True, n, k, ())
    if first is not None:
        return result_of(space, first[0], first[1], False, n, len(to_confirm), violated)
    u, best = candidates[0]
    return result_of(space, u, best, False, n, 0, violated)


def result_of(
    space: SearchSpace,
    u: np.ndarray,
    ev: Evaluation,
    feasible: bool,
    n: int,
    n_confirm: int,
    violated: tuple[str, ...] = (),
) -> PointResult:
    """The verdict of box point ``u`` of ``space`` from its evaluation ``ev``.

    ``n``: the coarse evaluations spent; ``n_confirm``: the runs at ``confirm_dt``.
    """
    check = ev.check
    return PointResult(
        space.gait,
        space.D,
        space.Tc,
        feasible,
        space.params(u),
        check.peak_load if check is not None else math.nan,
        None if feasible else ev.binding,
        dict(check.worst(4)) if check is not None else {},
        check.min_zmp_margin_m if check is not None else math.nan,
        n,
        n_confirm,
        tuple(map(float, u)),
        ev.detail,
        violated,
    )


def _distinct(cands: list[tuple[np.ndarray, Evaluation]], n: int) -> list[tuple[np.ndarray, Evaluation]]:
    """Up to ``n`` candidates, best first, at least 0.02 apart in the box."""
    out: list[tuple[np.ndarray, Evaluation]] = []
    for u, ev in cands:
        if len(out) == n:
            break
        if all(np.max(np.abs(u - w)) > 0.02 for w, _ in out):
            out.append((u, ev))
    return out
