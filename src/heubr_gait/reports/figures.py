"""The paper's figures 4, 6, 7, 8 and 9 redrawn from our cases, and a figure of the joint angles.

Every ``fig*`` function takes a sequence of :class:`~heubr_gait.analysis.comparison.CaseResult` and
returns a :class:`matplotlib.figure.Figure` built with the object API (no ``pyplot``: nothing shown,
nothing leaked); :func:`write_figures` saves them as PNG files under the names of ``docs/outputs.md``.

- Fig. 4, :func:`fig4_support_area`: the support interval x [m] (from the front heel at t = 0) over t [s],
  one panel per gait, every gait at the same step length D where the run has it;
- Fig. 6, :func:`fig6_zmp`: the ZMP x [m] inside the support interval over t [s], samples outside it or
  with no valid force split in red, the smallest margin annotated;
- Fig. 7, :func:`fig7_stick_figures`: stick figures every ~0.2 s coloured by their time (a colour bar in s),
  every panel on the same x and z range;
- Figs. 8 and 9, :func:`fig8_velocities`, :func:`fig9_torques`: joint velocities [rad/s] and torques
  [N m] of both legs (left solid, right dashed); a locked joint has no velocity (Fig. 8 omits it) and
  its torque is a reaction (Fig. 9 draws it thin and grey);
- joint angles, :func:`fig_joint_angles` (not a figure of the paper): the angle [rad] of each joint kind
  over t [s], one panel per kind, every case in its colour, with the URDF's joint range.

The panels of one figure share their y-limits (Figs. 4 and 7 also their x-limits), so that panel compares
to panel. Double support is shaded light grey in every time plot; panels per case lie on at most 3
columns; titles are wrapped and legends get fewer columns until they fit the figure.
"""

from __future__ import annotations

import math
import os
import re
import textwrap
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import gait as gait_named
from heubr_gait.io.files import make_folder, write_figure
from heubr_gait.reports.plotting import LEG_STYLES, draw_ground, draw_stick_figure, stick_points
from heubr_gait.robots import as_robot
from heubr_gait.robots.params import JOINT_KINDS, JOINT_NAMES, SIDES

if TYPE_CHECKING:
    from heubr_gait.analysis.comparison import CaseResult
    from heubr_gait.robots.base import Robot

DPI = 110
"""Resolution of the written PNG files [dots per inch]."""

FIGURE_FILES: tuple[str, ...] = (
    "fig4_support_area.png",
    "fig6_zmp.png",
    "fig7_stick_figures.png",
    "fig8_angular_velocities.png",
    "fig9_torques.png",
    "joint_angles.png",
)
"""File names written by :func:`write_figures`, in order: the paper's five figures, then the joint angles."""

STICK_PERIOD_S = 0.2
"""Time between two stick figures in Fig. 7 [s]."""

MAX_STICK_POSES = 16
"""At most this many stick figures per case in Fig. 7."""

STICK_COLOUR_MAP = "viridis"
"""Fig. 7 colours each pose by its time on this colour map (its colour bar in s)."""

MAX_LINE_POINTS = 1000
"""Time series longer than this are drawn with a stride (drawing speed only)."""

_PANEL_SIZE_IN = (5.2, 3.1)
_MIN_FIGURE_WIDTH_IN = 6.4
_FIT_FRACTION = 0.96
_DS_COLOUR = "0.90"
_SUPPORT_COLOUR = (0.55, 0.75, 0.95)
_KIND_COLOURS = {"hip": "tab:blue", "knee": "tab:orange", "ankle": "tab:green", "toe": "tab:purple"}
_SIDE_STYLES = {"left": "-", "right": "--"}
_LOCKED_COLOUR = "0.55"


# --- layout and common pieces -------------------------------------------------------------------


def _check_results(results: Sequence[CaseResult]) -> list[CaseResult]:
    cases = list(results)
    if not cases:
        raise InvalidParameter("results", cases, "need at least one CaseResult to draw")
    return cases


