"""The gait interface: what the planner, the dynamics, the envelope and the reports ask of a gait.

A :class:`Gait` is data: its letter and title, the contact modes of the front and the rear foot in
double support (the event order follows from them), whether the toe is locked to the foot, the
parameter fields it does not use, its presets, its envelope search box and its plot style. The code
that plans, checks, searches or draws a gait asks its :class:`Gait` (``heubr_gait.gaits.gait("C")``)
instead of branching on its letter. Modes: ``flat`` (heel, ball and tip on the ground), ``heel``
(rotating about the heel), ``ball`` (about the ball, ball and tip on the ground), ``tip`` (about the
tip); ``swing`` follows double support. ``docs/gaits.md`` has the table; ``docs/architecture.md`` how
to add a gait.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits.parameters import GaitParameters, field_names

FRONT_MODES: tuple[tuple[str, ...], ...] = (("flat",), ("heel", "flat"))
"""The front foot's mode sequences the planner plans: lands flat, or on its heel and rolls flat."""
REAR_MODES: tuple[tuple[str, ...], ...] = (("flat",), ("flat", "tip"), ("flat", "ball", "tip"))
"""The rear foot's double-support sequences the planner plans: flat to lift-off; heel off about the tip;
heel off about the ball, then about the tip (the toe leaves the ground at ``ball_to_tip``)."""


@dataclass(frozen=True)
class PlotStyle:
    """How the figures draw a gait.

    Attributes:
        colour: a matplotlib colour name.
        marker: a matplotlib marker.
        offset: the gait's shift along ``D`` in the envelope's given-points figure [m] (so the markers of
            gaits at one point do not hide each other).
    """

    colour: str
    marker: str
    offset: float = 0.0


@dataclass(frozen=True)
class SearchBox:
    """The envelope search box of a gait (:class:`heubr_gait.envelope.space.SearchSpace` reads it).

    Attributes:
        free: the parameters the search varies, in order; every other keeps the gait's default.
        fixed: fields set to a value at every point of the box (C: ``foot_flat_fraction`` 1).
        paper_order: every point of the box in the paper's event order (``event_order = "paper"``).
    """

    free: tuple[str, ...]
    fixed: Mapping[str, float] = field(default_factory=dict)
    paper_order: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "fixed", MappingProxyType(dict(self.fixed)))


