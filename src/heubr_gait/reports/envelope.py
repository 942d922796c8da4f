"""envelope.json, envelope.md and envelope.png, the one writer of both kinds of run.

:func:`write_reports` writes a run's three files: the frontier's (:class:`FrontierEnvelope`: the verdict
in words, the frontier and sensitivity tables, three panels) or, for ``--D VALUES``, the given
points' (:class:`~heubr_gait.envelope.points.PointsEnvelope`: the verdict on the grid, the table of
every point, the feasible points against speed).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from heubr_gait.envelope.cost import cot_verdict
from heubr_gait.envelope.frontier import GaitFrontier
from heubr_gait.envelope.points import PointsEnvelope
from heubr_gait.envelope.space import FREE_PARAMETERS
from heubr_gait.envelope.sweep import FrontierEnvelope
from heubr_gait.gaits import PAPER_COMPARISON, ByLetter, in_words, toe_locked_letters
from heubr_gait.io.files import write_atomic
from heubr_gait.io.files import write_figure as write_png
from heubr_gait.io.jsonio import dumps_strict
from heubr_gait.limits import Limits
from heubr_gait.reports.envelope_cost import cost_markdown, cost_verdict_text, write_cost_figure
from heubr_gait.robots import robot

GAIT_STYLE: ByLetter[tuple[str, str]] = ByLetter(lambda g: (g.style.colour, g.style.marker))
"""Each gait's colour and marker (its :attr:`~heubr_gait.gaits.base.Gait.style`)."""
_OFFSET: ByLetter[float] = ByLetter(lambda g: g.style.offset)
LITERATURE = (
    "For comparison, the literature: the humanoid H6 walked about 80 % faster with toe joints "
    "(Nishiwaki et al. 2002); a 2026 active-toe biped study reports 17.5 % lower cost of transport at "
    "1.33 m/s (Kim et al., arXiv 2606.19699)."
)


def limits_sentence(limits: Limits) -> str:
    """The limits in one sentence (for the verdict)."""
    kinds: dict[str, str] = {}
    for name, lim in limits.joints.items():
        kind = name.split("_", 1)[1].replace("_joint", "")
        text = f"{kind} [{lim.lower_rad:g}, {lim.upper_rad:g}] rad, {lim.velocity_radps:g} rad/s, {lim.effort_nm:g} N m"
        kinds.setdefault(kind, text)
        if kinds[kind] != text:
            kinds[kind] = f"{name}: {text}"  # the two sides differ
    return (
        "; ".join(kinds.values())
        + f"; ZMP at least {limits.min_zmp_margin_m * 1000:g} mm inside the support; friction {limits.friction:g}"
    )


def limits_section(limits: Limits) -> list[str]:
    """envelope.md's "Limits" section: the joint table, the ZMP margin, friction and the source."""
    out = ["## Limits (the same for every gait)\n"]
    out.append("| joint | lower [rad] | upper [rad] | velocity [rad/s] | effort [N m] |")
    out.append("|---|---|---|---|---|")
    for name, lim in limits.joints.items():
        out.append(f"| `{name}` | {lim.lower_rad:g} | {lim.upper_rad:g} | {lim.velocity_radps:g} | {lim.effort_nm:g} |")
    out.append(
        f"\nLeast ZMP margin {limits.min_zmp_margin_m * 1000:g} mm; friction coefficient "
        f"{limits.friction:g}; source: {limits.source}. A locked toe (gaits {in_words(toe_locked_letters())}) counts "
        "only its position: its torque is a structural reaction.\n"
    )
    return out


def _m(x: float | None) -> str:
    return "none" if x is None else f"{x:.2f} m"


def _v(x: float | None) -> str:
    return "none" if x is None else f"{x:.3f} m/s"


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{x:+.0f} %"


def _robot_title(name: str) -> str:

    return robot(name).title


