"""Scalar cubic-spline trajectories built piece by piece (scipy), with exact first and second derivatives.

:class:`Pieces` chains constant pieces, cubic splines through knots, and C2 pieces
(:meth:`Pieces.c2`): cubic splines that start and end with a given velocity *and*
acceleration, which a cubic spline's one condition per end cannot give; an extra knot
of free value near each end, solved for, supplies the second. The planner
(:mod:`heubr_gait.planning.cycle`) builds every foot angle and swing coordinate from them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

from heubr_gait.compiled.ppoly import c2_spline, ppoly_values

C2_KNOT_FRACTION = 0.1
"""Where the extra knots of a C2 piece sit: this fraction into its first (and last) interval. Near the ends
the piece is close to a cubic Hermite curve (peak acceleration about 6 x displacement / duration^2) with short
ramps of the acceleration to its end values; at 1/3 the peak would be 9 x."""


class Pieces:
    """Builder of a scalar piecewise polynomial (degree <= 3) from contiguous pieces."""

    def __init__(self, t0: float) -> None:
        self.x: list[float] = [t0]
        self.c: list[np.ndarray] = []

    def _append(self, t1: float, coeffs: np.ndarray) -> None:
        if t1 > self.x[-1]:
            self.c.append(np.asarray(coeffs, dtype=float))
            self.x.append(t1)

    def const(self, t1: float, value: float) -> Pieces:
        """A constant piece ``value`` from the current end to ``t1`` [s]."""
        self._append(t1, np.array([0.0, 0.0, 0.0, value]))
        return self

    def spline(self, knots: list[float], values: list[float], bc: object) -> Pieces:
        """A cubic spline from the current end through ``knots`` (the first one must be the current end)."""
        if knots[-1] > self.x[-1]:
            cs = CubicSpline(knots, values, bc_type=bc)
            for i in range(cs.c.shape[1]):
                self._append(float(cs.x[i + 1]), cs.c[:, i])
        return self

    def c2(
        self,
        knots: list[float],
        values: list[float],
        start: tuple[float, float],
        end: tuple[float, float] | None = None,
    ) -> Pieces:
        """A cubic spline through ``knots`` with start and end velocity and acceleration.

        It starts with ``start = (v0, a0)`` and ends with ``end = (v1, a1)`` (``None``: a zero second
        derivative at the end).

        A cubic spline takes one condition per end; the second is met by an extra knot of free value
        :data:`C2_KNOT_FRACTION` into the first (and the last) interval: the spline is linear in its values, so
        those values solve a small linear system. The first knot must be the current end.
        """
        return self.spline(*c2_knots(knots, values, start, end))

    def build(self) -> Traj:
        """The trajectory of the pieces so far (a constant 0 if there are none)."""
        if not self.c:  # a single instant: constant 0 is never evaluated meaningfully
            self.const(self.x[0] + 1.0, 0.0)
        return Traj(PPoly(np.stack(self.c, axis=1), np.array(self.x)))


def c2_knots(
    knots: list[float], values: list[float], start: tuple[float, float], end: tuple[float, float] | None
) -> tuple[list[float], list[float], object]:
    """Knots, values and end conditions of :meth:`Pieces.c2`'s spline (extra knots' values solved)."""
    t0, t1 = knots[0], knots[-1]
    f = C2_KNOT_FRACTION
    extra = [t0 + f * (knots[1] - t0)] + ([t1 - f * (t1 - knots[-2])] if end is not None else [])
    ts = sorted(list(knots) + extra)
    slots = [ts.index(x) for x in extra]
    bc = ((1, start[0]), (1, end[0])) if end is not None else ((1, start[0]), (2, 0.0))
    targets = np.array([start[1]] + ([end[1]] if end is not None else []))

    def curvature(extra_values: np.ndarray) -> tuple[np.ndarray, list[float]]:
        ys: list[float] = []
        known = iter(values)
        for i in range(len(ts)):
            ys.append(float(extra_values[slots.index(i)]) if i in slots else float(next(known)))
        cs = CubicSpline(ts, ys, bc_type=bc)
        ends = [float(cs(t0, 2))] + ([float(cs(t1, 2))] if end is not None else [])
        return np.array(ends), ys

    zero = np.zeros(len(extra))
    base, _ = curvature(zero)
    jac = np.column_stack([curvature(np.eye(len(extra))[j])[0] - base for j in range(len(extra))])
    solution = np.linalg.solve(jac, targets - base)
    return ts, curvature(solution)[1], bc


class Traj:
    """A scalar trajectory with exact first and second derivatives."""

    def __init__(self, pp: PPoly) -> None:
        self.pp = pp
        self.d1 = pp.derivative(1)
        self.d2 = pp.derivative(2)

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, first and second time derivative at the times ``t`` [s]."""
        return self.pp(t), self.d1(t), self.d2(t)


