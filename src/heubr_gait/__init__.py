"""heubr_gait: gait analysis of biped robots with actively driven toe joints (HEUBR_1)."""

from heubr_gait.comparison import Case, CaseResult, run_case
from heubr_gait.dynamics import CycleDynamics, cycle_dynamics, cycle_dynamics_batch, inverse_dynamics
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
from heubr_gait.gait_params import PRESETS, GaitParameters, gait_parameters
from heubr_gait.model import default_urdf_path, load, planar_root_joint
from heubr_gait.params import CONTACT_NAMES, HEUBR1, JOINT_NAMES, LINK_NAMES, JointLimit, RobotParameters
from heubr_gait.planning import PlannedCycle, plan_cycle, plan_cycles

__all__ = [
    "CONTACT_NAMES",
    "Case",
    "CaseCannotWalk",
    "CaseResult",
    "CycleDynamics",
    "GaitParameters",
    "GroundPenetration",
    "HEUBR1",
    "HeubrGaitError",
    "InvalidConfiguration",
    "InvalidParameter",
    "JOINT_NAMES",
    "JointLimit",
    "LINK_NAMES",
    "ModelLoadError",
    "OutputError",
    "OutputFolderInUse",
    "PRESETS",
    "PlannedCycle",
    "PlanningFailure",
    "RobotParameters",
    "TooMuchWork",
    "UnreachableStance",
    "cycle_dynamics",
    "cycle_dynamics_batch",
    "default_urdf_path",
    "gait_parameters",
    "inverse_dynamics",
    "load",
    "plan_cycle",
    "plan_cycles",
    "planar_root_joint",
    "run_case",
]
