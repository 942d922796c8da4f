"""What an actively driven toe buys each robot of the family, under its own limits (``scripts/compare_robots.py``).

For every robot (:func:`heubr_gait.robots.robot_names`: HEUBR_1, Talos, G1):

- the paper's four cases for it, compare-gaits' (:func:`heubr_gait.analysis.robot_sets.robot_paper_cases`:
  searched for the robot when it has a committed set, else scaled to it; HEUBR_1's are the paper's) through
  the comparison's code path (:func:`heubr_gait.analysis.comparison.run_case` and
  :func:`heubr_gait.io.outputs.case_record`), so every number is the one ``compare_gaits --robot NAME`` reports:
  peak knee torque [N m] and peak ankle angle [rad] over both legs, the cost of transport (``energy``),
  stability and the least ZMP margin [m];
- the ``--quick`` frontier (:func:`heubr_gait.envelope.run_frontier`, no sensitivity) under its URDF's limits,
  its cycle times, H range and bracket scaled by its leg (:func:`heubr_gait.envelope.search_box`): longest
  step [m] and top speed [m/s] per gait, and the limit that stops a longer step at the top speed.

:func:`compare_robots` returns the JSON-ready summary; :func:`write_robots_reports` writes robots.json,
robots.md and robots.png.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from heubr_gait.analysis.limits import DEFAULT_FRICTION, limits_from_urdf
from heubr_gait.dynamics.distributions import DEFAULT_FORCE_DISTRIBUTION
from heubr_gait.envelope import QUICK_BRACKET, QUICK_FRONTIER_TC, QUICK_SETTINGS

GAITS: tuple[str, ...] = ("A", "B", "C")
CASE_DT_S = 1e-3
"""Sampling step of the scaled paper cases [s] (``compare_gaits``' default)."""


@dataclass(frozen=True)
class ComparisonSettings:
    """What :func:`compare_robots` runs (every field is in ``robots.json``).

    Attributes:
        robots: robot names, in order.
        dt: sampling step of the scaled paper cases [s].
        friction: Coulomb coefficient of the force split.
        force_split: the force distribution (``heubr_gait.dynamics.distributions``).
        envelope_Tc: HEUBR_1's frontier cycle times [s], scaled by ``sqrt(k)`` per robot (default ``--quick``'s).
        gaits: the envelope's gaits.
    """

    robots: tuple[str, ...]
    dt: float = CASE_DT_S
    friction: float = DEFAULT_FRICTION
    force_split: str = DEFAULT_FORCE_DISTRIBUTION
    envelope_Tc: tuple[float, ...] = QUICK_FRONTIER_TC
    gaits: tuple[str, ...] = GAITS


def _case_summary(record: dict[str, Any]) -> dict[str, Any]:
    """The few numbers of one ``report.json`` case record this comparison shows."""
    peaks = record["peak_abs"]
    return {
        "name": record["name"],
        "role": record["role"],
        "gait": record["gait"],
        "D_m": record["params"]["D"],
        "Tc_s": record["params"]["Tc"],
        "stable": record["stable"],
        "min_zmp_margin_m": record["min_zmp_margin_m"],
        "peak_knee_torque_nm": max(peaks["torque"]["left_knee_joint"], peaks["torque"]["right_knee_joint"]),
        "peak_ankle_angle_rad": max(peaks["angle"]["left_ankle_joint"], peaks["angle"]["right_ankle_joint"]),
        "cost_of_transport": record["energy"]["cost_of_transport"],
        "absolute_work_J": record["energy"]["absolute_work_J"],
        "limit_violations": len(record["limit_violations"]),
    }


def _pct(new: float, old: float) -> float | None:
    return None if not old else 100.0 * (new / old - 1.0)


def robot_cases(name: str, settings: ComparisonSettings) -> dict[str, Any]:
    """The paper cases of one robot (compare-gaits'), through ``run_case`` and ``case_record`` (report.json's)."""
    from heubr_gait.analysis.cases import leg_ratio
    from heubr_gait.analysis.comparison import run_case
    from heubr_gait.analysis.robot_sets import robot_paper_cases
    from heubr_gait.io.outputs import case_record
    from heubr_gait.robots import robot

    r = robot(name)
    cases = []
    for case in robot_paper_cases(r, {"dt": settings.dt})[0]:  # compare-gaits' cases
        result = run_case(case, dt=settings.dt, friction=settings.friction, robot=r, force_split=settings.force_split)
        cases.append(_case_summary(case_record(result)))
    by = {c["role"]: c for c in cases}  # by the paper's case each stands for (their names give their own steps)
    c = by["C_D0.5"]
    versus = {
        other: {
            "knee_torque_pct": _pct(c["peak_knee_torque_nm"], by[other]["peak_knee_torque_nm"]),
            "ankle_angle_pct": _pct(c["peak_ankle_angle_rad"], by[other]["peak_ankle_angle_rad"]),
            "cost_of_transport_pct": _pct(c["cost_of_transport"], by[other]["cost_of_transport"]),
        }
        for other in ("A_D0.5", "B_D0.5")
    }
    return {
        "name": name,
        "title": r.title,
        "model": r.report_model(),
        "leg_length_m": r.params.leg_length,
        "scale_k": leg_ratio(r),
        "cases": cases,
        "C_D0.5_vs": versus,
    }


def envelope_plan(name: str, settings: ComparisonSettings) -> tuple[Any, Any]:
    """The ``--quick`` frontier of one robot (no sensitivity) under its own URDF's limits: the plan and the search.

    Its cycle times, H range and bracket are scaled by its leg (:func:`heubr_gait.envelope.search_box`).

    Raises:
        InvalidParameter: a cycle time out of range or with too few samples at the confirmation step.
    """
    from heubr_gait.envelope import QUICK_BRACKET, FrontierPlan, FrontierSearch, search_box
    from heubr_gait.exceptions import InvalidParameter
    from heubr_gait.io.inputs import ENVELOPE_TC_RANGE, check_samples_per_cycle
    from heubr_gait.robots import robot

    r = robot(name)
    quick = dataclasses.replace(QUICK_SETTINGS, force_split=settings.force_split)
    box = search_box(r, (), settings.envelope_Tc, quick)
    plan = FrontierPlan(box.Tc, settings.gaits, (), reference_Tc=box.reference_Tc)  # validated
    lo, hi = ENVELOPE_TC_RANGE
    for tc in plan.Tc:
        if not lo <= tc <= hi:
            raise InvalidParameter("--envelope-Tc", tc, f"{lo:g} <= Tc <= {hi:g} s on {r.title}", fix="drop it")
        check_samples_per_cycle(tc, box.settings.confirm_dt, field="confirm_dt")
    limits = limits_from_urdf(robot=r, friction=settings.friction)
    return plan, FrontierSearch(limits, box.settings, QUICK_BRACKET.scaled(box.scale_k), name)


def _gait_summary(f: Any, reference_Tc: float) -> dict[str, Any]:
    """One gait's frontier in the few numbers robots.json keeps (the binding limit: at the top speed)."""
    top = f.top_speed()
    counts: dict[str, int] = {}
    for e in f.entries:
        counts[e.binding or "?"] = counts.get(e.binding or "?", 0) + 1
    at_ref = f.at(reference_Tc)
    points = [p for e in f.entries for p in e.searches]
    return {
        "n_feasible": sum(p.feasible for p in points),
        "n_points": len(points),
        "max_D_m": f.max_D(),
        "max_D_at_reference_Tc_m": f.max_D_at(reference_Tc),
        "max_speed_mps": top.speed_mps if top else None,
        "max_speed_point": {"D": top.max_D_m, "Tc": top.Tc} if top else None,
        "binding_counts": dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))),
        "binding": top.binding if top else (f.entries[0].binding if f.entries else None),
        "binding_at_reference_Tc": at_ref.binding if at_ref is not None else None,
        "frontier": [
            {"Tc": e.Tc, "max_D_m": e.max_D_m, "speed_mps": e.speed_mps, "binding": e.binding} for e in f.entries
        ],  # fmt: skip
    }


