"""Reports of the grid sweep (``scripts/envelope.py --D VALUES``): figure, verdict, markdown."""

from __future__ import annotations

from typing import Any

from heubr_gait.envelope.grid import Envelope, _robot_title
from heubr_gait.envelope.report import GAIT_STYLE, limits_sentence
from heubr_gait.envelope.space import FREE_PARAMETERS


def _fmt(x: float | None, unit: str, digits: int = 2) -> str:
    return "none feasible" if x is None else f"{x:.{digits}f} {unit}"


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{x:+.0f} %"


def plot_envelope(envelope: Envelope, ax: Any) -> Any:
    """Feasible points of every gait, D [m] against walking speed D / Tc [m/s], on ``ax`` (returned).

    Each gait's feasible points are markers and the upper edge of its region
    (the highest feasible speed at each D) a line; infeasible points are grey dots.
    """
    shift = {"A": -0.008, "B": 0.0, "C": 0.008}
    everything = [p for pts in envelope.points.values() for p in pts]
    bad = [p for p in everything if not any(q.feasible for q in everything if q.D == p.D and q.Tc == p.Tc)]
    if bad:
        ax.scatter([p.D for p in bad], [p.speed_mps for p in bad], s=8, c="0.8", label="no gait feasible")
    for g, pts in envelope.points.items():
        color, marker = GAIT_STYLE.get(g, ("k", "x"))
        ok = [p for p in pts if p.feasible]
        ax.scatter(
            [p.D + shift.get(g, 0) for p in ok],
            [p.speed_mps for p in ok],
            s=28,
            c=color,
            marker=marker,
            alpha=0.8,
            label=f"gait {g} feasible ({len(ok)})",
        )
        ds = sorted({p.D for p in ok})
        ax.plot(ds, [max(p.speed_mps for p in ok if p.D == d) for d in ds], color=color, lw=1.5)
    ax.set_xlabel("step length D [m]")
    ax.set_ylabel("walking speed D / Tc [m/s]")
    ax.set_title("Feasible step and speed under the same joint limits")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    return ax


def write_figure(envelope: Envelope, path: Any) -> Any:
    """Write the envelope figure (PNG, Agg, no display) and return the path."""
    from pathlib import Path

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from heubr_gait.io.files import write_figure

    fig = Figure(figsize=(7.5, 5.0), dpi=120)
    FigureCanvasAgg(fig)
    plot_envelope(envelope, fig.add_subplot(1, 1, 1))
    fig.tight_layout()
    return write_figure(fig, Path(path))


def verdict_text(envelope: Envelope) -> str:
    """The verdict paragraph: how much longer a step and how much faster a walk gait C allows than A and B."""
    v = envelope.verdict()
    if not v:
        return "The verdict needs gait C and at least one of A, B in the sweep."
    parts = []
    for other in ("A", "B"):
        key = f"C_vs_{other}"
        if key not in v:
            continue
        r = v[key]
        dc, do = r["max_D_at_Tc2_m"]["C"], r["max_D_at_Tc2_m"][other]
        sc, so = r["max_speed_mps"]["C"], r["max_speed_mps"][other]
        parts.append(
            f"against gait {other}: longest step at Tc = {envelope.reference_Tc:g} s {_fmt(dc, 'm')} (C) vs "
            f"{_fmt(do, 'm')} ({other}), "
            f"{_pct(r['step_gain_pct'])}; top speed {_fmt(sc, 'm/s')} (C) vs {_fmt(so, 'm/s')} ({other}), "
            f"{_pct(r['speed_gain_pct'])}"
        )
    grid = envelope.grid
    return (
        "Under the same limits (" + limits_sentence(envelope.limits) + "), on the grid D "
        f"{grid.D[0]:g}-{grid.D[-1]:g} m ({len(grid.D)} values), Tc {grid.Tc[0]:g}-{grid.Tc[-1]:g} s "
        f"({len(grid.Tc)} values), gait C (driven toe) does "
        + "; ".join(parts)
        + ". For comparison, the toe-joint literature reports about 80 % faster walking with toe joints on the "
        "humanoid H6 (Nishiwaki et al. 2002). The envelope is what the search found (a lower bound) at the "
        "grid's resolution, every feasible point confirmed at 1 ms."
    )


