"""Gaits searched for another robot: the free parameters of A, B and C under its own limits.

HEUBR_1's presets scaled by leg length (:func:`heubr_gait.analysis.cases.scaled_paper_cases`, the same Froude
number) fix each case's step ``D``, hip height ``H``, cycle time ``Tc``, ``beta`` and ``mu`` for the robot:
those stay, as the paper's stated values stay in HEUBR_1's search. The rest is searched with the criterion of
HEUBR_1's B/C presets (``docs/gaits.md``), the largest least ZMP margin within every limit of the robot's
own URDF (:mod:`heubr_gait.studies.parameter_sets`, seeded ``differential_evolution`` from the scaled
case, confirmed at 1 ms):

- **B and C** share ``x_h1``, ``x_h3``, ``varphi1``, ``psi1``, ``phi1``, ``gamma`` and ``heel_off_fraction``
  in the box of HEUBR_1's search at the robot's step and foot angles; the criterion is the least margin of
  the two gaits;
- **A** (each of the two A cases): ``x_h1``, ``x_h3`` in ``[-D/2, D/2]`` and ``H`` in ``[0.7, 1.05] k``
  (``k`` the leg ratio); the paper states A's values for HEUBR_1 only.

:func:`draw_robot_sets` makes a robot's data file (``scripts/sample_parameter_sets.py --robot NAME``),
:func:`robot_paper_cases` gives compare-gaits its cases: the searched ones when the robot has a committed
file, else the scaled ones.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.analysis.cases import leg_ratio, restriction_clips, scaled_paper_cases
from heubr_gait.analysis.comparison import Case
from heubr_gait.exceptions import InputFileError
from heubr_gait.gaits import PRESETS
from heubr_gait.gaits import gait as gait_named
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.io.jsonio import loads_strict
from heubr_gait.io.reading import read_input_file
from heubr_gait.limits import LimitCheck, Limits
from heubr_gait.studies.parameter_sets import (
    BC_FIELDS,
    BCSearch,
    UnitBox,
    _de_candidates,
    _merit,
    _values,
    bc_parameters,
    check_set,
    first_confirmed,
    unit_point,
)

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

DATA_DIR = Path(__file__).resolve().parents[1] / "data"
ROBOT_SEARCH = BCSearch(popsize=5, maxiter=12)
"""The robots' search: HEUBR_1's seed, floor and safety factors, a smaller population and fewer generations."""
A_FIELDS: tuple[str, ...] = ("x_h1", "x_h3", "H")
"""The fields a robot's A search chooses."""
A_H_RANGE: tuple[float, float] = (0.7, 1.05)
"""The A search's hip height box over the leg ratio ``k`` (HEUBR_1's A presets: 0.8 and 1.0)."""
STATED_FIELDS: tuple[str, ...] = ("D", "H", "Tc", "beta", "mu", "alpha", "alpha_ball", "clearance")
"""The scaled case's fields the B/C search keeps."""


def robot_sets_path(name: str) -> Path:
    """The committed file of robot ``name``'s searched parameter sets (``data/parameter_sets_<name>.json``)."""
    return DATA_DIR / f"parameter_sets_{name}.json"


def _scaled(robot: Robot) -> dict[str, Case]:
    """The robot's scaled paper cases by the paper's case each stands for."""
    return {c.paper_case: c for c in scaled_paper_cases(robot)}


def stated_bc(robot: Robot) -> dict[str, Any]:
    """The fields of the robot's scaled B/C case that its search keeps (:data:`STATED_FIELDS`)."""
    params = _scaled(robot)[gait_named("B").default_preset].params
    return {f: getattr(params, f) for f in STATED_FIELDS}


def _a_box(base: GaitParameters, k: float, limits: Limits) -> UnitBox:
    """The A search's unit box around the scaled case ``base`` (its start: the scaled case's own point)."""
    half = 0.5 * base.D * (1 - 1e-9)
    lo, hi = A_H_RANGE[0] * k, A_H_RANGE[1] * k

    def params(u: np.ndarray) -> GaitParameters:
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        return base.replace(x_h1=-half + u[0] * 2 * half, x_h3=-half + u[1] * 2 * half, H=lo + u[2] * (hi - lo))

    start = np.clip([(base.x_h1 + half) / (2 * half), (base.x_h3 + half) / (2 * half), (base.H - lo) / (hi - lo)], 0, 1)
    return UnitBox(params, len(A_FIELDS), limits, np.array(start))


