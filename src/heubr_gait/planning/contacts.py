"""Contact phases of gaits A, B and C over one cycle ``[0, Tc)``: which foot points are on the ground, when.

In ``[0, Tc)`` the left foot leads (front) and the right trails (rear). Each foot is in one mode:
``flat`` (heel, ball and tip on the ground), ``heel`` (rotating about the heel), ``ball`` (about the
ball, ball and tip on the ground), ``tip`` (about the tip) or ``swing``. Front foot: A ``flat``; B and C
``heel`` on ``[0, t_ff)``, then ``flat``. Rear foot: ``flat`` on ``[0, t_ho)``, then B ``tip`` on
``[t_ho, Td)``, C ``ball`` on ``[t_ho, t_bt)`` and ``tip`` on ``[t_bt, Td)``; ``swing`` on ``[Td, Tc)``.
Times [s]: ``t_ff = foot_flat_fraction * Th``; ``t_ho = heel_off_fraction * Th`` (B, C; ``Td`` in A);
``t_bt = t_ff`` in the paper's event order, ``Th`` in the legacy one. Double support (``DS``) is
``[0, Td)``, single support (``SS``) ``[Td, Tc)``.

Intervals are half open: at an instant where the mode changes, the new mode is reported; a point just
leaving the ground (zero height and velocity) is not reported on it. Table and event order: ``docs/gaits.md``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from heubr_gait.compiled.contact_timing import contact_timing_at, contacts_in_modes
from heubr_gait.gaits import Gait
from heubr_gait.gaits import gait as gait_named
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.robots.params import CONTACT_NAMES

MODES: tuple[str, ...] = ("flat", "heel", "ball", "tip", "swing")
_POINTS_ON_GROUND: dict[str, tuple[bool, bool, bool]] = {
    "flat": (True, True, True),
    "heel": (True, False, False),
    "ball": (False, True, True),
    "tip": (False, False, True),
    "swing": (False, False, False),
}


@dataclass(frozen=True)
class ModeInterval:
    """A foot's contact mode on ``[start_s, end_s)``."""

    mode: str
    start_s: float
    end_s: float


def event_times(gait: str, params: GaitParameters) -> dict[str, float]:
    """The instants [s] of the cycle where contact modes change, by name.

    ``heel_strike`` (0), ``foot_flat`` (front foot flat), ``heel_off`` (rear
    heel lifts), ``ball_to_tip`` (gait C, rear pivot moves to the tip),
    ``toe_off`` (``Td``, the rear foot lifts), ``end`` (``Tc``). Events a gait
    does not have are left out.
    """
    return gait_named(gait).event_times(params)


def foot_modes(gait: str, params: GaitParameters) -> dict[str, tuple[ModeInterval, ...]]:
    """The contact modes of the ``left`` (front) and ``right`` (rear) foot over ``[0, Tc)``."""
    left, right = _modes_of(gait_named(gait), *event_key(gait, params))
    return {"left": left, "right": right}


def event_key(gait: str, params: GaitParameters) -> tuple[float, float, float, float, float]:
    """What the contact modes (and so the contacts and their timing) depend on [s].

    ``Tc``, ``Td``, and foot flat, heel off and ball-to-tip (0 where the gait has no such event).
    """
    return gait_named(gait).event_key(params)


@functools.lru_cache(maxsize=64)
def _modes_of(
    gait: Gait, Tc: float, Td: float, t_ff: float, t_ho: float, t_bt: float
) -> tuple[tuple[ModeInterval, ...], tuple[ModeInterval, ...]]:
    """:func:`foot_modes` from the event times (kept for the last few: a search's candidates often share them).

    Each mode of the gait's sequence ends where the next begins: the front foot's ``heel`` at foot flat, the
    rear foot's ``flat`` at heel off (or lift-off where it is its only mode), ``ball`` at ball-to-tip.
    """
    front_ends = {"heel": t_ff, "flat": Tc}
    rear_ends = {"flat": t_ho if gait.rear_rolls else Td, "ball": t_bt, "tip": Td}
    left = _sequence(gait.front_modes, front_ends)
    right = _sequence(gait.rear_modes, rear_ends)
    right.append(ModeInterval("swing", Td, Tc))
    return tuple(m for m in left if m.end_s > m.start_s), tuple(m for m in right if m.end_s > m.start_s)


