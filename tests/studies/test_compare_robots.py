"""``compare_robots`` at a reduced setting (G1, one cycle time, one CoT speed, gaits A and C), checked independently.

Against compare_gaits' report.json, the envelope command, and ``run_case`` with the limits' check at 1 ms.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from heubr_gait.analysis.comparison import Case, check_case_result, run_case
from heubr_gait.cli.envelope import main as envelope_main
from heubr_gait.cli.robots import main
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.robots import limits_from_urdf, robot, robot_names
from heubr_gait.studies import robot_comparison as rc
from heubr_gait.studies import robot_comparison_settings as rcs
from heubr_gait.studies.case_records import case_record
from support.paths import ROOT

# HEUBR_1's Tc = 2 s scaled to G1 (k = 0.6366): 1.5958 s; HEUBR_1's 0.25 m/s: 0.1995 m/s
REDUCED = ["--robots", "g1", "--envelope-Tc", "2", "--cot-speeds", "0.25", "--gaits", "A,C",
           "--no-cache", "--jobs", "2"]  # fmt: skip


@pytest.fixture(scope="module")
def g1(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare_robots")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "compare_robots.py"), *REDUCED, "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    report_dir = tmp_path_factory.mktemp("compare_gaits_g1")
    gaits = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "compare_gaits.py"), "--robot", "g1", "--no-figures",
         "--no-animation", "--quiet", "--out", str(report_dir)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert gaits.returncode == 0, gaits.stderr
    return (
        out,
        json.loads((out / "robots.json").read_text()),
        json.loads((report_dir / "report.json").read_text()),
        proc.stderr,
    )


@pytest.mark.slow
def test_writes_the_three_files_with_progress_lines(g1):
    out, data, _, stderr = g1
    assert {p.name for p in out.iterdir()} >= {"robots.json", "robots.md", "robots.png"}
    assert (out / "robots.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "5 units (1 robots: cases, frontier and CoT of 2 gaits) on 2 processes" in stderr
    assert "g1 cases: A_D0.19 stable" in stderr and "g1 frontier C: longest step" in stderr
    assert "g1 cot A: least cost of transport" in stderr and "done in" in stderr
    assert [r["name"] for r in data["robots"]] == ["g1"] and data["robots"][0]["failures"] == []
    run = data["run"]
    assert run["jobs"] == 2 and run["wall_s"] > 0 and run["cpu_s"] >= sum(run["cpu_by_part_s"].values()) > 0
    assert set(run["cpu_by_part_s"]) == {"cases", "frontier", "cot"}
    md = (out / "robots.md").read_text()
    assert "| G1 | 0.637 | C | C_D0.32 |" in md and "![robots](robots.png)" in md


@pytest.mark.slow
def test_the_case_numbers_are_compare_gaits_report_numbers(g1):
    out, data, report, _ = g1
    assert report["model"]["robot"] == "g1"
    cases = {c["name"]: c for c in data["robots"][0]["cases"]}
    # named from G1's own steps, each standing for the paper's case (its role)
    assert list(cases) == [c["name"] for c in report["cases"]] == ["A_D0.19", "A_D0.32", "B_D0.32", "C_D0.32"]
    assert [c["role"] for c in report["cases"]] == ["A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5"]
    for rc_ in report["cases"]:
        c = cases[rc_["name"]]
        torque, angle = rc_["peak_abs"]["torque"], rc_["peak_abs"]["angle"]
        assert c["peak_knee_torque_nm"] == max(torque["left_knee_joint"], torque["right_knee_joint"])
        assert c["peak_ankle_angle_rad"] == max(angle["left_ankle_joint"], angle["right_ankle_joint"])
        assert c["cost_of_transport"] == rc_["energy"]["cost_of_transport"]
        assert c["stable"] == rc_["stable"] and c["min_zmp_margin_m"] == rc_["min_zmp_margin_m"]
        assert c["D_m"] == rc_["params"]["D"]
        # the cost of transport is the work over m g D, G1's mass being the 3D URDF's (docs/robots.md)
        m_g_d = 33.34114202 * 9.81 * c["D_m"]
        assert c["cost_of_transport"] == pytest.approx(rc_["energy"]["absolute_work_J"] / m_g_d)
    assert 0.0 < cases["C_D0.32"]["peak_knee_torque_nm"] < 200.0
    a, c = cases["A_D0.32"], cases["C_D0.32"]
    vs = data["robots"][0]["C_vs"]["A"]  # C_D0.5 against A_D0.5, the paper's cases
    assert vs["knee_torque_pct"] == pytest.approx(100 * (c["peak_knee_torque_nm"] / a["peak_knee_torque_nm"] - 1))
    assert vs["ankle_angle_pct"] == pytest.approx(100 * (c["peak_ankle_angle_rad"] / a["peak_ankle_angle_rad"] - 1))
    # the table's row of gait C is the C_D0.32 case's report.json numbers
    md = (out / "robots.md").read_text()
    row = next(line for line in md.splitlines() if line.startswith("| G1 | 0.637 | C | C_D0.32 |"))
    cells = [x.strip() for x in row.split("|")[1:-1]]
    rep = next(x for x in report["cases"] if x["name"] == "C_D0.32")
    torque = max(rep["peak_abs"]["torque"]["left_knee_joint"], rep["peak_abs"]["torque"]["right_knee_joint"])
    assert float(cells[4]) == round(torque, 1)
    assert float(cells[5]) == round(max(rep["peak_abs"]["angle"][j] for j in ("left_ankle_joint",
                                                                             "right_ankle_joint")), 3)  # fmt: skip


@pytest.mark.slow
def test_the_frontier_is_the_envelope_commands_for_the_same_robot_and_cycle_time(g1, tmp_path):
    _, data, _, _ = g1
    env = data["robots"][0]["envelope"]
    k = data["robots"][0]["scale_k"]
    tc = round(2 * math.sqrt(k), 4)
    assert env["method"] == "frontier" and env["frontier_Tc"] == [tc] and env["reference_Tc_s"] == tc
    argv = ["--robot", "g1", "--quick", "--Tc", str(tc), "--sensitivity", "none", "--no-cot"]
    assert envelope_main([*argv, "--gaits", "A,C", "--no-cache", "--quiet", "--jobs", "2", "--out", str(tmp_path)]) == 0
    direct = json.loads((tmp_path / "envelope.json").read_text())
    assert env["limits"] == direct["limits"]
    assert env["bracket"] == direct["search"]["bracket"] and env["verdict"] == direct["verdict"]
    for g in ("A", "C"):
        mine, theirs = env["gaits"][g], direct["gaits"][g]
        assert mine["max_speed_mps"] == theirs["max_speed_mps"] and mine["max_D_m"] == theirs["max_D_m"]
        assert mine["binding"] == theirs["max_speed_binding"] and mine["binding_counts"] == theirs["binding_counts"]
        assert mine["n_feasible"] == theirs["n_feasible"] and mine["n_points"] == len(theirs["points"])
        assert mine["max_D_m"] is not None  # the frontier finds a feasible step for both gaits on G1
        assert [{k: e[k] for k in ("Tc", "max_D_m", "speed_mps", "binding")} for e in mine["frontier"]] == [
            {k: e[k] for k in ("Tc", "max_D_m", "speed_mps", "binding")} for e in theirs["frontier"]
        ]
    longest = {g: env["gaits"][g]["max_D_m"] for g in ("A", "C")}
    top = {g: env["gaits"][g]["max_speed_mps"] for g in ("A", "C")}
    vs = data["robots"][0]["C_vs"]["A"]
    assert vs["longest_step_pct"] == pytest.approx(100 * (longest["C"] / longest["A"] - 1))
    assert vs["top_speed_pct"] == pytest.approx(100 * (top["C"] / top["A"] - 1))
    assert env["limits"]["joints"]["left_knee_joint"]["effort"] == 139.0  # g1_29dof_rev_1_0.urdf's left_knee_joint


def _run_at_1ms(gait: str, params: dict, bot):
    """An independent check of a reported cycle: run_case at 1 ms and the URDF limits' check."""
    result = run_case(Case("check", gait, GaitParameters(**params)), dt=1e-3, friction=0.8, robot=bot)
    return result, check_case_result(result, limits_from_urdf(robot=bot, friction=0.8))