def _bc_box(robot: Robot, search: BCSearch, limits: Limits) -> tuple[UnitBox, dict[str, Any]]:
    """The B/C search's unit box at the robot's scaled step (its start: the scaled C case) and the kept fields."""
    stated = stated_bc(robot)
    scaled = _scaled(robot)[gait_named("C").default_preset].params
    start = np.clip(unit_point({f: getattr(scaled, f) for f in BC_FIELDS}, search, stated), 0.0, 1.0)
    return UnitBox(lambda u: bc_parameters(u, search, stated), len(BC_FIELDS), limits, start), stated


def _search_one(
    search: BCSearch, robot: Robot, gaits: str, box: UnitBox, fields: tuple[str, ...]
) -> tuple[dict[str, float], dict[str, Any], dict[str, Any]]:
    """One search: the values, its statistics and its outcome (``within_limits``, per gait ``binding``, ``worst``).

    The best candidate confirmed at 1 ms within every limit; when there is none, the least-violating one
    (the lowest merit of the candidates every gait of which was planned: the least summed excess over the
    limits, then the largest ZMP margin), its binding limit and three most used limits at 1 ms (the search's
    limits: ZMP margin >= 10 mm).
    """
    every: list[tuple[float, np.ndarray, bool]] = []
    seen, n_eval = _de_candidates(search, robot, gaits, lambda _p, c: _merit(c), search.maxiter, box, every)
    values, rejected = first_confirmed(robot, seen, search, gaits, box, fields)
    stats = {"evaluated": n_eval, "feasible_coarse": len(seen), "rejected_at_1ms": rejected}
    if values is not None:
        return values, stats, {"within_limits": True, "binding": {g: None for g in gaits}}
    _, u, _ = min([e for e in every if e[2]] or every, key=lambda e: e[0])
    params = box.params(u)
    checks = check_set(robot, params, gaits, box.limits, 1e-3)
    outcome = {
        "within_limits": False,
        "candidate": "the least-violating of all candidates (no set within every limit found)",
        "binding": {g: c.binding if isinstance(c, LimitCheck) else c for g, c in checks.items()},
        "worst": {g: c.worst() if isinstance(c, LimitCheck) else [] for g, c in checks.items()},
    }
    return _values(params, fields), stats, outcome