def sensitivity_movers(env: FrontierEnvelope, threshold_pct: float = 5.0) -> list[dict[str, Any]]:
    """The scaled limits that move a verdict figure by more than ``threshold_pct`` points, largest move first.

    A verdict figure: C vs A or B, step or speed; a limit that flips its sign counts too.
    """
    base = env.verdict()
    out = []
    for run in env.sensitivity:
        v = env.verdict(run.gaits)
        for key, b in base.items():
            for fig in ("step_gain_pct", "speed_gain_pct"):
                x0, x1 = b.get(fig), v.get(key, {}).get(fig)
                if x0 is None or x1 is None:
                    if x0 != x1:
                        out.append({"limit": run.limit, "scale": run.scale, "versus": key, "figure": fig,
                                    "base": x0, "scaled": x1, "move": float("inf")})  # fmt: skip
                    continue
                if abs(x1 - x0) > threshold_pct or (x0 > 0) != (x1 > 0):
                    out.append({"limit": run.limit, "scale": run.scale, "versus": key, "figure": fig,
                                "base": x0, "scaled": x1, "move": x1 - x0})  # fmt: skip
    return sorted(out, key=lambda r: -abs(r["move"]))


def verdict_text(env: FrontierEnvelope) -> str:
    """The verdict paragraph: step and top speed of C against A and B, the binding limits, what would change it."""
    v = env.verdict()
    if not v:
        return "The verdict needs gait C and at least one of A, B in the sweep."
    ref = env.reference_Tc
    parts = []
    s = PAPER_COMPARISON.subject
    for other in PAPER_COMPARISON.references:
        key = f"{s}_vs_{other}"
        if key not in v:
            continue
        r = v[key]
        at = r["max_speed_at"]

        def where(g: str, at: dict[str, Any] = at) -> str:
            return f" ({at[g]['D']:.2f} m in {at[g]['Tc']:g} s)" if at.get(g) else ""

        parts.append(
            f"against gait {other}: longest step at Tc = {ref:g} s {_m(r['max_D_at_Tc2_m'][s])} ({s}) vs "
            f"{_m(r['max_D_at_Tc2_m'][other])} ({other}), **{_pct(r['step_gain_pct'])}**; top speed "
            f"{_v(r['max_speed_mps'][s])}{where(s)} vs {_v(r['max_speed_mps'][other])}{where(other)}, "
            f"**{_pct(r['speed_gain_pct'])}**"
        )
    binds = []
    for g, f in env.gaits.items():
        e, top = f.at(ref), f.top_speed()
        binds.append(
            f"{g}: {e.binding if e else 'n/a'} at Tc = {ref:g} s, {top.binding if top else 'n/a'} at its top speed"
        )
    movers = sensitivity_movers(env)
    if env.sensitivity:
        if movers:
            seen: list[str] = []
            for m in movers:
                text = f"{m['limit']} x {m['scale']:g} ({m['versus'].replace('_', ' ')} {m['figure'].split('_')[0]} " \
                       f"{_pct(m['base'])} -> {_pct(m['scaled'])})"  # fmt: skip
                if text not in seen:
                    seen.append(text)
            change = "The assumed limits that move it by more than 5 points: " + "; ".join(seen[:6]) + "."
        else:
            change = "No assumed limit scaled by " + ", ".join(f"{s:g}" for s in env.plan.scales) + \
                     " moves any of these figures by more than 5 points."  # fmt: skip
    else:
        change = "No sensitivity run (--no-sensitivity)."
    return (
        "Under the same limits (" + limits_sentence(env.limits) + "), on the frontier (the longest feasible step "
        f"confirmed at 1 ms on the {env.bracket.resolution_m * 100:g} cm lattice at each of {len(env.plan.Tc)} "
        f"cycle times {env.plan.Tc[0]:g}-{env.plan.Tc[-1]:g} s and the archived ones, the top speed with Tc a "
        "decision variable), gait C (driven toe) does "
        + "; ".join(parts)
        + ". Binding limits: "
        + "; ".join(binds)
        + ". "
        + change
        + " "
        + LITERATURE
        + " "
        + _certainty(env)
        + _cost_sentence(env)
    )


def _cost_sentence(env: FrontierEnvelope) -> str:
    """The cost-of-transport verdict in words (with a leading space), or "" without a cost frontier."""
    return " " + cost_verdict_text(env.cost, cot_verdict(env.cost)) if env.cost else ""


def _by(u: dict[str, Any]) -> str:
    """An uncertain entry's spread in cm, and its seeds that confirmed nothing."""
    text = f"{u['spread_m'] * 100:.0f} cm"
    n = u.get("missed_seeds", 0)
    return text + (f", {n} seed{'s' if n > 1 else ''} confirmed no step" if n else "")


