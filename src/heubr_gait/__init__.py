"""heubr_gait: gait analysis of biped robots with actively driven toe joints (HEUBR_1).

Plan a cycle (:func:`plan_cycle`), analyse it (:func:`cycle_dynamics`, or :func:`run_case` for both),
check it against the joint limits (:func:`check_case_result` with :func:`limits_from_urdf`) and search
a feasible one (:func:`search_feasible`); ``docs/tutorial.md`` walks through them.
"""

from __future__ import annotations

# First, before any slow import (importlib.metadata takes tens of ms): a command's Ctrl-C or SIGTERM while the
# rest loads ends in one line.
import heubr_gait.cli.startup  # noqa: F401

# isort: split
import importlib
from typing import TYPE_CHECKING, Any

from heubr_gait.analysis.comparison import Case, CaseResult, check_case_result, run_case
from heubr_gait.dynamics.inverse import CycleDynamics, cycle_dynamics, cycle_dynamics_batch, inverse_dynamics
from heubr_gait.exceptions import (
    CaseCannotWalk,
    GroundPenetration,
    HeubrGaitError,
    InvalidConfiguration,
    InvalidParameter,
    ModelLoadError,
    OutputError,
    OutputFolderInUse,
    PlanningFailure,
    TooMuchWork,
    UnreachableStance,
)
from heubr_gait.gaits import PRESETS, gait_parameters
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.limits import LimitCheck, Limits
from heubr_gait.planning.cycle import PlannedCycle, plan_cycle, plan_cycles
from heubr_gait.robots import Robot, limits_from_urdf, load_limits, robot, robot_names
from heubr_gait.robots.model import default_urdf_path, load, planar_root_joint
from heubr_gait.robots.params import CONTACT_NAMES, HEUBR1, JOINT_NAMES, LINK_NAMES, JointLimit, RobotParameters
from heubr_gait.version import __version__

if TYPE_CHECKING:
    from heubr_gait.envelope.point import DEFAULT_SEARCH, PointResult, search_feasible
    from heubr_gait.envelope.space import SearchSettings
    from heubr_gait.reports.animation import AnimationTrack, write_animation_html

_LAZY: dict[str, str] = {
    "AnimationTrack": "heubr_gait.reports.animation",
    "DEFAULT_SEARCH": "heubr_gait.envelope.point",
    "PointResult": "heubr_gait.envelope.point",
    "SearchSettings": "heubr_gait.envelope.space",
    "search_feasible": "heubr_gait.envelope.point",
    "write_animation_html": "heubr_gait.reports.animation",
}
"""Names imported on first use (their modules load scipy's optimisers or meshcat)."""


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'heubr_gait' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "AnimationTrack",
    "CONTACT_NAMES",
    "Case",
    "CaseCannotWalk",
    "CaseResult",
    "CycleDynamics",
    "DEFAULT_SEARCH",
    "GaitParameters",
    "GroundPenetration",
    "HEUBR1",
    "HeubrGaitError",
    "InvalidConfiguration",
    "InvalidParameter",
    "JOINT_NAMES",
    "JointLimit",
    "LINK_NAMES",
    "LimitCheck",
    "Limits",
    "ModelLoadError",
    "OutputError",
    "OutputFolderInUse",
    "PRESETS",
    "PlannedCycle",
    "PlanningFailure",
    "PointResult",
    "Robot",
    "RobotParameters",
    "SearchSettings",
    "TooMuchWork",
    "UnreachableStance",
    "__version__",
    "check_case_result",
    "cycle_dynamics",
    "cycle_dynamics_batch",
    "default_urdf_path",
    "gait_parameters",
    "inverse_dynamics",
    "limits_from_urdf",
    "load",
    "load_limits",
    "plan_cycle",
    "plan_cycles",
    "planar_root_joint",
    "robot",
    "robot_names",
    "run_case",
    "search_feasible",
    "write_animation_html",
]
