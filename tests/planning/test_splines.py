"""C2 pieces: a cubic spline that meets given end velocities and accelerations, through its knots."""

from __future__ import annotations

import numpy as np
import pytest

from heubr_gait.planning.splines import Pieces


@pytest.mark.parametrize(
    ("knots", "values", "start", "end"),
    [
        ([0.0, 1.0], [0.0, 1.0], (0.0, 0.0), (0.0, 0.0)),
        ([1.0, 1.5, 2.0], [0.3, 0.12, 0.0], (0.4, -2.0), (0.0, 0.0)),
        ([0.3, 0.5, 1.0], [0.0, 0.1, 1.0], (0.0, 0.0), None),
        ([0.0, 0.2, 0.7, 1.1], [1.0, -0.5, 2.0, 0.0], (3.0, 10.0), (-1.0, 4.0)),
    ],
)
def test_a_c2_piece_meets_its_knots_and_both_end_derivatives(knots, values, start, end):
    traj = Pieces(knots[0]).c2(knots, values, start, end).build()
    p, v, a = traj(np.array(knots))
    np.testing.assert_allclose(p, values, atol=1e-12)
    assert v[0] == pytest.approx(start[0], abs=1e-9) and a[0] == pytest.approx(start[1], abs=1e-9)
    if end is None:
        assert a[-1] == pytest.approx(0.0, abs=1e-9)  # a natural end
    else:
        assert v[-1] == pytest.approx(end[0], abs=1e-9) and a[-1] == pytest.approx(end[1], abs=1e-9)
    # C2 inside: one-sided limits agree at every knot, the extra ones included
    x = traj.pp.x[1:-1]
    for d in (0, 1, 2):
        lo, hi = traj.pp(x - 1e-10, d), traj.pp(x + 1e-10, d)
        np.testing.assert_allclose(lo, hi, atol=1e-6)


def test_a_rest_to_rest_piece_is_monotone_and_close_to_hermite():
    traj = Pieces(0.0).c2([0.0, 1.0], [0.0, 1.0], (0.0, 0.0), (0.0, 0.0)).build()
    t = np.linspace(0.0, 1.0, 2001)
    p, v, a = traj(t)
    assert np.all(np.diff(p) >= 0.0) and v.min() >= -1e-12
    # a cubic Hermite rest-to-rest curve has peak |a| = 6 displacement / duration^2; the extra knots cost 11 %
    assert 6.0 < np.abs(a).max() < 6.7
