"""Piecewise cubics, one per row: the C2 pieces built, and every piece located and evaluated at many times.

Layout as :class:`heubr_gait.planning.splines.BatchTraj` (scipy's ``PPoly`` per row): breakpoints ``x`` (P, m + 1),
coefficients ``c`` (P, 4, m) in powers of ``s - x_i``, highest first. The piece of ``s`` is the number of inner
breakpoints ``x_1 .. x_{m-1}`` that are ``<= s`` (numpy's ``searchsorted(..., side="right")``), so the first
and the last piece extend beyond ``[x_0, x_m]`` as ``PPoly`` extrapolates.
"""

from __future__ import annotations

import numpy as np

from heubr_gait.compiled.cache import njit
from heubr_gait.compiled.linalg import lu_solve


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def _add_y(M: np.ndarray, rhs: np.ndarray, row: int, i: int, coef: float, ycol: np.ndarray, y: np.ndarray) -> None:
    """Adds ``coef * y_i`` to the left side of ``row`` (moved to the right side if ``y_i`` is known)."""
    if ycol[i] >= 0:
        M[row, ycol[i]] += coef
    else:
        rhs[row] -= coef * y[i]


@njit(cache=True, error_model="numpy")
def c2_spline(
    t: np.ndarray,
    y_known: np.ndarray,
    has_end: bool,
    v0: np.ndarray,
    a0: np.ndarray,
    v1: np.ndarray,
    a1: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Per row, the cubic spline through the knots ``t`` (P, n) with given end conditions.

    The start velocity and acceleration are ``(v0, a0)`` and, if ``has_end``, the end ones ``(v1, a1)`` (else
    a zero end acceleration).

    The values of knot 1 (and, with an end condition, knot n - 2) are free: they and the n slopes solve one
    linear system per row (slopes continuous in second derivative at the inner knots, the end conditions).
    ``y_known`` holds the other knots' values (the free ones are ignored). Returns the values (P, n) and the
    coefficients (P, 4, n - 1) of each piece in powers of ``s - t_i``, highest first; NaN where the system is
    singular.
    """
    P, n = t.shape
    ne = 2 if has_end else 1
    size = n + ne
    ycol = np.full(n, -1, dtype=np.int64)
    ycol[1] = n
    if has_end:
        ycol[n - 2] = n + 1
    M = np.zeros((size, size))
    rhs = np.zeros(size)
    y = np.zeros((P, n))
    coeffs = np.zeros((P, 4, n - 1))
    h = np.zeros(n - 1)
    first, second = np.int64(0), np.int64(1)  # knots 0 and 1 typed as int64, not as literals: _add_y compiled once
    for k in range(P):
        M[:, :] = 0.0
        rhs[:] = 0.0
        yk = y_known[k]
        for i in range(n - 1):
            h[i] = t[k, i + 1] - t[k, i]
        M[0, 0] = 1.0
        rhs[0] = v0[k]
        for j in range(1, n - 1):  # second derivative continuous at inner knot j
            hl, hr = h[j - 1], h[j]
            M[j, j - 1] = 1.0 / hl
            M[j, j] = 2.0 * (1.0 / hl + 1.0 / hr)
            M[j, j + 1] = 1.0 / hr
            _add_y(M, rhs, j, j - 1, 3.0 / hl**2, ycol, yk)
            _add_y(M, rhs, j, j, -3.0 / hl**2 + 3.0 / hr**2, ycol, yk)
            _add_y(M, rhs, j, j + 1, -3.0 / hr**2, ycol, yk)
        last, hl = n - 1, h[n - 2]
        if has_end:
            M[last, last] = 1.0
            rhs[last] = v1[k]
        else:  # p''(end) = (2 s_{n-2} + 4 s_{n-1} - 6 (y_{n-1} - y_{n-2}) / h) / h = 0
            M[last, last - 1] = 2.0 / hl
            M[last, last] = 4.0 / hl
            _add_y(M, rhs, last, last, -6.0 / hl**2, ycol, yk)
            _add_y(M, rhs, last, last - 1, 6.0 / hl**2, ycol, yk)
        # p''(t0) = 2 (3 (y1 - y0) / h - 2 s0 - s1) / h = a0
        h0 = h[0]
        M[n, 0] = -4.0 / h0
        M[n, 1] = -2.0 / h0
        _add_y(M, rhs, n, second, 6.0 / h0**2, ycol, yk)
        _add_y(M, rhs, n, first, -6.0 / h0**2, ycol, yk)
        rhs[n] += a0[k]
        if has_end:  # p''(t1) = (2 s_{n-2} + 4 s_{n-1} - 6 (y_{n-1} - y_{n-2}) / h) / h = a1
            M[n + 1, last - 1] = 2.0 / hl
            M[n + 1, last] = 4.0 / hl
            _add_y(M, rhs, n + 1, last, -6.0 / hl**2, ycol, yk)
            _add_y(M, rhs, n + 1, last - 1, 6.0 / hl**2, ycol, yk)
            rhs[n + 1] += a1[k]
        if not lu_solve(M, rhs, size):
            rhs[:] = np.nan
        for i in range(n):
            y[k, i] = rhs[ycol[i]] if ycol[i] >= 0 else yk[i]
        for i in range(n - 1):
            slope = (y[k, i + 1] - y[k, i]) / h[i]
            s0, s1 = rhs[i], rhs[i + 1]
            cubic = (s0 + s1 - 2.0 * slope) / h[i] ** 2
            coeffs[k, 0, i] = cubic
            coeffs[k, 1, i] = (slope - s0) / h[i] - cubic * h[i]
            coeffs[k, 2, i] = s0
            coeffs[k, 3, i] = y[k, i]
    return y, coeffs