def _certainty(env: FrontierEnvelope) -> str:
    """How sure the frontier is: the confirmed points, the steps beyond, the restarts' spread."""
    res = env.bracket.resolution_m
    unsure = {g: f.uncertain(res) for g, f in env.gaits.items()}
    text = (f"Every frontier point is confirmed at 1 ms and the step {res * 100:g} cm longer was searched and not "
            "found feasible.")  # fmt: skip
    if any(unsure.values()):
        text += (
            " How sure each step is: the first searches of an entry with other seeds confirmed shorter steps than "
            "the frontier's (the best of every search) by more than the resolution at "
            + "; ".join(
                f"{g} at Tc " + ", ".join(f"{u['Tc']:g} s ({_by(u)})" for u in us) for g, us in unsure.items() if us
            )
            + "."
        )
    elif env.bracket.restarts:
        text += f" The {env.bracket.restarts} restarts with other seeds agree to {res * 100:g} cm at every entry."
    else:
        text += " No restarts in this run (--quick): how sure each entry is was not measured."
    return text


def plot_frontier(env: FrontierEnvelope, axes: Any) -> Any:
    """Three panels on ``axes`` (returned): the frontier D(Tc), the speed D/Tc, the speed gain's sensitivity.

    The sensitivity: that of C's speed gain over A and B to each scaled limit.
    """
    ax_d, ax_v, ax_s = axes
    for g, f in env.gaits.items():
        color, marker = GAIT_STYLE.get(g, ("k", "x"))
        ok = [e for e in f.entries if e.max_D_m is not None]
        ax_d.plot([e.Tc for e in ok], [e.max_D_m for e in ok], color=color, marker=marker, label=f"gait {g}")
        ax_v.plot([e.Tc for e in ok], [e.speed_mps for e in ok], color=color, marker=marker, label=f"gait {g}")
        bound = [e for e in ok if e.at_search_bound]
        if bound:
            ax_d.scatter([e.Tc for e in bound], [e.max_D_m for e in bound], s=90, facecolors="none", edgecolors="k")
    ax_d.set_xlabel("cycle time Tc [s]")
    ax_d.set_ylabel("longest feasible step D [m]")
    ax_d.set_title("Frontier (1 cm)")
    ax_v.set_xlabel("cycle time Tc [s]")
    ax_v.set_ylabel("speed D / Tc [m/s]")
    ax_v.set_title("Speed along the frontier")
    for ax in (ax_d, ax_v):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    base = env.verdict()
    labels, rows = [], []
    # each comparison in the reference gait's colour
    s = PAPER_COMPARISON.subject
    versus = [(f"{s}_vs_{r}", GAIT_STYLE[r][0]) for r in PAPER_COMPARISON.references]
    for run in env.sensitivity:
        v = env.verdict(run.gaits)
        labels.append(f"{run.limit} x{run.scale:g}")
        rows.append([v.get(k, {}).get("speed_gain_pct") for k, _ in versus])
    if rows:
        y = np.arange(len(rows))
        for j, (key, color) in enumerate(versus):
            vals = [np.nan if r[j] is None else r[j] for r in rows]
            ax_s.barh(y + 0.2 * (1 - 2 * j), vals, height=0.4, color=color, label=key.replace("_", " "))
            b = base.get(key, {}).get("speed_gain_pct")
            if b is not None:
                ax_s.axvline(b, color=color, ls="--", lw=1)
        ax_s.set_yticks(y)
        ax_s.set_yticklabels(labels, fontsize=6)
        ax_s.legend(fontsize=8)
    ax_s.set_xlabel("C's top-speed gain [%] (dashed: base limits)")
    ax_s.set_title("Sensitivity to the assumed limits")
    ax_s.grid(True, alpha=0.3)
    return axes


def write_figure(env: FrontierEnvelope, path: Any) -> Any:
    """Write the frontier figure (PNG, Agg, no display) and return the path."""
    # at call time: matplotlib.backends.backend_agg is loaded only where write_figure runs
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    # at call time: matplotlib.figure is loaded only where write_figure runs
    from matplotlib.figure import Figure


    n = max(1, len(env.sensitivity))
    fig = Figure(figsize=(15, max(4.8, 0.18 * n + 1.5)), dpi=110)
    FigureCanvasAgg(fig)
    plot_frontier(env, fig.subplots(1, 3))
    fig.tight_layout()
    return write_png(fig, Path(path))