def search_robot(
    robot: Robot, search: BCSearch = ROBOT_SEARCH, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """The robot's searched values per paper case (``{"A_D0.3": {...}, ..., "BC": {...}}``), statistics, outcomes."""
    limits = robot.limits
    values: dict[str, Any] = {}
    stats: dict[str, Any] = {}
    outcome: dict[str, Any] = {}
    box, stated = _bc_box(robot, search, limits)
    values["BC"], stats["BC"], outcome["BC"] = _search_one(search, robot, "BC", box, BC_FIELDS)
    if progress:
        progress(f"{robot.name} B/C search: {_said(stats['BC'], outcome['BC'], search)}")
    scaled = _scaled(robot)
    for role in gait_named("A").paper_presets:
        a_box = _a_box(scaled[role].params, leg_ratio(robot), limits)
        values[role], stats[role], outcome[role] = _search_one(search, robot, "A", a_box, A_FIELDS)
        if progress:
            progress(f"{robot.name} {role} search: {_said(stats[role], outcome[role], search)}")
    return {"stated_bc": stated, "values": values, "stats": stats, "outcome": outcome}


def _said(stats: Mapping[str, Any], outcome: Mapping[str, Any], search: BCSearch) -> str:
    """A search's progress line: its candidates, and the binding limits when none is within every limit."""
    text = f"{stats['evaluated']} candidates, {stats['feasible_coarse']} feasible at {search.search_dt * 1000:g} ms"
    if outcome["within_limits"]:
        return text
    return f"{text}; none within every limit at 1 ms (binding: {outcome['binding']})"


def draw_robot_sets(
    robot: Robot, search: BCSearch = ROBOT_SEARCH, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """The content of :func:`robot_sets_path` for ``robot``: the searched values, settings and statistics."""
    found = search_robot(robot, search, progress)
    return {
        "about": f"the free parameters of gaits A, B and C searched for {robot.title} under its own limits "
        "(heubr_gait.studies.robot_sets); outcome[case].within_limits false: no set within every limit found, "
        "the values are the least-violating candidate's",
        "robot": robot.name,
        "search": asdict(search),
        "criterion": "largest least ZMP margin within every URDF limit (B and C: min over the two, shared values)",
        "start": "the case scaled from HEUBR_1's preset by leg length (heubr_gait.analysis.cases.scaled_paper_cases)",
        "a_fields": list(A_FIELDS),
        "a_H_range_over_k": list(A_H_RANGE),
        "bc_fields": list(BC_FIELDS),
        **found,
    }


@dataclass(frozen=True)
class RobotSets:
    """A robot's committed searched values: per paper case the fields to set on its scaled case.

    ``outcome``: per search (``"A_D0.3"``, ``"A_D0.5"``, ``"BC"``) whether a set within every limit was found
    and, if not, the binding limit of the least-violating candidate per gait (:func:`_search_one`).
    """

    robot: str
    values: Mapping[str, Mapping[str, float]]
    source: str
    outcome: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    @staticmethod
    def key(role: str) -> str:
        """The search that gave the paper's case ``role`` its values (B and C share ``"BC"``)."""
        return "BC" if role in (gait_named("B").default_preset, gait_named("C").default_preset) else role

    def fields_for(self, role: str) -> Mapping[str, float]:
        """The searched fields of the paper's case ``role`` (B and C share theirs)."""
        return self.values[self.key(role)]

    def origin(self, role: str, gait: str, name: str) -> str:
        """``Case.origin`` of the searched case ``name`` (the paper's ``role``): the file, the outcome if none found.

        ``gait``: the case's gait, whose binding limit is named.
        """
        text = f"searched for {self.robot} under its own limits ({self.source})"
        outcome = self.outcome.get(self.key(role), {"within_limits": True})
        if outcome["within_limits"]:
            return text
        binding = outcome["binding"][gait]
        return (
            f"{text}: no set within every limit found for {name}, the least-violating candidate "
            f"(binding at 1 ms: {binding})"
        )


def load_robot_sets(name: str, path: Path | None = None) -> RobotSets | None:
    """Robot ``name``'s committed searched values, or None when it has none."""
    p = path or robot_sets_path(name)
    if not p.exists():
        return None
    text = read_input_file(p, InputFileError, syntax="json", kind="a robot's parameter-set .json file")
    try:
        data = loads_strict(text)
    except ValueError as e:
        raise InputFileError(str(p), f"not JSON ({e})") from None
    source = str(p.relative_to(DATA_DIR.parents[1]) if path is None else p)
    return RobotSets(data["robot"], data["values"], source, data.get("outcome", {}))


def robot_paper_cases(robot: Robot, defaults: Mapping[str, object] | None = None) -> tuple[list[Case], str]:
    """The robot's four paper cases and where their parameters come from.

    The scaled cases with the committed searched values set (origin ``"searched"``) when the robot has a
    file; else the scaled ones (``"scaled"``). Names from the real step, roles the paper's cases. Each
    case's ``origin`` names the file, says when the search found no set within every limit, and keeps the
    scaled case's restriction clips (:func:`heubr_gait.analysis.cases.restriction_clips`) of the fields
    the search does not set.
    """
    sets = load_robot_sets(robot.name) if robot.has_committed_urdf and robot.urdf_dir is None else None
    cases = scaled_paper_cases(robot, defaults)
    if sets is None:
        return cases, "scaled"
    out = []
    for c in cases:
        searched = sets.fields_for(c.paper_case)
        clips = [k for k in restriction_clips(robot, PRESETS[c.paper_case][1]) if k.field not in searched]
        origin = "; ".join([sets.origin(c.paper_case, c.gait, c.name), *(k.words() for k in clips)])
        out.append(replace(c, params=c.params.replace(**searched), origin=origin))
    return out, "searched"


def dumps(data: dict[str, Any]) -> str:
    """The data file's text (stable key order, full float precision)."""
    return json.dumps(data, indent=1, sort_keys=True) + "\n"