def _grid(n: int) -> tuple[int, int]:
    """(rows, columns) for ``n`` panels: 1 column for 1, 2 up to 4, 3 beyond."""
    ncols = 1 if n == 1 else 2 if n <= 4 else 3
    return math.ceil(n / ncols), ncols


def _panel_figure(
    n: int, panel_size: tuple[float, float] = _PANEL_SIZE_IN, extra_height: float = 0.0
) -> tuple[Figure, list[Axes]]:
    """A constrained-layout figure with exactly ``n`` axes on a grid (unused cells removed), y shared."""
    nrows, ncols = _grid(n)
    width = max(panel_size[0] * ncols, _MIN_FIGURE_WIDTH_IN)
    fig = Figure(figsize=(width, panel_size[1] * nrows + extra_height), layout="constrained")
    grid = fig.subplots(nrows, ncols, squeeze=False)
    axes = list(grid.ravel())
    for ax in axes[n:]:
        fig.delaxes(ax)
    for ax in axes[1:n]:
        ax.sharey(axes[0])
    return fig, axes[:n]


def _renderer(fig: Figure) -> Any:
    """A renderer of ``fig`` to measure text before the figure is drawn (attaches an Agg canvas)."""
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    return canvas.get_renderer()


def _wrap_to_width(text: Text, max_width_px: float, renderer: Any) -> None:
    """Rewrap ``text`` at word boundaries (its line breaks kept) until it is at most ``max_width_px`` wide."""
    original = text.get_text()
    longest = max(len(line) for line in original.split("\n"))
    width = longest
    while width > 10 and text.get_window_extent(renderer).width > max_width_px:
        width = int(width * 0.9)
        text.set_text("\n".join(textwrap.fill(line, width) for line in original.split("\n")))


_QUANTITY = re.compile(r"\b(\w+) = (\S+) (m|s|rad)\b")


def _keep_together(text: str) -> str:
    """``text`` with no line break inside a quantity such as ``D = 0.5 m`` (non-breaking spaces)."""
    return _QUANTITY.sub(lambda m: "\u00a0".join((m.group(1), "=", m.group(2), m.group(3))), text)


def _fit_titles(fig: Figure) -> None:
    """Wrap the suptitle to the figure's width and each panel's title to its panel's width."""
    renderer = _renderer(fig)
    fig_width = fig.bbox.width
    suptitle = getattr(fig, "_suptitle", None)
    if suptitle is not None:
        _wrap_to_width(suptitle, _FIT_FRACTION * fig_width, renderer)
    for ax in fig.axes:
        _wrap_to_width(ax.title, _FIT_FRACTION * ax.get_position().width * fig_width, renderer)


def _fig_legend(fig: Figure, handles: Sequence[Any], ncols: int, fontsize: float | None = 9) -> Legend:
    """A legend below the panels with at most ``ncols`` columns, fewer until it fits the figure's width."""
    renderer = _renderer(fig)
    for k in range(max(1, min(ncols, len(handles))), 0, -1):
        legend = fig.legend(
            handles=list(handles), loc="outside lower center", ncols=k, frameon=False, fontsize=fontsize
        )
        if k == 1 or legend.get_window_extent(renderer).width <= _FIT_FRACTION * fig.bbox.width:
            return legend
        legend.remove()
    raise AssertionError("unreachable: one column always returns")


def _title(result: CaseResult) -> str:
    return f"{result.case.name} (gait {result.case.gait})"


def _stride(n: int) -> int:
    return max(1, math.ceil(n / MAX_LINE_POINTS))


