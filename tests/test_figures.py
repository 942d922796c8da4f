"""The figures module draws and writes the paper's figures from case results (synthetic data here)."""

from __future__ import annotations

import re
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.robots.params import JOINT_NAMES
from heubr_gait.viz import figures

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


@pytest.mark.slow
def test_write_figures_writes_the_five_named_pngs(written):
    paths, _ = written
    assert [p.name for p in paths] == list(figures.FIGURE_FILES)
    assert [p.name for p in sorted(paths[0].parent.iterdir())] == sorted(figures.FIGURE_FILES)


@pytest.mark.parametrize("index", range(5))
@pytest.mark.slow
def test_each_png_is_valid_wide_and_not_blank(written, index):
    path = written[0][index]
    with Image.open(path) as im:
        assert im.format == "PNG"
        assert im.width > 400 and im.height > 200
        colours = im.convert("RGB").getcolors(maxcolors=1 << 20)
    assert colours is not None and len(colours) > 20


def _labels_have_units(fig: Figure) -> None:
    for ax in fig.axes:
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
    assert len(fig.axes) == 3
    _labels_have_units(fig)
    for ax in fig.axes:
        assert ax.get_aspect() == 1.0
        assert len(ax.lines) > 20 * 4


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
