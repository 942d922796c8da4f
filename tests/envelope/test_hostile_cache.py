"""Cached and archived results are checked before use (issue 31, classes 2 to 4 for the cache and the archive).

The envelope's cache: a forged row, frontier or sensitivity entry (edited, or edited and resealed with the public
recipe) and another robot's entry copied under this robot's name are each detected with one warning line and
recomputed; a special or huge cache file is not read. The sweeps here are tiny: the unit tasks are replaced by
ones returning points made of the committed archive's parameters (real, feasible at 1 ms), so a forged point is
re-run for real.
``scripts/update_frontier_archive.py``: every hostile run file ends in exit 2 and one stderr line, the archive
(always a copy) byte for byte unchanged, and the committed archive's hash unchanged by the whole module.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.util
import json
import math
import os
import shutil
from pathlib import Path

import pytest

from heubr_gait.envelope import QUICK_BRACKET, QUICK_SETTINGS, FrontierEntry, FrontierSearch, Grid, PointResult
from heubr_gait.envelope import points as points_module
from heubr_gait.envelope import sweep as sweep_module
from heubr_gait.envelope.archive import (
    ArchivedPoint,
    ArchiveError,
    archive_text,
    default_archive_path,
    load_archive,
    parse_archive,
    write_archive,
)
from heubr_gait.envelope.points import row_key, run_points
from heubr_gait.envelope.sweep import FrontierPlan, run_frontier
from heubr_gait.envelope.trust import CacheSeal
from heubr_gait.envelope.units import POINT_RECORD, CacheReader, RunOptions, code_version
from heubr_gait.robots import limits_from_urdf
from support.paths import ROOT

COMMITTED = default_archive_path()
COMMITTED_SHA256 = hashlib.sha256(COMMITTED.read_bytes()).hexdigest()
# HEUBR_1's archived gait A point at Tc = 0.6 s (feasible at 1 ms against the URDF limits:
# tests/envelope/test_frontier.py)
FAST = next(p for p in load_archive() if (p.robot, p.gait, p.Tc_s) == ("heubr1", "A", 0.6))
LONG_D = 0.9
"""A step [m] of gait A at 0.6 s far beyond the frontier (0.54 m): the archived params at this step fail."""


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(autouse=True)
def committed_archive_unchanged():
    yield
    assert _sha(COMMITTED) == COMMITTED_SHA256, "a test changed the committed archive"


def _one_warning(err: str, *needles: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: ignoring"), err
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


def _reseal(path: Path, field: str, edit) -> None:
    """Edit the entries of the cache file ``path`` and recompute its tag as a forger with the source would."""
    data = json.loads(path.read_text())
    edit(data[field])
    header = {k: v for k, v in data["seal"].items() if k != "tag"}
    data["seal"]["tag"] = CacheSeal("", "", "").tag(header, field, data[field])
    path.write_text(json.dumps(data))


def _edit(path: Path, field: str, edit) -> None:
    data = json.loads(path.read_text())
    edit(data[field])
    path.write_text(json.dumps(data))


# ---------------------------------------------------------------- the --D rows
def _point(D: float, feasible: bool) -> PointResult:
    params = FAST.params.replace(D=D)
    return PointResult("A", D, FAST.Tc_s, feasible, params, 0.8, None if feasible else "zmp margin",
                       {"zmp margin": 0.9}, 0.012, 10, 1, (0.5,) * 12)  # fmt: skip


@pytest.fixture
def rows(tmp_path, monkeypatch):
    """A row cache of one (A, 0.6 s) row: 0.54 m feasible (the archived point), 0.9 m not; and its calls."""
    calls: list[tuple[str, float]] = []

    def fake_row(search, gait, Tc, Ds):
        calls.append((search.robot_name, Tc))
        return [_point(D, abs(D - FAST.D_m) < 1e-9) for D in Ds]

    monkeypatch.setattr(points_module, "search_row", fake_row)
    grid = Grid((FAST.D_m, LONG_D), (FAST.Tc_s,), ("A",))

    def run(robot_name: str = "heubr1", cache: Path = tmp_path / "cache"):
        search = FrontierSearch(limits_from_urdf(), QUICK_SETTINGS, robot_name=robot_name)
        return run_points(grid, search, RunOptions(jobs=1, cache_dir=cache), reference_Tc=FAST.Tc_s)

    first = run()
    assert calls == [("heubr1", 0.6)] and first.max_speed("A").D == FAST.D_m
    (path,) = (tmp_path / "cache").glob("row-*.json")
    return run, path, calls, grid


def test_a_genuine_cached_row_is_used_silently_without_a_new_search(rows, capsys):
    run, _, calls, _ = rows
    again = run()
    assert calls == [("heubr1", 0.6)] and capsys.readouterr().err == ""
    assert again.max_speed("A").speed_mps == pytest.approx(0.9, abs=1e-12)


@pytest.mark.parametrize(
    ("forge", "needle"),
    [(_edit, "does not match its seal"), (_reseal, "does not hold when run again at 1 ms")],
    ids=["edited", "edited-and-resealed"],
)
def test_a_row_edited_to_say_feasible_is_detected_with_one_warning_and_recomputed(rows, capsys, forge, needle):
    run, path, calls, _ = rows

    def feasible(points):
        points[1].update(feasible=True, binding=None)

    forge(path, "points", feasible)
    env = run()
    _one_warning(capsys.readouterr().err, needle, path.name)
    assert calls == [("heubr1", 0.6)] * 2  # recomputed
    best = env.max_speed("A")
    assert (best.D, best.speed_mps) == (FAST.D_m, pytest.approx(0.9, abs=1e-12))  # not 0.9 m / 0.6 s = 1.5 m/s
    assert json.loads(path.read_text())["points"][1]["feasible"] is False  # the cache repaired
    run()
    assert capsys.readouterr().err == "" and len(calls) == 2


def test_another_robots_row_copied_under_this_robots_name_is_detected_and_recomputed(rows, tmp_path, capsys):
    run, path, calls, grid = rows
    g1 = FrontierSearch(limits_from_urdf(), QUICK_SETTINGS, robot_name="g1")
    target = tmp_path / "cache" / f"row-{row_key(g1, 'A', FAST.Tc_s, grid.D, code_version())}.json"
    shutil.copyfile(path, target)
    env = run("g1")
    _one_warning(capsys.readouterr().err, "its seal's robot is 'heubr1', not this run's 'g1'", target.name)
    assert calls[-1] == ("g1", 0.6) and env.robot == "g1"
    assert json.loads(target.read_text())["seal"]["robot"] == "g1"


def test_a_row_of_another_grid_under_this_rows_name_is_detected(rows, capsys):
    run, path, calls, _ = rows

    def moved(points):
        points[0]["D"] = 0.3

    _reseal(path, "points", moved)
    run()
    _one_warning(capsys.readouterr().err, "not the grid's 0.54 m")
    assert len(calls) == 2


def test_a_fifo_or_a_12_gb_sparse_cache_entry_is_not_read_and_counts_as_damaged(tmp_path, capsys, no_hang):
    fifo, huge = tmp_path / "row-fifo.json", tmp_path / "row-huge.json"
    os.mkfifo(fifo)
    with open(huge, "wb") as f:
        f.truncate(12 * 2**30)
    for path in (fifo, huge):
        assert CacheReader().read(path, "points", POINT_RECORD) is None
        _one_warning(capsys.readouterr().err, "damaged cache entry", path.name)
    assert CacheReader().read(tmp_path / "row-absent.json", "points", POINT_RECORD) is None
    assert capsys.readouterr().err == ""  # a missing entry is no warning


def test_an_entry_without_a_seal_or_of_another_cache_schema_is_ignored(rows, capsys):
    run, path, calls, _ = rows
    data = json.loads(path.read_text())
    path.write_text(json.dumps({"points": data["points"]}))  # the format before seals
    run()
    _one_warning(capsys.readouterr().err, "carries no seal")
    data = json.loads(path.read_text())
    data["seal"]["schema"] = 1
    path.write_text(json.dumps(data))
    run()
    _one_warning(capsys.readouterr().err, "its seal's schema is 1, not this run's 2")
    assert len(calls) == 3


# ---------------------------------------------------------------- the frontier units
def _entry(D: float) -> dict:
    point = _point(D, True)
    return FrontierEntry("A", FAST.Tc_s, D, "zmp margin", False, point, None, (point,)).to_dict()


@pytest.fixture
def frontier(tmp_path, monkeypatch):
    calls: list[str] = []

    def fake_frontier(search, gait, Tcs, reference_Tc, archive):
        calls.append(gait)
        return [_entry(FAST.D_m)]

    monkeypatch.setattr(sweep_module, "_frontier_task", fake_frontier)
    plan = FrontierPlan((FAST.Tc_s,), ("A",), reference_Tc=FAST.Tc_s)
    search = FrontierSearch(limits_from_urdf(), QUICK_SETTINGS, QUICK_BRACKET)

    def run():
        return run_frontier(plan, search, RunOptions(jobs=1, cache_dir=tmp_path), archive=())

    assert run().gaits["A"].top_speed().max_D_m == FAST.D_m
    (path,) = tmp_path.glob("frontier-*.json")
    return run, path, calls


def test_a_genuine_cached_frontier_is_used_silently(frontier, capsys):
    run, _, calls = frontier
    assert run().gaits["A"].top_speed().max_D_m == FAST.D_m
    assert calls == ["A"] and capsys.readouterr().err == ""


def _longer_claim(entries):
    entries[0]["max_D_m"] = 1.05  # the claim only: its point is still the 0.54 m one


def _longer_point(entries):
    forged = _entry(1.05)  # a whole entry at 1.05 m, its params those of the archived point at that step
    entries[0].update(forged)


@pytest.mark.parametrize(
    ("forge", "edit", "needle"),
    [
        (_edit, _longer_claim, "does not match its seal"),
        (_reseal, _longer_claim, "is recorded at D 0.54 m"),
        (_reseal, _longer_point, "does not hold when run again"),
    ],
    ids=["edited", "claim-resealed", "point-resealed"],
)
def test_a_forged_frontier_entry_is_detected_with_one_warning_and_recomputed(frontier, capsys, forge, edit, needle):
    run, path, calls = frontier
    forge(path, "entries", edit)
    env = run()
    _one_warning(capsys.readouterr().err, needle, path.name)
    top = env.gaits["A"].top_speed()
    assert calls == ["A", "A"] and top.max_D_m == FAST.D_m  # not 1.05 m / 0.6 s = 1.75 m/s
    assert top.speed_mps == pytest.approx(0.9, abs=1e-12)


def test_a_forged_sensitivity_entry_is_detected_under_its_scaled_limit_and_recomputed(tmp_path, monkeypatch, capsys):
    calls: list[str] = []

    def fake_frontier(search, gait, Tcs, reference_Tc, archive):
        return [_entry(FAST.D_m)]

    def fake_sensitivity(search, gait, base, Tcs, limit, scale):
        calls.append(f"{limit} x {scale:g}")
        return [_entry(FAST.D_m)]

    monkeypatch.setattr(sweep_module, "_frontier_task", fake_frontier)
    monkeypatch.setattr(sweep_module, "_sensitivity_task", fake_sensitivity)
    plan = FrontierPlan((FAST.Tc_s,), ("A",), ("toe_joint effort",), (1.5,), reference_Tc=FAST.Tc_s)
    search = FrontierSearch(limits_from_urdf(), QUICK_SETTINGS, QUICK_BRACKET)

    def run():
        env = run_frontier(plan, search, RunOptions(jobs=1, cache_dir=tmp_path), archive=())
        (sens,) = env.sensitivity
        return sens.gaits["A"].top_speed().max_D_m

    assert run() == FAST.D_m and run() == FAST.D_m  # the second from the cache, its points holding again
    assert calls == ["toe_joint effort x 1.5"] and capsys.readouterr().err == ""
    (path,) = tmp_path.glob("sensitivity-*.json")
    _reseal(path, "entries", _longer_point)
    assert run() == FAST.D_m
    _one_warning(capsys.readouterr().err, "does not hold when run again", path.name)
    assert len(calls) == 2


@pytest.mark.slow
def test_a_real_tiny_frontier_read_back_from_its_cache_passes_every_check_and_is_not_searched_again(tmp_path, capsys):
    """Not faked: every entry's point re-run at 1 ms holds, so a genuine cache is used as it is."""
    plan = FrontierPlan((2.0,), ("A",))
    search = FrontierSearch(limits_from_urdf(), QUICK_SETTINGS, QUICK_BRACKET)
    first = run_frontier(plan, search, RunOptions(jobs=1, cache_dir=tmp_path), archive=())
    (path,) = tmp_path.glob("frontier-*.json")
    stamp = (path.stat().st_ino, path.stat().st_mtime_ns)
    again = run_frontier(plan, search, RunOptions(jobs=1, cache_dir=tmp_path), archive=())
    assert capsys.readouterr().err == ""
    assert (path.stat().st_ino, path.stat().st_mtime_ns) == stamp  # read, not recomputed and rewritten
    assert again.to_dict() == first.to_dict()
    assert sum(e.max_D_m is not None for e in first.gaits["A"].entries) >= 1


