"""Gait parameters of section III (:class:`GaitParameters`) and the paper's four cases as presets (:data:`PRESETS`).

The paper's parameters: step ``D`` [m], hip height ``H`` [m], cycle time ``Tc`` [s], double-support
ratio ``beta``, ``mu``, foot angle ``alpha`` [rad], hip knots ``x_h1``, ``x_h3`` [m] and the foot and
toe angles ``varphi1``, ``psi1``, ``phi1``, ``gamma`` [rad], with the restrictions of section III
(``gamma`` read as ``-pi < gamma < -pi/2``: ``docs/conventions.md``). What the paper leaves out and we
add (``docs/gaits.md``): the middle knot ``Th`` [s] (``None``: ``Td / 2``), the swing ``clearance`` [m],
the sampling step ``dt`` [s], ``foot_flat_fraction`` and ``heel_off_fraction`` (B and C: the front foot
flat and the rear heel off at these fractions of ``Th``), ``event_order`` (``"paper"``, the order of
section II and Table I, or ``"legacy"``, not the paper's, flagged in reports), ``max_leg_extension``
(the largest hip-ankle distance over the straight leg) and ``alpha_ball`` [rad] (the ankle-ball bar).

Physical bounds, the same for a case file and the Python API (:data:`CASE_FIELD_RANGES`): ``0 < D, H
<= 5`` m, ``0.1 <= Tc <= 100`` s (:data:`MIN_TC_S`), ``0 < clearance <= 1`` m; any real number type is
accepted. Angles a gait does not use (all four in A, ``gamma`` in B) are validated but have no effect.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from heubr_gait.exceptions import InvalidParameter, shown
from heubr_gait.robots.params import HEUBR1

GAITS: tuple[str, str, str] = ("A", "B", "C")
CASE_FIELD_RANGES: dict[str, tuple[float, float, str]] = {
    "D": (0.0, 5.0, "m"),
    "H": (0.0, 5.0, "m"),
    "Tc": (0.0, 100.0, "s"),
    "clearance": (0.0, 1.0, "m"),
}
"""Fields with a physical upper bound (exclusive lower, inclusive upper, unit), for a case file and the API."""
MIN_TC_S = 0.1
"""Shortest cycle time [s]: a walking step of a leg-sized robot takes longer (and shorter ones overflow)."""
EVENT_ORDERS: tuple[str, str] = ("paper", "legacy")
"""``event_order`` values: the paper's (section II, Table I) and ``"legacy"``, not the paper's."""
HIP_PATHS: tuple[str, str] = ("periodic", "monotone")
"""``hip_path`` values: the periodic cubic spline through eq. (3)'s knots, or the same knots without overshoot."""


def as_float(value: numbers.Real) -> float:
    """``value`` as a Python float; a numpy float narrower than 64 bits as the decimal it prints as.

    (``np.float32(0.01)`` is 0.01, not 0.009999999776). Raises OverflowError for an integer too large.
    """
    if isinstance(value, np.floating) and value.dtype.itemsize < 8:
        return float(str(value))
    return float(value)


UNUSED_FIELDS: dict[str, tuple[str, ...]] = {
    "A": ("varphi1", "psi1", "phi1", "gamma", "foot_flat_fraction", "heel_off_fraction", "event_order"),
    "B": ("gamma",),
    "C": (),
}
"""Fields a gait's plan does not depend on: a case file that sets one is refused (it would be ignored)."""


