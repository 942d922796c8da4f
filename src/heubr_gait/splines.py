"""Scalar cubic-spline trajectories built piece by piece (scipy), with exact first and second derivatives.

:class:`Pieces` chains constant pieces, cubic splines through knots, and C2 pieces
(:meth:`Pieces.c2`): cubic splines that start and end with a given velocity *and*
acceleration, which a cubic spline's one condition per end cannot give; an extra knot
of free value near each end, solved for, supplies the second. The planner
(:mod:`heubr_gait.planning`) builds every foot angle and swing coordinate from them.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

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
        """A cubic spline through ``knots`` that starts with velocity and acceleration ``start = (v0, a0)``
        and ends with ``end = (v1, a1)`` (``None``: a zero second derivative at the end).

        A cubic spline takes one condition per end; the second is met by an extra knot of free value
        :data:`C2_KNOT_FRACTION` into the first (and the last) interval: the spline is linear in its values, so
        those values solve a small linear system. The first knot must be the current end.
        """
        return self.spline(*c2_knots(knots, values, start, end))

    def build(self) -> Traj:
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
        return self.pp(t), self.d1(t), self.d2(t)


def const_traj(value: float) -> Traj:
    return Pieces(0.0).const(1.0, value).build()


# ---------------------------------------------------------------- planar kinematics
