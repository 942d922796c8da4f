"""Gaits searched for another robot: the free parameters of A, B and C under its own limits.

HEUBR_1's presets scaled by leg length (:func:`heubr_gait.analysis.cases.scaled_paper_cases`, the same Froude
number) fix each case's step ``D``, hip height ``H``, cycle time ``Tc``, ``beta`` and ``mu`` for the robot:
those stay, as the paper's stated values stay in HEUBR_1's search. The rest is searched with the criterion of
HEUBR_1's B/C presets (``docs/gaits.md``), the largest least ZMP margin within every limit of the robot's
own URDF (:mod:`heubr_gait.analysis.parameter_sets`, seeded ``differential_evolution`` from the scaled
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
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.analysis.cases import leg_ratio, scaled_paper_cases
from heubr_gait.analysis.comparison import Case
from heubr_gait.analysis.limits import Limits, limits_from_urdf
from heubr_gait.analysis.parameter_sets import (
    BC_FIELDS,
    BCSearch,
    UnitBox,
    _best_confirmed,
    _de_candidates,
    _merit,
    bc_parameters,
    unit_point,
)
from heubr_gait.planning.gait_params import GaitParameters

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

DATA_DIR = Path(__file__).resolve().parents[1] / "data"
ROBOT_SEARCH = BCSearch(popsize=5, maxiter=12)
"""The robots' search: HEUBR_1's seed, floor and safety factors, a smaller population and fewer generations."""
A_FIELDS: tuple[str, ...] = ("x_h1", "x_h3", "H")
"""The fields a robot's A search chooses."""
A_H_RANGE: tuple[float, float] = (0.7, 1.05)
"""The A search's hip height box over the leg ratio ``k`` (HEUBR_1's A presets: 0.8 and 1.0)."""
STATED_FIELDS: tuple[str, ...] = ("D", "H", "Tc", "beta", "mu", "alpha", "alpha_ball")
"""The scaled case's fields the B/C search keeps."""


def robot_sets_path(name: str) -> Path:
    """The committed file of robot ``name``'s searched parameter sets (``data/parameter_sets_<name>.json``)."""
    return DATA_DIR / f"parameter_sets_{name}.json"


def _scaled(robot: Robot) -> dict[str, Case]:
    """The robot's scaled paper cases by the paper's case each stands for."""
    return {c.paper_case: c for c in scaled_paper_cases(robot)}


def stated_bc(robot: Robot) -> dict[str, Any]:
    """The fields of the robot's scaled B/C case that its search keeps (:data:`STATED_FIELDS`)."""
    params = _scaled(robot)["B_D0.5"].params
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
    scaled = _scaled(robot)["C_D0.5"].params
    start = np.clip(unit_point({f: getattr(scaled, f) for f in BC_FIELDS}, search, stated), 0.0, 1.0)
    return UnitBox(lambda u: bc_parameters(u, search, stated), len(BC_FIELDS), limits, start), stated


def search_robot(
    robot: Robot, search: BCSearch = ROBOT_SEARCH, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """The robot's searched values per paper case (``{"A_D0.3": {...}, ..., "BC": {...}}``) and the statistics."""
    limits = limits_from_urdf(robot=robot)
    values: dict[str, Any] = {}
    stats: dict[str, Any] = {}
    box, stated = _bc_box(robot, search, limits)
    seen, n_eval = _de_candidates(search, robot, "BC", lambda _p, checks: _merit(checks), search.maxiter, box)
    values["BC"], rejected = _best_confirmed(seen, search, "BC", robot, box)
    stats["BC"] = {"evaluated": n_eval, "feasible_coarse": len(seen), "rejected_at_1ms": rejected}
    if progress:
        progress(
            f"{robot.name} B/C search: {n_eval} candidates, {len(seen)} feasible at {search.search_dt * 1000:g} ms"
        )
    scaled = _scaled(robot)
    for role in ("A_D0.3", "A_D0.5"):
        a_box = _a_box(scaled[role].params, leg_ratio(robot), limits)
        seen, n_eval = _de_candidates(search, robot, "A", lambda _p, checks: _merit(checks), search.maxiter, a_box)
        values[role], rejected = _best_confirmed(seen, search, "A", robot, a_box, A_FIELDS)
        stats[role] = {"evaluated": n_eval, "feasible_coarse": len(seen), "rejected_at_1ms": rejected}
        if progress:
            progress(f"{robot.name} {role} search: {n_eval} candidates, {len(seen)} feasible")
    return {"stated_bc": stated, "values": values, "stats": stats}


def draw_robot_sets(
    robot: Robot, search: BCSearch = ROBOT_SEARCH, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """The content of :func:`robot_sets_path` for ``robot``: the searched values, settings and statistics."""
    found = search_robot(robot, search, progress)
    return {
        "about": f"the free parameters of gaits A, B and C searched for {robot.title} under its own limits "
        "(heubr_gait.analysis.robot_sets)",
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
    """A robot's committed searched values: per paper case the fields to set on its scaled case."""

    robot: str
    values: Mapping[str, Mapping[str, float]]
    source: str

    def fields_for(self, role: str) -> Mapping[str, float]:
        """The searched fields of the paper's case ``role`` (B and C share theirs)."""
        return self.values["BC" if role in ("B_D0.5", "C_D0.5") else role]


def load_robot_sets(name: str, path: Path | None = None) -> RobotSets | None:
    """Robot ``name``'s committed searched values, or None when it has none."""
    p = path or robot_sets_path(name)
    if not p.is_file():
        return None
    data = json.loads(p.read_text())
    return RobotSets(data["robot"], data["values"], str(p.relative_to(DATA_DIR.parents[1]) if path is None else p))


def robot_paper_cases(robot: Robot, defaults: Mapping[str, object] | None = None) -> tuple[list[Case], str]:
    """The robot's four paper cases and where their parameters come from.

    The scaled cases with the committed searched values set (origin ``"searched"``) when the robot has a
    file; else the scaled ones (``"scaled"``). Names from the real step, roles the paper's cases.
    """
    sets = load_robot_sets(robot.name) if robot.has_committed_urdf and robot.urdf_dir is None else None
    cases = scaled_paper_cases(robot, defaults)
    if sets is None:
        return cases, "scaled"
    origin = f"searched for {robot.name} under its own limits ({sets.source})"
    return [
        replace(c, params=c.params.replace(**sets.fields_for(c.paper_case)), origin=origin) for c in cases
    ], "searched"


def dumps(data: dict[str, Any]) -> str:
    """The data file's text (stable key order, full float precision)."""
    return json.dumps(data, indent=1, sort_keys=True) + "\n"
