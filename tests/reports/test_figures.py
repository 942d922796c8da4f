"""The figures module draws and writes the paper's figures from case results (synthetic data here)."""

from __future__ import annotations

import re
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.reports import figures
from heubr_gait.robots.params import JOINT_NAMES

UNIT_IN_BRACKETS = re.compile(r"\[[^\]]+\]")
FOOT_ON_GROUND_Z = 1.0 + 0.2 * np.sin(0.4636)  # hip height with straight legs and flat feet [m]


def fake_result(
    name: str, gait: str, step: float, n: int = 2000, tc: float = 2.0, locked_toes: bool = False, unstable: bool = False
) -> Any:
    """A CaseResult look-alike: the zero configuration walking forward, sinusoidal joints, ZMP in the support."""
    t = np.arange(n) * (tc / n)
    w = 2 * np.pi / tc
    q = np.zeros((n, 11))
    v = np.zeros((n, 11))
    a = np.zeros((n, 11))
    q[:, 0], v[:, 0] = step * t / tc, step / tc
    q[:, 1] = FOOT_ON_GROUND_Z
    for j in range(8):
        amp = 0.3 if j % 4 != 3 or not locked_toes else 0.0
        q[:, 3 + j] = amp * np.sin(w * t + j)
        v[:, 3 + j] = amp * w * np.cos(w * t + j)
        a[:, 3 + j] = -amp * w**2 * np.sin(w * t + j)
    phase = np.where(t < 0.5 * tc, "DS", "SS")
    contacts = np.ones((n, 6), dtype=bool)
    contacts[phase == "SS", 3:] = False
    lo = q[:, 0] - 0.18 - np.where(phase == "DS", step, 0.0)
    hi = q[:, 0] + 0.23
    zmp = 0.5 * (lo + hi) + 0.05 * np.sin(3 * w * t)
    if unstable:
        zmp[1500:1600] = hi[1500:1600] + 0.02
    margin = np.minimum(zmp - lo, hi - zmp)
    valid = np.ones(n, dtype=bool)
    if unstable:
        valid[1200:1250] = False
    tau = 20 * np.sin(w * t[:, None] + np.arange(8)[None, :])
    locked = ("left_toe_joint", "right_toe_joint") if locked_toes else ()
    cycle = SimpleNamespace(
        gait=gait,
        params=SimpleNamespace(D=step),
        t=t,
        q=q,
        v=v,
        a=a,
        phase=phase,
        contacts=contacts,
        support_min_x=lo,
        support_max_x=hi,
        discontinuities=(),
        locked_joints=locked,
    )
    dynamics = SimpleNamespace(
        t=t,
        q=q,
        v=v,
        a=a,
        tau=tau,
        contact_forces=np.zeros((n, 6, 2)),
        contacts=contacts,
        zmp_x=zmp,
        cop_x=zmp + 0.002,
        com=np.stack([q[:, 0], np.full(n, 0.9)], axis=1),
        support_min_x=lo,
        support_max_x=hi,
        margin_m=margin,
        valid=valid,
        locked_joints=locked,
    )
    case = SimpleNamespace(name=name, gait=gait, params=SimpleNamespace(D=step))
    return SimpleNamespace(case=case, cycle=cycle, dynamics=dynamics)


def four_cases() -> list[Any]:
    return [
        fake_result("A_D0.3", "A", 0.3, locked_toes=True),
        fake_result("A_D0.5", "A", 0.5, locked_toes=True, unstable=True),
        fake_result("B_D0.5", "B", 0.5, locked_toes=True),
        fake_result("C_D0.5", "C", 0.5),
    ]


def test_fake_results_have_the_shapes_of_case_results():
    r = fake_result("x", "A", 0.3)
    assert r.cycle.q.shape == (2000, 11) and r.dynamics.tau.shape == (2000, 8)
    assert len(JOINT_NAMES) == 8
    assert np.all(r.dynamics.margin_m >= 0)


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[Path], float]:
    out = tmp_path_factory.mktemp("figs") / "figures"
    start = time.perf_counter()
    paths = figures.write_figures(four_cases(), out)
    return paths, time.perf_counter() - start


PAPER_FIGURES = (
    "fig4_support_area.png",
    "fig6_zmp.png",
    "fig7_stick_figures.png",
    "fig8_angular_velocities.png",
    "fig9_torques.png",
)


