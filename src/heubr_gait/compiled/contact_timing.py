"""Time since touchdown and until lift-off of every contact point at many instants, in one loop.

The arithmetic of :func:`heubr_gait.planning.contacts.contact_timing` (``t - a`` and ``b - t`` for the ground interval
``[a, b)`` that holds ``t``; ``inf`` for an interval that reaches past the cycles considered; 0 off the ground),
done per instant instead of per interval with boolean masks.
"""

from __future__ import annotations

import numpy as np

from heubr_gait.compiled.cache import njit


@njit(cache=True, error_model="numpy")
def contact_timing_at(
    t: np.ndarray, starts: np.ndarray, ends: np.ndarray, counts: np.ndarray, lo: float, hi: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(since_on, until_off)`` (N, C) [s] at the times ``t`` (N,) [s].

    Args: starts, ends (C, S) [s] each contact's ground intervals ``[a, b)`` (the first ``counts[c]`` of row
        c, in any order, not overlapping); ``lo``, ``hi`` [s] the ends of the time span the intervals cover
        (an interval starting at ``lo`` or ending at ``hi``, to 1e-12 s, reaches past it: ``inf``).
    """
    n = t.shape[0]
    nc = starts.shape[0]
    since = np.zeros((n, nc))
    until = np.zeros((n, nc))
    for c in range(nc):
        for j in range(counts[c]):
            a, b = starts[c, j], ends[c, j]
            open_start = a <= lo + 1e-12
            open_end = b >= hi - 1e-12
            for k in range(n):
                if t[k] >= a and t[k] < b:
                    since[k, c] = np.inf if open_start else t[k] - a
                    until[k, c] = np.inf if open_end else b - t[k]
    return since, until


@njit(cache=True, error_model="numpy")
def contacts_in_modes(
    t: np.ndarray, starts: np.ndarray, ends: np.ndarray, patterns: np.ndarray, counts: np.ndarray
) -> np.ndarray:
    """(N, 3F) which points of ``F`` feet (three each) are on the ground at the times ``t`` (N,) [s].

    Args: starts, ends (F, M) [s] each foot's contact modes ``[a, b)`` (the first ``counts[f]`` of row f, in
        order), patterns (F, M, 3) bool the points each mode has on the ground. A time in no mode has no
        point on the ground; where modes overlap the later one holds (as assigning them in order does).
    """
    n = t.shape[0]
    n_feet = starts.shape[0]
    out = np.zeros((n, 3 * n_feet), dtype=np.bool_)
    for f in range(n_feet):
        for j in range(counts[f]):
            a, b = starts[f, j], ends[f, j]
            for i in range(n):
                if t[i] >= a and t[i] < b:
                    for p in range(3):
                        out[i, 3 * f + p] = patterns[f, j, p]
    return out
