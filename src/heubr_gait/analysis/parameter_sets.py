"""Admissible parameter sets at the paper's stated values: the B and C presets' search, the robustness sample.

The sample is the one over which :mod:`heubr_gait.analysis.robustness` asks whether each claim holds.

For B and C the paper states only ``D``, ``H``, ``Tc``, ``beta``, ``mu`` and ``alpha``. :func:`search_bc`
chooses the rest (``x_h1``, ``x_h3``, ``varphi1``, ``psi1``, ``phi1``, ``gamma``, ``heel_off_fraction``)
in the box :class:`BCSearch` inside the paper's restrictions and event order, by
``scipy.optimize.differential_evolution`` (seeded) for the largest least ZMP margin [m] of the two gaits
within every URDF joint limit (:func:`heubr_gait.analysis.limits.check_case_result`). The best feasible
candidate, confirmed at 1 ms, is the preset; a spread-out subset of the other feasible candidates is the
robustness sample. Gait A's sets vary ``Th`` in ``[0.3, 0.7] Td`` and ``clearance`` in ``[0.02, 0.08]`` m.
:func:`draw_parameter_sets` makes both (``scripts/sample_parameter_sets.py`` writes :data:`DEFAULT_PATH`);
:func:`load_parameter_sets` reads them. The box, the criterion and the result: ``docs/gaits.md``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution
from scipy.stats import qmc

from heubr_gait.analysis.comparison import Case, run_case
from heubr_gait.analysis.limits import LimitCheck, Limits, check_case_result, load_limits
from heubr_gait.envelope import tightened
from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.planning.gait_params import GaitParameters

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
        n_sets: size of the robustness sample.
    """

    seed: int = 20261214
    popsize: int = 10
    maxiter: int = 30
    search_dt: float = 0.01
    safety: float = 0.02
    margin_safety_m: float = 0.006
    min_rear_pitch_at_Th: float = 0.1
    n_sets: int = 32


def bc_parameters(u: Sequence[float] | np.ndarray, search: BCSearch) -> GaitParameters:
    """The shared B/C parameters at unit-box point ``u`` (7 numbers in [0, 1])."""
    a = PAPER_STATED_BC["alpha"]
    half = 0.5 * PAPER_STATED_BC["D"] * (1 - 1e-9)
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    lo_pitch, hi_pitch = search.min_rear_pitch_at_Th + 1e-6, math.pi / 2 - _EDGE
    psi1 = math.pi / 2 - a - (lo_pitch + u[3] * (hi_pitch - lo_pitch))
    lo_phi = -a + _EDGE
    return GaitParameters(
        **PAPER_STATED_BC,
        foot_flat_fraction=1.0,
        x_h1=-half + u[0] * 2 * half,
        x_h3=-half + u[1] * 2 * half,
        varphi1=(a - math.pi / 2 + _EDGE) + u[2] * (math.pi / 2 - a - 2 * _EDGE),
        psi1=psi1,
        phi1=lo_phi + u[4] * (psi1 - _EDGE - lo_phi),
        gamma=(-math.pi + _EDGE) + u[5] * (math.pi / 2 - 2 * _EDGE),
        heel_off_fraction=0.98 * u[6],
    )


def check_set(params: GaitParameters, gaits: str, limits: Limits, dt: float, robot: Any) -> dict[str, Any]:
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


def _spread(points: np.ndarray, first: int, n: int) -> list[int]:
    """Greedy farthest-point order of ``points`` (rows in the unit box), starting at row ``first``."""
    chosen = [first]
    dist = np.linalg.norm(points - points[first], axis=1)
    while len(chosen) < min(n, len(points)):
        k = int(np.argmax(dist))
        if dist[k] == 0.0:
            break
        chosen.append(k)
        dist = np.minimum(dist, np.linalg.norm(points - points[k], axis=1))
    return chosen


def _values(params: GaitParameters, fields: Sequence[str]) -> dict[str, float]:
    return {f: float(getattr(params, f) if f != "Th" else params.th) for f in fields}


