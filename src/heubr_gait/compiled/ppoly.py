"""Piecewise cubics, one per row, located and evaluated at many times in one loop.

Layout as :class:`heubr_gait.splines.BatchTraj` (scipy's ``PPoly`` per row): breakpoints ``x`` (P, m + 1),
coefficients ``c`` (P, 4, m) in powers of ``s - x_i``, highest first. The piece of ``s`` is the number of inner
breakpoints ``x_1 .. x_{m-1}`` that are ``<= s`` (numpy's ``searchsorted(..., side="right")``), so the first
and the last piece extend beyond ``[x_0, x_m]`` as ``PPoly`` extrapolates.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _piece(x: np.ndarray, row: int, m: int, s: float) -> int:
    """Index of the piece of row ``row`` that holds ``s`` (binary search over the inner breakpoints)."""
    lo, hi = 0, m - 1  # count of inner breakpoints <= s lies in [lo, hi]
    while lo < hi:
        mid = (lo + hi) // 2
        if x[row, mid + 1] <= s:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def ppoly_values(x: np.ndarray, c: np.ndarray, s: np.ndarray, derivatives: bool) -> np.ndarray:
    """(3, P, N): the value at ``s`` (P, N) and, if ``derivatives``, its first and second derivative (else 0)."""
    P, N = s.shape
    m = c.shape[2]
    out = np.zeros((3, P, N))
    for i in range(P):
        for j in range(N):
            t = s[i, j]
            k = _piece(x, i, m, t)
            h = t - x[i, k]
            c0, c1, c2, c3 = c[i, 0, k], c[i, 1, k], c[i, 2, k], c[i, 3, k]
            out[0, i, j] = ((c0 * h + c1) * h + c2) * h + c3
            if derivatives:
                out[1, i, j] = (3.0 * c0 * h + 2.0 * c1) * h + c2
                out[2, i, j] = 6.0 * c0 * h + 2.0 * c1
    return out
