"""The robustness sample spreads over the admissible region, the toe preset acts, the monotone hip goes forward."""

from __future__ import annotations

import json

import numpy as np
import pytest

from heubr_gait.analysis.cases import PAPER_CASES, paper_cases
from heubr_gait.analysis.comparison import Case, CaseResult, check_case_result, run_case
from heubr_gait.dynamics.inverse import cycle_dynamics_batch
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import PRESETS
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.planning.cycle import plan_cycle, plan_cycles, plan_state
from heubr_gait.robots import load_limits, robot
from heubr_gait.studies.case_records import hip_backward_m
from heubr_gait.studies.parameter_sets import (
    BC_FIELDS,
    DEFAULT_PATH,
    PAPER_STATED_BC,
    BCSearch,
    draw_a_sets,
    load_parameter_sets,
    paper_cases_for_set,
    search_box,
    toe_at_lift_off,
    walk_sample,
)
from heubr_gait.studies.robustness import ROBUSTNESS_DT_S, robustness_info
from support.paths import ROOT

SETS = load_parameter_sets()
DATA = json.loads(DEFAULT_PATH.read_text())
SEARCH = BCSearch(**DATA["search"])
INFO = robustness_info(SETS, ROBUSTNESS_DT_S)
TD_A = PRESETS["A_D0.5"][1].Td


def test_the_sample_has_at_least_50_sets_per_gait_and_the_robustness_uses_50() -> None:
    assert len(SETS.sets["BC"]) >= 50 and len(SETS.sets["A"]) >= 50
    assert INFO["sets"] == SETS.n_sets >= 50
    assert [c.name for c in paper_cases_for_set(SETS, 0)] == list(PAPER_CASES)  # not the toe preset


def test_the_reported_spread_is_each_parameters_least_and_largest_value_inside_the_box() -> None:
    spread, box = INFO["spread"], search_box(SEARCH)
    assert set(spread) == set(BC_FIELDS) | {"Th", "clearance"}
    box = {**box, "Th": (0.3 * TD_A, 0.7 * TD_A), "clearance": (0.02, 0.08)}
    for field, (lo, hi) in box.items():
        gait = "A" if field in ("Th", "clearance") else "BC"
        values = [s[field] for s in SETS.sets[gait][: SETS.n_sets]]
        assert spread[field] == {"min": min(values), "max": max(values)}
        assert lo <= spread[field]["min"] < spread[field]["max"] <= hi, field
        # not degenerate: every parameter moves over at least 5 % of its range in the box
        assert spread[field]["max"] - spread[field]["min"] >= 0.05 * (hi - lo), field


def test_the_sample_includes_c_with_a_deep_toe_bend_at_lift_off() -> None:
    toe = [toe_at_lift_off(GaitParameters(**PAPER_STATED_BC, **v)) for v in SETS.sets["BC"]]
    assert INFO["c_toe_at_lift_off_rad"] == {"min": min(toe), "max": max(toe)}
    assert min(toe) < -1.0  # docs/gaits.md: down to -1.12 rad
    assert sum(t < -0.5 for t in toe) == 22 and sum(t < -1.0 for t in toe) == 4  # docs/gaits.md


def _results(gait: str, values: list[dict[str, float]]) -> list[CaseResult]:
    rob = robot("heubr1")
    params = [PRESETS[f"{gait}_D0.5"][1].replace(**v) for v in values]
    cycles = plan_cycles(gait, params, dt=1e-3, robot=rob)
    dynamics = cycle_dynamics_batch(cycles, friction=load_limits().friction)
    return [CaseResult(Case(gait, gait, p), c, d, rob) for p, c, d in zip(params, cycles, dynamics, strict=True)]


@pytest.mark.parametrize("gait", ["B", "C"])
def test_every_bc_set_of_the_sample_is_within_every_limit_at_1_ms(gait: str) -> None:
    limits = load_limits()
    for i, result in enumerate(_results(gait, SETS.sets["BC"])):
        check = check_case_result(result, limits)
        assert check.feasible, (gait, i, check.worst())