def envelope_markdown(env: FrontierEnvelope, figure: str | None = "envelope.png", wall_s: float | None = None) -> str:
    """envelope.md: verdict, frontier tables, sensitivity table, limits and search."""
    ref = env.reference_Tc
    out = [f"# Step and speed frontier of gaits A, B and C: {_robot_title(env.robot)}\n"]
    out.append("## Verdict\n")
    out.append(verdict_text(env) + "\n")
    out.append("## Summary\n")
    out.append(f"| gait | longest step at Tc = {ref:g} s | longest step (any Tc) | top speed (D, Tc) | binding there |")
    out.append("|---|---|---|---|---|")
    for g, f in env.gaits.items():
        top = f.top_speed()
        t = f"{top.speed_mps:.3f} m/s ({top.max_D_m:.2f} m, {top.Tc:g} s)" if top else "none feasible"
        out.append(f"| {g} | {_m(f.max_D_at(ref))} | {_m(f.max_D())} | {t} | {top.binding if top else 'n/a'} |")
    out.append("")
    out += _search_checks(env)
    if figure:
        out.append(f"![frontier]({figure})\n")
    out += _frontier_tables(env)
    out += _sensitivity_table(env)
    out += _cost_section(env)
    out += limits_section(env.limits)
    out += _search_paragraph(env)
    if wall_s is not None:
        out.append(f"Wall time of this run: {wall_s:.0f} s.\n")
    return "\n".join(out) + "\n"


def _cost_section(env: FrontierEnvelope) -> list[str]:
    """envelope.md's cost-of-transport section (:func:`~heubr_gait.reports.envelope_cost.cost_markdown`)."""
    if env.plan.cost is None:
        return ["## Cost of transport\n", "Not searched in this run (--no-cot).\n"]
    missing = [g for g in env.gaits if g not in env.cost]
    out = [cost_markdown(env.cost, figure="cot.png")] if env.cost else ["## Cost of transport\n"]
    if missing:
        out.append(f"No cost-of-transport frontier for {', '.join(missing)}: no feasible frontier entry.\n")
    return out


def _search_checks(env: FrontierEnvelope) -> list[str]:
    """The monotonicity count, the uncertain entries and the gaps of envelope.md's summary."""
    out: list[str] = []
    fails = env.monotonicity_failures()
    n_fail = sum(len(x) for x in fails.values())
    out.append(
        f"Monotonicity (a feasible D with an infeasible shorter D at the same Tc, a search failure): {n_fail} "
        + ("failures." if n_fail != 1 else "failure.")
        + "".join(
            f" {g}: " + ", ".join(f"Tc {x['Tc']:g} s D {x['infeasible_D_m']:g} m" for x in v) + "."
            for g, v in fails.items()
            if v
        )  # fmt: skip
        + "\n"
    )
    res = env.bracket.resolution_m
    for g, f in env.gaits.items():
        unsure = f.uncertain(res)
        if unsure:
            out.append(
                f"Uncertain entries of {g} (a seed's first search confirmed a step more than {res * 100:g} cm "
                "shorter than the frontier's, or none): "
                + "; ".join(f"Tc {u['Tc']:g} s by {_by(u)}" for u in unsure)
                + ".\n"
            )
        for gap in f.gaps():
            out.append(f"Gap of {g} at Tc {gap['Tc']:g} s: {gap['gap']}.\n")
    return out


def _frontier_tables(env: FrontierEnvelope) -> list[str]:
    """envelope.md's "Frontier" section: per gait and cycle time the step, speed, binding limit and seeds' steps."""
    out: list[str] = []
    out.append("## Frontier\n")
    out.append("Per cycle time: the longest step confirmed at 1 ms [m], the speed [m/s], the limit that stops a step "
               "1 cm longer (the binding of the search there), the steps each seed's first search confirmed (the "
               "main seed first) and the searches of the entry (first pass, continuation sweeps, gap rule, top "
               "speed) with the step after each; \\* a cycle time of the top-speed search, (a) an archived "
               "point's.\n")  # fmt: skip
    for g, f in env.gaits.items():
        out.append(f"### Gait {g}\n")
        out.append("| Tc [s] | max D [m] | speed [m/s] | binding | peak load | seeds' steps [m] | searches | "
                   "evaluations |")  # fmt: skip
        out.append("|---|---|---|---|---|---|---|---|")
        for e in f.entries:
            pl = e.point.peak_load if e.point is not None else None
            mark = "\\*" if e.refined else (" (a)" if e.origin == "archive" else "")
            seeds = " / ".join("none" if d is None else f"{d:.2f}" for d in e.restarts.get("max_D_m", [])) or "-"
            steps = ", ".join(f"{h['stage']} {_m(h['max_D_m']).replace(' m', '')}" for h in e.history) or "-"
            out.append(
                f"| {e.Tc:g}{mark} | {_m(e.max_D_m).replace(' m', '')} | "
                f"{'none' if e.speed_mps is None else f'{e.speed_mps:.3f}'} | {e.binding} | "
                f"{'n/a' if pl is None else f'{pl:.2f}'} | {seeds} | {steps} | {e.evaluations} |"
            )
        out.append("")
    return out


