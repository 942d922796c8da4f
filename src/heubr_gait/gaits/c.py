"""Gait C: heel strike and heel off with the toe joint driven (the rear foot turns about its ball, then its tip).

``foot_flat_fraction`` is not searched: in the paper's event order the planner needs it at 1 (Table I has
C's toe still flat at ``Th`` and the rear pivot moves to the tip when the front foot is flat).
"""

from __future__ import annotations

from heubr_gait.gaits.base import Gait, PlotStyle, SearchBox
from heubr_gait.gaits.parameters import BC_D05, PAPER_COMMON, GaitParameters

# C with its toe acting: the seeded search's deepest bend of C's toe joint at lift-off within every limit
# ("preset_toe" of heubr_gait/data/parameter_sets.json), rounded to 4 decimals; not one of the paper's cases.
C_D05_TOE = GaitParameters(
    **PAPER_COMMON,
    x_h1=0.085,
    x_h3=0.0639,
    varphi1=-0.6571,
    psi1=0.9852,
    phi1=-0.355,
    gamma=-1.8577,
    heel_off_fraction=0.7169,
)
"""``C_D0.5_toe``: gait C whose toe acts (not a paper case)."""

GAIT = Gait(
    letter="C",
    title="heel strike and heel off, toe driven",
    front_modes=("heel", "flat"),
    rear_modes=("flat", "ball", "tip"),
    toe_locked=False,
    unused_fields=(),
    presets={"C_D0.5": BC_D05, "C_D0.5_toe": C_D05_TOE},
    default_preset="C_D0.5",
    search=SearchBox(
        free=("H", "mu", "x_h1", "x_h3", "beta", "varphi1", "psi1", "phi1", "gamma", "Th", "heel_off_fraction"),
        fixed={"foot_flat_fraction": 1.0},
        paper_order=True,
    ),
    style=PlotStyle(colour="tab:green", marker="o", offset=0.008),
    paper_presets=("C_D0.5",),
)
"""Gait C."""