@pytest.mark.slow
def test_the_sample_is_deterministic_a_rerun_of_the_walk_gives_its_first_sets() -> None:
    rob = robot("heubr1")
    starts = [DATA[name] for name in DATA["walk_starts"]]
    assert walk_sample(rob, starts, SEARCH, n_sets=4)[0] == SETS.sets["BC"][:4]
    a_cases = {name: PRESETS[name][1] for name in ("A_D0.3", "A_D0.5")}
    assert draw_a_sets(rob, 4, SEARCH.seed, a_cases)[0] == SETS.sets["A"][:4]


def test_the_search_refuses_a_negative_pitch_floor() -> None:
    with pytest.raises(InvalidParameter, match="min_rear_pitch_at_Th = -0.1 .*0 <= min_rear_pitch_at_Th"):
        BCSearch(min_rear_pitch_at_Th=-0.1)


# ---------------------------------------------------------------- the toe preset


def test_the_toe_preset_is_the_toe_searchs_set_rounded_and_not_a_paper_case() -> None:
    gait, p = PRESETS["C_D0.5_toe"]
    assert gait == "C" and "C_D0.5_toe" not in PAPER_CASES
    assert "C_D0.5_toe" not in [c.name for c in paper_cases()]
    for field in BC_FIELDS:
        assert getattr(p, field) == round(SETS.preset_toe[field], 4), field  # type: ignore[index]
    for field, value in PAPER_STATED_BC.items():
        assert getattr(p, field) == value


def test_the_toe_preset_is_within_every_limit_and_its_toe_bends_by_1_175_rad_at_lift_off() -> None:
    gait, params = PRESETS["C_D0.5_toe"]
    result = run_case(Case("C_D0.5_toe", gait, params))
    check = check_case_result(result, load_limits())
    assert check.feasible, check.worst()
    assert check.min_zmp_margin_m == pytest.approx(0.0251, abs=5e-5)  # docs/gaits.md: 25.1 mm
    assert check.usage["right_toe_joint position"] == pytest.approx(0.979, abs=5e-4)
    toe = result.cycle.q[:, 3 + 7]  # right toe joint
    assert toe.min() == pytest.approx(-1.1753, abs=5e-5) and result.cycle.t[np.argmin(toe)] == 1.0
    assert toe_at_lift_off(params) == pytest.approx(-1.1753, abs=5e-5)
    # the preset C_D0.5 beside it: its toe bends 0.287 rad at most, 0.048 rad at lift-off
    assert toe_at_lift_off(PRESETS["C_D0.5"][1]) == pytest.approx(-0.0479, abs=5e-5)


# ---------------------------------------------------------------- the hip


def test_the_periodic_hip_of_a_d0_3_moves_29_mm_backwards() -> None:
    result = run_case(Case("A_D0.3", *PRESETS["A_D0.3"]), dt=1e-3)
    assert hip_backward_m(result) == pytest.approx(0.0289, abs=5e-5)
    assert result.cycle.v[:, 0].min() == pytest.approx(-0.075, abs=1e-6)
    assert hip_backward_m(run_case(Case("C_D0.5", *PRESETS["C_D0.5"]), dt=1e-3)) == 0.0


def test_the_monotone_hip_of_a_d0_3_never_moves_backwards_and_forward_in_double_support() -> None:
    gait, p = PRESETS["A_D0.3"]
    params = p.replace(hip_path="monotone")
    result = run_case(Case("A_D0.3", gait, params), dt=1e-3)
    t, vx = result.cycle.t, result.cycle.v[:, 0]
    assert hip_backward_m(result) < 1e-12
    assert vx.min() > -1e-12
    inside = (t > 0.01) & (t < params.Td - 0.01)
    assert vx[inside].min() > 0.0  # forward in double support
    # the knots of eq. (3) are the paper's: at Td and Tc the hip is at the same place, so it stands still between
    single = t >= params.Td
    assert np.abs(vx[single]).max() < 1e-12
    hip = plan_state(gait, params, np.array([0.0, params.th, params.Td]))[0][:, 0]
    periodic = plan_state(gait, p, np.array([0.0, p.th, p.Td]))[0][:, 0]
    assert np.allclose(hip, periodic, atol=1e-12, rtol=0)


