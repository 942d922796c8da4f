"""Every claim of the paper recomputed from the CSVs a run wrote: windows, divergence, sizes, support areas."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from heubr_gait.analysis.claims import MUCH_THRESHOLD, TIE_TOLERANCE, size_class, verdict
from support.default_run import default_run_folder, report_and_series

A_ONLY_UNUSED = ("varphi1", "psi1", "phi1", "gamma", "foot_flat_fraction", "heel_off_fraction")


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, dict[str, dict[str, np.ndarray]], Path]:
    out = default_run_folder(tmp_path_factory)  # one run for this module and the other reading it
    report, series = report_and_series(out)
    return report, series, out


def _divergence(s: dict[str, np.ndarray], r: dict[str, np.ndarray]) -> np.ndarray:
    """From the first sample where the rear-foot modes differ to the subject's rear lift-off."""
    k0 = int(np.flatnonzero(s["mode_right"] != r["mode_right"])[0])
    k1 = k0 + int(np.flatnonzero(s["mode_right"][k0:] == "swing")[0])
    mask = np.zeros(len(s["t"]), bool)
    mask[k0:k1] = True
    return mask


def _mask(series: dict, name: str, window: str, other: str | None) -> np.ndarray:
    cols = series[name]
    if window == "double_support":
        return cols["phase"] == "DS"
    if window == "cycle":
        return np.ones(len(cols["t"]), bool)
    if window == "rear_stance":
        return cols["mode_right"] != "swing"
    assert window == "divergence" and other is not None
    return _divergence(cols, series[other])


def _joints(kind: str) -> list[str]:
    return [f"right_{kind[5:]}_joint"] if kind.startswith("rear_") else [f"left_{kind}_joint", f"right_{kind}_joint"]


def _figure(cols: dict[str, np.ndarray], m: np.ndarray, claim: dict) -> float:
    q = claim["quantity"]
    if q in ("support_area", "support_width"):
        w = (cols["support_max_x"] - cols["support_min_x"])[m]
        return float(w.sum() * (cols["t"][1] - cols["t"][0])) if q == "support_area" else float(w.mean())
    prefix = {"angle": "q_", "velocity": "v_", "torque": "tau_"}[q]
    values = []
    for j in _joints(claim["joint"]):
        x = np.abs(cols[prefix + j][m])
        values.append(x.max() if claim["statistic"] == "peak" else np.sqrt(np.mean(x**2)))
    return float(max(values))


def _comparisons(report: dict) -> list[dict]:
    kinds = ("angle", "velocity", "torque", "support_area", "support_width")
    return [c for c in report["claims"] if c["quantity"] in kinds and c["applicable"]]


def test_every_comparison_equals_its_figure_recomputed_from_the_csvs_in_its_window(run) -> None:
    report, series, _ = run
    claims = _comparisons(report)
    for c in claims:
        s = _figure(series[c["subject"]], _mask(series, c["subject"], c["window"], c["reference"]), c)
        r = _figure(series[c["reference"]], _mask(series, c["reference"], c["window"], c["subject"]), c)
        rel = (s - r) / r
        assert c["relative_difference"] == pytest.approx(rel, rel=1e-9, abs=1e-12), c["claim"]
        size = "tie" if abs(rel) <= 0.01 else ("marginal" if abs(rel) < 0.10 else "much")
        assert c["size"] == size
        right_way = rel < 0 if c["expected"] == "smaller" else rel > 0
        assert c["holds"] is (right_way and size != "tie" and (c["expected_size"] != "much" or size == "much"))
    by_window = {
        w: sum(c["window"] == w for c in claims) for w in ("double_support", "cycle", "rear_stance", "divergence")
    }
    # 9 + 9 peaks (A vs A, C vs A: ankle, knee, hip x angle, velocity, torque), B vs C's 2 rear-leg peaks over
    # double support and the rear stance, peak and RMS over the divergence, 2 support areas, 1 support width
    assert by_window == {"double_support": 22, "cycle": 18, "rear_stance": 2, "divergence": 5}
    assert {c["statistic"] for c in claims if c["window"] == "divergence"} == {"peak", "rms"}


def test_b_and_c_move_identically_before_the_divergence_window_which_runs_from_heel_off_to_lift_off(run) -> None:
    _, series, _ = run
    b, c = series["B_D0.5"], series["C_D0.5"]
    m = _divergence(c, b)
    k0 = int(np.argmax(m))
    t = c["t"]
    assert t[k0] == pytest.approx(0.318) and t[m][-1] == pytest.approx(0.999)  # heel-off 0.6352 Th; Td = 1 s
    assert c["mode_right"][k0] == "ball_tip" and b["mode_right"][k0] == "tip" and c["mode_right"][k0 - 1] == "flat"
    motion = [k for k in c if k[:2] in ("q_", "v_", "a_")]
    for k in motion:
        assert np.array_equal(c[k][:k0], b[k][:k0]), k
    assert any(c[k][k0] != b[k][k0] for k in motion)