# ---------------------------------------------------------------- the archive
def test_an_archive_with_nan_or_a_non_finite_parameter_is_refused():
    records = json.loads(archive_text(load_archive()))
    text = json.dumps(records).replace(json.dumps(records[0]["D_m"]), "NaN", 1)
    with pytest.raises(ArchiveError, match="strict JSON"):
        parse_archive(text, "x.json")
    records[0]["params"]["H"] = 1e999  # JSON's overflow: inf
    with pytest.raises(ArchiveError, match="finite numbers"):
        parse_archive(json.dumps(records).replace("Infinity", "1e999"), "x.json")


def test_write_archive_refuses_an_archive_that_would_not_load_and_leaves_the_file(tmp_path):
    target = tmp_path / "archive.json"
    shutil.copyfile(COMMITTED, target)
    before = _sha(target)
    bad = dataclasses.replace(FAST, D_m=math.nan)
    with pytest.raises(ArchiveError, match="not valid strict JSON|finite"):
        write_archive(target, [*load_archive(target), bad])
    wrong = dataclasses.replace(FAST, D_m=3.0)  # a claim that is not its params' step
    with pytest.raises(ArchiveError, match="must equal params"):
        write_archive(target, [*load_archive(target), wrong])
    assert _sha(target) == before and not [p for p in tmp_path.iterdir() if p.name != "archive.json"]
    write_archive(target, load_archive(target))
    assert load_archive(target) == load_archive()