def robot_envelope(
    name: str,
    settings: ComparisonSettings,
    jobs: int | None = None,
    cache_dir: Path | None = None,
    on_unit: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The ``--quick`` frontier of one robot under its own URDF's limits (:func:`envelope_plan`), summarised."""
    from heubr_gait.envelope import RunOptions, run_frontier

    plan, search = envelope_plan(name, settings)
    env = run_frontier(plan, search, RunOptions(jobs=jobs, cache_dir=cache_dir, on_unit=on_unit))
    return {
        "method": "frontier",
        "frontier_Tc": list(plan.Tc),
        "reference_Tc_s": plan.reference_Tc,
        "H_range_m": list(search.settings.H_range),
        "bracket": dataclasses.asdict(search.bracket),
        "limits": search.limits.to_dict(),
        "gaits": {g: _gait_summary(f, plan.reference_Tc) for g, f in env.gaits.items()},
        "verdict": env.verdict(),
    }


def compare_robots(
    settings: ComparisonSettings,
    jobs: int | None = None,
    cache_dir: Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """``robots.json`` as a dict: per robot its scaled cases and its envelope (see the module docstring)."""
    say = progress or (lambda _message: None)
    robots = []
    for name in settings.robots:
        say(f"{name}: the scaled paper cases (dt = {settings.dt:g} s)")
        entry = robot_cases(name, settings)
        for c in entry["cases"]:
            say(
                f"{name} {c['name']}: {'stable' if c['stable'] else 'UNSTABLE'}, knee {c['peak_knee_torque_nm']:.1f} "
                f"N m, ankle {c['peak_ankle_angle_rad']:.3f} rad, cost of transport {c['cost_of_transport']:.3f}"
            )
        say(f"{name}: envelope, the frontier of {len(settings.gaits)} gaits at {len(settings.envelope_Tc)} cycle times")
        entry["envelope"] = robot_envelope(
            name,
            settings,
            jobs=jobs,
            cache_dir=None if cache_dir is None else cache_dir / name,
            on_unit=lambda label, name=name: say(f"{name}: envelope {label}"),  # type: ignore[misc]
        )
        for g, e in entry["envelope"]["gaits"].items():
            say(f"{name} gait {g}: longest step {e['max_D_m']}, top speed {e['max_speed_mps']}, binding {e['binding']}")
        robots.append(entry)
    return {
        "settings": {
            "robots": list(settings.robots),
            "case_dt_s": settings.dt,
            "friction": settings.friction,
            "force_split": settings.force_split,
            "envelope_Tc_heubr1_s": list(settings.envelope_Tc),
            "envelope_gaits": list(settings.gaits),
            "envelope_search": QUICK_SETTINGS.to_dict() | {"force_split": settings.force_split},
            "envelope_bracket_heubr1": dataclasses.asdict(QUICK_BRACKET),
        },
        "robots": robots,
    }


def _num(x: float | None, spec: str, unit: str = "") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "none"
    return f"{x:{spec}}{unit}"


def robots_markdown(data: dict[str, Any], figure: str | None = "robots.png", wall_s: float | None = None) -> str:
    """``robots.md``: one table of the cases, one of the envelopes, the figure."""
    out = ["# What a driven toe buys each robot, under its own limits\n"]
    out.append(
        "Per robot: the paper's four cases scaled to its leg (lengths by k, times by sqrt(k)), their free "
        "parameters searched under its own limits where it has a committed set (docs/gaits.md; "
        "`compare_gaits --robot NAME` reports the same numbers) and the `--quick` envelope under its own "
        "URDF's limits (the toe's assumed), its cycle times (by sqrt(k)), H range and step range scaled by k. "
        "Knee torque and ankle angle: "
        "peaks over both legs; cost of transport: absolute joint work / (m g D).\n"
    )
    out.append("## The paper's cases per robot\n")
    out.append(
        "| robot | k | case | D [m] | Tc [s] | stable | least ZMP margin [mm] | peak knee torque [N m] | "
        "peak ankle angle [rad] | cost of transport |"
    )
    out.append("|---|---|---|---|---|---|---|---|---|---|")
    for r in data["robots"]:
        for c in r["cases"]:
            out.append(
                f"| {r['title']} | {r['scale_k']:.3f} | {c['name']} | {c['D_m']:.3f} | {c['Tc_s']:.3f} | "
                f"{'yes' if c['stable'] else '**no**'} | {c['min_zmp_margin_m'] * 1000:.1f} | "
                f"{c['peak_knee_torque_nm']:.1f} | {c['peak_ankle_angle_rad']:.3f} | {c['cost_of_transport']:.3f} |"
            )
    out.append("\nC_D0.5 against A_D0.5 and B_D0.5 (change of C relative to the other, same step):\n")
    out.append("| robot | vs | knee torque | ankle angle | cost of transport |")
    out.append("|---|---|---|---|---|")
    for r in data["robots"]:
        for other, v in r["C_D0.5_vs"].items():
            out.append(
                f"| {r['title']} | {other} | {_num(v['knee_torque_pct'], '+.0f', ' %')} | "
                f"{_num(v['ankle_angle_pct'], '+.0f', ' %')} | {_num(v['cost_of_transport_pct'], '+.0f', ' %')} |"
            )
    out += _envelope_section(data)
    if figure:
        out.append(f"![robots]({figure})\n")
    if wall_s is not None:
        out.append(f"Wall time of this run: {wall_s:.0f} s.\n")
    return "\n".join(out) + "\n"


GAIT_COLORS = {"A": "tab:blue", "B": "tab:orange", "C": "tab:green"}
CASE_COLORS = {"A_D0.3": "tab:cyan", "A_D0.5": "tab:blue", "B_D0.5": "tab:orange", "C_D0.5": "tab:green"}


def _envelope_section(data: dict[str, Any]) -> list[str]:
    """robots.md's envelope table: per robot and gait the frontier's longest step, top speed and binding limit."""
    out = ["\n## The envelope (`--quick` frontier, scaled)\n"]
    out.append(
        "| robot | gait | longest step [m] | longest step at the reference Tc [m] | top speed [m/s] (D, Tc) | "
        "binding limit at the top speed |"
    )
    out.append("|---|---|---|---|---|---|")
    for r in data["robots"]:
        env = r["envelope"]
        for g, e in env["gaits"].items():
            top = (
                f"{e['max_speed_mps']:.3f} ({e['max_speed_point']['D']:g} m, {e['max_speed_point']['Tc']:g} s)"
                if e["max_speed_mps"] is not None
                else "none feasible"
            )
            out.append(
                f"| {r['title']} | {g} | {_num(e['max_D_m'], '.3f')} | {_num(e['max_D_at_reference_Tc_m'], '.3f')} "
                f"(Tc {env['reference_Tc_s']:g} s) | {top} | {e['binding'] or 'none'} |"
            )
    out.append("")
    for r in data["robots"]:
        env = r["envelope"]
        lo, hi = env["bracket"]["D_range_m"]
        out.append(
            f"- {r['title']}: frontier Tc {', '.join(f'{t:g}' for t in env['frontier_Tc'])} s, D {lo:g}-{hi:g} m "
            f"to {env['bracket']['resolution_m']:g} m, H {env['H_range_m'][0]:g}-{env['H_range_m'][1]:g} m; "
            f"limits from `{r['model']['urdf']}`."
        )
    out.append("")
    return out


def write_robots_reports(data: dict[str, Any], stage: Path, wall_s: float) -> None:
    """Write ``robots.png``, ``robots.md`` and ``robots.json`` (``data`` with its ``"run"``) into ``stage``.

    The JSON is written last; ``wall_s``: the run's wall time [s].
    """
    from heubr_gait.io.files import write_atomic
    from heubr_gait.io.jsonio import dumps_strict

    write_robots_figure(data, stage / "robots.png")
    write_atomic(stage / "robots.md", robots_markdown(data, "robots.png", wall_s))
    write_atomic(stage / "robots.json", dumps_strict(data, indent=1) + "\n")


def plot_robots(data: dict[str, Any], fig: Any) -> Any:
    """Six panels: knee torque, ankle angle, cost of transport per case; longest step, top speed, binding per gait."""
    import numpy as np

    robots = data["robots"]
    x = np.arange(len(robots))
    titles = [r["title"] for r in robots]
    axes = fig.subplots(2, 3)
    panels = (
        ("peak_knee_torque_nm", "peak knee torque [N m]"),
        ("peak_ankle_angle_rad", "peak |ankle angle| [rad]"),
        ("cost_of_transport", "cost of transport"),
    )
    names = list(CASE_COLORS)
    width = 0.8 / len(names)
    for ax, (key, label) in zip(axes[0], panels, strict=True):
        for i, case in enumerate(names):
            values = [next((c[key] for c in r["cases"] if c["role"] == case), np.nan) for r in robots]
            ax.bar(x + (i - 1.5) * width, values, width, color=CASE_COLORS[case], label=case)
        ax.set_xticks(x, titles)
        ax.set_title(label, fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0][0].legend(fontsize=7)
    width = 0.8 / len(GAITS)
    for ax, key, label in (
        (axes[1][0], "max_D_m", "longest feasible step [m]"),
        (axes[1][1], "max_speed_mps", "top feasible speed [m/s]"),
    ):
        for i, g in enumerate(GAITS):
            values = [
                (r["envelope"]["gaits"].get(g, {}).get(key) if g in r["envelope"]["gaits"] else None) for r in robots
            ]
            ax.bar(
                x + (i - 1) * width,
                [np.nan if v is None else v for v in values],
                width,
                color=GAIT_COLORS[g],
                label=f"gait {g}",
            )
        ax.set_xticks(x, titles)
        ax.set_title(label + " (--quick frontier)", fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    axes[1][0].legend(fontsize=7)
    ax = axes[1][2]
    ax.axis("off")
    lines = ["binding limit (at the top speed)"]
    for r in robots:
        lines.append(f"{r['title']}:")
        for g, e in r["envelope"]["gaits"].items():
            lines.append(f"  {g}: {e['binding'] or 'none'}")
    ax.text(0.0, 1.0, "\n".join(lines), va="top", ha="left", family="monospace", fontsize=7, transform=ax.transAxes)
    fig.suptitle("Each robot under its own limits: the paper's cases scaled to its leg", fontsize=10)
    return fig


def write_robots_figure(data: dict[str, Any], path: Path) -> Path:
    """Write the figure (PNG, Agg, atomically) and return the path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from heubr_gait.io.files import write_figure

    fig = Figure(figsize=(12.0, 7.0), dpi=110)
    FigureCanvasAgg(fig)
    plot_robots(data, fig)
    fig.tight_layout()
    return write_figure(fig, Path(path))


def check_robot_names(names: Sequence[str]) -> tuple[str, ...]:
    """``names`` if each is a known robot, once.

    Raises:
        UnknownRobot: an unknown name (the message lists the known ones).
        InvalidParameter: no name, or one given twice.
    """
    from heubr_gait.exceptions import InvalidParameter
    from heubr_gait.robots import robot

    if not names:
        raise InvalidParameter("--robots", "", "at least one robot", fix="e.g. --robots heubr1,talos,g1")
    for n in names:
        robot(n)  # UnknownRobot
    if len(set(names)) != len(names):
        raise InvalidParameter("--robots", ",".join(names), "a robot is named twice", fix="name each once")
    return tuple(names)