def _phase(result: CaseResult) -> np.ndarray:
    return np.asarray(result.cycle.phase).astype(str)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last + 1) index of every run of True in ``mask``."""
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[0::2], edges[1::2], strict=True)]


def _phase_spans(t: np.ndarray, phase: np.ndarray) -> list[tuple[str, float, float]]:
    """(phase, t_start, t_end) [s] of each run of equal phase; a run ends where the next one starts."""
    t = np.asarray(t, dtype=float)
    dt = float(t[1] - t[0]) if t.size > 1 else 0.0
    spans = []
    for name in ("DS", "SS"):
        for a, b in _runs(phase == name):
            end = float(t[b]) if b < t.size else float(t[-1]) + dt
            spans.append((name, float(t[a]), end))
    return sorted(spans, key=lambda s: s[1])


def _shade_ds(ax: Axes, spans: list[tuple[str, float, float]], vertical_time: bool = False) -> None:
    """Shade the double-support spans; time on the x axis unless ``vertical_time``."""
    for name, t0, t1 in spans:
        if name != "DS":
            continue
        if vertical_time:
            ax.axhspan(t0, t1, color=_DS_COLOUR, zorder=0, lw=0)
        else:
            ax.axvspan(t0, t1, color=_DS_COLOUR, zorder=0, lw=0)


def _label_phases(
    ax: Axes, spans: list[tuple[str, float, float]], vertical_time: bool = False, bottom: bool = False
) -> None:
    """Write 'DS' / 'SS' at the middle of each span, along the panel's right (or top, or ``bottom``) edge."""
    for name, t0, t1 in spans:
        mid = 0.5 * (t0 + t1)
        if vertical_time:
            ax.text(
                0.985, mid, name, transform=ax.get_yaxis_transform(), ha="right", va="center", fontsize=8, color="0.35"
            )
        else:
            y, va = (0.02, "bottom") if bottom else (0.98, "top")
            ax.text(mid, y, name, transform=ax.get_xaxis_transform(), ha="center", va=va, fontsize=8, color="0.35")


def _legend_columns(n_handles: int, n_panels: int) -> int:
    """Legend columns that fit the figure's width: 3 for one panel column, 5 per column beyond."""
    ncols = _grid(n_panels)[1]
    return max(1, min(n_handles, 3 if ncols == 1 else 5 * ncols))


def _locked(result: CaseResult) -> tuple[str, ...]:
    locked = getattr(result.dynamics, "locked_joints", None)
    if locked is None:
        locked = getattr(result.cycle, "locked_joints", None)
    return tuple(locked or ())


def _front_heel_x(q0: np.ndarray, robot: Robot | None) -> float:
    """The x [m] of the heel further forward at configuration ``q0``."""
    pts = stick_points(np.asarray(q0, dtype=float), robot)
    return float(max(pts["left_heel"][0], pts["right_heel"][0]))


def _robot(robot: Robot | None) -> Robot:

    return as_robot(robot)


# --- Fig. 4 -----------------------------------------------------------------------------------


def _step(result: CaseResult) -> float | None:
    """The case's step length D [m], or None when it has none."""
    d = getattr(result.case.params, "D", None)
    return float(d) if isinstance(d, int | float) and math.isfinite(d) else None


def _same_step(d: float | None, d_ref: float) -> bool:
    return d is not None and abs(d - d_ref) < 1e-9


def support_area_cases(results: Sequence[CaseResult]) -> list[tuple[str, CaseResult, str]]:
    """(gait, case, note) per distinct gait, in gait order: the cases Fig. 4 draws.

    The reference step is the D [m] of the first case of a gait other than A (the paper
    compares the gaits at B's and C's D = 0.5 m), else of the first case. Each gait shows its
    first case at that step; a gait with no case at it shows its first case, and the note
    (empty otherwise) says so.
    """
    cases = _check_results(results)
    reference = next((r for r in cases if gait_named(str(r.case.gait)).heel_strike), cases[0])
    d_ref = _step(reference)
    chosen = []
    for gait in sorted({str(r.case.gait) for r in cases}):
        of_gait = [r for r in cases if str(r.case.gait) == gait]
        same = [r for r in of_gait if d_ref is not None and _same_step(_step(r), d_ref)]
        if same or d_ref is None:
            chosen.append((gait, (same or of_gait)[0], ""))
        else:
            note = f"no gait {gait} case at D = {d_ref:g} m"
            chosen.append((gait, of_gait[0], note))
    return chosen