def test_a_fifo_archive_is_refused_without_blocking(tmp_path, no_hang):
    fifo = tmp_path / "archive.json"
    os.mkfifo(fifo)
    with pytest.raises(ArchiveError, match="not a regular file"):
        load_archive(fifo)


# ---------------------------------------------------------------- scripts/update_frontier_archive.py
def _script():
    path = ROOT / "scripts" / "update_frontier_archive.py"
    spec = importlib.util.spec_from_file_location("update_frontier_archive", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


SCRIPT = _script()


def _envelope(entries: list, robot: str = "heubr1", gaits: object = None) -> dict:
    return {"robot": robot, "limits": limits_from_urdf().to_dict(),
            "gaits": gaits if gaits is not None else {"A": {"frontier": entries}}}  # fmt: skip


def _entry_of(point: ArchivedPoint, **claims) -> dict:
    return {"Tc": point.Tc_s, "max_D_m": point.D_m, "params": dataclasses.asdict(point.params), **claims}


@pytest.fixture
def archive_copy(tmp_path):
    target = tmp_path / "archive.json"
    shutil.copyfile(COMMITTED, target)
    return target


def _refused(tmp_path, archive_copy, capsys, argv, needle) -> None:
    before = _sha(archive_copy)
    code = SCRIPT.main([*argv, "--archive", str(archive_copy)])
    captured = capsys.readouterr()
    assert code == 2 and captured.err.count("\n") == 1, captured.err
    assert captured.err.startswith("update_frontier_archive: error: ") and needle in captured.err, captured.err
    assert _sha(archive_copy) == before and load_archive(archive_copy) == load_archive()


def _run_folder(tmp_path, text: str) -> Path:
    run = tmp_path / "run"
    run.mkdir(exist_ok=True)
    (run / "envelope.json").write_text(text)
    return run


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        (json.dumps(_envelope([_entry_of(FAST, max_D_m=3.0, Tc=0.75)])), "claims max_D_m 3 but its params give 0.54"),
        (json.dumps(_envelope([_entry_of(FAST)])).replace('"max_D_m": 0.54', '"max_D_m": NaN'), "not strict JSON"),
        (json.dumps(_envelope([_entry_of(FAST)])).replace('"max_D_m": 0.54', '"max_D_m": 1e999'),
         "max_D_m is inf, not a finite number"),
        (json.dumps(_envelope([], gaits=[{"frontier": []}])), "not an object of gait letters"),
        (json.dumps(_envelope([], gaits={"Z": {"frontier": []}})), "gait 'Z' is not one of"),
        (json.dumps(_envelope([], robot="asimo")), "asimo"),
        (json.dumps(_envelope([_entry_of(FAST, params=[1, 2])])), "params is list"),
        (json.dumps(_envelope([], gaits={"A": {"frontier": 3}})), "'frontier' is not a list"),
        (json.dumps({**_envelope([]), "limits": [1]}), "not a limits record"),
    ],
    ids=["claim-not-its-params", "nan", "infinite", "gaits-a-list", "gait-Z", "unknown-robot", "params-a-list",
         "frontier-not-a-list", "limits-a-list"],  # fmt: skip
)
def test_a_hostile_envelope_json_is_refused_in_one_line_and_the_archive_is_unchanged(
    tmp_path, archive_copy, capsys, text, needle
):
    _refused(tmp_path, archive_copy, capsys, ["--from", str(_run_folder(tmp_path, text))], needle)