def test_a_rear_leg_claim_is_evaluated_over_its_stance_never_its_swing(run) -> None:
    report, series, _ = run
    rear = [c for c in report["claims"] if c["joint"].startswith("rear_")]
    assert {c["window"] for c in rear} == {"double_support", "cycle", "rear_stance", "divergence"}
    for c in rear:
        if c["window"] == "cycle":
            assert c["applicable"] is False and c["holds"] is None and c["relative_difference"] is None
            assert c["evidence"].startswith("not applicable")
            continue
        for name in (c["subject"], c["reference"]):
            m = _mask(series, name, c["window"], c["reference"] if name == c["subject"] else c["subject"])
            assert m.any() and not np.any(series[name]["mode_right"][m] == "swing")


def test_size_classes_at_their_thresholds_and_much_needs_much() -> None:
    assert (TIE_TOLERANCE, MUCH_THRESHOLD) == (0.01, 0.10)
    assert [size_class(x) for x in (0.0, -0.01, 0.0100001, -0.0999, 0.10, -0.1, 2.0)] == [
        "tie", "tie", "marginal", "marginal", "much", "much", "much",
    ]  # fmt: skip
    assert verdict(-0.05, "smaller") is True and verdict(-0.05, "smaller", "much") is False
    assert verdict(-0.10, "smaller", "much") is True and verdict(0.10, "smaller", "much") is False
    assert verdict(-0.01, "smaller") is False and verdict(0.011, "larger") is True


def test_much_claims_with_a_marginal_size_do_not_hold(run) -> None:
    report, _, _ = run
    much = [c for c in report["claims"] if c["expected_size"] == "much" and c["applicable"]]
    assert len(much) == 2 * 18 and all(c["size"] for c in much)
    for c in much:
        if c["size"] != "much":
            assert c["holds"] is False
    knee = next(c for c in much if (c["subject"], c["joint"], c["quantity"], c["window"]) ==
                ("C_D0.5", "knee", "angle", "double_support"))  # fmt: skip
    assert knee["size"] == "marginal" and knee["holds"] is False
    assert knee["relative_difference"] == pytest.approx(-0.028, abs=0.001)


def test_the_ankle_angle_against_a_holds_by_construction_a_leaves_the_range_b_and_c_keep(run) -> None:
    report, series, _ = run
    a, c = series["A_D0.5"], series["C_D0.5"]
    ds = a["phase"] == "DS"
    assert np.abs(a["q_right_ankle_joint"][ds]).max() == pytest.approx(1.136, abs=1e-3)  # beyond +-1.0 rad
    for case in ("B_D0.5", "C_D0.5"):
        assert all(np.abs(series[case][f"q_{s}_ankle_joint"]).max() <= 1.0 for s in ("left", "right"))
    claim = next(x for x in report["claims"] if (x["subject"], x["reference"], x["joint"], x["quantity"], x["window"])
                 == ("C_D0.5", "A_D0.5", "ankle", "angle", "double_support"))  # fmt: skip
    assert claim["holds"] is True and "A leaves the ankle range B and C must keep" in claim["by_construction"]
    assert np.abs(c["q_right_ankle_joint"][ds]).max() < 1.0
    unflagged = [x for x in report["claims"] if x["applicable"] and x["quantity"] == "torque" and x["joint"] == "knee"]
    assert all(x["by_construction"] is None for x in unflagged)


def test_a_b_vs_c_peak_before_the_gaits_diverge_is_a_tie_by_construction(run) -> None:
    report, series, _ = run
    b, c = series["B_D0.5"], series["C_D0.5"]
    k0 = int(np.argmax(_divergence(c, b)))
    for claim in report["claims"]:
        if claim["subject"] != "C_D0.5" or claim["reference"] != "B_D0.5" or claim["statistic"] != "peak":
            continue
        if claim["quantity"] not in ("velocity", "torque") or not claim["applicable"]:
            continue
        col = {"velocity": "v_", "torque": "tau_"}[claim["quantity"]] + _joints(claim["joint"])[0]
        m = _mask(series, "C_D0.5", claim["window"], "B_D0.5")
        idx = np.flatnonzero(m)
        kc, kb = idx[np.argmax(np.abs(c[col][m]))], idx[np.argmax(np.abs(b[col][m]))]
        early = bool(kc < k0 and kb < k0) and claim["size"] == "tie"  # a tie that follows from the setup
        assert (claim["by_construction"] is not None) is early, claim["window"]
        if early:
            assert "tie by construction" in claim["by_construction"]
    torque = next(x for x in report["claims"] if (x["joint"], x["quantity"], x["window"]) ==
                  ("rear_ankle", "torque", "double_support"))  # fmt: skip
    assert torque["by_construction"] and torque["size"] == "tie" and torque["holds"] is False
    diverged = next(x for x in report["claims"] if (x["joint"], x["quantity"], x["window"], x["statistic"]) ==
                    ("rear_ankle", "torque", "divergence", "peak"))  # fmt: skip
    assert diverged["relative_difference"] == pytest.approx(-0.126, abs=0.001) and diverged["holds"] is True


