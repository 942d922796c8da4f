"""The step and speed envelope of gaits A, B and C under one set of limits: the frontier.

One module per concept:

- :mod:`~heubr_gait.envelope.space`: the free parameters, their box, the search settings;
- :mod:`~heubr_gait.envelope.evaluation`: one candidate's merit (batched, and through ``run_case``);
- :mod:`~heubr_gait.envelope.point`: the search of one ``(gait, D, Tc)`` (differential evolution);
- :mod:`~heubr_gait.envelope.maximise`: the longest step at one Tc with D a decision variable (or the top speed);
- :mod:`~heubr_gait.envelope.entry`: one entry searched (seeds, slices) and certified at 1 ms;
- :mod:`~heubr_gait.envelope.frontier`: the frontier entry and a gait's frontier;
- :mod:`~heubr_gait.envelope.continuation`: the walk over Tc, continuation sweeps, the gap rule, the top speed;
- :mod:`~heubr_gait.envelope.archive`: the committed archive of points confirmed feasible at 1 ms;
- :mod:`~heubr_gait.envelope.sensitivity`: the frontier with one assumed limit scaled;
- :mod:`~heubr_gait.envelope.cost`: the least cost of transport and peak knee torque at each speed;
- :mod:`~heubr_gait.envelope.sweep`: every gait's frontier, sensitivity and cost runs as units;
- :mod:`~heubr_gait.envelope.units`: how the units run (processes, Dask) and their cache;
- :mod:`~heubr_gait.envelope.points`: given points (``--D VALUES``) by the same point search;
- :mod:`~heubr_gait.reports.envelope`: envelope.json, envelope.md and the figure of either.
"""

from heubr_gait.envelope.archive import ArchivedPoint, load_archive
from heubr_gait.envelope.continuation import gait_frontier
from heubr_gait.envelope.evaluation import Evaluation, evaluate, evaluate_batch
from heubr_gait.envelope.frontier import (
    RESOLUTION_M,
    SEARCH_BOUND,
    BracketSettings,
    FrontierEntry,
    FrontierSearch,
    GaitFrontier,
    search_and_certify,
)
from heubr_gait.envelope.maximise import OptimumSettings
from heubr_gait.envelope.point import PointResult, search_feasible
from heubr_gait.envelope.points import (
    DEFAULT_D,
    DEFAULT_TC,
    QUICK_D,
    QUICK_TC,
    Grid,
    PointsEnvelope,
    row_key,
    run_points,
    search_row,
)
from heubr_gait.envelope.sensitivity import DEFAULT_SCALES, sensitivity_frontier, sensitivity_tcs
from heubr_gait.envelope.space import (
    FREE_PARAMETERS,
    QUICK_SETTINGS,
    REFERENCE_TC,
    SearchBox,
    SearchSettings,
    SearchSpace,
    search_box,
    tightened,
)
from heubr_gait.envelope.sweep import (
    DEFAULT_FRONTIER_TC,
    QUICK_BRACKET,
    QUICK_FRONTIER_TC,
    FrontierEnvelope,
    FrontierPlan,
    assumed_limits,
    default_sensitivity,
    run_frontier,
)
from heubr_gait.envelope.units import RunOptions, SchedulerUnavailable, code_version, robot_fingerprint

__all__ = [
    "DEFAULT_D",
    "DEFAULT_FRONTIER_TC",
    "DEFAULT_SCALES",
    "DEFAULT_TC",
    "FREE_PARAMETERS",
    "QUICK_BRACKET",
    "QUICK_D",
    "QUICK_FRONTIER_TC",
    "QUICK_SETTINGS",
    "QUICK_TC",
    "REFERENCE_TC",
    "RESOLUTION_M",
    "SEARCH_BOUND",
    "ArchivedPoint",
    "BracketSettings",
    "Evaluation",
    "FrontierEntry",
    "FrontierEnvelope",
    "FrontierPlan",
    "FrontierSearch",
    "GaitFrontier",
    "Grid",
    "OptimumSettings",
    "PointResult",
    "PointsEnvelope",
    "RunOptions",
    "SchedulerUnavailable",
    "SearchBox",
    "SearchSettings",
    "SearchSpace",
    "assumed_limits",
    "code_version",
    "default_sensitivity",
    "evaluate",
    "evaluate_batch",
    "gait_frontier",
    "load_archive",
    "robot_fingerprint",
    "row_key",
    "run_frontier",
    "run_points",
    "search_and_certify",
    "search_box",
    "search_feasible",
    "search_row",
    "sensitivity_frontier",
    "sensitivity_tcs",
    "tightened",
]