def _sensitivity_table(env: FrontierEnvelope) -> list[str]:
    """envelope.md's sensitivity section (empty without a sensitivity)."""
    out: list[str] = []
    ref = env.reference_Tc
    if env.sensitivity:
        out.append("## Sensitivity to the assumed limits\n")
        out.append(
            "Each assumed limit scaled (both joints of a kind; a range about its middle), the frontier re-run at "
            + "; ".join(f"{g}: " + ", ".join(f"{t:g}" for t in ts) + " s" for g, ts in env.sensitivity_tc.items())
            + " (the reference cycle time and the top speed's neighbourhood). Step: longest step at "
            f"Tc = {ref:g} s; speed: the top speed over those cycle times; gains of C in %.\n"
        )
        gs = list(env.gaits)
        out.append(
            "| limit | scale | "
            + " | ".join(f"step {g} [m]" for g in gs)
            + " | "
            + " | ".join(f"speed {g} [m/s]" for g in gs)
            + " | C vs A step | C vs A speed | C vs B step | C vs B speed | re-searched |"
        )
        out.append("|---" * (2 + 2 * len(gs) + 5) + "|")
        base = env.verdict()

        def row(name: str, scale: str, gaits: dict[str, Any], v: dict[str, Any], n: str) -> str:
            cells = [_m(gaits[g].max_D_at(ref)).replace(" m", "") for g in gs]
            for g in gs:
                t = gaits[g].top_speed()
                cells.append("none" if t is None else f"{t.speed_mps:.3f}")
            for key in ("C_vs_A", "C_vs_B"):
                for fig in ("step_gain_pct", "speed_gain_pct"):
                    cells.append(_pct(v.get(key, {}).get(fig)))
            return f"| {name} | {scale} | " + " | ".join(cells) + f" | {n} |"

        base_gaits = {g: _restricted(env.gaits[g], env.sensitivity_tc.get(g, [])) for g in gs}
        out.append(row("(as assumed)", "1", base_gaits, env.verdict(base_gaits), "-"))
        _ = base
        for run in env.sensitivity:
            n = sum(1 for f in run.gaits.values() for e in f.entries if not e.reused)
            out.append(row(run.limit, f"{run.scale:g}", run.gaits, env.verdict(run.gaits), str(n)))
        out.append("")
    return out


def _search_paragraph(env: FrontierEnvelope) -> list[str]:
    """envelope.md's "Search" section: what was searched, how hard."""
    out: list[str] = []
    s, b = env.settings, env.bracket
    o = b.optimum
    out.append("## Search\n")
    out.append(
        "Free parameters: " + "; ".join(f"{k}: {', '.join(FREE_PARAMETERS[k])}" for k in env.gaits) + ". "
        f"Per Tc, D (in {b.D_range_m[0]:g}-{b.D_range_m[1]:g} m) maximised as a decision variable with them: "
        f"differential evolution (scipy, vectorized; population {o.population}, {o.generations} generations) on "
        f"D minus {o.penalty_m:g} m per unit of summed violation, then SLSQP from the best {o.polish} holding "
        f"candidates, then fixed-D slices {', '.join(f'{x * 100:g}' for x in b.ladder_m)} cm above the best "
        f"({b.ladder_rounds} rounds at most), at dt = {s.search_dt * 1000:g} ms with every limit tightened by "
        f"{s.safety * 100:g} % and {s.margin_safety_m * 1000:g} mm more ZMP margin; the longest holding "
        f"candidates rounded down to {b.resolution_m * 100:g} cm and confirmed by `run_case` at "
        f"{s.confirm_dt * 1000:g} ms against the limits as stated; the step {b.resolution_m * 100:g} cm longer "
        f"searched by `search_feasible` (the entry climbs while it holds). {b.restarts} restarts with other "
        f"seeds per entry, up to {b.sweeps} continuation sweeps along Tc, the {100 * b.gap_ratio:g} % gap rule, "
        f"the top speed {'with Tc a decision variable' if b.top_speed else 'not searched'}; the archived points "
        "as warm starts and confirmed candidates. Before the force split every candidate is screened on the "
        "limits that need none (positions, velocities, the ZMP margin).\n"
    )
    return out


