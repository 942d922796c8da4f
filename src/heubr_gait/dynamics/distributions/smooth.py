"""The smooth load transfer: normal forces ramp to zero before lift-off and up from zero after touchdown.

This is the way whole-body controllers add and remove contacts (TSID's contact transitions bound a
contact's normal force by a maximum that they ramp over a transition time).
"""

from __future__ import annotations

import math

import numpy as np

from heubr_gait.dynamics.distributions.base import ForceDistribution, Stretch
from heubr_gait.exceptions import InvalidParameter

DEFAULT_TRANSITION_S = 0.2
"""Default transition time [s]: a fifth of the paper's double support (Td = 1 s).

``docs/dynamics.md`` gives the torque steps it leaves in the paper's four cases."""
MAX_TRANSITION_S = 1.0
BOUND_SCALE = 10.0
"""The bound on a normal force is ``BOUND_SCALE m g w``: it forces zero at w = 0 and never binds a contact that
is fully down (one point may carry more than the weight, e.g. a stance heel while the body decelerates)."""
PENALTY = 1.0
"""Weight of a contact's normal force in transition: ``PENALTY (1/w - 1)`` times the torques' scale, per N^2."""


def ramp(x: np.ndarray) -> np.ndarray:
    """``3 x^2 - 2 x^3`` on [0, 1] (0 below, 1 above): a ramp with zero slope at both ends."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


class SmoothTransfer(ForceDistribution):
    """The minimum-torque QP with contact transitions.

    Each contact has a weight ``w = ramp(min(since_on, until_off) / transition_s)``: 0 at touchdown and at
    lift-off, 1 once the contact has been down (and will stay down) for ``transition_s``. Its normal force
    is bounded by ``10 m g w`` (so it is exactly zero at touchdown and lift-off, as TSID's contact transitions
    bound it) and pays ``PENALTY (1/w - 1)`` times the torques' scale per N^2 in the cost (so the load moves
    off it gradually rather than at the bound's pace). The same torque cost, friction cone and unilateral
    constraints as :class:`~heubr_gait.dynamics.distributions.min_torque.MinTorque`. Where the motion leaves no
    split within the bounds (the ZMP must already be over the remaining support when a contact lifts off),
    the sample is reported invalid.

    Args:
        transition_s: the transition time [s], in (0, 1].
    """

    name = "smooth"
    needs_contact_timing = True

    def __init__(self, transition_s: float = DEFAULT_TRANSITION_S) -> None:
        if (
            isinstance(transition_s, bool)
            or not isinstance(transition_s, (int, float))
            or not math.isfinite(transition_s)
        ):
            raise InvalidParameter("transition_s", transition_s, "must be a finite number of seconds")
        if not 0.0 < transition_s <= MAX_TRANSITION_S:
            raise InvalidParameter(
                "transition_s", transition_s, f"0 < transition_s <= {MAX_TRANSITION_S} s", fix="use e.g. 0.1"
            )
        self.transition_s = float(transition_s)

    @property
    def description(self) -> str:
        """What the method does, with its transition time [s], in one line (reports name it)."""
        return (
            f"contact transitions over {self.transition_s:g} s (each normal force <= 10 m g w(t) and weighted by "
            "1/w - 1, w ramping 0 -> 1 after touchdown and 1 -> 0 before lift-off) on the minimum sum of squared "
            "driving torques (QP: batched active set, proxsuite fallback), f_z >= 0, friction cone"
        )

    def _w(self, stretch: Stretch) -> np.ndarray:
        return ramp(np.minimum(stretch.since_on, stretch.until_off) / self.transition_s)

    def normal_force_bounds(self, stretch: Stretch) -> np.ndarray:
        """(K, n) upper bounds of the normal forces [N]: ``BOUND_SCALE m g w``, zero at touchdown and lift-off."""
        return BOUND_SCALE * stretch.weight_n * self._w(stretch)

    def normal_force_weights(self, stretch: Stretch) -> np.ndarray:
        """(K, n) extra relative weights on the normal forces' squares: ``PENALTY (1/w - 1)``."""
        w = np.maximum(self._w(stretch), 1e-9)
        return PENALTY * (1.0 / w - 1.0)
