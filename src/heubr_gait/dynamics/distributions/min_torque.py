"""The minimum-torque split: the QP with no bound on the normal forces."""

from __future__ import annotations

import numpy as np

from heubr_gait.dynamics.distributions.base import ForceDistribution, Stretch
from heubr_gait.dynamics.force_split import METHOD_NAME


class MinTorque(ForceDistribution):
    """Minimise the driving torques' sum of squares; a contact carries load up to the instant it lifts off."""

    name = "min-torque"

    @property
    def description(self) -> str:
        """What the method does, in one line (reports name it)."""
        return METHOD_NAME

    def normal_force_bounds(self, stretch: Stretch) -> np.ndarray | None:
        """None: no upper bound on the normal forces."""
        return None
