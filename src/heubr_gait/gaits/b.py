"""Gait B: heel strike and heel off, the toe locked (the rear foot turns about its tip)."""

from __future__ import annotations

from heubr_gait.gaits.base import Gait, PlotStyle, SearchBox
from heubr_gait.gaits.parameters import BC_D05

GAIT = Gait(
    letter="B",
    title="heel strike and heel off, toe locked",
    front_modes=("heel", "flat"),
    rear_modes=("flat", "tip"),
    toe_locked=True,
    unused_fields=("gamma",),
    presets={"B_D0.5": BC_D05},
    default_preset="B_D0.5",
    search=SearchBox(
        free=(
            "H",
            "mu",
            "x_h1",
            "x_h3",
            "beta",
            "varphi1",
            "psi1",
            "phi1",
            "Th",
            "foot_flat_fraction",
            "heel_off_fraction",
        ),
        paper_order=True,
    ),
    style=PlotStyle(colour="tab:orange", marker="^", offset=0.0),
    paper_presets=("B_D0.5",),
)
"""Gait B."""