def envelope_markdown(envelope: Envelope, figure: str | None = "envelope.png", wall_s: float | None = None) -> str:
    """envelope.md: limits, summary, verdict, and the grid of verdicts per gait."""
    g = envelope.grid
    out = [f"# Step and speed envelope of gaits A, B and C: {_robot_title(envelope.robot)}\n"]
    out.append("## Verdict\n")
    out.append(verdict_text(envelope) + "\n")
    out.append("## Summary\n")
    out.append(
        f"| gait | feasible points | longest step at Tc = {envelope.reference_Tc:g} s | longest step "
        "| top speed (D, Tc) |"
    )
    out.append("|---|---|---|---|---|")
    for gait in g.gaits:
        best = envelope.max_speed(gait)
        top = f"{best.speed_mps:.3f} m/s ({best.D:g} m, {best.Tc:g} s)" if best else "none feasible"
        out.append(
            f"| {gait} | {len(envelope.feasible(gait))} / {len(envelope.points[gait])} | "
            f"{_fmt(envelope.max_D_at(gait), 'm')} | {_fmt(envelope.max_D(gait), 'm')} | {top} |"
        )
    out.append("")
    if figure:
        out.append(f"![envelope]({figure})\n")
    out.append("## Limits (the same for every gait)\n")
    out.append("| joint | lower [rad] | upper [rad] | velocity [rad/s] | effort [N m] |")
    out.append("|---|---|---|---|---|")
    for name, lim in envelope.limits.joints.items():
        out.append(f"| `{name}` | {lim.lower_rad:g} | {lim.upper_rad:g} | {lim.velocity_radps:g} | {lim.effort_nm:g} |")
    out.append(
        f"\nLeast ZMP margin {envelope.limits.min_zmp_margin_m * 1000:g} mm; friction coefficient "
        f"{envelope.limits.friction:g}; source: {envelope.limits.source}. A locked toe (gaits A and B) counts "
        "only its position: its torque is a structural reaction.\n"
    )
    s = envelope.settings
    out.append("## Search\n")
    out.append(
        "Free parameters: " + "; ".join(f"{k}: {', '.join(FREE_PARAMETERS[k])}" for k in g.gaits) + ". "
        f"Multi-start local search (gait defaults, the neighbouring D's best, {s.n_sobol} scrambled-Sobol "
        f"starts; {s.local_method} from the best {s.n_refine}, {s.maxfev} evaluations each) at dt = "
        f"{s.search_dt * 1000:g} ms with every limit tightened by {s.safety * 100:g} % and "
        f"{s.margin_safety_m * 1000:g} mm more ZMP margin; the best {s.n_confirm} candidates confirmed in turn "
        "by `run_case` at "
        f"{s.confirm_dt * 1000:g} ms against the limits as stated; then one repair pass re-searches every "
        "infeasible point that has a feasible grid neighbour, starting from the neighbours' parameters. "
        "Peak load: max over driving joints of |tau|/effort and |v|/velocity limit.\n"
    )
    if wall_s is not None:
        out.append(f"Wall time of this run: {wall_s:.0f} s.\n")
    out.append("## Every point\n")
    out.append("Cell: peak load of the chosen feasible cycle, or the binding limit of an infeasible point.\n")
    for gait in g.gaits:
        counts = ", ".join(f"{k} {n}" for k, n in envelope.binding_counts(gait).items()) or "none"
        out.append(f"### Gait {gait}\n\nBinding limits of the infeasible points: {counts}.\n")
        out.append("| D [m] \\ Tc [s] | " + " | ".join(f"{tc:g}" for tc in g.Tc) + " |")
        out.append("|---" * (len(g.Tc) + 1) + "|")
        by = {(p.D, p.Tc): p for p in envelope.points[gait]}
        for d in g.D:
            cells = []
            for tc in g.Tc:
                p = by[(d, tc)]
                cells.append(f"**{p.peak_load:.2f}**" if p.feasible else str(p.binding))
            out.append(f"| {d:g} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out) + "\n"
