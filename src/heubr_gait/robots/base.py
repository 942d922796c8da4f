"""One robot the pipeline can walk: its planar URDF, its planner parameters, its limits and where they come from."""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from functools import cache, cached_property
from pathlib import Path
from typing import Any

import pinocchio as pin
from pinocchio.robot_wrapper import RobotWrapper

from heubr_gait.exceptions import HeubrGaitError, InvalidParameter, ModelLoadError, value_or_type
from heubr_gait.limits import Limits
from heubr_gait.robots.limit_files import limits_from_urdf
from heubr_gait.robots.model import BASE_NAMES, load, packaged_urdf_path, shared
from heubr_gait.robots.params import JOINT_NAMES, JointLimit, RobotParameters
from heubr_gait.robots.reduction import SagittalModel
from heubr_gait.robots.toe import ToeSplit


@dataclass(frozen=True, eq=False, repr=False)
class Robot:
    """A sagittal robot of the 9-link family: the one object the planner, the dynamics and the limits take.

    It can stand wherever a Pinocchio ``RobotWrapper`` of the planar model is expected
    (:attr:`model`, :attr:`data`, :attr:`visual_model`, :attr:`collision_model` are its wrapper's,
    loaded once on first use).

    Attributes:
        name: the name ``--robot`` takes (``"heubr1"``, ``"talos"``, ``"g1"``).
        title: how the docs write it (``"HEUBR_1"``).
        urdf_file: file name of its planar URDF in ``robots/`` (``"talos_sagittal.urdf"``).
        source: what its numbers come from (the paper, or a 3D URDF of example-robot-data).
        params: the planner's parameters (lengths [m], masses [kg], foot geometry, joint limits).
        limits_source: joint name -> ``"urdf"`` (the robot's own URDF) or ``"assumed"`` (ours).
        reduce: builds the :class:`~heubr_gait.robots.reduction.SagittalModel` from the 3D URDF
            (``None`` for HEUBR_1, whose planar URDF is written from its parameters).
        toe: the toe split of a reduced humanoid (``None`` for HEUBR_1, whose toe is its own).
        urdf_dir: the folder its planar URDF was written to by :meth:`with_urdf_in` (a robot with a toe
            split other than the default has no committed URDF) or read from by :meth:`with_urdf`, else ``None``.
        committed_toe: the toe split of its committed planar URDF (``ToeSplit()`` but for the human model).
        origin: the 3D URDF a robot of ``robot(urdf=...)`` was reduced from (it has no committed URDF), else
            ``None``.

    Two robots are equal when every field but ``reduce`` is; a robot of :func:`heubr_gait.robots.robot`
    pickles as its name, toe split and URDF location, and is rebuilt by ``robot(name, toe)`` on loading.
    """

    name: str
    title: str
    urdf_file: str
    source: str
    params: RobotParameters
    limits_source: Mapping[str, str]
    reduce: Callable[[], SagittalModel] | None = None
    toe: ToeSplit | None = None
    urdf_dir: Path | None = None
    origin: Path | None = None
    committed_toe: ToeSplit = ToeSplit()

    def _fields(self) -> tuple[Any, ...]:
        return (
            self.name,
            self.title,
            self.urdf_file,
            self.source,
            self.params,
            dict(self.limits_source),
            self.toe,
            self.urdf_dir,
            self.origin,
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Robot):
            return NotImplemented
        return self is other or self._fields() == other._fields()

    def __hash__(self) -> int:
        return hash((self.name, self.toe, self.urdf_dir, self.urdf_file, self.origin))

    def __repr__(self) -> str:
        toe = "" if self.toe is None or self.toe == self.committed_toe else f", {self.toe}"
        text = f"robot({self.name!r}{toe})" if self.origin is None else f"robot(urdf={str(self.origin)!r}{toe})"
        return text if self.urdf_dir is None else f"{text}.with_urdf({str(self.urdf_dir / self.urdf_file)!r})"

    def __reduce__(self) -> tuple[Any, ...]:
        """By name, toe split and URDF location when ``robot(name, toe)`` rebuilds it, else field by field."""
        try:  # a robot of robot(urdf=...) is pickled field by field: no other process knows its name
            named = None if self.origin is not None else _named(self.name, self.toe, self.urdf_dir, self.urdf_file)
        except HeubrGaitError:  # not one of robot()'s: pickled field by field
            named = None
        if named == self:
            return (_named, (self.name, self.toe, self.urdf_dir, self.urdf_file))
        fields = (self.name, self.title, self.urdf_file, self.source, self.params, dict(self.limits_source))
        return (Robot, (*fields, self.reduce, self.toe, self.urdf_dir, self.origin, self.committed_toe))

    @property
    def joint_limits(self) -> Mapping[str, JointLimit]:
        """Joint name -> limits, as written in the planar URDF."""
        return self.params.joint_limits

    @cached_property
    def limits(self) -> Limits:
        """Its default limit set: its planar URDF's joint limits, the default ZMP margin and friction.

        What :func:`heubr_gait.robots.limit_files.limits_from_urdf` gives for it (read once); a limit file's
        overrides: :func:`heubr_gait.robots.limit_files.load_limits`, other values: ``robot.limits.replace(...)``.

        Raises:
            ModelLoadError: its URDF is missing, malformed, or a joint has no complete ``<limit>``.
        """
        return limits_from_urdf(robot=self)

    @property
    def urdf_relative_path(self) -> Path:
        """``robots/<urdf_file>``, relative to the repository."""
        return Path("robots") / self.urdf_file

    @property
    def has_committed_urdf(self) -> bool:
        """Whether its planar URDF is one of the committed ones (HEUBR_1, or a named robot's default toe split)."""
        return self.origin is None and (self.toe is None or self.toe == self.committed_toe)

    def urdf_text(self) -> str:
        """Its planar URDF as text (HEUBR_1's from its parameters, a humanoid's from its reduction)."""
        # at call time: keeps robots.urdf out of the start-up of import heubr_gait
        from heubr_gait.robots.urdf import (
            sagittal_urdf_text,
            urdf_text,
        )

        return urdf_text(self.params) if self.reduce is None else sagittal_urdf_text(self.reduce())

    def with_urdf_in(self, folder: Path) -> Robot:
        """The same robot with its planar URDF written to ``folder / urdf_file`` (atomically), read from there.

        For a toe split other than the default, which has no committed URDF.

        Raises:
            InvalidParameter: ``folder`` is not a ``str`` or ``os.PathLike``.
        """
        # at call time: keeps io.files out of the start-up of import heubr_gait
        from heubr_gait.io.files import write_atomic

        _check_path("folder", folder)
        write_atomic(Path(folder) / self.urdf_file, self.urdf_text())
        return replace(self, urdf_dir=Path(folder))

    def with_urdf(self, path: str | Path) -> Robot:
        """The same robot (planner parameters, limits source) with its model read from the planar URDF ``path``.

        A variant of its own URDF (other masses, say), with the joints and contact frames of the family.

        Raises:
            InvalidParameter: ``path`` is not a ``str`` or ``os.PathLike``.
        """
        _check_path("path", path)
        path = Path(path)
        return replace(self, urdf_dir=path.parent, urdf_file=path.name)

    def urdf_path(self) -> Path:
        """The committed planar URDF as the package ships it, or the one written by :meth:`with_urdf_in`.

        The shipped one is :func:`heubr_gait.robots.model.packaged_urdf_path`'s.

        Raises:
            ModelLoadError: none exists.
        """
        if self.urdf_dir is not None:
            path = self.urdf_dir / self.urdf_file
            if not path.is_file():
                raise ModelLoadError(str(path), "file not found; call Robot.with_urdf_in(folder) again")
            return path
        if self.origin is not None:  # robot(urdf=...): its planar URDF in a private temporary folder

            # at call time: keeps io.files out of the start-up of import heubr_gait
            from heubr_gait.io.files import write_atomic

            text = self.urdf_text()
            path = private_urdf_folder() / hashlib.sha256(text.encode()).hexdigest()[:16] / self.urdf_file
            if not path.is_file():
                path.parent.mkdir(exist_ok=True)
                write_atomic(path, text)
            return path
        if not self.has_committed_urdf:
            raise ModelLoadError(
                self.urdf_file,
                "a toe split other than the default has no committed URDF; call Robot.with_urdf_in(folder) first",
            )
        return packaged_urdf_path(self.urdf_file)

    def load(self, fixed_base: bool = False) -> RobotWrapper:
        """A new Pinocchio wrapper of its planar URDF (:func:`heubr_gait.robots.model.load`): nq = 11 (8 fixed)."""
        return load(self.urdf_path(), fixed_base=fixed_base)

    @cached_property
    def wrapper(self) -> RobotWrapper:
        """Its planar-base Pinocchio wrapper: the one of its URDF file that the process shares.

        From :func:`heubr_gait.robots.model.shared`; read-only, :meth:`load` gives a private one.
        """
        return shared(self.urdf_path())

    @property
    def model(self) -> pin.Model:
        """The wrapper's ``pinocchio.Model``."""
        return self.wrapper.model

    @property
    def data(self) -> pin.Data:
        """The wrapper's ``pinocchio.Data``."""
        return self.wrapper.data

    @property
    def visual_model(self) -> Any:
        """The wrapper's visual geometry."""
        return self.wrapper.visual_model

    @property
    def collision_model(self) -> Any:
        """The wrapper's collision geometry."""
        return self.wrapper.collision_model

    @property
    def total_mass(self) -> float:
        """Total mass read from its planar URDF through Pinocchio [kg]."""
        return float(pin.computeTotalMass(self.model))

    @property
    def joint_slice(self) -> slice:
        """Where the joints are in ``q`` and ``v``: after the planar base (``slice(3, 11)``)."""
        return slice(len(BASE_NAMES), len(BASE_NAMES) + len(JOINT_NAMES))

    def described(self) -> str:
        """How an error names it: its title and how it was built (``"Talos, robot('talos')"``)."""
        return f"{self.title}, {self!r}"

    def report_model(self) -> dict[str, Any]:
        """The ``model`` record of ``report.json``: robot, urdf, total mass [kg], limits source per joint."""
        record: dict[str, Any] = {
            "robot": self.name,
            "urdf": self.urdf_file if self.urdf_dir is not None else str(self.urdf_relative_path),
            "total_mass_kg": self.total_mass,
            "limits_source": {j: self.limits_source[j] for j in JOINT_NAMES},
        }
        if self.toe is not None:
            record["toe"] = self.toe.record()
        if self.origin is not None:
            record["reduced_from"] = self.origin.name
        return record


def _check_path(field: str, value: object) -> None:
    """Refuse a ``value`` that is not a non-empty ``str`` or ``os.PathLike`` in one line."""
    if isinstance(value, bool) or not isinstance(value, (str, os.PathLike)) or not os.fspath(value):
        raise InvalidParameter(field, value_or_type(value), "must be a path (a non-empty str or os.PathLike)")


@cache
def private_urdf_folder() -> Path:
    """A temporary folder of this process for the planar URDFs of ``robot(urdf=...)``, removed at exit."""
    folder = Path(tempfile.mkdtemp(prefix="heubr_gait-robots-"))
    atexit.register(shutil.rmtree, folder, True)
    return folder


def _named(name: str, toe: ToeSplit | None, urdf_dir: Path | None, urdf_file: str) -> Robot:
    """``robot(name, toe)``, its URDF read from ``urdf_dir / urdf_file`` if ``urdf_dir`` is given (unpickling)."""
    # at call time: robots imports this module at its top (a circle)
    from heubr_gait.robots import robot

    rebuilt = robot(name, toe)
    return rebuilt if urdf_dir is None else replace(rebuilt, urdf_dir=urdf_dir, urdf_file=urdf_file)
