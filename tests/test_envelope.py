"""The step and speed envelope (issue 6): limits, the search, the sweep, its CLI, cache and Dask.

The CLI's ``--quick`` sweep runs once per session (about 35 s on 2 cores);
every feasible point it reports is re-run through ``run_case`` (the code path
of compare_gaits) at 1 ms and checked against the URDF's numbers here,
independently of :mod:`heubr_gait.limits`.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from heubr_gait.cli.envelope import main
from heubr_gait.comparison import Case, run_case
from heubr_gait.envelope import FREE_PARAMETERS, Grid, SearchSettings, SearchSpace, tightened
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gait_params import GaitParameters
from heubr_gait.limits import LimitFileError, check_limits, limits_from_urdf, load_limits
from heubr_gait.params import HEUBR1, JOINT_NAMES

ROOT = Path(__file__).resolve().parents[1]
BINDING = re.compile(
    r"^(reach|ground clearance|zmp margin|friction|(left|right)_(hip|knee|ankle|toe)_joint (position|velocity|effort))$"
)
# The URDF's numbers, written out (docs/model.md): (lower, upper, velocity, effort).
URDF_LIMITS = {"hip": (-1.6, 1.6, 6.0, 150.0), "knee": (0.0, 2.5, 6.0, 150.0), "ankle": (-1.0, 1.0, 6.0, 100.0),
               "toe": (-1.2, 1.2, 6.0, 50.0)}  # fmt: skip


# ---------------------------------------------------------------- limits
def test_limits_read_from_the_urdf_are_the_documented_numbers():
    limits = limits_from_urdf()
    for name in JOINT_NAMES:
        lim = limits.joints[name]
        kind = name.split("_")[1]
        assert (lim.lower_rad, lim.upper_rad, lim.velocity_radps, lim.effort_nm) == URDF_LIMITS[kind]
        assert lim == HEUBR1.joint_limits[name]
    assert limits.min_zmp_margin_m == 0.01
    assert limits.friction == 0.8


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_a_limit_file_overrides_one_joint_and_the_margin(tmp_path, suffix):
    path = tmp_path / f"limits{suffix}"
    if suffix == ".toml":
        path.write_text("min_zmp_margin_m = 0.02\nfriction = 0.6\n[joints.right_knee_joint]\neffort = 120.0\n")
    else:
        path.write_text(json.dumps({"min_zmp_margin_m": 0.02, "friction": 0.6,
                                    "joints": {"right_knee_joint": {"effort": 120.0}}}))  # fmt: skip
    limits = load_limits(path)
    assert limits.joints["right_knee_joint"].effort_nm == 120.0
    assert limits.joints["left_knee_joint"].effort_nm == 150.0
    assert limits.joints["right_knee_joint"].upper_rad == 2.5
    assert (limits.min_zmp_margin_m, limits.friction) == (0.02, 0.6)
    assert limits.fingerprint() != limits_from_urdf().fingerprint()


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[joints.left_elbow_joint]\neffort = 1.0\n", "unknown joint 'left_elbow_joint'; valid joints are"),
        ("[joints.left_knee_joint]\ntorque = 1.0\n", "unknown key 'torque'"),
        ("[joints.left_knee_joint]\nlower = 3.0\n", "lower_rad"),
        ("[joints.left_knee_joint]\neffort = -5.0\n", "effort_nm"),
        ("margin = 0.1\n", "unknown key 'margin'"),
        ("min_zmp_margin_m = 'x'\n", "must be a finite number"),
        ("this is not toml", "not valid TOML"),
    ],
)
def test_a_bad_limit_file_is_refused_naming_the_problem(tmp_path, text, needle):
    path = tmp_path / "limits.toml"
    path.write_text(text)
    with pytest.raises(LimitFileError, match=re.escape(needle)):
        load_limits(path)


def test_check_limits_ignores_a_locked_toe_torque_and_names_the_worst_limit():
    limits = limits_from_urdf()
    n = 5
    q, v, tau = np.zeros((n, 11)), np.zeros((n, 11)), np.zeros((n, 8))
    q[:, 3 + JOINT_NAMES.index("left_knee_joint")] = 1.25  # mid range: position usage 0
    q[:, 3 + JOINT_NAMES.index("right_knee_joint")] = 0.5
    tau[:, JOINT_NAMES.index("left_toe_joint")] = 500.0  # a reaction, ten times the effort limit
    tau[2, JOINT_NAMES.index("right_hip_joint")] = -120.0
    v[1, 3 + JOINT_NAMES.index("left_ankle_joint")] = 3.0
    margin, valid = np.full(n, 0.05), np.ones(n, bool)
    locked = ("left_toe_joint", "right_toe_joint")
    check = check_limits(q, v, tau, margin, valid, locked, limits)
    assert check.feasible and check.binding is None
    assert check.peak_load == pytest.approx(120.0 / 150.0)
    assert "left_toe_joint effort" not in check.usage
    assert check.usage["right_knee_joint position"] == pytest.approx(0.75 / 1.25)
    assert check.usage["left_ankle_joint velocity"] == pytest.approx(0.5)
    # the same toe torque on a driven toe (gait C) binds
    driven = check_limits(q, v, tau, margin, valid, (), limits)
    assert driven.binding == "left_toe_joint effort"
    assert driven.usage["left_toe_joint effort"] == pytest.approx(10.0)
    # 4 mm of margin where 10 mm are asked: the margin binds
    thin = check_limits(q, v, tau, np.full(n, 0.004), valid, locked, limits)
    assert thin.binding == "zmp margin" and thin.usage["zmp margin"] == pytest.approx(1.6)


# ---------------------------------------------------------------- the search space
@pytest.mark.parametrize("gait", ["A", "B", "C"])
def test_every_corner_of_the_search_box_satisfies_the_papers_restrictions(gait):
    space = SearchSpace(gait, 0.6, 1.5, SearchSettings())
    assert space.names == FREE_PARAMETERS[gait]
    rng = np.random.default_rng(0)
    corners = [np.array([(k >> i) & 1 for i in range(space.dim)], float) for k in range(2**space.dim)]
    for u in corners + list(rng.random((50, space.dim))):
        p = space.params(u)  # GaitParameters validates the restrictions
        assert abs(p.x_h1) <= 0.3 and abs(p.x_h3) <= 0.3
        assert p.phi1 < p.psi1 < math.pi / 2 - p.alpha and -math.pi < p.gamma < -math.pi / 2
        assert (p.D, p.Tc) == (0.6, 1.5)
        back = space.point(p)
        if "phi1" in space.names and u[space.names.index("psi1")] == 0.0:  # phi1's interval is empty there
            back[space.names.index("phi1")] = u[space.names.index("phi1")]
        np.testing.assert_allclose(back, u, atol=1e-9)


def test_tightened_limits_shrink_ranges_about_their_middle():
    t = tightened(limits_from_urdf(), 0.1, 0.005)
    knee = t.joints["left_knee_joint"]
    assert (knee.lower_rad, knee.upper_rad) == pytest.approx((0.125, 2.375))
    assert knee.effort_nm == pytest.approx(135.0) and knee.velocity_radps == pytest.approx(5.4)
    assert t.min_zmp_margin_m == pytest.approx(0.015)


@pytest.mark.parametrize(
    ("kwargs", "field"), [({"D": ()}, "D"), ({"Tc": (2.0, -1.0)}, "Tc"), ({"Tc": (2.0, 2.0)}, "Tc")]
)
def test_a_bad_grid_is_refused(kwargs, field):
    args = {"D": (0.5,), "Tc": (2.0,), **kwargs}
    with pytest.raises(InvalidParameter) as err:
        Grid(**args)
    assert err.value.field == field


# ---------------------------------------------------------------- the CLI: bad input
@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--D", ""], "D = [] is out of bounds: the grid needs at least one D value"),
        (["--Tc", "2,-1"], "Tc = -1.0 is out of bounds: every Tc must be a finite number > 0 s"),
        (["--limits", "LIMITS"], "unknown joint 'left_elbow_joint'; valid joints are ['left_hip_joint'"),
    ],
)
def test_bad_input_gives_one_line_and_no_envelope_json(tmp_path, capsys, argv, needle):
    limits = tmp_path / "bad.toml"
    limits.write_text("[joints.left_elbow_joint]\neffort = 10.0\n")
    out = tmp_path / "out"
    argv = [str(limits) if a == "LIMITS" else a for a in argv]
    code = main([*argv, "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("envelope: error: ")
    assert needle in err
    assert not (out / "envelope.json").exists()


def test_an_unreachable_scheduler_gives_one_line_and_no_envelope_json(tmp_path, capsys):
    code = main(["--D", "0.3", "--Tc", "2", "--gaits", "A", "--out", str(tmp_path), "--quiet", "--no-cache",
                 "--scheduler", "tcp://127.0.0.1:1"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 3 and len(err.strip().splitlines()) == 1 and "cannot connect" in err
    assert not (tmp_path / "envelope.json").exists()


# ---------------------------------------------------------------- the quick sweep (what CI runs)
@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("quick")
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "envelope.py"), "--quick", "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    wall = time.perf_counter() - start
    assert proc.returncode == 0, proc.stderr
    return out, json.loads((out / "envelope.json").read_text()), wall, proc.stderr


def test_the_quick_sweep_writes_its_outputs_with_a_progress_bar(quick):
    # its wall time is measured, not asserted (a timed test flakes on a shared machine; docs/envelope.md)
    out, data, _wall, stderr = quick
    assert "36/36" in stderr and ("point/s" in stderr or "s/point" in stderr)
    assert (out / "envelope.md").is_file() and (out / "envelope.png").stat().st_size > 10_000
    assert data["grid"] == {"D": [0.2, 0.4, 0.6, 0.8], "Tc": [1.0, 2.0, 3.0], "gaits": ["A", "B", "C"]}
    assert data["limits"]["joints"]["right_ankle_joint"] == {"lower": -1.0, "upper": 1.0, "velocity": 6.0,
                                                             "effort": 100.0}  # fmt: skip


def test_the_summary_numbers_follow_from_the_points(quick):
    _, data, _, _ = quick
    for g in data["gaits"].values():
        assert len(g["points"]) == 12
        ok = [p for p in g["points"] if p["feasible"]]
        assert g["n_feasible"] == len(ok)
        at2 = [p["D"] for p in ok if p["Tc"] == 2.0]
        assert g["max_D_at_Tc2_m"] == (max(at2) if at2 else None)
        assert g["max_speed_mps"] == (max(p["D"] / p["Tc"] for p in ok) if ok else None)
    # the easiest points are walkable in every gait: a short step at the paper's cycle time
    for gait in "ABC":
        short = next(p for p in data["gaits"][gait]["points"] if (p["D"], p["Tc"]) == (0.2, 2.0))
        assert short["feasible"] and 0.0 < short["peak_load"] < 0.5


def test_every_feasible_point_rerun_through_run_case_is_within_every_urdf_limit(quick):
    _, data, _, _ = quick
    n_checked = 0
    for gait, g in data["gaits"].items():
        for p in g["points"]:
            if not p["feasible"]:
                continue
            params = GaitParameters(**p["params"])
            assert (params.D, params.Tc, params.dt) == (p["D"], p["Tc"], 1e-3)
            result = run_case(Case(f"{gait}_{p['D']}_{p['Tc']}", gait, params), dt=1e-3, friction=0.8)
            cyc, dyn = result.cycle, result.dynamics
            assert dyn.stable and dyn.valid.all()
            assert dyn.min_margin_m >= 0.01
            assert dyn.min_margin_m == pytest.approx(p["min_zmp_margin_m"], abs=1e-12)
            locked = set(dyn.locked_joints)
            assert locked == ({"left_toe_joint", "right_toe_joint"} if gait in "AB" else set())
            load = 0.0
            for i, name in enumerate(JOINT_NAMES):
                lower, upper, vel, eff = URDF_LIMITS[name.split("_")[1]]
                q = cyc.q[:, 3 + i]
                assert q.min() >= lower and q.max() <= upper, name
                if name in locked:
                    continue
                v_peak, tau_peak = np.abs(cyc.v[:, 3 + i]).max(), np.abs(dyn.tau[:, i]).max()
                assert v_peak <= vel and tau_peak <= eff, name
                load = max(load, v_peak / vel, tau_peak / eff)
            assert load == pytest.approx(p["peak_load"], rel=1e-12)
            n_checked += 1
    assert n_checked >= 15


def test_every_infeasible_point_names_its_binding_limit(quick):
    _, data, _, _ = quick
    n = 0
    for g in data["gaits"].values():
        for p in g["points"]:
            if p["feasible"]:
                assert p["binding"] is None
            else:
                assert p["binding"] is not None and BINDING.match(p["binding"]), p["binding"]
                n += 1
        assert sum(g["binding_counts"].values()) == sum(not p["feasible"] for p in g["points"])
    assert n >= 1


def test_a_rerun_with_the_same_inputs_comes_from_the_cache(quick):
    out, data, wall, _ = quick
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "envelope.py"), "--quick", "--out", str(out), "--quiet"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    rerun = time.perf_counter() - start
    assert proc.returncode == 0 and proc.stderr == ""
    again = json.loads((out / "envelope.json").read_text())
    assert again["gaits"] == data["gaits"]
    assert again["run"]["wall_s"] < 2.0 < wall
    assert rerun < 15.0


def test_the_verdict_in_envelope_md_states_the_numbers_and_the_limits(quick):
    out, data, _, _ = quick
    md = (out / "envelope.md").read_text()
    v = data["verdict"]["C_vs_A"]
    assert "Nishiwaki et al. 2002" in md and "80 %" in md
    assert "ankle [-1, 1] rad, 6 rad/s, 100 N m" in md and "ZMP at least 10 mm" in md
    dc = v["max_D_at_Tc2_m"]["C"]
    assert (f"{dc:.2f} m (C)" if dc is not None else "none feasible (C)") in md


# ---------------------------------------------------------------- Dask
def test_a_dask_cluster_with_two_workers_gives_the_local_results(tmp_path):
    from distributed import LocalCluster

    argv = ["--D", "0.3,0.6", "--Tc", "1.25,2", "--gaits", "A,C", "--quick", "--quiet", "--no-cache"]
    assert main([*argv, "--out", str(tmp_path / "local"), "--jobs", "1"]) == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert len(cluster.workers) == 2
        assert main([*argv, "--out", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address]) == 0
    local = json.loads((tmp_path / "local" / "envelope.json").read_text())
    dask = json.loads((tmp_path / "dask" / "envelope.json").read_text())
    assert dask["run"]["scheduler"].startswith("tcp://")
    for key in ("limits", "grid", "search", "gaits", "verdict"):
        assert dask[key] == local[key], key
    assert sum(p["feasible"] for g in local["gaits"].values() for p in g["points"]) >= 2