def test_the_monotone_hip_is_c2_finite_differences_of_q_agree_at_the_knots() -> None:
    gait, p = PRESETS["A_D0.3"]
    params = p.replace(hip_path="monotone")
    h = 1e-4
    extra = 0.1 * params.th  # the C2 pieces' extra knots sit 0.1 of the interval in
    for tk in (0.0, extra, params.th, params.Td - extra, params.Td, params.Td + 0.1, params.Tc - 0.1):
        ts = tk + h * np.arange(-2, 3)
        q, v, a = plan_state(gait, params, ts)
        x = q[:, 0]
        # velocity: the central difference and the planned velocity agree; the one-sided ones on each side too
        assert (x[3] - x[1]) / (2 * h) == pytest.approx(v[2, 0], abs=1e-6)
        assert (x[2] - x[1]) / h == pytest.approx((x[3] - x[2]) / h, abs=1e-3)
        # acceleration: the second differences left and right of the knot agree (no jump)
        left, right = (x[2] - 2 * x[1] + x[0]) / h**2, (x[4] - 2 * x[3] + x[2]) / h**2
        assert left == pytest.approx(right, abs=5e-3)
        assert (x[3] - 2 * x[2] + x[1]) / h**2 == pytest.approx(a[2, 0], abs=5e-3)


def test_the_default_hip_path_is_the_periodic_spline_exactly() -> None:
    gait, p = PRESETS["A_D0.3"]
    assert p.hip_path == "periodic"
    assert np.array_equal(plan_cycle(gait, p).q, plan_cycle(gait, p.replace(hip_path="periodic")).q)


def test_an_unknown_hip_path_is_refused_with_the_valid_ones() -> None:
    with pytest.raises(InvalidParameter, match=r"hip_path = 'forward'.*\['periodic', 'monotone'\]"):
        PRESETS["A_D0.3"][1].replace(hip_path="forward")


def test_report_json_gives_each_case_its_hip_backward_excursion() -> None:
    from heubr_gait.reports.compare import case_record

    result = run_case(Case("A_D0.3", *PRESETS["A_D0.3"]), dt=1e-3)
    record = case_record(result)
    assert record["hip_backward_m"] == hip_backward_m(result) > 0.02
    x = result.cycle.q[:, 0]
    k = int(np.argmax(x))  # in single support, past the stance ankle; then it falls back before Tc
    assert record["hip_backward_m"] == pytest.approx(x[k] - x[k:].min(), abs=1e-12)


def test_the_toe_case_file_runs_the_toe_preset_beside_the_presets() -> None:

    from heubr_gait.analysis.cases import load_cases

    path = ROOT / "examples" / "toe_acting.toml"
    cases = {c.name: c for c in load_cases(path)}
    assert list(cases) == ["A_D0.5", "B_D0.5", "C_D0.5", "C_D0.5_toe"]
    for name, case in cases.items():
        assert (case.gait, case.params) == PRESETS[name], name


def test_the_hip_case_file_gives_a_d0_3_the_monotone_hip_and_the_rest_as_presets() -> None:

    from heubr_gait.analysis.cases import load_cases

    path = ROOT / "examples" / "hip_monotone.toml"
    cases = {c.name: c for c in load_cases(path)}
    assert list(cases) == list(PAPER_CASES)
    assert cases["A_D0.3"].params == PRESETS["A_D0.3"][1].replace(hip_path="monotone")
    for name in PAPER_CASES[1:]:
        assert (cases[name].gait, cases[name].params) == PRESETS[name], name


def test_a_batch_may_mix_hip_paths_and_equals_planning_one_by_one() -> None:
    gait, p = PRESETS["A_D0.3"]
    params = [p, p.replace(hip_path="monotone"), p.replace(D=0.28, hip_path="monotone"), p.replace(D=0.28)]
    for cycle, one in zip(plan_cycles(gait, params), params, strict=True):
        assert np.array_equal(cycle.q, plan_cycle(gait, one).q)
        assert np.array_equal(cycle.a, plan_cycle(gait, one).a)
