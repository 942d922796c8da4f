"""The Python API's argument checks: types, shapes, finiteness, order and the command line's bounds.

Each check raises one of the package's exceptions naming the argument, the value and the bound:
:class:`~heubr_gait.exceptions.InvalidParameter` for a number or an object of the wrong kind,
:class:`~heubr_gait.exceptions.InvalidConfiguration` for an array of the wrong shape, type or order, or
with a value that is not finite. numpy scalars count as the numbers they hold.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from heubr_gait.exceptions import InvalidConfiguration, InvalidParameter
from heubr_gait.gaits.parameters import finite_real
from heubr_gait.inputs.validation import FRICTION_RANGE
from heubr_gait.robots import as_robot
from heubr_gait.robots.params import CONTACT_NAMES

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot


def friction(value: object) -> float:
    """The Coulomb coefficient ``value``, in :data:`heubr_gait.inputs.validation.FRICTION_RANGE` (as ``--friction``)."""
    x = finite_real("friction", value, "a finite real number")
    lo, hi = FRICTION_RANGE
    if not lo < x <= hi:
        raise InvalidParameter("friction", value, f"{lo:g} < friction <= {hi:g} (as --friction)")
    return x


def same_robot(own: Robot, given: object, what: str = "the cycle was planned") -> Robot:
    """``own``, the robot a cycle or a result carries, checked against the ``robot`` argument ``given``.

    Raises:
        InvalidParameter: ``given`` is a robot other than ``own`` (naming both), or not a Robot at all
            (:func:`heubr_gait.robots.as_robot`).
    """
    if given is None or given is own:
        return own
    other = as_robot(given)
    if other != own:
        raise InvalidParameter(
            "robot",
            other,
            f"{what} for {own.described()}, not {other.title}",
            fix=f"drop robot= (it carries its robot), or plan with robot={other!r}",
        )
    return own


def _array(name: str, value: object, shape: tuple[int | None, ...], what: str) -> np.ndarray:
    """``value`` as an array (no copy of an array) of ``shape`` (None: any length) with finite real entries."""
    if value is None:
        raise InvalidConfiguration(f"{name} = None: must be {what}")
    try:
        x = value if isinstance(value, np.ndarray) else np.asarray(value)
    except (ValueError, TypeError) as e:  # a ragged list
        raise InvalidConfiguration(f"{name} is not an array: must be {what} ({e})") from e
    if x.dtype == np.bool_ or not (np.issubdtype(x.dtype, np.floating) or np.issubdtype(x.dtype, np.integer)):
        raise InvalidConfiguration(f"{name} has dtype {x.dtype}: must be {what} of real numbers")
    if x.ndim != len(shape) or any(n is not None and n != m for n, m in zip(shape, x.shape, strict=False)):
        wanted = "(" + ", ".join("N" if n is None else str(n) for n in shape) + ("," if len(shape) == 1 else "") + ")"
        raise InvalidConfiguration(f"{name} has shape {x.shape}: must be {what} of shape {wanted}")
    if not np.isfinite(x).all():
        bad = np.argwhere(~np.isfinite(x))[0]
        raise InvalidConfiguration(f"{name}{list(bad.tolist())} = {x[tuple(bad)]}: must be finite")
    return x


def motion(
    t: object,
    q: object,
    v: object,
    a: object,
    contacts: object,
    support_min_x: object,
    support_max_x: object,
    nq: int,
    nv: int,
) -> np.ndarray:
    """Check a motion's arrays (see :func:`heubr_gait.dynamics.inverse.inverse_dynamics`); returns ``contacts``.

    ``t`` (N,) finite, ``>= 0`` and increasing [s], N >= 1; ``q`` (N, nq), ``v`` and ``a`` (N, nv) finite;
    ``contacts`` (N, 6) of dtype bool; ``support_min_x <= support_max_x`` (N,) finite [m].

    Raises:
        InvalidConfiguration: the first array that breaks a rule, named with its shape, dtype or value.
    """
    tt = _array("t", t, (None,), "an array of sample times [s]")
    n = tt.shape[0]
    if n == 0:
        raise InvalidConfiguration("t is empty: a motion needs at least one sample")
    if tt[0] < 0:
        raise InvalidConfiguration(f"t[0] = {tt[0]} s: sample times must be >= 0 s")
    steps = np.diff(tt)
    if steps.size and not (steps > 0).all():
        k = int(np.argmax(~(steps > 0)))
        raise InvalidConfiguration(
            f"t[{k + 1}] = {tt[k + 1]} s <= t[{k}] = {tt[k]} s: sample times must increase strictly"
        )
    _array("q", q, (n, nq), "a configuration array")
    _array("v", v, (n, nv), "a velocity array")
    _array("a", a, (n, nv), "an acceleration array")
    try:
        c = contacts if isinstance(contacts, np.ndarray) else np.asarray(contacts)
    except (ValueError, TypeError) as e:
        raise InvalidConfiguration(f"contacts is not an array: must be (N, 6) bool ({e})") from e
    if c.dtype != np.bool_:
        raise InvalidConfiguration(f"contacts has dtype {c.dtype}: must be bool (True where a point is on the ground)")
    if c.shape != (n, len(CONTACT_NAMES)):
        raise InvalidConfiguration(
            f"contacts has shape {c.shape}: must be (N, {len(CONTACT_NAMES)}) = ({n}, {len(CONTACT_NAMES)}), "
            f"one column per contact point {list(CONTACT_NAMES)}"
        )
    lo = _array("support_min_x", support_min_x, (n,), "an array of support bounds [m]")
    hi = _array("support_max_x", support_max_x, (n,), "an array of support bounds [m]")
    swapped = np.flatnonzero(lo > hi)
    if swapped.size:
        k = int(swapped[0])
        raise InvalidConfiguration(
            f"support_min_x[{k}] = {lo[k]} m > support_max_x[{k}] = {hi[k]} m: the bounds are swapped"
        )
    return c


def contact_timing(timing: object, shape: tuple[int, ...]) -> None:
    """Raise :class:`InvalidConfiguration` unless ``timing`` is ``(since_on, until_off)``.

    Two float arrays of ``shape`` (N, 6) [s] without NaN.
    """
    if not (isinstance(timing, tuple) and len(timing) == 2):
        raise InvalidConfiguration("contact_timing must be a pair (since_on, until_off) of (N, 6) arrays [s]")
    for name, x in zip(("since_on", "until_off"), timing, strict=True):
        x = np.asarray(x)
        if x.shape != shape or not np.issubdtype(x.dtype, np.floating) or np.isnan(x).any():
            raise InvalidConfiguration(
                f"contact_timing's {name} has shape {x.shape} and dtype {x.dtype}: must be {shape} floats, no NaN"
            )
