"""How robust each claim is: the fraction of admissible parameter sets in which it holds.

The paper underdetermines its parameters (for gaits B and C only D, H, Tc,
beta, mu and alpha survive), so a verdict at one preset may hinge on the
preset. :func:`claims_over_sets` re-evaluates every claim of
:func:`heubr_gait.analysis.claims.evaluate_claims` for each set of the committed sample
(:mod:`heubr_gait.studies.parameter_sets`); :func:`heubr_gait.analysis.claims.attach_robustness`
then gives each claim ``{"sets": N, "holds_fraction": f}``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from heubr_gait.analysis.claims import Claim, evaluate_claims
from heubr_gait.analysis.comparison import run_case
from heubr_gait.dynamics.distributions import DEFAULT_FORCE_DISTRIBUTION, ForceDistribution
from heubr_gait.planning.gait_params import defaults_for
from heubr_gait.studies.parameter_sets import (
    ParameterSets,
    paper_cases_for_set,
    spread,
    toe_at_lift_off,
)

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

ROBUSTNESS_DT_S = 2e-3
"""Sampling step of the robustness evaluation [s] (the preset's own claims use the run's step)."""


def claims_over_sets(
    sets: ParameterSets,
    dt: float = ROBUSTNESS_DT_S,
    friction: float = 0.8,
    robot: Robot | None = None,
    progress: Callable[[str], None] | None = None,
    force_split: str | ForceDistribution = DEFAULT_FORCE_DISTRIBUTION,
) -> list[list[Claim]]:
    """The claims of the four paper cases for each parameter set of ``sets``."""
    per_set = []
    for i in range(sets.n_sets):
        results = {
            c.name: run_case(c, dt=dt, friction=friction, robot=robot, force_split=force_split)
            for c in paper_cases_for_set(sets, i)
        }
        per_set.append(evaluate_claims(results))
        if progress and (i + 1) % 8 == 0:
            progress(f"robustness: {i + 1} of {sets.n_sets} parameter sets")
    return per_set


def robustness_info(sets: ParameterSets, dt: float) -> dict[str, Any]:
    """The report's ``"robustness"`` block: what the fractions were measured over.

    ``"spread"``: each free parameter's least and largest value over the sets used (B/C fields and gait
    A's ``Th`` [s] and ``clearance`` [m]); ``"c_toe_at_lift_off_rad"``: the same for C's toe joint at ``Td``.
    """
    n = sets.n_sets
    bc, a = sets.sets["BC"][:n], sets.sets["A"][:n]
    toe = [toe_at_lift_off(defaults_for("C").replace(**values)) for values in bc]
    return {
        "sets": n,
        "source": "heubr_gait/data/parameter_sets.json (scripts/sample_parameter_sets.py)",
        "selection": "B/C: a seeded random walk inside the feasible region (B and C within every limit), "
        "from the margin preset and from the deepest-toe set; gait A: Th and clearance from a seeded Sobol "
        "sample, stable sets kept",
        "dt_s": dt,
        "spread": {**spread(bc), **spread(a)},
        "c_toe_at_lift_off_rad": {"min": min(toe), "max": max(toe)} if toe else None,
    }