def const_traj(value: float) -> Traj:
    """A trajectory that is ``value`` at every time, with zero derivatives."""
    return Pieces(0.0).const(1.0, value).build()


# ---------------------------------------------------------------- planar kinematics


# ---------------------------------------------------------------- many trajectories at once
def _stacked(arrays: Sequence[np.ndarray], axis: int) -> np.ndarray:
    """``np.stack(arrays, axis=axis)`` for arrays of one shape, ``axis`` 1 or the last new one.

    By assigning each into its place (the same numbers, without stack's generic checks: the spline pieces are
    built from dozens of small ones).
    """
    first = np.asarray(arrays[0])
    shape = first.shape[:axis] + (len(arrays),) + first.shape[axis:]
    out = np.empty(shape, dtype=np.result_type(*arrays))
    index: list = [slice(None)] * len(shape)
    for i, x in enumerate(arrays):
        index[axis] = i
        out[tuple(index)] = x
    return out


def _as_batch(x: object, size: int) -> np.ndarray:
    """``x`` (a number or a (size,) array) as a (size,) float array (read-only where broadcast)."""
    if isinstance(x, (float, int)):
        return np.full(size, float(x))
    if isinstance(x, np.ndarray) and x.shape == (size,) and x.dtype == np.float64:
        return x
    return np.broadcast_to(np.asarray(x, dtype=float), (size,))


