"""The project's exceptions: one base class, each error names the bad value, the bound and the fix."""

from __future__ import annotations


class HeubrGaitError(Exception):
    """Base class of every error raised on purpose by ``heubr_gait``."""


class ModelLoadError(HeubrGaitError):
    """A robot description file is missing, unreadable or malformed."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot load robot model {path!r}: {reason}")


class InvalidParameter(HeubrGaitError):
    """A user parameter is outside its admissible range.

    Attributes:
        field: the parameter's name.
        value: the value given.
        bound: a text stating the admissible range.
    """

    def __init__(self, field: str, value: object, bound: str, where: str = "") -> None:
        self.field = field
        self.value = value
        self.bound = bound
        self.where = where
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}{field} = {value!r} is out of bounds: {bound}")


class UnreachableStance(HeubrGaitError):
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


class CaseCannotWalk(HeubrGaitError):
    """A gait case cannot be walked (for example the leg cannot reach); the message names the case."""

    def __init__(self, case: str, reason: str) -> None:
        self.case = case
        self.reason = reason
        super().__init__(f"case {case}: {reason}")


class InvalidConfiguration(HeubrGaitError):
    """An array given to a model function has the wrong shape or is not finite."""