def _sequence(modes: tuple[str, ...], ends: dict[str, float]) -> list[ModeInterval]:
    """The intervals of ``modes`` from 0 [s], each to its end in ``ends`` [s]."""
    out, start = [], 0.0
    for mode in modes:
        out.append(ModeInterval(mode, start, ends[mode]))
        start = ends[mode]
    return out


def modes_at(gait: str, params: GaitParameters, t: np.ndarray) -> dict[str, np.ndarray]:
    """The mode names (str arrays) of the ``left`` and ``right`` foot at times ``t`` in ``[0, Tc)``."""
    t = np.asarray(t, dtype=float)
    out: dict[str, np.ndarray] = {}
    for side, intervals in foot_modes(gait, params).items():
        modes = np.full(t.shape, "swing", dtype="<U5")
        for m in intervals:
            modes[(t >= m.start_s) & (t < m.end_s)] = m.mode
        out[side] = modes
    return out


def contacts_at(gait: str, params: GaitParameters, t: np.ndarray) -> np.ndarray:
    """Which contact points are on the ground at ``t``: bool array ``(..., 6)`` in CONTACT_NAMES order.

    The points of each foot's mode at ``t`` (:func:`modes_at`, read from the intervals directly, in one
    compiled pass: :func:`heubr_gait.compiled.contact_timing.contacts_in_modes`).
    """
    t = np.asarray(t, dtype=float)
    starts, ends, patterns, counts = _mode_arrays_of(gait_named(gait), *event_key(gait, params))
    out = contacts_in_modes(np.ascontiguousarray(t.reshape(-1)), starts, ends, patterns, counts)
    return out.reshape(t.shape + (len(CONTACT_NAMES),))