def search_bc(
    search: BCSearch, robot: Any, progress: Callable[[str], None] | None = None
) -> tuple[dict[str, float], list[dict[str, float]], dict[str, Any]]:
    """The B/C preset, the B/C robustness sample and statistics of the search (see the module text)."""
    say = progress or (lambda _msg: None)
    limits = load_limits()
    coarse = tightened(limits, search.safety, search.margin_safety_m)
    seen: list[tuple[float, np.ndarray]] = []
    n_eval = 0

    def merit(u: np.ndarray) -> float:
        nonlocal n_eval
        n_eval += 1
        checks = check_set(bc_parameters(u, search), "BC", coarse, search.search_dt, robot)
        m = _merit(checks)
        if _feasible(checks):
            seen.append((m, np.array(u, dtype=float)))
        return m

    differential_evolution(
        merit,
        [(0.0, 1.0)] * len(BC_FIELDS),
        seed=search.seed,
        popsize=search.popsize,
        maxiter=search.maxiter,
        tol=0.0,
        polish=False,
        init="sobol",
        updating="immediate",
    )
    say(f"B/C search: {n_eval} candidates evaluated, {len(seen)} feasible at {search.search_dt * 1000:g} ms")
    if not seen:
        raise HeubrGaitError("the B/C search found no feasible parameter set; widen the search")
    seen.sort(key=lambda mu: mu[0])
    points = np.array([u for _, u in seen])
    order = _spread(points, 0, len(points))
    preset: dict[str, float] | None = None
    sample: list[dict[str, float]] = []
    confirmed = rejected = 0
    for k in order:
        params = bc_parameters(points[k], search)
        if not _feasible(check_set(params, "BC", limits, 1e-3, robot)):
            rejected += 1
            continue
        confirmed += 1
        values = _values(params, BC_FIELDS)
        if preset is None:
            preset = values
        else:
            sample.append(values)
        if len(sample) >= search.n_sets:
            break
    if preset is None or len(sample) < search.n_sets:
        raise HeubrGaitError(
            f"the B/C search confirmed {len(sample)} sets at 1 ms, fewer than n_sets = {search.n_sets}; "
            "search longer (maxiter) or lower n_sets"
        )
    stats = {"evaluated": n_eval, "feasible_coarse": len(seen), "confirmed": confirmed, "rejected_at_1ms": rejected}
    return preset, sample, stats


def draw_a_sets(
    n_sets: int, seed: int, robot: Any, a_cases: dict[str, GaitParameters]
) -> tuple[list[dict[str, float]], dict[str, Any]]:
    """Gait A's sets: ``Th`` and ``clearance`` from a scrambled Sobol sample, kept when every A case is stable."""
    sobol = qmc.Sobol(2, scramble=True, seed=seed).random(2 * n_sets)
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
    search: BCSearch | None = None, robot: Any = None, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """Run the B/C search and draw gait A's sets; the content of :data:`DEFAULT_PATH`."""
    from heubr_gait.planning.gait_params import PRESETS
    from heubr_gait.robots import robot as robot_named

    search = search or BCSearch()
    robot = robot or robot_named()
    preset, bc_sets, bc_stats = search_bc(search, robot, progress)
    a_cases = {name: PRESETS[name][1] for name in ("A_D0.3", "A_D0.5")}
    a_sets, a_stats = draw_a_sets(search.n_sets, search.seed, robot, a_cases)
    return {
        "about": "admissible parameter sets at the paper's stated values (heubr_gait.analysis.parameter_sets)",
        "search": asdict(search),
        "paper_stated_bc": PAPER_STATED_BC,
        "criterion": "largest least ZMP margin of gaits B and C within every URDF limit (min over B and C)",
        "preset_bc": preset,
        "sets": {"BC": bc_sets, "A": a_sets},
        "stats": {"BC": bc_stats, "A": a_stats},
    }


def dumps(data: dict[str, Any]) -> str:
    """The data file's text (stable key order, full float precision)."""
    return json.dumps(data, indent=1, sort_keys=True) + "\n"


@dataclass(frozen=True)
class ParameterSets:
    """The committed sample: the B/C preset values and the per-gait sets (``{"BC": [...], "A": [...]}``)."""

    preset_bc: dict[str, float]
    sets: dict[str, list[dict[str, float]]]
    source: str

    @property
    def n_sets(self) -> int:
        """How many paired sets (the smaller of the two samples)."""
        return min(len(self.sets["BC"]), len(self.sets["A"]))


def load_parameter_sets(path: str | Path = DEFAULT_PATH) -> ParameterSets:
    """Read a parameter-set file written by :func:`dumps`."""
    data = json.loads(Path(path).read_text())
    return ParameterSets(data["preset_bc"], data["sets"], str(path))


def paper_cases_for_set(sets: ParameterSets, i: int) -> list[Case]:
    """The four paper cases with set ``i``'s values (A's for both A cases, the shared B/C values for B and C)."""
    from heubr_gait.planning.gait_params import PRESETS

    cases = []
    for name, (gait, params) in PRESETS.items():
        values = sets.sets["A"][i] if gait == "A" else sets.sets["BC"][i]
        cases.append(Case(name, gait, params.replace(**values)))
    return cases