def test_same_angles_takes_every_joint_and_the_toe_c_bends_makes_them_differ(run) -> None:
    report, series, _ = run
    for claim in (c for c in report["claims"] if c["quantity"] == "same_angles"):
        m = _mask(series, "C_D0.5", claim["window"], "B_D0.5")
        for j, entry in claim["measures"].items():
            pc, pb = np.abs(series["C_D0.5"][f"q_{j}"][m]).max(), np.abs(series["B_D0.5"][f"q_{j}"][m]).max()
            assert entry["subject"] == pytest.approx(pc, abs=1e-12) and entry["reference"] == pytest.approx(
                pb, abs=1e-12
            )
        toe = claim["measures"]["right_toe_joint"]
        assert toe["reference"] == 0.0 and toe["relative_difference"] is None
        assert toe["subject"] == pytest.approx(0.287, abs=1e-3)
        assert claim["holds"] is False and "right_toe_joint" in claim["evidence"]
        assert len(claim["measures"]) == 8


def test_the_support_areas_of_fig_4_come_from_the_support_columns(run) -> None:
    report, series, _ = run
    areas = {
        (c["subject"], c["reference"], c["window"]): c for c in report["claims"] if c["quantity"] == "support_area"
    }
    assert set(areas) == {(s, r, w) for s, r in (("C_D0.5", "B_D0.5"), ("B_D0.5", "A_D0.5"))
                          for w in ("double_support", "cycle")}  # fmt: skip
    assert all(areas[k]["applicable"] is False for k in areas if k[2] == "cycle")
    c_b = areas[("C_D0.5", "B_D0.5", "double_support")]
    ds = series["C_D0.5"]["phase"] == "DS"
    area = {n: float((series[n]["support_max_x"] - series[n]["support_min_x"])[ds].sum() * 1e-3) for n in series}
    assert area["C_D0.5"] == pytest.approx(0.435, abs=1e-3) and area["B_D0.5"] == pytest.approx(0.426, abs=1e-3)
    assert c_b["holds"] is False and c_b["size"] == "marginal"  # C's support is wider than B's: against Fig. 4
    assert "0.142 m vs B_D0.5 0.092 m" in c_b["evidence"]
    assert areas[("B_D0.5", "A_D0.5", "double_support")]["holds"] is True


def test_the_headline_counts_the_applicable_double_support_claims(run) -> None:
    report, _, _ = run
    ds = [c for c in report["claims"] if c["window"] == "double_support"]
    built = [c for c in ds if c["by_construction"]]
    assert report["headline"] == {
        "window": "double_support",
        "holds": sum(c["holds"] is True for c in ds),
        "claims": len(ds),
        "by_construction": len(built),
        "holds_by_construction": sum(c["holds"] is True for c in built),
        "holds_on_merit": sum(c["holds"] is True and not c["by_construction"] for c in ds),
        "not_applicable": 0,
    }
    assert len(ds) == 28


def test_the_report_labels_every_table_with_its_window_and_lists_only_the_parameters_a_uses(run) -> None:
    report, _, out = run
    text = (out / "report.md").read_text()
    for q in ("angle", "velocity", "torque"):
        assert f"Peak |{q}|" in text and "over the whole cycle [0, Tc)\n" in text.split(f"Peak |{q}|", 1)[1][:60]
    for label in ("over double support [0, Td)", "over the whole cycle [0, Tc)", "over the rear leg's stance",
                  "where B and C differ"):  # fmt: skip
        assert f"### The paper's comparisons {label}" in text
    for case in report["cases"]:
        assert set(case["params"]) >= set(case["params_used"])  # every field kept in params
        line = next(x for x in text.splitlines() if x.startswith(f"- {case['name']} (gait "))
        for name in A_ONLY_UNUSED:
            assert (f"{name} = " in line) is (case["gait"] != "A" and not (name == "gamma" and case["gait"] == "B"))
        assert ("gamma" in case["params_used"]) is (case["gait"] == "C")


def test_b_and_c_sampled_differently_have_no_divergence_window_and_still_give_their_claims() -> None:
    import heubr_gait as hg
    from heubr_gait.analysis.claims import evaluate_claims

    b = hg.run_case(hg.Case("B_D0.5", *hg.PRESETS["B_D0.5"]), dt=0.01)
    c = hg.run_case(hg.Case("C_D0.5", *hg.PRESETS["C_D0.5"]), dt=0.02)
    claims = evaluate_claims({"B_D0.5": b, "C_D0.5": c})
    assert {x.window for x in claims} == {"double_support", "cycle", "rear_stance"}
    same = next(x for x in claims if x.quantity == "same_angles" and x.window == "double_support")
    assert "pointwise" not in same.evidence and same.holds is False  # the toe still bends
    rear = [x for x in claims if x.joint.startswith("rear_") and x.window == "rear_stance"]
    assert len(rear) == 3 and all(x.applicable and x.by_construction is None for x in rear)
