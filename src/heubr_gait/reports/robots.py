"""The writers of ``compare_robots``: ``robots.md`` (the tables), ``robots.png`` (the figure), ``robots.json``.

They read the dict of :func:`heubr_gait.studies.robot_comparison.compare_robots`. A robot part that failed is
one line of the table naming what failed and why.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from heubr_gait.gaits import PAPER_COMPARISON
from heubr_gait.gaits import gait as gait_named
from heubr_gait.io.files import write_atomic, write_figure
from heubr_gait.io.jsonio import dumps_strict

_VS = f"{PAPER_COMPARISON.subject}_vs"
"""robots.json's key of the paper's comparison (C against A and B)."""
METRICS: tuple[tuple[str, str], ...] = (
    ("knee_torque_pct", "peak knee torque\n(paper case, N m)"),
    ("ankle_angle_pct", "peak ankle angle\n(paper case, rad)"),
    ("least_cot_pct", "least cost of\ntransport (speeds)"),
    ("cot_at_common_speed_pct", "cost of transport\n(common speed)"),
    ("longest_step_pct", "longest step\n(frontier, m)"),
    ("top_speed_pct", "top speed\n(frontier, m/s)"),
)
"""The figure's and the %-table's metrics: robots.json's ``C_vs`` keys and their labels."""


def _num(x: float | None, spec: str, unit: str = "") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:{spec}}{unit}"


def failure_line(r: dict[str, Any], parts: tuple[str, ...] = ("cases", "frontier", "cot")) -> str | None:
    """The robot's failed parts among ``parts`` in one line, grouped by error (None: none failed).

    E.g. ``"cases, frontier A B C, cot A B C failed: InvalidParameter: ..."``.
    """
    by_error: dict[str, dict[str, list[str]]] = {}
    for f in r.get("failures", []):
        if f["part"] in parts:
            by_error.setdefault(f["error"], {}).setdefault(f["part"], []).append(f["gait"] or "")
    if not by_error:
        return None
    groups = []
    for error, failed in by_error.items():
        what = ", ".join(" ".join([part, *gaits]).strip() for part, gaits in failed.items())
        groups.append(f"{what} failed: {error}")
    return "; ".join(groups).replace("|", "/")


def _case_of(r: dict[str, Any], gait: str) -> dict[str, Any] | None:
    role = gait_named(gait).default_preset
    return next((c for c in r["cases"] if c["role"] == role), None)