def fig4_support_area(results: Sequence[CaseResult], robot: Robot | None = None) -> Figure:
    """Fig. 4: the support interval over one cycle, one panel per distinct gait, at one step length.

    Each panel draws the case of its gait that :func:`support_area_cases` picks (the
    gaits at the same D where the run has it, a note in the title where not): the
    interval ``[support_min_x, support_max_x]`` shifted by the front heel's x at t = 0
    (horizontal, [m]) against t (vertical, [s]), with double support shaded and
    every phase labelled. Dotted lines mark the front heel (x = 0) and, when the
    case has a step length ``D``, the next foothold (x = D). The panels share both axes.
    """
    chosen = support_area_cases(results)
    n = len(chosen)
    fig = Figure(figsize=(max(3.6 * n + 0.4, _MIN_FIGURE_WIDTH_IN), 4.6), layout="constrained")
    axes = list(np.atleast_1d(fig.subplots(1, n, sharex=True, sharey=True, squeeze=False)).ravel())
    robot = _robot(robot)
    t_end = 0.0
    for ax, (gait, r, note) in zip(axes, chosen, strict=True):
        t = np.asarray(r.dynamics.t, dtype=float)
        ref = _front_heel_x(r.cycle.q[0], robot)
        lo = np.asarray(r.dynamics.support_min_x, dtype=float) - ref
        hi = np.asarray(r.dynamics.support_max_x, dtype=float) - ref
        spans = _phase_spans(t, _phase(r))
        _shade_ds(ax, spans, vertical_time=True)
        ax.fill_betweenx(t, lo, hi, color=_SUPPORT_COLOUR, alpha=0.8, lw=0, label="support interval")
        ax.plot(lo, t, color="tab:blue", lw=1.0)
        ax.plot(hi, t, color="tab:blue", lw=1.0)
        ax.axvline(0.0, color="k", ls=":", lw=0.8)
        d = _step(r)
        if d is not None:
            ax.axvline(d, color="k", ls=":", lw=0.8)
            ax.text(d, 1.0, " D", transform=ax.get_xaxis_transform(), ha="left", va="bottom", fontsize=8)
        ax.text(0.0, 1.0, "heel ", transform=ax.get_xaxis_transform(), ha="right", va="bottom", fontsize=8)
        _label_phases(ax, spans, vertical_time=True)
        t_end = max(t_end, spans[-1][2] if spans else float(t[-1]))
        ax.set_ylim(float(t[0]), t_end)
        step = f", D = {d:g} m" if d is not None else ""
        title = f"gait {gait} ({r.case.name}{step}{': ' + note if note else ''})"
        ax.set_title(_keep_together(title), pad=14)
        ax.set_xlabel("x relative to the front heel at t = 0 [m]")
        ax.set_ylabel("t [s]")
        ax.tick_params(labelleft=True)
        ax.grid(alpha=0.3)
    fig.suptitle("Fig. 4  Support interval over one cycle")
    _fit_titles(fig)
    _fig_legend(
        fig,
        [Patch(color=_SUPPORT_COLOUR, label="support interval"), Patch(color=_DS_COLOUR, label="double support (DS)")],
        ncols=2,
        fontsize=None,
    )
    return fig


# --- Fig. 6 -----------------------------------------------------------------------------------