@pytest.mark.slow
def test_write_figures_writes_the_paper_s_five_named_pngs_then_the_joint_angles(written):
    paths, _ = written
    assert [p.name for p in paths] == list(figures.FIGURE_FILES)
    assert [p.name for p in sorted(paths[0].parent.iterdir())] == sorted(figures.FIGURE_FILES)
    assert figures.FIGURE_FILES == (*PAPER_FIGURES, "joint_angles.png")


@pytest.mark.parametrize("index", range(len(figures.FIGURE_FILES)))
@pytest.mark.slow
def test_each_png_is_valid_wide_and_not_blank(written, index):
    path = written[0][index]
    with Image.open(path) as im:
        assert im.format == "PNG"
        assert im.width > 400 and im.height > 200
        colours = im.convert("RGB").getcolors(maxcolors=1 << 20)
    assert colours is not None and len(colours) > 20


def panels(fig: Figure) -> list[Any]:
    """The figure's panels: its axes without a colour bar's (matplotlib labels those ``<colorbar>``)."""
    return [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]


def _labels_have_units(fig: Figure) -> None:
    for ax in panels(fig):
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            assert label, f"empty axis label on {ax.get_title()!r}"
            assert UNIT_IN_BRACKETS.search(label), f"no [unit] in {label!r}"


@pytest.mark.parametrize("n_cases", [1, 2, 3, 4, 5, 6])
@pytest.mark.parametrize(
    "make", [figures.fig6_zmp, figures.fig8_velocities, figures.fig9_torques], ids=["fig6", "fig8", "fig9"]
)
def test_per_case_figures_have_one_labelled_panel_per_case(make, n_cases):
    cases = [
        fake_result(f"case{i}", "ABC"[i % 3], 0.3 + 0.05 * i, n=400, locked_toes=i % 2 == 0) for i in range(n_cases)
    ]
    fig = make(cases)
    assert isinstance(fig, Figure)
    assert len(fig.axes) == n_cases
    assert [ax.get_title().split(" ")[0] for ax in fig.axes] == [c.case.name for c in cases]
    _labels_have_units(fig)


def test_stick_figures_have_one_equal_aspect_panel_per_case():
    cases = four_cases()[:3]
    fig = figures.fig7_stick_figures(cases)
    assert len(panels(fig)) == 3
    _labels_have_units(fig)
    for ax in panels(fig):
        assert ax.get_aspect() == 1.0
        # a pose every 0.2 s over Tc = 2 s, the last included: 11 poses of 7 sticks (2 x 3 per leg, the trunk)
        assert len([ln for ln in ax.lines if len(ln.get_xdata()) >= 2 and ln.get_linestyle() != "-."]) >= 11 * 7


def test_stick_figures_share_one_x_and_z_range_and_colour_each_pose_by_its_time_on_a_bar_in_s():
    # two steps, 0.3 and 0.5 m: the panel of the shorter one would be narrower on its own
    cases = [fake_result("A_D0.3", "A", 0.3, locked_toes=True), fake_result("C_D0.5", "C", 0.5)]
    fig = figures.fig7_stick_figures(cases)
    drawn(fig)
    top, bottom = panels(fig)
    assert top.get_xlim() == bottom.get_xlim() and top.get_ylim() == bottom.get_ylim()
    lo, hi = top.get_xlim()
    for ax in (top, bottom):
        x_lo, x_hi = panel_data_range(ax, 0)
        assert lo <= x_lo and x_hi <= hi  # every pose inside the common range
    assert panel_data_range(top, 0) != pytest.approx(panel_data_range(bottom, 0))  # the ranges differ in the data
    (bar,) = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert UNIT_IN_BRACKETS.search(bar.get_xlabel()) and bar.get_xlabel().startswith("t [s]")
    assert bar.get_xlim() == pytest.approx((0.0, 2.0 - 2.0 / 2000))  # the cycles' time, one scale for both
    # each pose's sticks share one colour, and the colours run through the colour map with time
    colours = {tuple(ln.get_color()) for ln in top.lines if len(ln.get_xdata()) >= 2 and ln.get_linewidth() > 1.0}
    assert len(colours) == 11


def test_support_area_has_one_panel_per_distinct_gait():
    fig = figures.fig4_support_area(four_cases())
    assert len(fig.axes) == 3
    assert [ax.get_title()[:6] for ax in fig.axes] == ["gait A", "gait B", "gait C"]
    _labels_have_units(fig)


