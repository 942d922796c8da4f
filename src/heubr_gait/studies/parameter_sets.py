"""Admissible parameter sets at the paper's stated values: the B and C presets' search, the robustness sample.

The sample is the one over which :mod:`heubr_gait.studies.robustness` asks whether each claim holds.

For B and C the paper states only ``D``, ``H``, ``Tc``, ``beta``, ``mu`` and ``alpha``. :func:`search_bc`
chooses the rest (``x_h1``, ``x_h3``, ``varphi1``, ``psi1``, ``phi1``, ``gamma``, ``heel_off_fraction``)
in the box :class:`BCSearch` inside the paper's restrictions and event order, by
``scipy.optimize.differential_evolution`` (seeded) for the largest least ZMP margin [m] of the two gaits
within every URDF joint limit (:func:`heubr_gait.analysis.comparison.check_case_result`). The best feasible
candidate, confirmed at 1 ms, is the preset. :func:`search_toe` runs the same search for the deepest bend of
C's toe joint at lift-off (the ``C_D0.5_toe`` preset). The robustness sample is a seeded random walk inside
the feasible region (:func:`walk_feasible`): two chains, from the preset and from the toe set, each step a
Gaussian move in the unit box refused when it leaves the feasible region, every ``walk_thin``-th accepted
state kept when it is feasible at 1 ms too. Gait A's sets vary ``Th`` in ``[0.3, 0.7] Td`` and
``clearance`` in ``[0.02, 0.08]`` m.
:func:`draw_parameter_sets` makes both (``scripts/sample_parameter_sets.py`` writes :data:`DEFAULT_PATH`);
:func:`load_parameter_sets` reads them. The box, the criterion and the result: ``docs/gaits.md``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import differential_evolution
from scipy.stats import qmc

from heubr_gait.analysis.cases import PAPER_CASES
from heubr_gait.analysis.comparison import Case, check_case_result, run_case
from heubr_gait.envelope import tightened
from heubr_gait.exceptions import HeubrGaitError, InputFileError, InvalidParameter, shown
from heubr_gait.gaits import PRESETS
from heubr_gait.gaits import gait as gait_named
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.io.jsonio import loads_strict
from heubr_gait.io.reading import read_input_file
from heubr_gait.limits import LimitCheck, Limits
from heubr_gait.robots import load_limits
from heubr_gait.robots import robot as robot_named

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

PAPER_STATED_BC: dict[str, Any] = {"D": 0.5, "H": 0.95, "Tc": 2.0, "beta": 0.5, "mu": 1.0, "alpha": 0.4636}
"""What section IV states for gaits B and C."""
BC_FIELDS: tuple[str, ...] = ("x_h1", "x_h3", "varphi1", "psi1", "phi1", "gamma", "heel_off_fraction")
"""The fields a B/C parameter set gives (the rest: :data:`PAPER_STATED_BC` and the defaults)."""
A_FIELDS: tuple[str, ...] = ("Th", "clearance")
"""The fields an A parameter set gives (the rest: the paper's values of ``A_D0.3`` and ``A_D0.5``)."""
DEFAULT_PATH = Path(__file__).resolve().parents[1] / "data" / "parameter_sets.json"
"""The committed sample, read by ``compare_gaits``."""
_EDGE = 0.01  # [rad] kept from the open bounds of the paper's angle restrictions


@dataclass(frozen=True)
class BCSearch:
    """Settings of the B/C search (every field is written into the data file).

    Attributes:
        seed: seed of ``differential_evolution``.
        popsize: population size multiplier (``popsize * 7`` candidates per generation).
        maxiter: generations.
        search_dt: sampling step of the search [s].
        safety: the search asks at most ``1 - safety`` of every velocity and effort limit and joint half range.
        margin_safety_m: the search asks this much more ZMP margin [m].
        min_rear_pitch_at_Th: least pitch of the rear foot at ``Th`` [rad] (heel up): the part of the
            roll gait C makes about the ball, with its toe joint bending by the same angle.
        n_sets: size of the robustness sample (per gait).
        walk_step: standard deviation of a random-walk step in the unit box.
        walk_thin: accepted random-walk steps between two kept sets.
        toe_maxiter: generations of the toe search (:func:`search_toe`).
    """

    seed: int = 20261214
    popsize: int = 10
    maxiter: int = 30
    search_dt: float = 0.01
    safety: float = 0.02
    margin_safety_m: float = 0.006
    min_rear_pitch_at_Th: float = 0.1
    n_sets: int = 50
    walk_step: float = 0.08
    walk_thin: int = 4
    toe_maxiter: int = 20

    def __post_init__(self) -> None:
        highest = math.pi / 2 - PAPER_STATED_BC["alpha"] - 2 * _EDGE
        if not 0.0 <= self.min_rear_pitch_at_Th < highest:
            raise InvalidParameter(
                "min_rear_pitch_at_Th", self.min_rear_pitch_at_Th, f"0 <= min_rear_pitch_at_Th < {highest:.4f} rad"
            )
        if not (self.n_sets >= 1 and self.walk_thin >= 1 and 0.0 < self.walk_step <= 1.0):
            raise InvalidParameter(
                "n_sets, walk_thin, walk_step",
                (self.n_sets, self.walk_thin, self.walk_step),
                "n_sets >= 1, walk_thin >= 1, 0 < walk_step <= 1",
            )


def bc_parameters(
    u: Sequence[float] | np.ndarray, search: BCSearch, stated: Mapping[str, Any] = PAPER_STATED_BC
) -> GaitParameters:
    """The shared B/C parameters at unit-box point ``u`` (7 numbers in [0, 1]).

    ``stated``: the fields the search keeps (the paper's :data:`PAPER_STATED_BC`, or another robot's scaled
    ones with its ``alpha_ball``: ``psi1`` and ``phi1`` are bounded by the ball bar, ``varphi1`` by ``alpha``).
    """
    a = stated["alpha"]
    a_ball = stated.get("alpha_ball") or a
    half = 0.5 * stated["D"] * (1 - 1e-9)
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    lo_pitch, hi_pitch = search.min_rear_pitch_at_Th + 1e-6, math.pi / 2 - _EDGE
    psi1 = math.pi / 2 - a_ball - (lo_pitch + u[3] * (hi_pitch - lo_pitch))
    lo_phi = -a_ball + _EDGE
    return GaitParameters(
        **stated,
        foot_flat_fraction=1.0,
        x_h1=-half + u[0] * 2 * half,
        x_h3=-half + u[1] * 2 * half,
        varphi1=(a - math.pi / 2 + _EDGE) + u[2] * (math.pi / 2 - a - 2 * _EDGE),
        psi1=psi1,
        phi1=lo_phi + u[4] * (psi1 - _EDGE - lo_phi),
        gamma=(-math.pi + _EDGE) + u[5] * (math.pi / 2 - 2 * _EDGE),
        heel_off_fraction=0.98 * u[6],
    )


def search_box(search: BCSearch) -> dict[str, tuple[float, float]]:
    """Each B/C field's range [m, rad, fraction] over the unit box of :func:`bc_parameters`.

    ``phi1``'s upper end is the largest ``psi1``'s (each point's own ``phi1`` stays below its ``psi1``).
    """
    a = PAPER_STATED_BC["alpha"]
    half = 0.5 * PAPER_STATED_BC["D"] * (1 - 1e-9)
    psi1_hi = math.pi / 2 - a - search.min_rear_pitch_at_Th - 1e-6
    return {
        "x_h1": (-half, half),
        "x_h3": (-half, half),
        "varphi1": (a - math.pi / 2 + _EDGE, -_EDGE),
        "psi1": (-a + _EDGE, psi1_hi),
        "phi1": (-a + _EDGE, psi1_hi - _EDGE),
        "gamma": (-math.pi + _EDGE, -math.pi / 2 - _EDGE),
        "heel_off_fraction": (0.0, 0.98),
    }


def unit_point(
    values: Mapping[str, float], search: BCSearch, stated: Mapping[str, Any] = PAPER_STATED_BC
) -> np.ndarray:
    """The unit-box point of :func:`bc_parameters` that gives the B/C ``values`` (its inverse)."""
    a = stated["alpha"]
    a_ball = stated.get("alpha_ball") or a
    half = 0.5 * stated["D"] * (1 - 1e-9)
    lo_pitch, hi_pitch = search.min_rear_pitch_at_Th + 1e-6, math.pi / 2 - _EDGE
    lo_phi, psi1 = -a_ball + _EDGE, values["psi1"]
    u = [
        (values["x_h1"] + half) / (2 * half),
        (values["x_h3"] + half) / (2 * half),
        (values["varphi1"] - (a - math.pi / 2 + _EDGE)) / (math.pi / 2 - a - 2 * _EDGE),
        (math.pi / 2 - a_ball - psi1 - lo_pitch) / (hi_pitch - lo_pitch),
        (values["phi1"] - lo_phi) / (psi1 - _EDGE - lo_phi),
        (values["gamma"] - (-math.pi + _EDGE)) / (math.pi / 2 - 2 * _EDGE),
        values["heel_off_fraction"] / 0.98,
    ]
    return np.array(u, dtype=float)


def toe_at_lift_off(params: GaitParameters) -> float:
    """Gait C's rear toe joint angle at lift-off ``Td`` [rad]: the toe's pitch ``sigma`` minus the foot's ``rho``."""
    sigma = -math.pi / 2 - params.gamma
    rho = math.pi / 2 - params.ball_alpha - params.phi1
    return sigma - rho


def check_set(robot: Robot, params: GaitParameters, gaits: str, limits: Limits, dt: float) -> dict[str, Any]:
    """Plan and analyse ``params`` for each gait letter in ``gaits``: ``{gait: LimitCheck or error text}``."""
    out: dict[str, Any] = {}
    for gait in gaits:
        try:
            result = run_case(Case(gait, gait, params), dt=dt, friction=limits.friction, robot=robot)
        except HeubrGaitError as e:
            out[gait] = f"{type(e).__name__}: {e}"
            continue
        out[gait] = check_case_result(result, limits)
    return out


@dataclass(frozen=True)
class UnitBox:
    """A search's unit box: the parameters at a point, its dimension, the limits, a first point.

    Attributes:
        params: unit-box point -> the candidate's gait parameters.
        dim: the box's dimension.
        limits: every limit a candidate must hold (untightened).
        start: a point of the first population (``differential_evolution``'s ``x0``), or None.
    """

    params: Callable[[np.ndarray], GaitParameters]
    dim: int
    limits: Limits
    start: np.ndarray | None = None


def _feasible(checks: dict[str, Any]) -> bool:
    return all(isinstance(c, LimitCheck) and c.feasible for c in checks.values())


def _merit(checks: dict[str, Any]) -> float:
    """Lower is better: minus the least ZMP margin [m] when every other limit holds, else a penalty."""
    penalty, margins = 0.0, []
    for c in checks.values():
        if not isinstance(c, LimitCheck):
            penalty += 10.0
            continue
        penalty += sum(max(0.0, u - 1.0) for name, u in c.usage.items() if name != "zmp margin")
        margins.append(c.min_zmp_margin_m)
    if len(margins) < len(checks):
        return penalty + 1.0
    return penalty - min(margins)


def _values(params: GaitParameters, fields: Sequence[str]) -> dict[str, float]:
    return {f: float(getattr(params, f) if f != "Th" else params.th) for f in fields}


def _de_candidates(
    search: BCSearch,
    robot: Robot,
    gaits: str,
    merit_of: Callable[[GaitParameters, dict[str, Any]], float],
    maxiter: int,
    box: UnitBox | None = None,
    every: list[tuple[float, np.ndarray, bool]] | None = None,
) -> tuple[list[tuple[float, np.ndarray]], int]:
    """The coarse-feasible candidates of a seeded ``differential_evolution`` run, best first, and the evaluations.

    ``box``: the unit box, its parameters and limits (None: the paper's B/C box, HEUBR_1's URDF limits).
    ``every``: if given, every evaluated candidate's ``(merit, point, planned)`` is appended to it, in order
    (``planned``: every gait was planned and analysed, none refused).
    """
    box = box or UnitBox(lambda u: bc_parameters(u, search), len(BC_FIELDS), load_limits())
    coarse = tightened(box.limits, search.safety, search.margin_safety_m)
    seen: list[tuple[float, np.ndarray]] = []
    n_eval = 0

    def merit(u: np.ndarray) -> float:
        nonlocal n_eval
        n_eval += 1
        params = box.params(u)
        checks = check_set(robot, params, gaits, coarse, search.search_dt)
        m = merit_of(params, checks)
        if every is not None:
            every.append((m, np.array(u, dtype=float), all(isinstance(c, LimitCheck) for c in checks.values())))
        if _feasible(checks):
            seen.append((m, np.array(u, dtype=float)))
        return m

    differential_evolution(
        merit,
        [(0.0, 1.0)] * box.dim,
        seed=search.seed,
        popsize=search.popsize,
        maxiter=maxiter,
        tol=0.0,
        polish=False,
        init="sobol",
        updating="immediate",
        x0=box.start,
    )
    seen.sort(key=lambda mu: mu[0])
    return seen, n_eval


def _best_confirmed(
    seen: list[tuple[float, np.ndarray]],
    search: BCSearch,
    gaits: str,
    robot: Robot,
    box: UnitBox | None = None,
    fields: Sequence[str] = BC_FIELDS,
) -> tuple[dict[str, float], int]:
    """The best candidate of ``seen`` feasible at 1 ms within every limit, and how many were refused first.

    Raises:
        HeubrGaitError: none of ``seen`` is feasible at 1 ms.
    """
    values, rejected = first_confirmed(robot, seen, search, gaits, box, fields)
    if values is None:
        raise HeubrGaitError("the search found no parameter set feasible at 1 ms; widen the search")
    return values, rejected


def first_confirmed(
    robot: Robot,
    seen: list[tuple[float, np.ndarray]],
    search: BCSearch,
    gaits: str,
    box: UnitBox | None = None,
    fields: Sequence[str] = BC_FIELDS,
) -> tuple[dict[str, float] | None, int]:
    """As :func:`_best_confirmed`, with ``(None, len(seen))`` when none of ``seen`` is feasible at 1 ms."""
    box = box or UnitBox(lambda u: bc_parameters(u, search), len(BC_FIELDS), load_limits())
    for rejected, (_, u) in enumerate(seen):
        params = box.params(u)
        if _feasible(check_set(robot, params, gaits, box.limits, 1e-3)):
            return _values(params, fields), rejected
    return None, len(seen)


def search_bc(
    robot: Robot, search: BCSearch, progress: Callable[[str], None] | None = None
) -> tuple[dict[str, float], dict[str, Any]]:
    """The B/C preset (the largest least ZMP margin of B and C) and statistics of the search."""
    seen, n_eval = _de_candidates(search, robot, "BC", lambda _p, checks: _merit(checks), search.maxiter)
    if progress:
        progress(f"B/C search: {n_eval} candidates, {len(seen)} feasible at {search.search_dt * 1000:g} ms")
    preset, rejected = _best_confirmed(seen, search, "BC", robot)
    return preset, {"evaluated": n_eval, "feasible_coarse": len(seen), "rejected_at_1ms": rejected}


def _toe_merit(params: GaitParameters, checks: dict[str, Any]) -> float:
    """Lower is better: C's toe joint angle at lift-off [rad] when B and C are feasible, else a penalty."""
    if _feasible(checks):
        return toe_at_lift_off(params)
    return 10.0 + _merit(checks)


def search_toe(
    robot: Robot, search: BCSearch, progress: Callable[[str], None] | None = None
) -> tuple[dict[str, float], dict[str, Any]]:
    """The deepest bend of C's toe joint at lift-off (most negative) with B and C within every limit.

    The same box, limits and confirmation as :func:`search_bc`, ``search.toe_maxiter`` generations; both
    gaits must be feasible so that the set can start a random walk of the shared B/C sample.
    """
    seen, n_eval = _de_candidates(search, robot, "BC", _toe_merit, search.toe_maxiter)
    if progress:
        progress(f"toe search: {n_eval} candidates, {len(seen)} feasible at {search.search_dt * 1000:g} ms")
    values, rejected = _best_confirmed(seen, search, "BC", robot)
    return values, {"evaluated": n_eval, "feasible_coarse": len(seen), "rejected_at_1ms": rejected}


def _reflected(u: np.ndarray) -> np.ndarray:
    """``u`` folded back into the unit box (a reflecting wall, so the walk's steps stay symmetric)."""
    u = np.mod(u, 2.0)
    return np.where(u > 1.0, 2.0 - u, u)


def walk_feasible(
    robot: Robot, start: dict[str, float], n_sets: int, search: BCSearch, seed: int
) -> tuple[list[dict[str, float]], dict[str, int]]:
    """``n_sets`` B/C sets of a random walk inside the feasible region from the feasible set ``start``.

    Each step moves the unit-box point by a Gaussian of ``search.walk_step`` (reflected at the box); a step
    that leaves the coarse feasible region (the search's limits, step and safety, both gaits) is refused.
    Every ``search.walk_thin``-th accepted state is kept when it is feasible at 1 ms within every limit.
    """
    rng = np.random.default_rng(seed)
    coarse, limits = tightened(load_limits(), search.safety, search.margin_safety_m), load_limits()
    u = unit_point(start, search)
    out: list[dict[str, float]] = []
    stats = {"proposed": 0, "accepted": 0, "rejected_at_1ms": 0}
    while len(out) < n_sets:
        if stats["proposed"] > 200 * search.walk_thin * n_sets:
            raise HeubrGaitError(f"the random walk kept {len(out)} of {n_sets} sets; lower walk_step or n_sets")
        stats["proposed"] += 1
        trial = _reflected(u + search.walk_step * rng.standard_normal(len(BC_FIELDS)))
        if not _feasible(check_set(robot, bc_parameters(trial, search), "BC", coarse, search.search_dt)):
            continue
        u = trial
        stats["accepted"] += 1
        if stats["accepted"] % search.walk_thin:
            continue
        params = bc_parameters(u, search)
        if _feasible(check_set(robot, params, "BC", limits, 1e-3)):
            out.append(_values(params, BC_FIELDS))
        else:
            stats["rejected_at_1ms"] += 1
    return out, stats


def walk_sample(
    robot: Robot, starts: Sequence[dict[str, float]], search: BCSearch, n_sets: int | None = None
) -> tuple[list[dict[str, float]], list[dict[str, int]]]:
    """The B/C sample: ``n_sets`` (default ``search.n_sets``) sets shared out over one walk per start.

    Chain ``k`` takes seed ``search.seed + k`` and the sets ``k, k + len(starts), ...`` of the sample, so
    any prefix of the sample is the same whatever ``n_sets`` is.
    """
    n = search.n_sets if n_sets is None else n_sets
    chains = [
        walk_feasible(robot, start, len(range(k, n, len(starts))), search, search.seed + k)
        for k, start in enumerate(starts)
    ]
    sample = [chains[i % len(starts)][0][i // len(starts)] for i in range(n)]
    return sample, [stats for _, stats in chains]


def draw_a_sets(
    robot: Robot, n_sets: int, seed: int, a_cases: dict[str, GaitParameters]
) -> tuple[list[dict[str, float]], dict[str, Any]]:
    """Gait A's sets: ``Th`` and ``clearance`` from a scrambled Sobol sample, kept when every A case is stable."""
    sobol = qmc.Sobol(2, scramble=True, seed=seed).random(2 ** math.ceil(math.log2(2 * n_sets)))  # balanced: 2^m
    out, tried = [], 0
    for u in sobol:
        tried += 1
        td = next(iter(a_cases.values())).Td
        values = {"Th": float((0.3 + 0.4 * u[0]) * td), "clearance": float(0.02 + 0.06 * u[1])}
        ok = True
        for params in a_cases.values():
            try:
                result = run_case(Case("A", "A", params.replace(**values)), dt=1e-3, robot=robot)
            except HeubrGaitError:
                ok = False
                break
            ok = ok and result.dynamics.stable
        if ok:
            out.append(values)
        if len(out) >= n_sets:
            break
    return out, {"evaluated": tried, "kept": len(out)}


def draw_parameter_sets(
    search: BCSearch | None = None, robot: Robot | None = None, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """Run the B/C and toe searches, the random walk, and draw gait A's sets; the content of :data:`DEFAULT_PATH`."""
    search = search or BCSearch()
    robot = robot or robot_named()
    preset, bc_stats = search_bc(robot, search, progress)
    toe, toe_stats = search_toe(robot, search, progress)
    bc_sets, walk_stats = walk_sample(robot, [preset, toe], search)
    if progress:
        progress(f"random walk: {len(bc_sets)} B/C sets kept")
    a_cases = dict(gait_named("A").presets)  # A_D0.3, A_D0.5
    a_sets, a_stats = draw_a_sets(robot, search.n_sets, search.seed, a_cases)
    return {
        "about": "admissible parameter sets at the paper's stated values (heubr_gait.studies.parameter_sets)",
        "search": asdict(search),
        "paper_stated_bc": PAPER_STATED_BC,
        "criterion": "largest least ZMP margin of gaits B and C within every URDF limit (min over B and C)",
        "criterion_toe": "most negative toe joint angle of gait C at lift-off, B and C within every URDF limit",
        "preset_bc": preset,
        "preset_toe": toe,
        "walk_starts": ["preset_bc", "preset_toe"],
        "sets": {"BC": bc_sets, "A": a_sets},
        "stats": {"BC": bc_stats, "toe": toe_stats, "walk": walk_stats, "A": a_stats},
    }


def dumps(data: dict[str, Any]) -> str:
    """The data file's text (stable key order, full float precision)."""
    return json.dumps(data, indent=1, sort_keys=True) + "\n"


def spread(sets: Sequence[dict[str, float]]) -> dict[str, dict[str, float]]:
    """Each field's least and largest value over ``sets`` (``{field: {"min": .., "max": ..}}``)."""
    fields = sets[0].keys() if sets else ()
    return {f: {"min": min(s[f] for s in sets), "max": max(s[f] for s in sets)} for f in fields}


@dataclass(frozen=True)
class ParameterSets:
    """The committed sample: the B/C preset values, the per-gait sets (``{"BC": [...], "A": [...]}``), the toe set."""

    preset_bc: dict[str, float]
    sets: dict[str, list[dict[str, float]]]
    source: str
    preset_toe: dict[str, float] | None = None

    @property
    def n_sets(self) -> int:
        """How many paired sets (the smaller of the two samples)."""
        return min(len(self.sets["BC"]), len(self.sets["A"]))


def load_parameter_sets(path: str | Path = DEFAULT_PATH) -> ParameterSets:
    """Read a parameter-set file written by :func:`dumps` (through the package's one reader, bounded).

    Raises:
        InputFileError: not a regular file, too large or nested too deeply, not JSON, or not of that form.
    """
    text = read_input_file(path, InputFileError, syntax="json", kind="a parameter-set .json file")
    try:
        data = loads_strict(text)
        return ParameterSets(data["preset_bc"], data["sets"], str(path), data.get("preset_toe"))
    except (ValueError, KeyError, TypeError) as e:
        raise InputFileError(str(path), f"not a parameter-set file ({shown(str(e))})") from None


SET_FAMILY: dict[str, str] = {"A": "A", "B": "BC", "C": "BC"}
"""Which of the file's families (``sets["A"]``, ``sets["BC"]``) a paper case of each gait takes its values from."""

def paper_cases_for_set(sets: ParameterSets, i: int) -> list[Case]:
    """The four paper cases with set ``i``'s values (A's for both A cases, the shared B/C values for B and C)."""
    cases = []
    for name in PAPER_CASES:
        gait, params = PRESETS[name]
        values = sets.sets[SET_FAMILY[gait]][i]
        cases.append(Case(name, gait, params.replace(**values)))
    return cases