def fig6_zmp(results: Sequence[CaseResult]) -> Figure:
    """Fig. 6: ZMP x [m] against t [s] inside the support interval, one panel per case.

    Samples where the ZMP leaves the support or no force split inside the
    friction cone exists are drawn in red; the smallest margin (distance of the
    ZMP to the nearer support edge, negative outside) is annotated where it occurs.
    """
    cases = _check_results(results)
    fig, axes = _panel_figure(len(cases), extra_height=0.4)
    y_lo, y_hi = math.inf, -math.inf
    for ax, r in zip(axes, cases, strict=True):
        dyn = r.dynamics
        t = np.asarray(dyn.t, dtype=float)
        zmp = np.asarray(dyn.zmp_x, dtype=float)
        lo = np.asarray(dyn.support_min_x, dtype=float)
        hi = np.asarray(dyn.support_max_x, dtype=float)
        margin = np.asarray(dyn.margin_m, dtype=float)
        valid = np.asarray(dyn.valid, dtype=bool)
        spans = _phase_spans(t, _phase(r))
        _shade_ds(ax, spans)
        ax.fill_between(t, lo, hi, color=_SUPPORT_COLOUR, alpha=0.7, lw=0)
        s = slice(None, None, _stride(t.size))
        cop = getattr(dyn, "cop_x", None)
        if cop is not None:
            ax.plot(t[s], np.asarray(cop, dtype=float)[s], color="0.3", lw=0.8, ls=":")
        ax.plot(t[s], zmp[s], color="k", lw=1.4)
        bad = ~valid | (margin < 0.0)
        if bad.any():
            ax.plot(t[bad], zmp[bad], ls="none", marker=".", ms=3, color="red")
        k = int(np.argmin(margin))
        stable = not bad.any()
        colour = "tab:green" if stable else "red"
        ax.plot([t[k]], [zmp[k]], marker="o", ms=6, mfc="none", mec=colour, mew=1.5)
        ax.annotate(
            f"min margin {1e3 * margin[k]:.1f} mm\nat t = {t[k]:.2f} s",
            xy=(t[k], zmp[k]),
            xytext=(0.97, 0.95) if t[k] < 0.5 * (t[0] + t[-1]) else (0.03, 0.95),
            textcoords="axes fraction",
            ha="right" if t[k] < 0.5 * (t[0] + t[-1]) else "left",
            va="top",
            fontsize=8,
            color=colour,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": colour, "alpha": 0.85},
            arrowprops={"arrowstyle": "->", "color": colour, "lw": 0.8},
        )
        _label_phases(ax, spans, bottom=True)
        ax.set_xlim(float(t[0]), spans[-1][2] if spans else float(t[-1]))
        y_lo = min(y_lo, float(min(np.nanmin(lo), np.nanmin(zmp))))
        y_hi = max(y_hi, float(max(np.nanmax(hi), np.nanmax(zmp))))
        verdict = "stable" if stable else f"UNSTABLE ({int(bad.sum())} samples)"
        ax.set_title(f"{_title(r)}: {verdict}", color="k" if stable else "red")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("x [m]")
        ax.grid(alpha=0.3)
    pad = 0.08 * ((y_hi - y_lo) or 1.0)
    axes[0].set_ylim(y_lo - pad, y_hi + 2 * pad)  # the panels share y
    fig.suptitle("Fig. 6  ZMP in the support interval")
    _fit_titles(fig)
    handles = [
        Line2D([], [], color="k", lw=1.4, label="ZMP (momentum rate)"),
        Line2D([], [], color="0.3", lw=0.8, ls=":", label="CoP (contact forces)"),
        Patch(color=_SUPPORT_COLOUR, label="support interval"),
        Patch(color=_DS_COLOUR, label="double support"),
        Line2D([], [], ls="none", marker=".", color="red", label="outside support / no valid split"),
    ]
    _fig_legend(fig, handles, ncols=_legend_columns(len(handles), len(cases)))
    return fig


# --- Fig. 7 -----------------------------------------------------------------------------------


def _stick_indices(t: np.ndarray) -> np.ndarray:
    """Sample indices every ~:data:`STICK_PERIOD_S` over the cycle, at most :data:`MAX_STICK_POSES`, last included."""
    span = float(t[-1] - t[0])
    n = min(MAX_STICK_POSES, max(2, int(round(span / STICK_PERIOD_S)) + 1))
    idx = np.searchsorted(t, np.linspace(float(t[0]), float(t[-1]), n))
    return np.unique(np.clip(idx, 0, t.size - 1))


_STICK_MARGIN_M = 0.1
"""Room around the stick figures in Fig. 7 [m]."""


