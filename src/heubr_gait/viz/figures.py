"""The paper's figures 4, 6, 7, 8 and 9 redrawn from our cases.

Every ``fig*`` function takes a sequence of :class:`~heubr_gait.analysis.comparison.CaseResult` and
returns a :class:`matplotlib.figure.Figure` built with the object API (no ``pyplot``: nothing shown,
nothing leaked); :func:`write_figures` saves them as PNG files under the names of ``docs/outputs.md``.

- Fig. 4, :func:`fig4_support_area`: the support interval x [m] (from the front heel at t = 0) over t [s];
- Fig. 6, :func:`fig6_zmp`: the ZMP x [m] inside the support interval over t [s], samples outside it or
  with no valid force split in red, the smallest margin annotated;
- Fig. 7, :func:`fig7_stick_figures`: stick figures every ~0.1 s, earlier poses fainter;
- Figs. 8 and 9, :func:`fig8_velocities`, :func:`fig9_torques`: joint velocities [rad/s] and torques
  [N m] of both legs (left solid, right dashed); a locked joint has no velocity (Fig. 8 omits it) and
  its torque is a reaction (Fig. 9 draws it thin and grey).

Double support is shaded light grey in every time plot; panels per case lie on at most 3 columns.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.io.files import write_figure
from heubr_gait.robots.params import JOINT_KINDS, JOINT_NAMES, SIDES

if TYPE_CHECKING:
    import pinocchio as pin

    from heubr_gait.analysis.comparison import CaseResult

DPI = 110
"""Resolution of the written PNG files [dots per inch]."""

FIGURE_FILES: tuple[str, ...] = (
    "fig4_support_area.png",
    "fig6_zmp.png",
    "fig7_stick_figures.png",
    "fig8_angular_velocities.png",
    "fig9_torques.png",
)
"""File names written by :func:`write_figures`, in order."""

STICK_PERIOD_S = 0.1
"""Time between two stick figures in Fig. 7 [s]."""

MAX_STICK_POSES = 25
"""At most this many stick figures per case in Fig. 7."""

MAX_LINE_POINTS = 1000
"""Time series longer than this are drawn with a stride (drawing speed only)."""

_PANEL_SIZE_IN = (5.2, 3.1)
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
    """A constrained-layout figure with exactly ``n`` axes on a grid (unused cells removed)."""
    nrows, ncols = _grid(n)
    fig = Figure(figsize=(panel_size[0] * ncols, panel_size[1] * nrows + extra_height), layout="constrained")
    grid = fig.subplots(nrows, ncols, squeeze=False)
    axes = list(grid.ravel())
    for ax in axes[n:]:
        fig.delaxes(ax)
    return fig, axes[:n]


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


def _front_heel_x(q0: np.ndarray, robot: pin.RobotWrapper | None) -> float:
    """The x [m] of the heel further forward at configuration ``q0``."""
    from heubr_gait.viz.plotting import stick_points

    pts = stick_points(np.asarray(q0, dtype=float), robot)
    return float(max(pts["left_heel"][0], pts["right_heel"][0]))


def _robot(robot: pin.RobotWrapper | None) -> pin.RobotWrapper:
    if robot is not None:
        return robot
    from heubr_gait.robots.model import load

    return load()


# --- Fig. 4 -----------------------------------------------------------------------------------


def fig4_support_area(results: Sequence[CaseResult], robot: pin.RobotWrapper | None = None) -> Figure:
    """Fig. 4: the support interval over one cycle, one panel per distinct gait.

    Each panel draws the first case of its gait: the interval
    ``[support_min_x, support_max_x]`` shifted by the front heel's x at t = 0
    (horizontal, [m]) against t (vertical, [s]), with double support shaded and
    every phase labelled. Dotted lines mark the front heel (x = 0) and, when the
    case has a step length ``D``, the next foothold (x = D).
    """
    cases = _check_results(results)
    first_of_gait: dict[str, CaseResult] = {}
    for r in cases:
        first_of_gait.setdefault(str(r.case.gait), r)
    gaits = sorted(first_of_gait)
    n = len(gaits)
    fig = Figure(figsize=(3.6 * n + 0.4, 4.4), layout="constrained")
    axes = list(np.atleast_1d(fig.subplots(1, n, sharey=True, squeeze=False)).ravel())
    robot = _robot(robot)
    for ax, gait in zip(axes, gaits, strict=True):
        r = first_of_gait[gait]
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
        d = getattr(r.case.params, "D", None)
        if isinstance(d, int | float) and math.isfinite(d):
            ax.axvline(float(d), color="k", ls=":", lw=0.8)
            ax.text(float(d), 1.0, " D", transform=ax.get_xaxis_transform(), ha="left", va="bottom", fontsize=8)
        ax.text(0.0, 1.0, "heel ", transform=ax.get_xaxis_transform(), ha="right", va="bottom", fontsize=8)
        _label_phases(ax, spans, vertical_time=True)
        ax.set_ylim(float(t[0]), spans[-1][2] if spans else float(t[-1]))
        ax.set_xlabel("x relative to the front heel at t = 0 [m]")
        ax.set_title(f"gait {gait} ({r.case.name})", pad=14)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("t [s]")
    for ax in axes[1:]:
        ax.set_ylabel("t [s]")
        ax.tick_params(labelleft=True)
    fig.legend(
        handles=[
            Patch(color=_SUPPORT_COLOUR, label="support interval"),
            Patch(color=_DS_COLOUR, label="double support (DS)"),
        ],
        loc="outside lower center",
        ncols=2,
        frameon=False,
    )
    fig.suptitle("Fig. 4  Support interval over one cycle")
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
        pad = 0.08 * float(np.nanmax(hi) - np.nanmin(lo) or 1.0)
        ax.set_ylim(
            float(min(np.nanmin(lo), np.nanmin(zmp))) - pad, float(max(np.nanmax(hi), np.nanmax(zmp))) + 2 * pad
        )
        verdict = "stable" if stable else f"UNSTABLE ({int(bad.sum())} samples)"
        ax.set_title(f"{_title(r)}: {verdict}", color="k" if stable else "red")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("x [m]")
        ax.grid(alpha=0.3)
    fig.legend(
        handles=[
            Line2D([], [], color="k", lw=1.4, label="ZMP (momentum rate)"),
            Line2D([], [], color="0.3", lw=0.8, ls=":", label="CoP (contact forces)"),
            Patch(color=_SUPPORT_COLOUR, label="support interval"),
            Patch(color=_DS_COLOUR, label="double support"),
            Line2D([], [], ls="none", marker=".", color="red", label="outside support / no valid split"),
        ],
        loc="outside lower center",
        ncols=_legend_columns(5, len(cases)),
        frameon=False,
        fontsize=9,
    )
    fig.suptitle("Fig. 6  ZMP in the support interval")
    return fig


# --- Fig. 7 -----------------------------------------------------------------------------------


def _stick_indices(t: np.ndarray) -> np.ndarray:
    """Sample indices every ~:data:`STICK_PERIOD_S` over the cycle, at most :data:`MAX_STICK_POSES`, last included."""
    span = float(t[-1] - t[0])
    n = min(MAX_STICK_POSES, max(2, int(round(span / STICK_PERIOD_S)) + 1))
    idx = np.searchsorted(t, np.linspace(float(t[0]), float(t[-1]), n))
    return np.unique(np.clip(idx, 0, t.size - 1))


def fig7_stick_figures(results: Sequence[CaseResult], robot: pin.RobotWrapper | None = None) -> Figure:
    """Fig. 7: stick figures of each case's cycle every ~0.1 s, earlier poses fainter; x, z [m], equal aspect."""
    from heubr_gait.viz.plotting import draw_ground, draw_stick_figure

    cases = _check_results(results)
    robot = _robot(robot)
    fig, axes = _panel_figure(len(cases), panel_size=(5.2, 3.6), extra_height=0.4)
    for ax, r in zip(axes, cases, strict=True):
        t = np.asarray(r.cycle.t, dtype=float)
        q = np.asarray(r.cycle.q, dtype=float)
        idx = _stick_indices(t)
        alphas = np.linspace(0.15, 1.0, idx.size)
        for j, (i, a) in enumerate(zip(idx, alphas, strict=True)):
            draw_stick_figure(ax, q[i], robot, alpha=float(a), lw=2.0 if j == idx.size - 1 else 1.2)
        x0, x1 = ax.dataLim.x0, ax.dataLim.x1
        draw_ground(ax, x0 - 0.1, x1 + 0.1)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"{_title(r)}: {idx.size} poses, t = {t[idx[0]]:.2f}-{t[idx[-1]]:.2f} s", fontsize=10)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.grid(alpha=0.3)
    fig.legend(
        handles=[
            Line2D([], [], color=(0.20, 0.40, 0.80), lw=2, label="left leg"),
            Line2D([], [], color=(0.90, 0.50, 0.15), lw=2, label="right leg"),
            Line2D([], [], color=(0.45, 0.47, 0.52), lw=4, label="trunk"),
            Line2D([], [], color="k", lw=2, alpha=0.2, label=f"earlier (every ~{STICK_PERIOD_S:g} s)"),
        ],
        loc="outside lower center",
        ncols=_legend_columns(4, len(cases)),
        frameon=False,
        fontsize=9,
    )
    fig.suptitle("Fig. 7  Stick figures of one cycle")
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
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncols=_legend_columns(len(handles), len(cases)),
        frameon=False,
        fontsize=9,
    )
    fig.suptitle(title)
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


# --- files ------------------------------------------------------------------------------------


def write_figures(
    results: Sequence[CaseResult], out_dir: str | os.PathLike[str], robot: pin.RobotWrapper | None = None
) -> list[Path]:
    """Write the five figures of :data:`FIGURE_FILES` as PNG into ``out_dir`` (created); return their paths.

    Each file is written to a temporary name and renamed, so a failure leaves no
    truncated PNG under a final name.
    """
    cases = _check_results(results)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    robot = _robot(robot)
    makers: list[Callable[[], Figure]] = [
        lambda: fig4_support_area(cases, robot),
        lambda: fig6_zmp(cases),
        lambda: fig7_stick_figures(cases, robot),
        lambda: fig8_velocities(cases),
        lambda: fig9_torques(cases),
    ]
    paths = []
    for name, make in zip(FIGURE_FILES, makers, strict=True):
        fig = make()
        try:
            path = write_figure(fig, out / name, dpi=DPI, format="png")
        finally:
            fig.clear()
        paths.append(path)
    return paths