def _restricted(f: Any, tcs: list[float]) -> Any:

    return GaitFrontier(f.gait, tuple(e for e in f.entries if any(abs(e.Tc - t) < 1e-9 for t in tcs)))


def write_reports(env: FrontierEnvelope | PointsEnvelope, stage: Path, extra: dict[str, Any], wall_s: float) -> None:
    """Write ``envelope.png``, ``cot.png`` (with a cost frontier), ``envelope.md``, ``envelope.json`` into ``stage``.

    The JSON last.

    ``extra``: what the run adds to the JSON (``"model"``, ``"run"``); ``wall_s``: the run's wall time [s].
    """
    if isinstance(env, PointsEnvelope):
        write_points_figure(env, stage / "envelope.png")
        text = points_markdown(env, "envelope.png", wall_s)
    else:
        write_figure(env, stage / "envelope.png")
        if env.cost:
            write_cost_figure(env.cost, stage / "cot.png")
        text = envelope_markdown(env, "envelope.png", wall_s)
    write_atomic(stage / "envelope.md", text)
    write_atomic(stage / "envelope.json", dumps_strict({**env.to_dict(), **extra}, indent=1) + "\n")


# ---------------------------------------------------------------- given points (--D VALUES)
def _fmt(x: float | None, unit: str, digits: int = 2) -> str:
    return "none feasible" if x is None else f"{x:.{digits}f} {unit}"


def plot_points(env: PointsEnvelope, ax: Any) -> Any:
    """Feasible points of every gait, D [m] against walking speed D / Tc [m/s], on ``ax`` (returned).

    Each gait's feasible points are markers and the upper edge of its region (the highest feasible
    speed at each D) a line; points no gait makes feasible are grey dots.
    """
    everything = [p for pts in env.points.values() for p in pts]
    bad = [p for p in everything if not any(q.feasible for q in everything if q.D == p.D and q.Tc == p.Tc)]
    if bad:
        ax.scatter([p.D for p in bad], [p.speed_mps for p in bad], s=8, c="0.8", label="no gait feasible")
    for g, pts in env.points.items():
        color, marker = GAIT_STYLE.get(g, ("k", "x"))
        ok = [p for p in pts if p.feasible]
        ax.scatter([p.D + _OFFSET.get(g, 0) for p in ok], [p.speed_mps for p in ok], s=28, c=color, marker=marker,
                   alpha=0.8, label=f"gait {g} feasible ({len(ok)})")  # fmt: skip
        ds = sorted({p.D for p in ok})
        ax.plot(ds, [max(p.speed_mps for p in ok if p.D == d) for d in ds], color=color, lw=1.5)
    ax.set_xlabel("step length D [m]")
    ax.set_ylabel("walking speed D / Tc [m/s]")
    ax.set_title("Feasible step and speed under the same joint limits")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    return ax


def write_points_figure(env: PointsEnvelope, path: Any) -> Any:
    """Write the given points' figure (PNG, Agg, no display) and return the path."""
    # at call time: matplotlib.backends.backend_agg is loaded only where write_points_figure runs
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    # at call time: matplotlib.figure is loaded only where write_points_figure runs
    from matplotlib.figure import Figure


    fig = Figure(figsize=(7.5, 5.0), dpi=120)
    FigureCanvasAgg(fig)
    plot_points(env, fig.add_subplot(1, 1, 1))
    fig.tight_layout()
    return write_png(fig, Path(path))