def fig7_stick_figures(results: Sequence[CaseResult], robot: Robot | None = None) -> Figure:
    """Fig. 7: stick figures of each case's cycle every ~0.2 s, coloured by time; x, z [m], equal aspect.

    Every panel has the same x and z range (the union of the cases' poses), so a longer step looks longer;
    the colour bar gives each pose's time [s] on one scale for every case, the last pose drawn thicker.
    """
    cases = _check_results(results)
    robot = _robot(robot)
    fig, axes = _panel_figure(len(cases), panel_size=(4.4, 3.6), extra_height=0.8)
    for ax in axes[1:]:
        ax.sharex(axes[0])
    times = [np.asarray(r.cycle.t, dtype=float) for r in cases]
    norm = Normalize(min(float(t[0]) for t in times), max(max(float(t[-1]) for t in times), 1e-9))
    cmap = colormaps[STICK_COLOUR_MAP]
    for ax, r, t in zip(axes, cases, times, strict=True):
        q = np.asarray(r.cycle.q, dtype=float)
        idx = _stick_indices(t)
        for j, i in enumerate(idx):
            last = j == idx.size - 1
            draw_stick_figure(ax, q[i], robot, lw=2.0 if last else 1.1, colour=cmap(norm(float(t[i]))))
        ax.set_title(f"{_title(r)}: {idx.size} poses, t = {t[idx[0]]:.2f}-{t[idx[-1]]:.2f} s", fontsize=10)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.grid(alpha=0.3)
    x0 = min(ax.dataLim.x0 for ax in axes) - _STICK_MARGIN_M
    x1 = max(ax.dataLim.x1 for ax in axes) + _STICK_MARGIN_M
    z0 = min(-0.05, min(ax.dataLim.y0 for ax in axes) - 0.02)  # the ground's hatching (0.03 m) shows below z = 0
    z1 = max(ax.dataLim.y1 for ax in axes) + _STICK_MARGIN_M
    for ax in axes:
        draw_ground(ax, x0, x1)
        ax.set_xlim(x0, x1)
        ax.set_ylim(z0, z1)
        ax.set_aspect("equal", adjustable="box")
    fig.suptitle("Fig. 7  Stick figures of one cycle")
    _fit_titles(fig)
    bar = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=axes, location="bottom", shrink=0.6, aspect=40)
    bar.set_label(f"t [s] of the pose (one every ~{STICK_PERIOD_S:g} s)")
    handles = [
        Line2D([], [], color="0.3", lw=1.5, ls=LEG_STYLES["left"], label="left leg"),
        Line2D([], [], color="0.3", lw=1.5, ls=LEG_STYLES["right"], label="right leg"),
        Line2D([], [], color="0.3", lw=3, label="trunk"),
        Line2D([], [], color=cmap(1.0), lw=2.5, label="last pose (thicker)"),
    ]
    _fig_legend(fig, handles, ncols=_legend_columns(len(handles), len(cases)))
    return fig


# --- Figs. 8 and 9 ----------------------------------------------------------------------------


def _joint_panels(
    results: Sequence[CaseResult],
    series: Callable[[CaseResult], np.ndarray],
    ylabel: str,
    title: str,
    locked_mode: str,
) -> Figure:
    """Per-case panels of one (N, 8) joint quantity; ``locked_mode`` 'omit' or 'reaction'."""
    cases = _check_results(results)
    fig, axes = _panel_figure(len(cases), extra_height=0.5)
    any_locked = False
    for ax, r in zip(axes, cases, strict=True):
        t = np.asarray(r.cycle.t, dtype=float)
        y = np.asarray(series(r), dtype=float)
        locked = set(_locked(r))
        spans = _phase_spans(t, _phase(r))
        _shade_ds(ax, spans)
        s = slice(None, None, _stride(t.size))
        omitted = []
        for side in SIDES:
            for kind in JOINT_KINDS:
                name = f"{side}_{kind}_joint"
                col = y[s, JOINT_NAMES.index(name)]
                if name in locked:
                    any_locked = True
                    if locked_mode == "omit":
                        omitted.append(name)
                        continue
                    ax.plot(t[s], col, color=_LOCKED_COLOUR, lw=0.8, ls=_SIDE_STYLES[side])
                else:
                    ax.plot(t[s], col, color=_KIND_COLOURS[kind], lw=1.3, ls=_SIDE_STYLES[side])
        if omitted:
            kinds = sorted({n.split("_")[1] for n in omitted})
            ax.text(
                0.99,
                0.03,
                f"{', '.join(kinds)} joints locked (v = 0): not drawn",
                transform=ax.transAxes,
                ha="right",
                va="bottom",
                fontsize=8,
                color="0.35",
            )
        ax.axhline(0.0, color="0.5", lw=0.6)
        _label_phases(ax, spans)
        ax.set_xlim(float(t[0]), spans[-1][2] if spans else float(t[-1]))
        ax.margins(y=0.12)
        ax.set_title(_title(r))
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    handles: list[Any] = [Line2D([], [], color=c, lw=1.5, label=k) for k, c in _KIND_COLOURS.items()]
    handles += [Line2D([], [], color="k", lw=1.2, ls=ls, label=side) for side, ls in _SIDE_STYLES.items()]
    if any_locked and locked_mode == "reaction":
        handles.append(Line2D([], [], color=_LOCKED_COLOUR, lw=0.8, label="reaction (locked)"))
    handles.append(Patch(color=_DS_COLOUR, label="double support"))
    fig.suptitle(title)
    _fit_titles(fig)
    _fig_legend(fig, handles, ncols=_legend_columns(len(handles), len(cases)))
    return fig


