"""The cost-of-transport frontier in words, tables and a figure (:mod:`heubr_gait.envelope.cost`).

:func:`write_cost_figure`: the least cost of transport against speed per gait, and the least peak knee
torque [N m] against speed (PNG, Agg). :func:`cost_markdown`: a markdown section, one table row per speed
and the verdict in plain words (:func:`cost_verdict_text`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from heubr_gait.envelope.cost import CostFrontier, cot_verdict
from heubr_gait.gaits import PAPER_COMPARISON, ByLetter
from heubr_gait.io.files import write_figure as write_png

COST_STYLE: ByLetter[tuple[str, str]] = ByLetter(lambda g: (g.style.colour, g.style.marker))
"""Colour and marker of each gait (its :attr:`~heubr_gait.gaits.base.Gait.style`, as in the envelope's figure)."""
LITERATURE = (
    "For comparison only: Kim et al. (arXiv 2606.19699) report a 17.5 % lower cost of transport with active "
    "toes at 1.33 m/s, for a 14-dof biped with its own model, actuators and energy measure; a different robot "
    "and model, not a test of this one."
)


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{x:+.1f} %"


def _num(x: float | None, fmt: str = ".3f") -> str:
    return "-" if x is None else format(x, fmt)


def _speeds(speeds: list[float]) -> str:
    if not speeds:
        return "no speed"
    return ", ".join(f"{v:g}" for v in speeds) + " m/s"


def _span(speeds: list[float]) -> str:
    return f"{speeds[0]:g} m/s" if len(speeds) == 1 else f"{speeds[0]:g}-{speeds[-1]:g} m/s"


def plot_cost(frontiers: Mapping[str, CostFrontier], axes: Any) -> Any:
    """Two panels on ``axes`` (returned): the least cost of transport and the least peak knee torque.

    Both against speed; an ``x`` at the foot of each panel at the speed that ended a gait's frontier.
    """
    ax_c, ax_k = axes
    ends = []
    for j, (g, f) in enumerate(sorted(frontiers.items())):
        color, marker = COST_STYLE.get(g, ("k", "x"))
        cot, knee = f.cot_frontier, f.knee_frontier
        ax_c.plot([p.speed_mps for p in cot], [p.cot for p in cot], color=color, marker=marker, label=f"gait {g}")
        ax_k.plot([p.speed_mps for p in knee], [p.peak_knee_torque_nm for p in knee], color=color, marker=marker,
                  label=f"gait {g}")  # fmt: skip
        end = f.end
        if end is not None:
            ends.append(end.speed_mps)
            for ax in (ax_c, ax_k):  # at the foot of the panel (that speed has no value), one height per gait
                ax.scatter([end.speed_mps], [0.03 + 0.04 * j], marker="x", s=60, color=color,
                           transform=ax.get_xaxis_transform())  # fmt: skip
    ax_c.set_xlabel("walking speed D / Tc [m/s]")
    ax_c.set_ylabel("least cost of transport [-]")
    ax_c.set_title("Least cost of transport")
    ax_k.set_xlabel("walking speed D / Tc [m/s]")
    ax_k.set_ylabel("least peak knee torque [N m]")
    ax_k.set_title("Least peak knee torque (x: first speed with no feasible cycle found)", fontsize=10)
    for ax in (ax_c, ax_k):
        if ends:
            lo, hi = ax.get_xlim()
            ax.set_xlim(lo, max(hi, max(ends) + 0.05))
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    return axes


def write_cost_figure(frontiers: Mapping[str, CostFrontier], path: str | Path) -> Path:
    """Write the two-panel figure (PNG, Agg, no display) and return the path."""
    # at call time: matplotlib.backends.backend_agg is loaded only where write_cost_figure runs
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    # at call time: matplotlib.figure is loaded only where write_cost_figure runs
    from matplotlib.figure import Figure


    fig = Figure(figsize=(11, 4.4), dpi=110)
    FigureCanvasAgg(fig)
    plot_cost(frontiers, fig.subplots(1, 2))
    fig.tight_layout()
    return write_png(fig, Path(path))


def cost_verdict_text(frontiers: Mapping[str, CostFrontier], verdict: Mapping[str, Any] | None = None) -> str:
    """One paragraph: which gait is the cheapest where, C against A and B, where each frontier ends."""
    v = dict(verdict) if verdict is not None else cot_verdict(frontiers)
    if not v["speeds_mps"]:
        return "No gait has a feasible cycle at any speed searched."
    out = []
    for g, speeds in v["cheapest_at"].items():
        if speeds == v["speeds_mps"]:
            out.append(f"gait {g} is the cheapest at every speed where a gait has a point ({_span(speeds)})")
        elif speeds:
            out.append(f"gait {g} is the cheapest at {_speeds(speeds)}")
    text = "Under the envelope's limits, " + "; ".join(out) + "."
    s = PAPER_COMPARISON.subject
    if s in frontiers and not v[f"{s}_cheapest_anywhere"]:
        text += f" Gait {s} (driven toe) is not the cheapest at any speed."
    for ref in PAPER_COMPARISON.references:
        vals = [x for x in v[f"{s}_vs_{ref}_pct"] if x is not None]
        if s in frontiers and ref in frontiers and vals:
            cheaper = sum(x < 0 for x in vals)
            text += (f" {s} against {ref}: {min(vals):+.1f} % to {max(vals):+.1f} % over the {len(vals)} speeds "
                     f"both reach ({s} cheaper at {cheaper} of them).")  # fmt: skip
    ends = []
    for g, f in sorted(frontiers.items()):
        top = f.cot_frontier[-1].speed_mps if f.cot_frontier else None
        if f.end is not None:
            ends.append(f"{g} at {f.end.speed_mps:g} m/s ({f.end.binding}; last point {_num(top, 'g')} m/s)")
    if ends:
        text += " No feasible cycle found, ending the frontier: " + ", ".join(ends) + "."
    text += (
        " Each figure is the least the search found (an upper bound on the true least cost), every point "
        "confirmed at 1 ms within every limit."
    )
    return text


def cost_markdown(
    frontiers: Mapping[str, CostFrontier], figure: str | None = "cot.png", literature: bool = True
) -> str:
    """A markdown section: the verdict, the tables per speed, the figure.

    The tables: the least cost of transport (C vs A and B in %), the least-CoT point's D, Tc and knee
    torque, and the least peak knee torque.
    """
    v = cot_verdict(frontiers)
    gaits = sorted(frontiers)
    out = ["## Cost of transport\n", cost_verdict_text(frontiers, v) + (" " + LITERATURE if literature else "") + "\n"]
    out.append("Least cost of transport (absolute work of the driving joints over one cycle / (m g D)) per speed:\n")
    out.append("| speed [m/s] | " + " | ".join(f"CoT {g}" for g in gaits) + " | cheapest | C vs A | C vs B |")
    out.append("|---|" + "---|" * len(gaits) + "---|---|---|")
    for row in v["per_speed"]:
        cots = " | ".join(_num(row["cot"][g]) for g in gaits)
        out.append(f"| {row['speed_mps']:g} | {cots} | {row['cheapest']} | {_pct(row['C_vs_A_pct'])} | "
                   f"{_pct(row['C_vs_B_pct'])} |")  # fmt: skip
    out.append("\nAt the least-CoT point: step D [m], cycle time Tc [s], peak knee torque [N m]:\n")
    out.append("| speed [m/s] | " + " | ".join(f"{g}: D, Tc, knee" for g in gaits) + " |")
    out.append("|---|" + "---|" * len(gaits))
    knee_rows = ["| speed [m/s] | " + " | ".join(f"{g} [N m] (CoT)" for g in gaits) + " |",
                 "|---|" + "---|" * len(gaits)]  # fmt: skip
    for speed in v["speeds_mps"]:
        cells, kcells = [], []
        for g in gaits:
            p = _at(frontiers[g].cot_frontier, speed)
            k = _at(frontiers[g].knee_frontier, speed)
            cells.append("-" if p is None else f"{p.D_m:.3f}, {p.Tc_s:.3f}, {p.peak_knee_torque_nm:.1f}")
            kcells.append("-" if k is None else f"{k.peak_knee_torque_nm:.1f} ({k.cot:.3f})")
        out.append(f"| {speed:g} | " + " | ".join(cells) + " |")
        knee_rows.append(f"| {speed:g} | " + " | ".join(kcells) + " |")
    out.append("\nLeast peak knee torque per speed (what sizes a knee actuator), with that point's CoT:\n")
    out += knee_rows
    if figure:
        out.append(f"\n![cost of transport and knee torque against speed]({figure})")
    return "\n".join(out) + "\n"


def _at(points: tuple[Any, ...], speed: float) -> Any:
    for p in points:
        if abs(p.speed_mps - speed) <= 1e-9:
            return p
    return None