def finite_real(name: str, value: object, expected: str = "a real number") -> float:
    """``value`` as a float (:func:`as_float`) if it is a finite real number: an int or float (numpy's too), not a bool.

    Raises:
        InvalidParameter: naming ``name``: not a real number ("must be ``expected``"), an integer too large for
            a float, or not finite.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):  # numpy's too
        raise InvalidParameter(name, value, f"must be {expected}")
    try:
        x = as_float(value)
    except OverflowError as e:
        raise InvalidParameter(name, value, "must be a finite real number") from e
    if not math.isfinite(x):
        raise InvalidParameter(name, value, "must be finite")
    return x


@dataclass(frozen=True)
class GaitParameters:
    """Parameters of one walking cycle (section III of the paper), validated on construction.

    Attributes:
        D: step length [m].
        H: hip height at the knots ``kTc``, ``kTc + Td``, ``(k+1)Tc`` [m].
        Tc: period of one step (double plus single support) [s].
        beta: ``Td / Tc``, the double-support fraction.
        mu: hip height at ``kTc + Th`` is ``mu * H``.
        alpha: foot angle of the robot [rad] (must equal the robot's; its ankle-heel bar above the sole).
        alpha_ball: the robot's ankle-ball bar angle above the sole [rad] when the ankle is not midway
            along the sole (a reduced humanoid, ``docs/robots.md``); ``None`` means ``alpha``.
        Th: middle knot of double support [s]; ``None`` means ``Td / 2``.
        x_h1: hip ahead of the rear ankle at ``kTc`` [m].
        x_h3: hip behind the front ankle at ``kTc + Td`` [m].
        varphi1: bar angle ``q11`` of the front foot at heel strike [rad] (B, C).
        psi1: bar angle ``q72`` of the rear foot at ``Th`` [rad] (B, C).
        phi1: bar angle ``q73`` of the rear foot at ``Td`` [rad] (B, C).
        gamma: bar angle ``q83`` of the rear toe at ``Td`` [rad] (C).
        clearance: least sole height of the flat swing foot at mid-swing [m].
        dt: sampling step [s].
        foot_flat_fraction: front foot flat at ``foot_flat_fraction * Th`` (B, C).
        heel_off_fraction: rear heel lifts at ``heel_off_fraction * Th`` (B, C).
        max_leg_extension: largest hip-ankle distance / straight-leg length.
        event_order: ``"paper"`` (section II, Table I) or ``"legacy"`` (not the paper's).
        hip_path: the hip's forward path through eq. (3)'s knots: ``"periodic"`` (a periodic cubic spline)
            or ``"monotone"`` (C2 pieces between the knots, knot velocities by the Fritsch-Butland rule, zero
            acceleration at the knots: it moves backwards only where the knots do).
    """

    D: float = 0.5
    H: float = 0.95
    Tc: float = 2.0
    beta: float = 0.5
    mu: float = 1.0
    alpha: float = HEUBR1.alpha
    Th: float | None = None
    x_h1: float = 0.051
    x_h3: float = 0.0431
    varphi1: float = -0.3708
    psi1: float = 1.0019
    phi1: float = -0.3606
    gamma: float = -2.9907
    clearance: float = 0.04
    dt: float = 1e-3
    foot_flat_fraction: float = 1.0
    heel_off_fraction: float = 0.6352
    max_leg_extension: float = 0.999
    event_order: str = "paper"
    alpha_ball: float | None = None
    hip_path: str = "periodic"

    def __post_init__(self) -> None:
        self._check_numbers()
        self._check_times_and_steps()
        self._check_angles()
        self._check_fractions()

    def _check_numbers(self) -> None:
        """``event_order`` known; the other fields finite reals, stored as floats (``Th``, ``alpha_ball``: or None)."""
        if self.event_order not in EVENT_ORDERS:
            raise InvalidParameter("event_order", self.event_order, f"must be one of {list(EVENT_ORDERS)}")
        if self.hip_path not in HIP_PATHS:
            raise InvalidParameter("hip_path", self.hip_path, f"must be one of {list(HIP_PATHS)}")
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if (f.name in ("Th", "alpha_ball") and value is None) or f.name in ("event_order", "hip_path"):
                continue
            object.__setattr__(self, f.name, finite_real(f.name, value))

    def _check_times_and_steps(self) -> None:
        """The lengths [m], times [s] and friction within their bounds."""
        _positive(self, "D", "m")
        _positive(self, "H", "m")
        _positive(self, "Tc", "s")
        _positive(self, "clearance", "m")
        _positive(self, "alpha", "rad")
        for name, (lo, hi, unit) in CASE_FIELD_RANGES.items():
            if not lo < getattr(self, name) <= hi:
                raise InvalidParameter(name, getattr(self, name), f"{lo:g} < {name} <= {hi:g} {unit}")
        if not self.Tc >= MIN_TC_S:
            raise InvalidParameter("Tc", self.Tc, f"Tc >= {MIN_TC_S:g} s (a shorter walking cycle is not physical)")
        if not self.alpha < math.pi / 2:
            raise InvalidParameter("alpha", self.alpha, "must be < pi/2 rad")
        if not 0.0 < self.beta < 1.0:
            raise InvalidParameter("beta", self.beta, "0 < beta < 1")
        if not 0.0 <= self.mu <= 1.0:
            raise InvalidParameter("mu", self.mu, "0 <= mu <= 1")
        if not 0.0 < self.dt < self.Tc:
            raise InvalidParameter("dt", self.dt, f"0 < dt < Tc = {self.Tc} s")
        Td = self.beta * self.Tc
        if self.Th is not None and not 0.0 < self.Th < Td:
            raise InvalidParameter("Th", self.Th, f"0 < Th < Td = beta*Tc = {Td} s")
        for name in ("x_h1", "x_h3"):
            value = getattr(self, name)
            if not abs(value) <= 0.5 * self.D:
                raise InvalidParameter(name, value, f"|{name}| <= 0.5*D = {0.5 * self.D} m")

    def _check_angles(self) -> None:
        """The foot and leg angles [rad] within the paper's restrictions."""
        a = self.alpha
        if not a - math.pi / 2 < self.varphi1 < 0.0:
            raise InvalidParameter("varphi1", self.varphi1, f"alpha - pi/2 = {a - math.pi / 2:.6g} < varphi1 < 0 rad")
        if self.alpha_ball is not None and not 0.0 < self.alpha_ball < math.pi / 2:
            raise InvalidParameter("alpha_ball", self.alpha_ball, "0 < alpha_ball < pi/2 rad")
        a = self.ball_alpha  # the rear foot turns about its ball: its bar is ankle-ball
        if not self.psi1 < math.pi / 2 - a:
            raise InvalidParameter("psi1", self.psi1, f"psi1 < pi/2 - alpha = {math.pi / 2 - a:.6g} rad")
        if not self.psi1 > -a:
            raise InvalidParameter("psi1", self.psi1, f"psi1 > -alpha = {-a:.6g} rad (foot past vertical)")
        if not self.phi1 < self.psi1:
            raise InvalidParameter("phi1", self.phi1, f"phi1 < psi1 = {self.psi1} rad")
        # Physical: the rear foot may not turn past vertical (its ankle would pass over the pivot).
        if not self.phi1 > -a:
            raise InvalidParameter("phi1", self.phi1, f"phi1 > -alpha = {-a:.6g} rad (foot past vertical)")
        if not -math.pi < self.gamma < -math.pi / 2:
            raise InvalidParameter("gamma", self.gamma, "-pi < gamma < -pi/2 rad")

    def _check_fractions(self) -> None:
        """The event fractions and the leg-extension bound in (0, 1), in the event order's sequence."""
        if not 0.0 < self.foot_flat_fraction <= 1.0:
            raise InvalidParameter("foot_flat_fraction", self.foot_flat_fraction, "0 < foot_flat_fraction <= 1")
        if not 0.0 <= self.heel_off_fraction < 1.0:
            raise InvalidParameter("heel_off_fraction", self.heel_off_fraction, "0 <= heel_off_fraction < 1")
        if self.event_order == "paper" and not self.heel_off_fraction < self.foot_flat_fraction:
            raise InvalidParameter(
                "heel_off_fraction",
                self.heel_off_fraction,
                f"the paper's event order needs the rear heel off before the front foot is flat: "
                f"heel_off_fraction < foot_flat_fraction = {self.foot_flat_fraction}; lower heel_off_fraction, "
                "raise foot_flat_fraction, or set event_order = 'legacy' (not the paper's order)",
            )
        if not 0.0 < self.max_leg_extension < 1.0:
            raise InvalidParameter("max_leg_extension", self.max_leg_extension, "0 < max_leg_extension < 1")

    @property
    def ball_alpha(self) -> float:
        """The ankle-ball bar angle in effect [rad]: ``alpha_ball``, else ``alpha``."""
        return self.alpha if self.alpha_ball is None else self.alpha_ball

    # --- derived times [s] ---
    @property
    def Td(self) -> float:
        """Double-support time ``beta * Tc`` [s]."""
        return self.beta * self.Tc

    @property
    def th(self) -> float:
        """The middle knot ``Th`` in effect [s] (``Td / 2`` unless given)."""
        return 0.5 * self.Td if self.Th is None else self.Th

    @property
    def t_foot_flat(self) -> float:
        """Gaits B and C: when the front foot becomes flat [s]."""
        return self.foot_flat_fraction * self.th

    @property
    def t_heel_off(self) -> float:
        """Gaits B and C: when the rear heel leaves the ground [s]."""
        return self.heel_off_fraction * self.th

    @property
    def t_ball_to_tip(self) -> float:
        """Gait C: when the rear foot's pivot moves from the ball to the tip [s].

        The paper's order: when the front foot is flat (``t_foot_flat``); the
        legacy order: at ``Th``.
        """
        return self.t_foot_flat if self.event_order == "paper" else self.th

    @property
    def is_paper_order(self) -> bool:
        """True for the paper's event order (``event_order == "paper"``)."""
        return self.event_order == "paper"

    def replace(self, **changes: object) -> GaitParameters:
        """A copy with some fields changed (validated; unknown names raise :class:`InvalidParameter`)."""
        return with_overrides(self, changes)


def _positive(p: GaitParameters, name: str, unit: str) -> None:
    value = getattr(p, name)
    if not value > 0:
        raise InvalidParameter(name, value, f"must be > 0 {unit}")


def field_names() -> tuple[str, ...]:
    """Names of the fields of :class:`GaitParameters`, in order."""
    return tuple(f.name for f in dataclasses.fields(GaitParameters))


def check_gait(gait: object) -> str:
    """Return ``gait`` if it is one of ``"A"``, ``"B"``, ``"C"``, else raise :class:`InvalidParameter`."""
    if gait not in GAITS:
        raise InvalidParameter("gait", gait, f"must be one of {list(GAITS)}")
    return str(gait)


def with_overrides(base: GaitParameters, overrides: Mapping[str, object]) -> GaitParameters:
    """``base`` with the fields in ``overrides`` changed.

    Raises:
        InvalidParameter: a name is not a field (the message lists the valid
            ones), or the result violates a restriction.
    """
    valid = field_names()
    for name in overrides:
        if name not in valid:
            raise InvalidParameter(str(name), overrides[name], f"unknown field; valid fields are {list(valid)}")
    try:
        return dataclasses.replace(base, **overrides)  # type: ignore[arg-type]
    except InvalidParameter as e:
        raise _blame_given(base, overrides, e) from e


def _blame_given(base: GaitParameters, overrides: Mapping[str, object], error: InvalidParameter) -> InvalidParameter:
    """``error`` restated on a field of ``overrides`` when it names a field that was not given.

    That is a restriction between two fields, such as ``phi1 < psi1``, broken by the given one.
    """
    if error.field in overrides or not overrides:
        return error
    culprit = next(iter(overrides))
    for name, value in overrides.items():  # the first given field that breaks a restriction on its own
        try:
            dataclasses.replace(base, **{name: value})  # type: ignore[arg-type]
        except InvalidParameter:
            culprit = name
            break
    return InvalidParameter(
        culprit,
        overrides[culprit],
        f"it leaves {error.field} = {shown(error.value)} (not given) out of bounds: {error.bound}",
        where=error.where,
        fix=f"change {culprit}, or give {error.field} too",
    )


# --- the paper's cases (section IV) ---
_PAPER_COMMON: dict[str, Any] = {"Tc": 2.0, "beta": 0.5, "mu": 1.0, "alpha": 0.4636}
_A_D03 = GaitParameters(D=0.3, H=1.0, x_h1=0.0, x_h3=0.0, **_PAPER_COMMON)
_A_D05 = GaitParameters(D=0.5, H=0.8, x_h1=-0.05, x_h3=-0.05, **_PAPER_COMMON)
# B and C: only D = 0.5 m and H = 0.95 m survive in the paper; the rest (the class defaults above) is the best
# set of the seeded search in heubr_gait.studies.parameter_sets, rounded to 4 decimals, shared by B and C
# (docs/gaits.md).
_BC_D05 = GaitParameters(**_PAPER_COMMON)
# C with its toe acting: the same search's deepest bend of C's toe joint at lift-off within every limit
# ("preset_toe" of heubr_gait/data/parameter_sets.json), rounded to 4 decimals; not one of the paper's cases.
_C_D05_TOE = GaitParameters(
    **_PAPER_COMMON,
    x_h1=0.085,
    x_h3=0.0639,
    varphi1=-0.6571,
    psi1=0.9852,
    phi1=-0.355,
    gamma=-1.8577,
    heel_off_fraction=0.7169,
)

PRESETS: dict[str, tuple[str, GaitParameters]] = {
    "A_D0.3": ("A", _A_D03),
    "A_D0.5": ("A", _A_D05),
    "B_D0.5": ("B", _BC_D05),
    "C_D0.5": ("C", _BC_D05),
    "C_D0.5_toe": ("C", _C_D05_TOE),
}
"""The paper's four cases and ``C_D0.5_toe`` (gait C whose toe acts; not a paper case): name -> (gait, parameters)."""


def preset(name: str) -> tuple[str, GaitParameters]:
    """The preset ``name`` as ``(gait, params)``; raises :class:`InvalidParameter` listing the names."""
    if name not in PRESETS:
        raise InvalidParameter("preset", name, f"must be one of {sorted(PRESETS)}")
    return PRESETS[name]


def defaults_for(gait: str) -> GaitParameters:
    """Default parameters of a gait: the paper's D = 0.5 m case of that gait (``A_D0.5``, ``B_D0.5``, ``C_D0.5``)."""
    return PRESETS[f"{check_gait(gait)}_D0.5"][1]


def gait_parameters(gait: str, overrides: Mapping[str, object] | None = None) -> GaitParameters:
    """:func:`defaults_for` ``gait`` with ``overrides`` applied (what a TOML case file gives).

    Raises:
        InvalidParameter: as a case file: an unknown field, a field ``gait`` does not use (it would be
            ignored: ``gamma`` for gait B), or a value out of bounds.
    """
    base = defaults_for(gait)
    if overrides is not None and not isinstance(overrides, Mapping):
        raise InvalidParameter("overrides", overrides, "must be a dict of field name -> value")
    for name, value in (overrides or {}).items():
        if name in UNUSED_FIELDS[gait]:
            raise InvalidParameter(
                name, value, f"gait {gait} does not use {name} (it would be ignored)", fix=f"remove {name}"
            )
    return with_overrides(base, overrides or {})
