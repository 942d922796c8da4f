"""Gait A: both feet flat, the toe locked (the paper's flat-footed gait)."""

from __future__ import annotations

from heubr_gait.gaits.base import Gait, PlotStyle, SearchBox
from heubr_gait.gaits.parameters import PAPER_COMMON, GaitParameters

A_D03 = GaitParameters(D=0.3, H=1.0, x_h1=0.0, x_h3=0.0, **PAPER_COMMON)
"""The paper's case A, D = 0.3 m."""
A_D05 = GaitParameters(D=0.5, H=0.8, x_h1=-0.05, x_h3=-0.05, **PAPER_COMMON)
"""The paper's case A, D = 0.5 m (gait A's defaults)."""

GAIT = Gait(
    letter="A",
    title="flat feet, toe locked",
    front_modes=("flat",),
    rear_modes=("flat",),
    toe_locked=True,
    unused_fields=("varphi1", "psi1", "phi1", "gamma", "foot_flat_fraction", "heel_off_fraction", "event_order"),
    presets={"A_D0.3": A_D03, "A_D0.5": A_D05},
    default_preset="A_D0.5",
    search=SearchBox(free=("H", "mu", "x_h1", "x_h3", "beta")),
    style=PlotStyle(colour="tab:blue", marker="s", offset=-0.008),
    paper_presets=("A_D0.3", "A_D0.5"),
)
"""Gait A."""