@pytest.mark.slow
def test_every_reported_frontier_point_holds_every_limit_at_1_ms_by_an_independent_run(g1):
    _, data, _, _ = g1
    bot = robot("g1")
    n = 0
    for g, e in data["robots"][0]["envelope"]["gaits"].items():
        for entry in e["frontier"]:
            if entry["max_D_m"] is None:
                continue
            assert entry["params"]["D"] == pytest.approx(entry["max_D_m"], abs=1e-12)
            assert entry["params"]["Tc"] == pytest.approx(entry["Tc"], abs=1e-12)
            result, check = _run_at_1ms(g, entry["params"], bot)
            assert check.feasible, (g, entry["Tc"], check.worst())
            assert check.min_zmp_margin_m >= 0.01 and check.min_zmp_margin_m == pytest.approx(
                entry["min_zmp_margin_m"], abs=1e-9
            )
            n += 1
    assert n >= 2  # the reference Tc of A and C at least


@pytest.mark.slow
def test_every_reported_cost_of_transport_is_a_cycle_within_the_limits_with_that_cost(g1):
    _, data, _, _ = g1
    bot, r = robot("g1"), data["robots"][0]
    cot = r["cot"]
    assert cot["speeds_mps"] == [0.1995] and cot["common_speed_mps"] == 0.1995  # 0.25 m/s x sqrt(0.6366)
    assert cot["froude_number"] == pytest.approx(0.1995**2 / (9.81 * r["leg_length_m"]))
    assert cot["froude_number"] == pytest.approx(0.25**2 / 9.81, rel=1e-3)  # HEUBR_1's, leg 1 m
    for g in ("A", "C"):
        gait = cot["gaits"][g]
        assert gait["points"], f"no CoT point for gait {g} on G1"
        for p in gait["points"]:
            result, check = _run_at_1ms(g, p["params"], bot)
            assert check.feasible, (g, p["speed_mps"], check.worst())
            assert p["D_m"] / p["Tc_s"] == pytest.approx(p["speed_mps"], rel=1e-3)
            assert case_record(result)["energy"]["cost_of_transport"] == pytest.approx(p["cot"], rel=1e-9)
        assert gait["least_cot"] == min(p["cot"] for p in gait["points"]) == gait["cot_at_common_speed"]
    vs = r["C_vs"]["A"]
    a, c = cot["gaits"]["A"]["least_cot"], cot["gaits"]["C"]["least_cot"]
    assert vs["least_cot_pct"] == pytest.approx(100 * (c / a - 1)) == vs["cot_at_common_speed_pct"]