def points_verdict_text(env: PointsEnvelope) -> str:
    """The verdict on the given points: how much longer a step and faster a walk gait C allows than A and B."""
    v = env.verdict()
    if not v:
        return "The verdict needs gait C and at least one of A, B."
    parts = []
    s = PAPER_COMPARISON.subject
    for other in PAPER_COMPARISON.references:
        r = v.get(f"{s}_vs_{other}")
        if r is None:
            continue
        dc, do = r["max_D_at_Tc2_m"][s], r["max_D_at_Tc2_m"][other]
        sc, so = r["max_speed_mps"][s], r["max_speed_mps"][other]
        parts.append(
            f"against gait {other}: longest step at Tc = {env.reference_Tc:g} s {_fmt(dc, 'm')} ({s}) vs "
            f"{_fmt(do, 'm')} ({other}), {_pct(r['step_gain_pct'])}; top speed {_fmt(sc, 'm/s')} ({s}) vs "
            f"{_fmt(so, 'm/s')} ({other}), {_pct(r['speed_gain_pct'])}"
        )
    grid = env.grid
    return (
        "Under the same limits (" + limits_sentence(env.limits) + "), at the given points D "
        f"{grid.D[0]:g}-{grid.D[-1]:g} m ({len(grid.D)} values), Tc {grid.Tc[0]:g}-{grid.Tc[-1]:g} s "
        f"({len(grid.Tc)} values), gait C (driven toe) does " + "; ".join(parts) + ". " + LITERATURE + " What the "
        "search found is a lower bound at these points (the frontier, without `--D`, finds the longest step to "
        "1 cm), every feasible point confirmed at 1 ms."
    )


def points_markdown(env: PointsEnvelope, figure: str | None = "envelope.png", wall_s: float | None = None) -> str:
    """envelope.md of given points: verdict, summary, limits, search and every point's verdict per gait."""
    g = env.grid
    out = [f"# Step and speed envelope of gaits A, B and C at given points: {_robot_title(env.robot)}\n"]
    out += ["## Verdict\n", points_verdict_text(env) + "\n", "## Summary\n"]
    out.append(f"| gait | feasible points | longest step at Tc = {env.reference_Tc:g} s | longest step "
               "| top speed (D, Tc) |")  # fmt: skip
    out.append("|---|---|---|---|---|")
    for gait in g.gaits:
        best = env.max_speed(gait)
        top = f"{best.speed_mps:.3f} m/s ({best.D:g} m, {best.Tc:g} s)" if best else "none feasible"
        out.append(f"| {gait} | {len(env.feasible(gait))} / {len(env.points[gait])} | "
                   f"{_fmt(env.max_D_at(gait), 'm')} | {_fmt(env.max_D(gait), 'm')} | {top} |")  # fmt: skip
    out.append("")
    if figure:
        out.append(f"![envelope]({figure})\n")
    out += limits_section(env.limits)
    s = env.settings
    out.append("## Search\n")
    out.append(
        "Free parameters: " + "; ".join(f"{k}: {', '.join(FREE_PARAMETERS[k])}" for k in g.gaits) + ". "
        "Per (gait, Tc) each D in turn, by the frontier's point search: warm starts (the nearest feasible D's "
        f"parameters), then differential evolution (population {s.population}, at most {s.generations} "
        f"generations, twice as many until the row has a feasible D) at dt = {s.search_dt * 1000:g} ms with "
        f"every limit tightened by {s.safety * 100:g} % and {s.margin_safety_m * 1000:g} mm more ZMP margin; up "
        f"to {s.n_confirm} candidates confirmed by `run_case` at {s.confirm_dt * 1000:g} ms against the limits "
        "as stated. Peak load: max over driving joints of |tau|/effort and |v|/velocity limit.\n"
    )
    if wall_s is not None:
        out.append(f"Wall time of this run: {wall_s:.0f} s.\n")
    out.append("## Every point\n")
    out.append("Cell: peak load of the chosen feasible cycle, or the binding limit of an infeasible point.\n")
    for gait in g.gaits:
        out += _points_table(env, gait)
    return "\n".join(out) + "\n"


def _points_table(env: PointsEnvelope, gait: str) -> list[str]:
    g = env.grid
    counts = ", ".join(f"{k} {n}" for k, n in env.binding_counts(gait).items()) or "none"
    out = [f"### Gait {gait}\n\nBinding limits of the infeasible points: {counts}.\n"]
    out.append("| D [m] \\ Tc [s] | " + " | ".join(f"{tc:g}" for tc in g.Tc) + " |")
    out.append("|---" * (len(g.Tc) + 1) + "|")
    by = {(p.D, p.Tc): p for p in env.points[gait]}
    for d in g.D:
        cells = [
            f"**{by[(d, tc)].peak_load:.2f}**" if by[(d, tc)].feasible else str(by[(d, tc)].binding) for tc in g.Tc
        ]
        out.append(f"| {d:g} | " + " | ".join(cells) + " |")
    out.append("")
    return out