def test_torque_figure_labels_locked_joints_as_reactions():
    fig = figures.fig9_torques(four_cases()[:2])
    labels = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert "reaction (locked)" in labels


def test_velocity_figure_omits_locked_joints_with_a_note():
    fig = figures.fig8_velocities([fake_result("A", "A", 0.3, n=200, locked_toes=True)])
    (ax,) = fig.axes
    assert len([ln for ln in ax.lines if len(ln.get_xdata()) > 2]) == 6
    assert any("locked" in t.get_text() for t in ax.texts)


def test_no_results_is_an_invalid_parameter():
    with pytest.raises(InvalidParameter, match="results"):
        figures.fig6_zmp([])


# --- shared scales, Fig. 4's cases, the joint angles, titles and legends that fit ------------------------------


def drawn(fig: Figure) -> Any:
    """Draw ``fig`` (constrained layout and aspect applied) and return its renderer."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def panel_data_range(ax: Any, axis: int) -> tuple[float, float]:
    """The smallest and largest coordinate along ``axis`` (0 x, 1 y) of the panel's curves of more than 2 points."""
    values = [np.asarray(ln.get_xydata())[:, axis] for ln in ax.lines if len(ln.get_xdata()) > 2]
    return float(min(v.min() for v in values)), float(max(v.max() for v in values))


def scaled(result: Any, factor: float) -> Any:
    """``result`` with its joint velocities and torques times ``factor``."""
    result.cycle.v = result.cycle.v * factor
    result.dynamics.tau = result.dynamics.tau * factor
    return result


@pytest.mark.parametrize(
    "name",
    # the stick figures take over 1.5 s on a loaded machine
    [pytest.param(n, marks=pytest.mark.slow) if n == "fig7_stick_figures.png" else n for n in figures.FIGURE_FILES],
)
def test_the_panels_of_every_figure_share_y_limits_that_hold_every_panel_s_curves(name):
    cases = four_cases()
    cases[3] = scaled(cases[3], 4.0)  # one case with 4 times the velocities and torques of the others
    fig = figures.figure_makers(cases)[name]()
    drawn(fig)
    limits = {ax.get_ylim() for ax in panels(fig)}
    assert len(panels(fig)) >= 3 and len(limits) == 1, limits
    ((y_lo, y_hi),) = limits
    for ax in panels(fig):
        lo, hi = panel_data_range(ax, 1)
        assert y_lo <= lo and hi <= y_hi, (ax.get_title(), lo, hi, limits)


@pytest.mark.parametrize("make", [figures.fig8_velocities, figures.fig9_torques], ids=["fig8", "fig9"])
def test_a_small_panel_is_drawn_on_the_scale_of_the_largest(make):
    small, large = fake_result("small", "A", 0.3, n=400), scaled(fake_result("large", "C", 0.5, n=400), 4.0)
    fig = make([small, large])
    ax_small, ax_large = fig.axes
    assert ax_small.get_ylim() == ax_large.get_ylim()
    # the small panel's curves fill about a quarter of the common scale
    span = np.subtract(*ax_small.get_ylim()[::-1])
    small_span = np.subtract(*panel_data_range(ax_small, 1)[::-1])
    large_span = np.subtract(*panel_data_range(ax_large, 1)[::-1])
    assert large_span == pytest.approx(4.0 * small_span, rel=0.02)
    assert 0.2 < small_span / span < 0.3


def test_support_area_panels_share_both_axes():
    fig = figures.fig4_support_area(four_cases())
    drawn(fig)
    assert len({ax.get_xlim() for ax in fig.axes}) == 1 and len({ax.get_ylim() for ax in fig.axes}) == 1


def test_support_area_draws_gait_a_at_the_step_of_b_and_c():
    cases = four_cases()
    assert [(g, r.case.name, note) for g, r, note in figures.support_area_cases(cases)] == [
        ("A", "A_D0.5", ""),
        ("B", "B_D0.5", ""),
        ("C", "C_D0.5", ""),
    ]
    fig = figures.fig4_support_area(cases)
    titles = [ax.get_title().replace("\u00a0", " ") for ax in fig.axes]
    assert titles == ["gait A (A_D0.5, D = 0.5 m)", "gait B (B_D0.5, D = 0.5 m)", "gait C (C_D0.5, D = 0.5 m)"]
    # the rear end of the support in double support is at -(D + 0.18) m from the origin in the fake data: A and B alike
    rear = [panel_data_range(ax, 0)[0] for ax in fig.axes]
    assert rear[0] == pytest.approx(rear[1]) and rear[1] == pytest.approx(rear[2])