RIGHT_LEG_SIGN_NOTE = (
    "every joint child minus parent about +y; the right (rear) leg's sign is opposite to the paper's printed eq. (1)"
)
"""Caption of Figs. 8 and 9: the paper's printed eq. (1) reads the chain front toe -> trunk -> rear toe, so its
rear-leg joint angles are parent minus child; ours are child minus parent for both legs (the URDF's +y axes)."""


def fig8_velocities(results: Sequence[CaseResult]) -> Figure:
    """Fig. 8: angular velocities [rad/s] of hip, knee, ankle, toe of both legs; locked joints omitted with a note."""
    return _joint_panels(
        results,
        lambda r: np.asarray(r.cycle.v)[:, 3:11],
        "angular velocity [rad/s]",
        "Fig. 8  Joint angular velocities (left solid, right dashed)\n" + RIGHT_LEG_SIGN_NOTE,
        locked_mode="omit",
    )


def fig9_torques(results: Sequence[CaseResult]) -> Figure:
    """Fig. 9: joint torques [N m] of both legs; a locked joint's reaction torque thin and grey."""
    return _joint_panels(
        results,
        lambda r: np.asarray(r.dynamics.tau),
        "torque [N m]",
        "Fig. 9  Joint torques, parent on child (left solid, right dashed)\n" + RIGHT_LEG_SIGN_NOTE,
        locked_mode="reaction",
    )


# --- joint angles -----------------------------------------------------------------------------


def _joint_range(robot: Robot, name: str) -> tuple[float, float] | None:
    """The URDF's position range [rad] of joint ``name``, or None when the model has no finite one."""
    model = robot.model
    if not model.existJointName(name):
        return None
    i = model.joints[model.getJointId(name)].idx_q
    lo, hi = float(model.lowerPositionLimit[i]), float(model.upperPositionLimit[i])
    return (lo, hi) if max(abs(lo), abs(hi)) < 1e3 else None


def _common_spans(cases: Sequence[CaseResult]) -> list[tuple[str, float, float]]:
    """The phase spans of the cases when all cases have the same ones (to the ms), else none."""
    spans = [_phase_spans(np.asarray(r.cycle.t, dtype=float), _phase(r)) for r in cases]
    keys = {tuple((n, round(t0, 3), round(t1, 3)) for n, t0, t1 in sp) for sp in spans}
    return spans[0] if len(keys) == 1 else []