@pytest.mark.slow
def test_a_robot_whose_cases_fail_is_reported_in_one_line_and_the_others_go_on(tmp_path, monkeypatch, capsys):
    real = rc.UNITS["cases"]

    def cases(name, settings):
        if name == "talos":
            raise InvalidParameter("varphi1", 0.157, "alpha - pi/2 < varphi1 < 0 rad", where="B_D0.35")
        return real(name, settings)

    monkeypatch.setitem(rc.UNITS, "cases", cases)  # --jobs 1: the units run in this process
    argv = ["--robots", "talos,g1", "--envelope-Tc", "2", "--cot-speeds", "0.25", "--gaits", "A",
            "--jobs", "1", "--no-cache", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "talos cases FAILED: InvalidParameter: B_D0.35: varphi1 = 0.157 is out of bounds" in err
    data = json.loads((tmp_path / "robots.json").read_text())
    talos, g1 = data["robots"]
    assert talos["failures"] == [{"part": "cases", "gait": None, "error": "InvalidParameter: B_D0.35: varphi1 = "
                                  "0.157 is out of bounds: alpha - pi/2 < varphi1 < 0 rad"}]  # fmt: skip
    assert talos["cases"] == [] and talos["C_D0.5_vs"] is None
    assert talos["envelope"]["gaits"]["A"]["max_D_m"] is not None  # its frontier and CoT still ran
    assert talos["cot"]["gaits"]["A"]["points"]
    assert g1["failures"] == [] and len(g1["cases"]) == 4 and g1["envelope"]["gaits"]["A"]["max_D_m"] is not None
    assert data["run"]["failures"] == 1
    md = (tmp_path / "robots.md").read_text().splitlines()
    failed = [line for line in md if line.startswith("| Talos | 0.705 | **cases failed: InvalidParameter")]
    assert len(failed) == 1 and "varphi1 = 0.157" in failed[0]
    assert any(line.startswith("| G1 | 0.637 | A | A_D0.32 |") for line in md)


def test_every_robot_is_compared_by_default():
    from heubr_gait.cli.robots import build_parser

    args = build_parser().parse_args([])
    assert args.robots == robot_names() and len(robot_names()) == 7 and args.jobs is None


def test_the_quick_preset_and_the_froude_scaled_speeds():
    quick = rcs.ComparisonSettings.preset(("g1",), True)
    assert quick.envelope_Tc == (1.0, 2.0) and quick.bracket.restarts == 0 and quick.cot.retry_factor == 0
    full = rcs.ComparisonSettings.preset(("g1",), False, envelope_Tc=(2.0,))
    assert full.envelope_Tc == (2.0,) and full.cot.population == 16
    k = rcs.robot_identity("talos")["scale_k"]
    speeds, common = rcs.cot_speeds("talos", quick)
    assert speeds == tuple(round(v * math.sqrt(k), 4) for v in (0.15, 0.25, 0.35)) and common == speeds[1]
    assert rcs.cot_speeds("heubr1", quick) == ((0.15, 0.25, 0.35), 0.25)


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--robots", "g1,atlas"], "robot = 'atlas' is out of bounds: must be one of " + ", ".join(robot_names())),
        (["--robots", "g1,g1"], "a robot is named twice"),
        (["--envelope-Tc", "2,-1"], "every Tc must be a finite number > 0 s"),
        (["--gaits", "A,X"], "gaits are a comma list of A, B, C"),
        (["--robots", "g1", "--dt", "5"], "dt = 5.0 is out of bounds: 0 < dt < Tc = 1.5957"),
        (["--robots", "g1", "--dt", "1e-9"], "1.6e+09 samples per cycle > 100000"),
        (["--robots", "g1", "--cot-speeds", "0.1,0.2"], "--cot-speeds = '0.1,0.2' is out of bounds: must hold"),
        (
            ["--robots", "g1", "--cot-speeds", "0.25,9"],
            "--cot-speeds = '0.25,9' is out of bounds: on G1 a speed of 7.1809 m/s",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    try:
        code = main([*argv, "--out", str(out)])
    except SystemExit as e:  # argparse's own errors (one line too: OneLineParser)
        code = e.code
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and needle in err, err
    assert not out.exists()


@pytest.mark.slow
def test_a_rerun_reads_the_frontier_and_cot_cache_and_a_damaged_entry_is_recomputed(tmp_path, capsys):
    argv = ["--robots", "g1", "--envelope-Tc", "2", "--cot-speeds", "0.25", "--gaits", "A", "--jobs", "1",
            "--quiet", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    first = json.loads((tmp_path / "robots.json").read_text())
    cache = tmp_path / ".cache" / "g1"
    cot_files = sorted(cache.glob("cot-*.json"))
    assert len(cot_files) == 1 and len(sorted(cache.glob("frontier-*.json"))) == 1
    assert main(argv) == 0  # from the cache
    again = json.loads((tmp_path / "robots.json").read_text())
    assert again["run"]["cpu_by_part_s"]["cot"] < first["run"]["cpu_by_part_s"]["cot"]
    cot_files[0].write_text('{"entries": [{"cot_frontier": 3}]}')  # damaged: recomputed, with one warning
    assert main(argv) == 0
    assert "ignoring a damaged cache entry" in capsys.readouterr().err
    third = json.loads((tmp_path / "robots.json").read_text())
    for d in (first, again, third):
        d.pop("run")
    assert first == again == third
    assert json.loads(cot_files[0].read_text())["entries"][0]["cot_search"]["robot"] == "g1"
