"""The project's exceptions: one base class, each error names the bad value, the bound and the fix.

Two families matter to the command-line tools (``heubr_gait.cli.common.exit_code``):

- :class:`PlanningFailure` and its subclasses: a valid case that cannot be
  walked (exit 3);
- every other :class:`HeubrGaitError`: bad input (exit 2).
"""

from __future__ import annotations

import math
import numbers

_SHOWN_CHARS = 80


def shown(value: object, limit: int = _SHOWN_CHARS) -> str:
    """``repr(value)``, cut to ``limit`` characters (a hostile input may be megabytes long)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


SIMPLE_TYPES: tuple[type, ...] = (int, float, str, type(None))
"""The types a wrong-type message shows by value; any other value is shown by its type's name."""


def value_or_type(value: object, simple: tuple[type, ...] = SIMPLE_TYPES) -> object:
    """``value`` itself if it is one of the ``simple`` types, else its type's name: what a wrong-type error shows."""
    return value if isinstance(value, simple) else type(value).__name__


class HeubrGaitError(Exception):
    """Base class of every error raised on purpose by ``heubr_gait``."""


class ModelLoadError(HeubrGaitError):
    """A robot description file is missing, unreadable or malformed."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot load robot model {path!r}: {reason}")


class MissingDependency(HeubrGaitError):
    """An optional package a module needs is not installed (the module names it and the install command)."""

    def __init__(self, package: str, needed_by: str, fix: str) -> None:
        self.package = package
        self.needed_by = needed_by
        self.fix = fix
        super().__init__(f"{needed_by} needs {package}, which is not installed; {fix}")


class InvalidParameter(HeubrGaitError):
    """A user parameter is outside its admissible range.

    Attributes:
        field: the parameter's name.
        value: the value given.
        bound: a text stating the admissible range.
        where: what the parameter belongs to (for example ``"case x"``), or ``""``.
        fix: how to get a valid value, or ``""``.
    """

    def __init__(self, field: str, value: object, bound: str, where: str = "", fix: str = "") -> None:
        self.field = field
        self.value = value
        self.bound = bound
        self.where = where
        self.fix = fix
        prefix = f"{where}: " if where else ""
        suffix = f"; {fix}" if fix else ""
        name = field if len(field) <= _SHOWN_CHARS else shown(field)
        super().__init__(f"{prefix}{name} = {shown(value)} is out of bounds: {bound}{suffix}")

    def at(self, where: str) -> InvalidParameter:
        """The same error, located at ``where`` unless it already names a place."""
        return InvalidParameter(self.field, self.value, self.bound, where=self.where or where, fix=self.fix)


class TooMuchWork(InvalidParameter):
    """An input would make a run exceed a documented resource bound (samples, steps, evaluations).

    Raised before anything is allocated; the message names the value, the bound and the fix.
    """

    def at(self, where: str) -> TooMuchWork:
        """The same error, located at ``where`` unless it already names a place."""
        return TooMuchWork(self.field, self.value, self.bound, where=self.where or where, fix=self.fix)


class PlanningFailure(HeubrGaitError):
    """Base class of the planning failures: the case is valid but cannot be walked (exit 3)."""


class UnreachableStance(PlanningFailure):
    """A planned stance asks a leg for more length than it has."""

    def __init__(self, gait: str, time_s: float, leg: str, required_m: float, available_m: float) -> None:
        self.gait = gait
        self.time_s = time_s
        self.leg = leg
        self.required_m = required_m
        self.available_m = available_m
        super().__init__(
            f"gait {gait}: at t = {time_s:.4f} s the {leg} leg cannot reach: hip-ankle distance "
            f"{required_m:.4f} m > available {available_m:.4f} m; lower H or shorten D"
        )


class GroundPenetration(PlanningFailure):
    """A planned foot point goes below the ground.

    Attributes:
        gait: the gait letter.
        time_s: the first instant found [s].
        point: the contact point's name (CONTACT_NAMES).
        z_m: its height there [m].
    """

    def __init__(self, gait: str, time_s: float, point: str, z_m: float) -> None:
        self.gait = gait
        self.time_s = time_s
        self.point = point
        self.z_m = z_m
        super().__init__(
            f"gait {gait}: at t = {time_s:.4f} s the {point} is at z = {z_m:.3e} m, below the ground; "
            "raise clearance, or make the rear foot leave the ground less steeply (phi1, gamma)"
        )


class PhaseTooShort(PlanningFailure):
    """The planned motion is not finite: a phase of the cycle is too short for its cubic pieces.

    Attributes:
        gait: the gait letter.
        time_s: the first instant found [s].
    """

    def __init__(self, gait: str, time_s: float) -> None:
        self.gait = gait
        self.time_s = time_s
        super().__init__(
            f"gait {gait}: at t = {time_s:.4f} s the planned motion is not finite: a phase of the cycle is too "
            "short for its cubic pieces; lengthen it (Th, beta, foot_flat_fraction, heel_off_fraction)"
        )


class HipBelowFoot(PlanningFailure):
    """The planned hip is not above a foot point: the legs would fold through it (for example H far too low).

    Attributes:
        gait: the gait letter.
        time_s: the first instant found [s].
        point: the contact point's name (CONTACT_NAMES).
        hip_z_m: the hip's height there [m]; point_z_m: the point's [m].
    """

    def __init__(self, gait: str, time_s: float, point: str, hip_z_m: float, point_z_m: float) -> None:
        self.gait = gait
        self.time_s = time_s
        self.point = point
        self.hip_z_m = hip_z_m
        self.point_z_m = point_z_m
        super().__init__(
            f"gait {gait}: at t = {time_s:.4f} s the hip is at z = {hip_z_m:.4g} m, not above the {point} "
            f"(z = {point_z_m:.4g} m): no leg can stand like that; raise H (and mu)"
        )


class CaseCannotWalk(PlanningFailure):
    """A gait case cannot be walked (for example the leg cannot reach); the message names the case."""

    def __init__(self, case: str, reason: str) -> None:
        self.case = case
        self.reason = reason
        super().__init__(f"case {case}: {reason}")


class InvalidConfiguration(HeubrGaitError):
    """An array given to a model function has the wrong shape or is not finite."""


class OutputError(HeubrGaitError):
    """An output folder cannot be used (not a folder, not writable, holds a folder where a file goes)."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"--out {path!r}: {reason}")