def fig_joint_angles(results: Sequence[CaseResult], robot: Robot | None = None) -> Figure:
    """The joint angles [rad] over t [s]: one panel per joint kind (hip, knee, ankle, toe), every case in it.

    Each case has its colour (earlier cases drawn thicker, so that equal curves stay
    visible), the left leg solid and the right leg dashed; dotted lines mark the URDF's
    range of that joint. Double support is shaded when every case has the same phases.
    The panels share their y-limits. Angles are child minus parent about +y
    (:data:`RIGHT_LEG_SIGN_NOTE`).
    """
    cases = _check_results(results)
    robot = _robot(robot)
    fig, axes = _panel_figure(len(JOINT_KINDS), extra_height=0.6)
    spans = _common_spans(cases)
    t_end = max(float(np.asarray(r.cycle.t, dtype=float)[-1]) for r in cases)
    colours = [f"C{i % 10}" for i in range(len(cases))]
    # earlier cases thicker, so a later case drawn over an equal one (C over B) leaves it visible
    widths = np.linspace(2.6, 1.2, len(cases)) if len(cases) > 1 else np.array([1.4])
    for ax, kind in zip(axes, JOINT_KINDS, strict=True):
        _shade_ds(ax, spans)
        for r, colour, width in zip(cases, colours, widths, strict=True):
            t = np.asarray(r.cycle.t, dtype=float)
            q = np.asarray(r.cycle.q, dtype=float)[:, 3:11]
            s = slice(None, None, _stride(t.size))
            for side in SIDES:
                col = q[s, JOINT_NAMES.index(f"{side}_{kind}_joint")]
                ax.plot(t[s], col, color=colour, lw=float(width), ls=_SIDE_STYLES[side])
        limits = _joint_range(robot, f"left_{kind}_joint")
        if limits is not None:
            for bound in limits:
                ax.axhline(bound, color="k", ls=":", lw=0.9)
        _label_phases(ax, spans)
        ax.set_xlim(min(float(np.asarray(r.cycle.t)[0]) for r in cases), spans[-1][2] if spans else t_end)
        ax.margins(y=0.08)
        ax.set_title(f"{kind} joints")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{kind} angle [rad]")
        ax.grid(alpha=0.3)
    fig.suptitle(
        "Joint angles of every case (left solid, right dashed; dotted: the URDF's joint range)\n" + RIGHT_LEG_SIGN_NOTE
    )
    _fit_titles(fig)
    handles: list[Any] = [
        Line2D([], [], color=c, lw=1.5, label=r.case.name) for r, c in zip(cases, colours, strict=True)
    ]
    handles += [Line2D([], [], color="k", lw=1.2, ls=ls, label=side) for side, ls in _SIDE_STYLES.items()]
    handles.append(Line2D([], [], color="k", lw=0.9, ls=":", label="URDF joint range"))
    if spans:
        handles.append(Patch(color=_DS_COLOUR, label="double support"))
    _fig_legend(fig, handles, ncols=_legend_columns(len(handles), len(JOINT_KINDS)))
    return fig


# --- files ------------------------------------------------------------------------------------


def figure_makers(
    results: Sequence[CaseResult], robot: Robot | None = None
) -> dict[str, Callable[[], Figure]]:
    """File name of :data:`FIGURE_FILES` -> a function that builds that figure of ``results``."""
    cases = _check_results(results)
    robot = _robot(robot)
    return {
        "fig4_support_area.png": lambda: fig4_support_area(cases, robot),
        "fig6_zmp.png": lambda: fig6_zmp(cases),
        "fig7_stick_figures.png": lambda: fig7_stick_figures(cases, robot),
        "fig8_angular_velocities.png": lambda: fig8_velocities(cases),
        "fig9_torques.png": lambda: fig9_torques(cases),
        "joint_angles.png": lambda: fig_joint_angles(cases, robot),
    }


def write_figures(
    results: Sequence[CaseResult], out_dir: str | os.PathLike[str], robot: Robot | None = None
) -> list[Path]:
    """Write the figures of :data:`FIGURE_FILES` as PNG into ``out_dir`` (created); return their paths.

    Each file is written to a temporary name and renamed, so a failure leaves no
    truncated PNG under a final name.
    """
    makers = figure_makers(results, robot)
    out = make_folder(out_dir)
    paths = []
    for name in FIGURE_FILES:
        fig = makers[name]()
        try:
            path = write_figure(fig, out / name, dpi=DPI, format="png")
        finally:
            fig.clear()
        paths.append(path)
    return paths