class BatchTraj:
    """``P`` scalar piecewise cubics with the same number of pieces, evaluated together.

    ``x`` (P, m + 1) breakpoints (non-decreasing; a piece of zero length is never used), ``c`` (P, 4, m) the
    coefficients of each piece in ``s - x_i``, highest power first (scipy's ``PPoly`` layout). Outside
    ``[x_0, x_m]`` the first and last pieces extend, as ``PPoly`` extrapolates.
    """

    def __init__(self, x: np.ndarray, c: np.ndarray) -> None:
        self.x, self.c = np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(c, dtype=float)

    def _values(self, s: np.ndarray, derivatives: bool) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        shape = s.shape
        flat = np.ascontiguousarray(s).reshape(self.c.shape[0], -1)
        return ppoly_values(self.x, self.c, flat, derivatives).reshape((3,) + shape)

    def position(self, s: np.ndarray) -> np.ndarray:
        """The value at ``s`` (P, N), as the first of :meth:`__call__`'s results."""
        return self._values(s, False)[0]

    def __call__(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, first and second derivative at ``s`` (P, N), each (P, N)."""
        p, v, a = self._values(s, True)
        return p, v, a


def _spline_coefficients(t: np.ndarray, y: np.ndarray, slopes: np.ndarray) -> np.ndarray:
    """(P, 4, n - 1) cubic coefficients (highest power first) from knots, values and slopes, each (P, n)."""
    h = np.diff(t, axis=1)
    m = np.diff(y, axis=1) / h
    s0, s1 = slopes[:, :-1], slopes[:, 1:]
    cubic = (s0 + s1 - 2.0 * m) / h**2
    return _stacked([cubic, (m - s0) / h - cubic * h, s0, y[:, :-1]], 1)


class BatchPieces:
    """Builder of ``P`` scalar piecewise cubics from contiguous pieces, :class:`Pieces` for many at once.

    Every argument is a number or a (P,) array (one value per trajectory); the trajectories share the
    sequence of pieces. The C2 pieces solve, per trajectory, one linear system for the knots' slopes and
    the extra knots' values together (the same spline :meth:`Pieces.c2` builds with scipy).
    """

    def __init__(self, t0: object, size: int) -> None:
        self.size = size
        self.x: list[np.ndarray] = [_as_batch(t0, size)]
        self.c: list[np.ndarray] = []

    def const(self, t1: object, value: object) -> BatchPieces:
        """A constant piece ``value`` (a number or (P,)) from the current end to ``t1`` [s] of every trajectory."""
        zero = np.zeros(self.size)
        self.c.append(_stacked([zero, zero, zero, _as_batch(value, self.size)], 1))
        self.x.append(np.maximum(_as_batch(t1, self.size), self.x[-1]))
        return self

    def c2(
        self,
        knots: Sequence[object],
        values: Sequence[object],
        start: tuple[object, object],
        end: tuple[object, object] | None = None,
    ) -> BatchPieces:
        """:meth:`Pieces.c2` for every trajectory; the first knot is the current end.

        Through ``knots`` with ``start = (v0, a0)`` and ``end = (v1, a1)`` (``None``: a zero second derivative
        at the end).
        """
        P = self.size
        kn = [_as_batch(k, P) for k in knots]
        f = C2_KNOT_FRACTION
        ts = [kn[0], kn[0] + f * (kn[1] - kn[0])] + kn[1:-1]
        if end is not None:
            ts.append(kn[-1] - f * (kn[-1] - kn[-2]))
        ts.append(kn[-1])
        t = _stacked(ts, 1)
        n = t.shape[1]
        known = [i for i in range(n) if i not in (1, n - 2 if end is not None else 1)]
        y_known = np.zeros((P, n))
        for i, v in zip(known, values, strict=True):
            y_known[:, i] = _as_batch(v, P)
        v0, a0 = (np.ascontiguousarray(_as_batch(x, P)) for x in start)
        v1, a1 = (np.ascontiguousarray(_as_batch(x, P)) for x in (end if end is not None else (0.0, 0.0)))
        _, coeffs = c2_spline(np.ascontiguousarray(t), y_known, end is not None, v0, a0, v1, a1)
        for i in range(n - 1):
            self.c.append(coeffs[:, :, i])
            self.x.append(t[:, i + 1])
        return self

    def build(self) -> BatchTraj:
        """The trajectories of the pieces so far (a constant 0 if there are none)."""
        if not self.c:
            self.const(self.x[0] + 1.0, 0.0)
        return BatchTraj(_stacked(self.x, 1), _stacked(self.c, 2))


def batch_const(value: object, size: int) -> BatchTraj:
    """``P`` constant trajectories."""
    return BatchPieces(0.0, size).const(1.0, value).build()


def batch_periodic(knots: Sequence[object], values: Sequence[object], size: int) -> BatchTraj:
    """``P`` periodic cubic splines through ``knots``, as scipy's ``CubicSpline(..., bc_type="periodic")``.

    The last value must equal the first.
    """
    t = _stacked([_as_batch(k, size) for k in knots], 1)
    y = _stacked([_as_batch(v, size) for v in values], 1)
    n = t.shape[1]
    r = n - 1  # unknown slopes s_0 .. s_{n-2}; s_{n-1} = s_0
    h = np.diff(t, axis=1)
    m = np.diff(y, axis=1) / h
    M = np.zeros((size, r, r))
    rhs = np.zeros((size, r))
    for j in range(r):  # second derivative continuous at knot j (knot 0 is knot n-1)
        jl = (j - 1) % r
        hl, hr = h[:, jl], h[:, j]
        M[:, j, jl] += 1.0 / hl
        M[:, j, j] += 2.0 * (1.0 / hl + 1.0 / hr)
        M[:, j, (j + 1) % r] += 1.0 / hr
        rhs[:, j] = 3.0 * (m[:, jl] / hl + m[:, j] / hr)
    s = np.linalg.solve(M, rhs[..., None])[..., 0]
    slopes = np.concatenate([s, s[:, :1]], axis=1)
    return BatchTraj(t, _spline_coefficients(t, y, slopes))