class OutputFolderInUse(OutputError):
    """Another run holds the lock of the output folder."""


class ReductionError(HeubrGaitError):
    """A 3D humanoid cannot be reduced to the sagittal 9-link model."""

    def __init__(self, what: str, problem: str, fix: str) -> None:
        self.what = what
        self.problem = problem
        self.fix = fix
        super().__init__(f"cannot reduce {what}: {problem}; {fix}")


class UnknownRobot(InvalidParameter):
    """A robot name that is not one of :func:`heubr_gait.robots.robot_names`."""

    def __init__(self, name: object, known: tuple[str, ...]) -> None:
        fix = "name a known robot (--robot NAME on a command line)"
        super().__init__("robot", name, f"must be one of {', '.join(known)}", fix=fix)


def require_real(field: str, value: object, integer: bool = False, optional: bool = False) -> None:
    """Raise :class:`InvalidParameter` unless ``value`` is a finite real number (not a bool).

    ``integer``: an integer is needed; ``optional``: None is accepted too. numpy's scalars count as numbers.
    The range is the caller's to check: this only turns a wrong type (None, a string, a list) into one line
    naming the field, instead of a ``TypeError`` from a comparison.
    """
    if value is None and optional:
        return
    kind = numbers.Integral if integer else numbers.Real
    what = "an integer" if integer else "a finite real number"
    if isinstance(value, bool) or not isinstance(value, kind):
        shown_value = value_or_type(value, (*SIMPLE_TYPES, list, tuple))
        raise InvalidParameter(field, shown_value, f"must be {what}" + (" or None" if optional else ""))
    if not math.isfinite(float(value)):  # type: ignore[arg-type]
        raise InvalidParameter(field, value, f"must be {what}")


class RobotSpecError(ModelLoadError):
    """A robot spec file (``--robot-spec``) is missing, unreadable, too large, nested too deeply or not TOML."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        HeubrGaitError.__init__(self, f"robot spec {path!r}: {reason}")


class InputFileError(HeubrGaitError):
    """A data file read from outside (a parameter-set file, say) is missing, not a regular file, too large or bad."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"input file {path!r}: {reason}")