def toe_table(data: dict[str, Any]) -> list[str]:
    """Per robot and gait: the paper case's knee torque and ankle angle, the CoT, the frontier's step and speed."""
    out = [
        "| robot | k | gait | case | peak knee torque [N m] | peak ankle angle [rad] | least CoT (at v [m/s]) | "
        "CoT at the common speed | longest step [m] | top speed [m/s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data["robots"]:
        env, cot = r["envelope"]["gaits"], r["cot"]["gaits"]
        head = f"| {r['title']} | {r['scale_k']:.3f} |"
        line = failure_line(r)
        if line is not None:
            out.append(f"{head} **{line}** | | | | | | | |")
        for g in data["settings"]["envelope_gaits"]:
            c, e, t = _case_of(r, g), env.get(g, {}), cot.get(g, {})
            if c is None and not e and not t:
                continue  # every part of this gait failed: the line above says why
            if t.get("least_cot") is not None:
                least = f"{t['least_cot']:.3f} ({t['least_cot_speed_mps']:.3f})"
            else:
                least = f"none ({t['cot_end']['binding']})" if t.get("cot_end") else "-"
            step = _num(e.get("max_D_m"), ".2f")
            if e and e.get("max_D_m") is None:
                step = f"none ({e['binding']})"
            out.append(
                f"{head} {g} | {c['name'] if c else '-'} | {_num(c['peak_knee_torque_nm'] if c else None, '.1f')} | "
                f"{_num(c['peak_ankle_angle_rad'] if c else None, '.3f')} | {least} | "
                f"{_num(t.get('cot_at_common_speed'), '.3f')} ({r['cot']['common_speed_mps']:.3f}) | "
                f"{step} | {_num(e.get('max_speed_mps'), '.3f')} |"
            )
    return out


def pct_table(data: dict[str, Any]) -> list[str]:
    """C against A and B in % per robot (``100 (C / X - 1)``; negative: C lower)."""
    out = [
        "| robot | C vs | knee torque | ankle angle | least CoT | CoT at the common speed | longest step | top speed |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in data["robots"]:
        line = failure_line(r)
        if line is not None and all(x is None for v in r[_VS].values() for x in v.values()):
            out.append(f"| {r['title']} | **{line}** | | | | | | |")
            continue
        for other, v in r[_VS].items():
            cells = " | ".join(_num(v[key], "+.0f", " %") for key, _ in METRICS)
            out.append(f"| {r['title']} | {other} | {cells} |")
    return out


def cases_table(data: dict[str, Any]) -> list[str]:
    """Every paper case of every robot (compare-gaits' numbers)."""
    out = [
        "| robot | case | D [m] | Tc [s] | stable | least ZMP margin [mm] | peak knee torque [N m] | "
        "peak ankle angle [rad] | cost of transport |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in data["robots"]:
        line = failure_line(r, ("cases",))
        if line is not None:
            out.append(f"| {r['title']} | **{line}** | | | | | | | |")
        for c in r["cases"]:
            out.append(
                f"| {r['title']} | {c['name']} | {c['D_m']:.3f} | {c['Tc_s']:.3f} | "
                f"{'yes' if c['stable'] else '**no**'} | {c['min_zmp_margin_m'] * 1000:.1f} | "
                f"{c['peak_knee_torque_nm']:.1f} | {c['peak_ankle_angle_rad']:.3f} | {c['cost_of_transport']:.3f} |"
            )
    return out


def envelope_table(data: dict[str, Any]) -> list[str]:
    """Per robot and gait: the frontier's longest step, at the reference Tc, top speed, binding limit."""
    out = [
        "| robot | gait | longest step [m] | at the reference Tc [m] | top speed [m/s] (D, Tc) | binding at the "
        "top speed | least CoT's end (speed, binding) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in data["robots"]:
        env = r["envelope"]
        line = failure_line(r, ("frontier", "cot"))
        if line is not None:
            out.append(f"| {r['title']} | **{line}** | | | | | |")
        for g, e in env["gaits"].items():
            top = (
                f"{e['max_speed_mps']:.3f} ({e['max_speed_point']['D']:g} m, {e['max_speed_point']['Tc']:g} s)"
                if e["max_speed_mps"] is not None
                else "none feasible"
            )
            end = r["cot"]["gaits"].get(g, {}).get("cot_end")
            end_text = "every speed has a point" if end is None else f"{end['speed_mps']:g} m/s, {end['binding']}"
            out.append(
                f"| {r['title']} | {g} | {_num(e['max_D_m'], '.3f')} | {_num(e['max_D_at_reference_Tc_m'], '.3f')} "
                f"(Tc {env['reference_Tc_s']:g} s) | {top} | {e['binding'] or 'none'} | {end_text} |"
            )
    return out


def robots_markdown(data: dict[str, Any], figure: str | None = "robots.png") -> str:
    """``robots.md``: what the toe buys (per gait, then C against A and B), the cases, the frontiers, the run."""
    s = data["settings"]
    out = ["# What a driven toe buys each robot, under its own limits\n"]
    out.append(
        "Per robot (k: its leg over HEUBR_1's; lengths scale by k, times by sqrt(k)): the paper's cases "
        "(`compare_gaits --robot NAME`'s numbers; the gait's D_0.5 case), the cost-of-transport frontier at "
        f"HEUBR_1's speeds {', '.join(f'{v:g}' for v in s['cot_speeds_heubr1_mps'])} m/s times sqrt(k) (the same "
        f"Froude numbers; the common speed: {s['cot_common_speed_heubr1_mps']:g} m/s times sqrt(k), the paper "
        "cases' D / Tc), and the step and speed frontier at HEUBR_1's cycle times "
        f"{', '.join(f'{t:g}' for t in s['envelope_Tc_heubr1_s'])} s times sqrt(k), under the robot's URDF "
        "limits (the toe's assumed). Cost of transport: absolute joint work / (m g D); every frontier point "
        f"confirmed at 1 ms. Settings: {'--quick' if s.get('quick') else 'default'}.\n"
    )
    out += ["## What the toe buys\n", *toe_table(data), ""]
    out += ["C against A and B [%] (100 (C / X - 1); negative: C lower):\n", *pct_table(data), ""]
    if figure:
        out.append(f"![robots]({figure})\n")
    out += ["## The paper's cases per robot\n", *cases_table(data), ""]
    out += ["## The frontiers\n", *envelope_table(data), ""]
    for r in data["robots"]:
        env = r["envelope"]
        lo, hi = env["bracket"]["D_range_m"]
        out.append(
            f"- {r['title']}: frontier Tc {', '.join(f'{t:g}' for t in env['frontier_Tc'])} s, D {lo:g}-{hi:g} m "
            f"to {env['bracket']['resolution_m']:g} m, H {env['H_range_m'][0]:g}-{env['H_range_m'][1]:g} m; "
            f"CoT speeds {', '.join(f'{v:g}' for v in r['cot']['speeds_mps'])} m/s; limits from "
            f"`{r['model']['urdf']}`."
        )
    run = data.get("run", {})
    if "wall_s" in run:
        out.append(
            f"\nThis run: {run['wall_s']:.0f} s wall, {run['cpu_s']:.0f} s CPU on {run['jobs']} processes (the "
            f"units: {', '.join(f'{k} {v:.0f} s' for k, v in run.get('cpu_by_part_s', {}).items())}); "
            f"{run['failures']} failed parts.\n"
        )
    return "\n".join(out) + "\n"


def plot_robots(data: dict[str, Any], fig: Any) -> Any:
    """Two panels, C against A and C against B: grouped bars per robot of each metric in %."""
    robots = data["robots"]
    x = np.arange(len(robots))
    width = 0.8 / len(METRICS)
    colors = ("tab:red", "tab:purple", "tab:green", "tab:olive", "tab:blue", "tab:cyan")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, other in zip(axes, PAPER_COMPARISON.references, strict=True):
        for i, ((key, label), color) in enumerate(zip(METRICS, colors, strict=True)):
            values = [r[_VS][other][key] for r in robots]
            xs = x + (i - (len(METRICS) - 1) / 2) * width
            ax.bar(xs, [np.nan if v is None else v for v in values], width, color=color, label=label)
            for xi, v in zip(xs, values, strict=True):
                if v is None:
                    ax.text(xi, 0.0, "n/a", rotation=90, ha="center", va="bottom", fontsize=6, color="0.4")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_ylabel(f"C vs {other} [%]")
        ax.set_title(f"gait C (driven toe) against gait {other}: 100 (C / {other} - 1); below 0: C lower", fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    axes[1].set_xticks(x, [r["title"] for r in robots], fontsize=8)
    axes[0].legend(fontsize=6.5, ncol=3, loc="best")
    mode = "--quick" if data["settings"].get("quick") else "default"
    fig.suptitle(f"What the driven toe buys each robot under its own limits ({mode} settings)", fontsize=10)
    return fig


def write_robots_figure(data: dict[str, Any], path: Path) -> Path:
    """Write the figure (PNG, Agg, atomically) and return the path."""
    # at call time: matplotlib.backends.backend_agg is loaded only where write_robots_figure runs
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    # at call time: matplotlib.figure is loaded only where write_robots_figure runs
    from matplotlib.figure import Figure


    fig = Figure(figsize=(12.0, 7.5), dpi=110)
    FigureCanvasAgg(fig)
    plot_robots(data, fig)
    fig.tight_layout()
    return write_figure(fig, Path(path))


def write_robots_reports(data: dict[str, Any], stage: Path) -> None:
    """Write ``robots.png``, ``robots.md`` and ``robots.json`` (``data``, with its ``"run"``) into ``stage``.

    The JSON is written last.
    """
    write_robots_figure(data, stage / "robots.png")
    write_atomic(stage / "robots.md", robots_markdown(data, "robots.png"))
    write_atomic(stage / "robots.json", dumps_strict(data, indent=1) + "\n")