def test_support_area_without_a_at_the_step_of_b_and_c_draws_the_a_there_is_and_says_so():
    cases = [c for c in four_cases() if c.case.name != "A_D0.5"]
    chosen = figures.support_area_cases(cases)
    assert chosen[0][:1] == ("A",) and chosen[0][1].case.name == "A_D0.3"
    assert chosen[0][2] == "no gait A case at D = 0.5 m"
    fig = figures.fig4_support_area(cases)
    title = fig.axes[0].get_title().replace("\n", " ").replace("\u00a0", " ")
    assert title == "gait A (A_D0.3, D = 0.3 m: no gait A case at D = 0.5 m)"
    rear = [panel_data_range(ax, 0)[0] for ax in fig.axes]
    assert rear[0] - rear[1] == pytest.approx(0.2)  # 0.2 m less step behind the heel


def test_joint_angle_figure_has_one_panel_per_joint_kind_with_both_legs_of_every_case():
    cases = four_cases()
    fig = figures.fig_joint_angles(cases)
    assert [ax.get_title() for ax in fig.axes] == ["hip joints", "knee joints", "ankle joints", "toe joints"]
    _labels_have_units(fig)
    for ax in fig.axes:
        curves = [ln for ln in ax.lines if len(ln.get_xdata()) > 2]
        assert len(curves) == 2 * len(cases)
    ankle = fig.axes[2]
    kind = JOINT_NAMES.index("left_ankle_joint")
    stride = figures._stride(cases[0].cycle.t.size)  # 2000 samples drawn every 2nd
    np.testing.assert_allclose(ankle.lines[0].get_ydata(), cases[0].cycle.q[::stride, 3 + kind])
    # the URDF's ankle range, +-1.0 rad, drawn as two horizontal lines
    bounds = sorted(ln.get_ydata()[0] for ln in ankle.lines if len(ln.get_xdata()) == 2)
    assert bounds == pytest.approx([-1.0, 1.0])
    labels = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert [c.case.name for c in cases] == labels[: len(cases)] and "URDF joint range" in labels


def _bbox(artist: Any, renderer: Any) -> Any:
    return artist.get_window_extent(renderer)


def _inside(inner: Any, outer: Any) -> bool:
    return inner.x0 >= outer.x0 - 0.5 and inner.y0 >= outer.y0 - 0.5 and inner.x1 <= outer.x1 + 0.5 and (
        inner.y1 <= outer.y1 + 0.5
    )


@pytest.mark.parametrize("n_cases", [1, 2, pytest.param(4, marks=pytest.mark.slow)])  # four: over 1.5 s loaded
@pytest.mark.parametrize("name", figures.FIGURE_FILES)
def test_titles_and_legends_lie_inside_the_figure_and_do_not_overlap(name, n_cases):
    gaits = ["C", "A", "B", "C"]
    cases = [
        fake_result(f"C_a_rather_long_custom_case_name_{i}", gaits[i], 0.5, n=400, unstable=i == 0)
        for i in range(n_cases)
    ]
    fig = figures.figure_makers(cases)[name]()
    renderer = drawn(fig)
    page = fig.bbox
    texts = [fig._suptitle] + [ax.title for ax in fig.axes if ax.get_title()]
    assert fig.legends
    for artist in [*texts, *fig.legends]:
        assert _inside(_bbox(artist, renderer), page), (name, getattr(artist, "get_text", lambda: "legend")())
    boxes = [_bbox(t, renderer) for t in texts] + [_bbox(legend, renderer) for legend in fig.legends]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert not a.overlaps(b), (name, a, b)
    # no title runs over a panel's plotting area either
    for t in texts:
        for ax in fig.axes:
            assert not _bbox(t, renderer).overlaps(ax.get_window_extent(renderer)), (name, t.get_text())


def test_a_single_case_figure_s_legend_lies_inside_the_figure():
    fig = figures.fig6_zmp([fake_result("C_custom", "C", 0.5, n=400)])
    renderer = drawn(fig)
    (legend,) = fig.legends
    box = legend.get_window_extent(renderer)
    assert _inside(box, fig.bbox), (box, fig.bbox)
    assert box.y1 <= fig.axes[0].get_window_extent(renderer).y0  # below the panel, not over it
