"""One robot the pipeline can walk: its planar URDF, its limits and where they come from."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from pinocchio.robot_wrapper import RobotWrapper

from heubr_gait.exceptions import ModelLoadError
from heubr_gait.model import load
from heubr_gait.params import JointLimit
from heubr_gait.robots.reduction import SagittalModel

_ROOT = Path(__file__).resolve().parents[3]
_DATA = Path(__file__).resolve().parents[1] / "data"


@dataclass(frozen=True)
class Robot:
    """A sagittal robot of the 9-link family.

    Attributes:
        name: the name ``--robot`` takes (``"heubr1"``, ``"talos"``, ``"g1"``).
        title: how the docs write it (``"HEUBR_1"``).
        urdf_file: file name of its planar URDF in ``robots/`` (``"talos_sagittal.urdf"``).
        source: what its numbers come from (the paper, or a 3D URDF of example-robot-data).
        joint_limits: joint name -> limits, as written in the planar URDF.
        limits_source: joint name -> ``"urdf"`` (the robot's own URDF) or ``"assumed"`` (ours).
        reduce: builds the :class:`~heubr_gait.robots.reduction.SagittalModel` from the 3D URDF
            (``None`` for HEUBR_1, whose planar URDF is written from its parameters).
    """

    name: str
    title: str
    urdf_file: str
    source: str
    joint_limits: Mapping[str, JointLimit]
    limits_source: Mapping[str, str]
    reduce: Callable[[], SagittalModel] | None = None

    @property
    def urdf_relative_path(self) -> Path:
        """``robots/<urdf_file>``, relative to the repository."""
        return Path("robots") / self.urdf_file

    def urdf_path(self) -> Path:
        """The committed planar URDF (source tree, else the package's data folder).

        Raises:
            ModelLoadError: neither exists.
        """
        candidates = [_ROOT / self.urdf_relative_path, _DATA / self.urdf_file]
        for candidate in candidates:
            if candidate.is_file():
                return candidate
        raise ModelLoadError(str(candidates[0]), f"file not found; run scripts/make_urdf.py --robot {self.name}")

    def load(self, fixed_base: bool = False) -> RobotWrapper:
        """Its planar URDF in Pinocchio (:func:`heubr_gait.model.load`): planar base, nq = 11 (8 fixed)."""
        return load(self.urdf_path(), fixed_base=fixed_base)

    @property
    def total_mass(self) -> float:
        """Total mass read from its planar URDF through Pinocchio [kg]."""
        import pinocchio as pin

        return float(pin.computeTotalMass(self.load().model))