@functools.lru_cache(maxsize=64)
def _mode_arrays_of(
    gait: Gait, Tc: float, Td: float, t_ff: float, t_ho: float, t_bt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`foot_modes` (left, right) as read-only arrays.

    Starts, ends (2, M) [s], the points on the ground (2, M, 3) and each foot's number of modes (2,).
    """
    modes = _modes_of(gait, Tc, Td, t_ff, t_ho, t_bt)
    width = max(len(m) for m in modes)
    starts, ends = np.zeros((2, width)), np.zeros((2, width))
    patterns = np.zeros((2, width, 3), dtype=bool)
    for f, intervals in enumerate(modes):
        for j, m in enumerate(intervals):
            starts[f, j], ends[f, j] = m.start_s, m.end_s
            patterns[f, j] = _POINTS_ON_GROUND[m.mode]
    counts = np.array([len(m) for m in modes], dtype=np.int64)
    for x in (starts, ends, patterns, counts):
        x.setflags(write=False)
    return starts, ends, patterns, counts


def phase_at(params: GaitParameters, t: np.ndarray) -> np.ndarray:
    """``"DS"`` on ``[0, Td)`` and ``"SS"`` on ``[Td, Tc)``, as a str array."""
    t = np.asarray(t, dtype=float)
    return np.where(t < params.Td, "DS", "SS")


def support_interval(contact_x: np.ndarray, contacts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Extreme x [m] of the points on the ground.

    Args:
        contact_x: ``(N, 6)`` x of the contact points in the world [m].
        contacts: ``(N, 6)`` bool, which are on the ground.

    Returns:
        ``(min_x, max_x)``, each ``(N,)``; NaN where no point is on the ground
        (never happens in a planned cycle: one foot always supports).
    """
    contact_x = np.asarray(contact_x, dtype=float)
    contacts = np.asarray(contacts, dtype=bool)
    # column by column: numpy's reductions over a last axis of six are slower than six whole-column steps
    lo = np.full(contacts.shape[:-1], np.inf)
    hi = np.full(contacts.shape[:-1], -np.inf)
    for c in range(contacts.shape[-1]):
        on, x = contacts[..., c], contact_x[..., c]
        np.minimum(lo, np.where(on, x, np.inf), out=lo)
        np.maximum(hi, np.where(on, x, -np.inf), out=hi)
    none = ~contacts.any(axis=-1)
    lo = np.where(none, np.nan, lo)
    hi = np.where(none, np.nan, hi)
    return lo, hi


def _on_intervals(gait: str, params: GaitParameters) -> list[list[tuple[float, float]]]:
    """Per contact point (CONTACT_NAMES order), its ground intervals over three cycles ``[-Tc, 2 Tc)``.

    The gait is periodic with the legs swapped every cycle: in the cycles before and after ``[0, Tc)``
    the left foot does what the right does in it, and vice versa. Touching intervals are merged, so a point
    that stays down across the seam between cycles has one interval.
    """
    return _intervals_of(params.Tc, _modes_of(gait_named(gait), *event_key(gait, params)))


def _intervals_of(
    Tc: float, modes: tuple[tuple[ModeInterval, ...], tuple[ModeInterval, ...]]
) -> list[list[tuple[float, float]]]:
    """:func:`_on_intervals` from the cycle time [s] and the (left, right) modes."""
    by_side = {"left": modes[0], "right": modes[1]}
    per_foot: dict[str, list[list[tuple[float, float]]]] = {}
    for side in ("left", "right"):
        points: list[list[tuple[float, float]]] = [[], [], []]
        for m in by_side[side]:
            for k, on in enumerate(_POINTS_ON_GROUND[m.mode]):
                if on:
                    points[k].append((m.start_s, m.end_s))
        per_foot[side] = points
    out = []
    for side, other in (("left", "right"), ("right", "left")):
        for k in range(3):
            spans = [(a - Tc, b - Tc) for a, b in per_foot[other][k]]
            spans += per_foot[side][k]
            spans += [(a + Tc, b + Tc) for a, b in per_foot[other][k]]
            merged: list[tuple[float, float]] = []
            for a, b in sorted(spans):
                if merged and a <= merged[-1][1] + 1e-12:
                    merged[-1] = (merged[-1][0], max(merged[-1][1], b))
                else:
                    merged.append((a, b))
            out.append(merged)
    return out


def _interval_arrays(gait: str, params: GaitParameters) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_on_intervals` as read-only arrays: starts, ends (6, W) [s] and counts (6,)."""
    return _interval_arrays_of(gait_named(gait), *event_key(gait, params))


@functools.lru_cache(maxsize=64)
def _interval_arrays_of(
    gait: Gait, Tc: float, Td: float, t_ff: float, t_ho: float, t_bt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_interval_arrays` from the event times (kept for the last few)."""
    spans = _intervals_of(Tc, _modes_of(gait, Tc, Td, t_ff, t_ho, t_bt))
    width = max(1, max(len(x) for x in spans))
    starts = np.zeros((len(spans), width))
    ends = np.zeros((len(spans), width))
    for c, intervals in enumerate(spans):
        for j, (a, b) in enumerate(intervals):
            starts[c, j], ends[c, j] = a, b
    counts = np.array([len(x) for x in spans], dtype=np.int64)
    for x in (starts, ends, counts):
        x.setflags(write=False)
    return starts, ends, counts


def contact_timing(gait: str, params: GaitParameters, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For every contact point at times ``t`` in ``[0, Tc]``: time since it touched down and until it lifts off [s].

    Returns ``(since_on, until_off)``, each ``(N, 6)`` in CONTACT_NAMES order; both 0 where the point is off
    the ground, ``inf`` where its ground interval reaches past the three cycles considered (never for the
    paper's gaits). At a touchdown instant ``since_on`` is 0 (the new mode is reported, as in
    :func:`contacts_at`); just before a lift-off ``until_off`` tends to 0.
    """
    t = np.asarray(t, dtype=float)
    starts, ends, counts = _interval_arrays(gait, params)
    since, until = contact_timing_at(
        np.ascontiguousarray(t.reshape(-1)), starts, ends, counts, -params.Tc, 2.0 * params.Tc
    )
    shape = t.shape + (len(CONTACT_NAMES),)
    return since.reshape(shape), until.reshape(shape)