def test_unplannable_params_are_refused_in_one_line_and_nothing_is_written(tmp_path, archive_copy, capsys):
    far = FAST.params.replace(D=1.4)  # the leg cannot reach a 1.4 m step at this hip height
    entry = {"Tc": far.Tc, "max_D_m": far.D, "params": dataclasses.asdict(far)}
    run = _run_folder(tmp_path, json.dumps(_envelope([entry])))
    _refused(tmp_path, archive_copy, capsys, ["--from", str(run)], "its params cannot be planned")


def test_run_files_that_are_fifos_devices_or_huge_are_refused_before_they_are_read(
    tmp_path, archive_copy, capsys, no_hang
):
    run = tmp_path / "run"
    run.mkdir()
    os.mkfifo(run / "envelope.json")
    _refused(tmp_path, archive_copy, capsys, ["--from", str(run)], "is not a regular file")
    _refused(tmp_path, archive_copy, capsys, ["--from-cost", "/dev/zero"], "is not a regular file")
    huge = tmp_path / "cot.json"
    with open(huge, "wb") as f:
        f.truncate(SCRIPT.MAX_RUN_BYTES + 1)
    _refused(tmp_path, archive_copy, capsys, ["--from-cost", str(huge)], "more than the bound")


def test_a_fifo_archive_is_refused_by_the_script_without_blocking(tmp_path, capsys, no_hang):
    fifo = tmp_path / "archive.json"
    os.mkfifo(fifo)
    code = SCRIPT.main(["--check", "--archive", str(fifo)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "is not a regular file" in err


@pytest.mark.parametrize(
    ("record", "needle"),
    [
        ({"gaits": {"B": {"cot_frontier": [{"speed_mps": 9.0, "params": "P"}]}}}, "claims speed_mps 9"),
        ({"gaits": {"B": {"cot_frontier": [{"speed_mps": None, "params": "P"}]}}}, "speed_mps is None"),
        ({"robot": 7, "gaits": {}}, "is not a robot's name"),
        ({"robot": "asimo", "gaits": {}}, "asimo"),
        ({"gaits": {"B": {"cot_frontier": "fast"}}}, "'cot_frontier' is not a list"),
    ],
)
def test_a_hostile_cost_run_is_refused_in_one_line(tmp_path, archive_copy, capsys, record, needle):
    params = dataclasses.asdict(FAST.params)
    text = json.dumps(record).replace('"P"', json.dumps(params))
    (tmp_path / "cot.json").write_text(text)
    _refused(tmp_path, archive_copy, capsys, ["--from-cost", str(tmp_path / "cot.json")], needle)


def test_a_consistent_run_point_is_archived_as_the_point_its_params_give(tmp_path, capsys):
    target = tmp_path / "archive.json"
    target.write_text("[]\n")
    run = _run_folder(tmp_path, json.dumps(_envelope([_entry_of(FAST)])))
    assert SCRIPT.main(["--from", str(run), "--archive", str(target)]) == 0
    assert "added 1 points" in capsys.readouterr().out
    (kept,) = load_archive(target)
    assert kept == FAST and (kept.D_m, kept.Tc_s) == (kept.params.D, kept.params.Tc) == (0.54, 0.6)
    json.loads(target.read_text(), parse_constant=lambda c: pytest.fail(f"{c} in the archive"))