@dataclass(frozen=True, eq=False)
class Gait:
    """One gait: everything the package asks of it (a gait compares equal only to itself).

    Attributes:
        letter: its name, one letter (``"A"``); cases, files and figures use it.
        title: a few words for the docs and reports.
        front_modes: the front (leading) foot's modes over ``[0, Tc)``, one of :data:`FRONT_MODES`.
        rear_modes: the rear foot's modes over ``[0, Td)``, one of :data:`REAR_MODES`; it swings after.
        toe_locked: the toe joint stays locked to the foot (not driven): it moves with the foot.
        unused_fields: fields of :class:`GaitParameters` the plan does not depend on (a case file that
            sets one is refused: it would be ignored).
        presets: the gait's named parameter sets, in order (``"C_D0.5"``: name -> parameters).
        default_preset: the preset whose parameters are the gait's defaults.
        search: the envelope search box.
        style: the figures' colour, marker and offset.
        paper_presets: the presets that are the paper's cases (section IV), in order; none for a new gait.
    """

    letter: str
    title: str
    front_modes: tuple[str, ...]
    rear_modes: tuple[str, ...]
    toe_locked: bool
    unused_fields: tuple[str, ...]
    presets: Mapping[str, GaitParameters]
    default_preset: str
    search: SearchBox
    style: PlotStyle
    paper_presets: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not (isinstance(self.letter, str) and len(self.letter) == 1 and self.letter.isupper()):
            raise InvalidParameter("letter", self.letter, "must be one upper-case letter")
        if tuple(self.front_modes) not in FRONT_MODES:
            raise InvalidParameter("front_modes", self.front_modes, f"must be one of {list(FRONT_MODES)}")
        if tuple(self.rear_modes) not in REAR_MODES:
            raise InvalidParameter("rear_modes", self.rear_modes, f"must be one of {list(REAR_MODES)}")
        if "ball" not in self.rear_modes and not self.toe_locked:
            raise InvalidParameter(
                "toe_locked", self.toe_locked, "a driven toe needs the rear foot's ball mode", fix="add 'ball'"
            )
        for name in (self.default_preset, *self.paper_presets):
            if name not in self.presets:
                raise InvalidParameter("default_preset", name, f"must be one of {list(self.presets)}")
        object.__setattr__(self, "front_modes", tuple(self.front_modes))
        object.__setattr__(self, "rear_modes", tuple(self.rear_modes))
        object.__setattr__(self, "presets", MappingProxyType(dict(self.presets)))

    # --- what the contact modes imply ---
    @property
    def heel_strike(self) -> bool:
        """The front foot lands on its heel and rolls flat (at ``foot_flat``); else it lands flat."""
        return "heel" in self.front_modes

    @property
    def rear_rolls(self) -> bool:
        """The rear heel lifts before lift-off (at ``heel_off``) and the rear foot turns; else it stays flat."""
        return len(self.rear_modes) > 1

    @property
    def ball_to_tip(self) -> bool:
        """The rear foot turns about its ball first, then about the tip (the ``ball_to_tip`` event)."""
        return "ball" in self.rear_modes

    @property
    def locked_joints(self) -> tuple[str, ...]:
        """The joints held locked while the gait walks (the toe joints where :attr:`toe_locked`)."""
        return ("left_toe_joint", "right_toe_joint") if self.toe_locked else ()

    @property
    def used_fields(self) -> tuple[str, ...]:
        """The fields of :class:`GaitParameters` the plan depends on, in order."""
        return tuple(f for f in field_names() if f not in self.unused_fields)

    @property
    def motion_unused_fields(self) -> tuple[str, ...]:
        """The fields the gait's motion does not depend on.

        :attr:`unused_fields` and, where the rear foot stays flat, ``alpha_ball`` (its ball bar, which a case
        may still give).
        """
        return (*self.unused_fields, *(() if self.rear_rolls else ("alpha_ball",)))

    def event_times(self, params: GaitParameters) -> dict[str, float]:
        """The instants [s] of the cycle where contact modes change, by name, in order.

        ``heel_strike`` (0), ``foot_flat``, ``heel_off``, ``ball_to_tip``, ``toe_off`` (``Td``), ``end``
        (``Tc``); the events the gait does not have are left out.
        """
        events = {"heel_strike": 0.0}
        if self.heel_strike:
            events["foot_flat"] = params.t_foot_flat
        if self.rear_rolls:
            events["heel_off"] = params.t_heel_off
        if self.ball_to_tip:
            events["ball_to_tip"] = params.t_ball_to_tip
        events["toe_off"] = params.Td
        events["end"] = params.Tc
        return events

    def event_key(self, params: GaitParameters) -> tuple[float, float, float, float, float]:
        """``Tc``, ``Td``, foot flat, heel off and ball-to-tip [s] (0 where the gait has no such event)."""
        return (
            params.Tc,
            params.Td,
            params.t_foot_flat if self.heel_strike else 0.0,
            params.t_heel_off if self.rear_rolls else 0.0,
            params.t_ball_to_tip if self.ball_to_tip else 0.0,
        )

    def check_parameters(self, params: GaitParameters) -> None:
        """The gait's own restriction on its parameters (beyond :class:`GaitParameters`' bounds).

        Raises:
            InvalidParameter: a rear foot that turns about its ball, in the paper's event order, with the
                front foot flat before ``Th`` (``foot_flat_fraction`` != 1).
        """
        if self.ball_to_tip and params.is_paper_order and params.foot_flat_fraction != 1.0:
            raise InvalidParameter(
                "foot_flat_fraction",
                params.foot_flat_fraction,
                f"gait {self.letter} in the paper's event order needs 1: Table I has {self.letter}'s toe still flat "
                "at Th and the text moves the rear pivot to the tip when the front foot is flat, so the front foot "
                "is flat at Th; set event_order = 'legacy' for another value",
            )

    @property
    def defaults(self) -> GaitParameters:
        """The gait's default parameters (its :attr:`default_preset`)."""
        return self.presets[self.default_preset]

    def __repr__(self) -> str:
        return f"Gait({self.letter!r}, {self.title!r})"
