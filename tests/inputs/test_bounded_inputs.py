"""Input files, caches and outputs as untrusted or strict data; physics checked before the work.

- parsing is bounded: the nesting depth and key length of case, limit and envelope files are counted on
  the text before a parser runs;
- caches are untrusted input: an entry that does not validate is recomputed, with one warning line;
- strict JSON: every output parses with ``json.loads`` refusing NaN and Infinity;
- physics before work: a message names the field the user gave; no numpy warning reaches stderr; a hip
  that cannot stand above its feet is a case that cannot be walked (exit 3).
"""

from __future__ import annotations

import json
import math
import re
import sys
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import pytest

from heubr_gait.envelope.point import PointResult
from heubr_gait.envelope.units import ENTRY_RECORD, POINT_RECORD, CacheReader
from heubr_gait.exceptions import HipBelowFoot, InvalidParameter
from heubr_gait.gaits import PRESETS, gait_parameters
from heubr_gait.io.jsonio import conforms, dumps_strict, loads_strict
from heubr_gait.io.text_shape import MAX_KEY_CHARS, MAX_NESTING_DEPTH, check_text_shape
from heubr_gait.planning.cycle import plan_cycle
from heubr_gait.reports import compare as outputs
from support.cli_runs import digest, in_process, refusal
from support.paths import ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

FAST = ["--quiet", "--no-figures", "--no-animation", "--no-robustness", "--dt", "0.02"]
A_SMALL = 'gait = "A"\nD = 0.3\nH = 1.0\nx_h1 = 0.0\nx_h3 = 0.0\n'


def run(tool: str, argv: list[str]) -> tuple[int, str]:
    """Run a CLI in this process: (exit status, stderr); a numpy or Python warning fails the test."""
    return in_process(tool, argv, warnings_fail=True)


def refused(tool: str, tmp_path: Path, argv: list[str], expected: int, fragments: tuple[str, ...]) -> str:
    """Run ``tool`` on ``argv`` into a fresh ``--out``; assert the exit status, one stderr line holding every
    fragment, and every file in ``tmp_path`` intact."""
    before = digest(tmp_path)
    code, stderr = run(tool, ["--out", str(tmp_path / "out"), *argv])
    line = refusal(code, stderr, expected, *fragments)
    after = digest(tmp_path)
    assert {k: v for k, v in after.items() if k in before} == before
    return line


# ---------------------------------------------------------------- parsing is bounded
def real_depth(value: object) -> int:
    """Containers (tables, arrays) around the deepest value of parsed data, the root included."""
    if isinstance(value, dict):
        return 1 + max((real_depth(v) for v in value.values()), default=0)
    if isinstance(value, list):
        return 1 + max((real_depth(v) for v in value), default=0)
    return 0


TOML_NESTINGS = {
    "dotted key": lambda d: ".".join(["a"] * (d - 1)) + " = 1\n",
    "header": lambda d: "[" + ".".join(["a"] * (d - 1)) + "]\nx = 1\n",
    "header and dotted key": lambda d: (
        "[" + ".".join(["a"] * (d // 2)) + "]\n" + ".".join(["b"] * (d - d // 2 - 1)) + " = 1\n"
    ),
    "arrays": lambda d: "x = " + "[" * (d - 1) + "1" + "]" * (d - 1) + "\n",
    "inline tables": lambda d: "x = " + "{a = " * (d - 2) + "1" + "}" * (d - 2) + "\n",
    "dotted keys in inline tables": lambda d: "x.y = " + "{a.b = " * ((d - 2) // 2) + "1" + "}" * ((d - 2) // 2) + "\n",
    "arrays of inline tables": lambda d: "x = [" + "{a = [" * ((d - 2) // 2) + "1" + "]}" * ((d - 2) // 2) + "]\n",
}


@pytest.mark.parametrize("form", sorted(TOML_NESTINGS))
@pytest.mark.parametrize("depth", [MAX_NESTING_DEPTH + k for k in (-2, -1, 0, 1, 2)])
def test_the_depth_counted_on_the_text_is_the_parsers_own_depth(form, depth):
    text = TOML_NESTINGS[form](depth)
    actual = real_depth(tomllib.loads(text))
    problem = check_text_shape(text, "toml")
    assert (problem is None) == (actual <= MAX_NESTING_DEPTH), (form, actual, problem)
    if problem:
        assert f"{actual} levels" in problem


@pytest.mark.parametrize("depth", [MAX_NESTING_DEPTH, MAX_NESTING_DEPTH + 1])
def test_the_depth_of_json_is_counted_outside_strings(depth):
    text = '{"k[": ' * (depth - 1) + '["{[}]"]' + "}" * (depth - 1)
    assert real_depth(json.loads(text)) == depth
    assert (check_text_shape(text, "json") is None) == (depth <= MAX_NESTING_DEPTH)


def test_brackets_and_dots_inside_strings_and_comments_do_not_count():
    text = (
        '["A_D0.3"]\ngait = "A"  # a.b.c [[[[ {{{{\n'
        + "note = '" + "[" * 40 + "'\n"
        + 'long = """\n' + "a.b." * 40 + "\n[[[[\n" + '"""\n'
        + "D = 0.3\n"
    )  # fmt: skip
    tomllib.loads(text)
    assert check_text_shape(text, "toml") is None


def test_a_ten_thousand_deep_dotted_key_in_a_case_file_is_refused_before_the_parser_runs(tmp_path):
    cases = tmp_path / "deep.toml"
    cases.write_text("a" + ".a" * 10_000 + " = 1\n")  # 20 kB: a RecursionError after 783 MB in the parser
    tracemalloc.start()
    start = time.perf_counter()
    line = refused("compare", tmp_path, ["--cases", str(cases), *FAST], 2, ("case file", "deep.toml"))
    elapsed = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert "nested too deeply: 10001 levels" in line and f"bound {MAX_NESTING_DEPTH}" in line
    assert "flatten" in line
    assert elapsed < 5.0 and peak < 50e6, (elapsed, peak)


def test_deep_headers_and_inline_tables_of_a_limit_file_are_refused(tmp_path):
    for name, text in (
        ("deep_header.toml", "[" + ".".join(["j"] * 5_000) + "]\neffort = 1\n"),
        ("deep_inline.toml", "joints = " + "{a = " * 5_000 + "1" + "}" * 5_000 + "\n"),
        ("deep.json", '{"joints": ' * 5_000 + "1" + "}" * 5_000),
    ):
        path = tmp_path / name
        path.write_text(text)
        refused("envelope", tmp_path, ["--quick", "--limits", str(path)], 2, ("limit file", name, "nested too deeply"))


def test_a_deep_or_long_keyed_envelope_file_is_refused(tmp_path):
    cases = tmp_path / "c.toml"
    cases.write_text(f'["a"]\n{A_SMALL}')
    deep = tmp_path / "deep_env.json"
    deep.write_text("[" * 50_000 + "]" * 50_000)
    refused("compare", tmp_path, ["--cases", str(cases), "--envelope", str(deep), *FAST], 2,
            ("envelope file", "nested too deeply: 50000 levels"))  # fmt: skip
    long = tmp_path / "long_env.json"
    long.write_text('{"' + "k" * 10_000 + '": 1}')
    refused("compare", tmp_path, ["--cases", str(cases), "--envelope", str(long), *FAST], 2,
            ("envelope file", f"key of 10000 characters, more than the bound {MAX_KEY_CHARS}"))  # fmt: skip


def test_a_key_longer_than_the_bound_is_refused_in_a_case_file(tmp_path):
    cases = tmp_path / "long.toml"
    cases.write_text('["' + "x" * 5_000 + '"]\ngait = "A"\n')
    refused("compare", tmp_path, ["--cases", str(cases), *FAST], 2, ("case file", "key of 5000 characters"))


# ---------------------------------------------------------------- caches are untrusted input
def _point_record() -> dict:
    p = PointResult("A", 0.3, 2.0, True, gait_parameters("A", {"D": 0.3}), 0.5, None,
                    {"left_knee_joint effort": 0.4}, 0.02, 12, 1, (0.1, 0.2), "", ())  # fmt: skip
    return json.loads(dumps_strict(p.to_dict()))


@pytest.mark.parametrize(
    "text",
    ["[]", "null", '"str"', "1e999", "Infinity", "{", '{"points": null}', '{"points": [1]}', '{"points": {}}',
     '{"points": [{"D": "x"}]}', "NaN", ""],
)  # fmt: skip
def test_a_damaged_cache_entry_counts_as_missing_with_one_warning_line(tmp_path, capsys, text):
    path = tmp_path / "row-x.json"
    path.write_text(text)
    reader = CacheReader()
    assert reader.read(path, "points", POINT_RECORD) is None
    assert reader.read(path, "points", POINT_RECORD) is None  # a second one: no second line
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("warning: ignoring a damaged cache entry") and "row-x.json" in err[0]


def test_a_cache_entry_of_the_wrong_types_or_size_counts_as_missing(tmp_path, capsys):
    good = _point_record()
    assert conforms(good, POINT_RECORD)
    path = tmp_path / "row.json"
    path.write_text(dumps_strict({"points": [good]}))
    assert CacheReader().read(path, "points", POINT_RECORD, size=1) == [good]
    assert CacheReader().read(path, "points", POINT_RECORD, size=2) is None  # a row of another grid
    for key, bad in (("D", "0.3"), ("D", 0.0), ("feasible", 1), ("usage", {"x": None}), ("evaluations", 1.5),
                     ("u", [True]), ("params", []), ("violated", "x"), ("min_zmp_margin_m", 10**400)):  # fmt: skip
        path.write_text(json.dumps({"points": [{**good, key: bad}]}))
        assert CacheReader().read(path, "points", POINT_RECORD) is None, key
    record = dict(good)
    del record["usage"]
    assert not conforms(record, POINT_RECORD)
    entry = {"Tc": 2.0, "max_D_m": 0.3, "binding": None, "at_search_bound": False, "point": good, "beyond": None,
             "searches": [good], "probes_D_m": [], "refined": False, "reused": ""}  # fmt: skip
    assert conforms(entry, ENTRY_RECORD)
    assert not conforms({**entry, "searches": [{**good, "Tc": None}]}, ENTRY_RECORD)
    assert not conforms({**entry, "restarts": {"max_D_m": ["0.3"]}}, ENTRY_RECORD)
    capsys.readouterr()


@pytest.mark.slow
def test_a_rerun_over_a_damaged_row_cache_recomputes_it_and_gives_the_same_strict_envelope(tmp_path):
    argv = ["--quick", "--D", "0.3", "--Tc", "2", "--gaits", "A", "--jobs", "1", "--quiet", "--out", str(tmp_path)]
    assert run("envelope", argv) == (0, "")
    first = loads_strict((tmp_path / "envelope.json").read_text())  # the writers' JSON is strict
    (row,) = (tmp_path / ".cache").glob("row-*.json")
    for path in (tmp_path / ".cache").glob("*.json"):
        loads_strict(path.read_text())
    for damaged in ("[]", "null", '"str"', "1e999", '{"points": [{"D": []}]}'):
        row.write_text(damaged)
        code, stderr = run("envelope", argv)
        assert code == 0 and len(stderr.strip().splitlines()) == 1 and "damaged cache entry" in stderr, stderr
        again = loads_strict((tmp_path / "envelope.json").read_text())
        assert again["gaits"] == first["gaits"]
        assert conforms(loads_strict(row.read_text())["points"], [POINT_RECORD])  # rewritten, valid
    assert run("envelope", argv) == (0, "")  # from the repaired cache, silently


# ---------------------------------------------------------------- strict JSON
def test_the_strict_writer_writes_non_finite_numbers_and_numpy_values_as_json():
    data = {"nan": math.nan, "inf": [math.inf, -math.inf], "np": np.float32(0.5), "arr": np.array([1.0, np.nan]),
            "i": np.int64(3), "b": np.bool_(True), "t": (1, 2.5)}  # fmt: skip
    text = dumps_strict(data, indent=1)
    assert loads_strict(text) == {"nan": None, "inf": [None, None], "np": 0.5, "arr": [1.0, None], "i": 3,
                                  "b": True, "t": [1, 2.5]}  # fmt: skip
    for bad in ("NaN", "[Infinity]", '{"x": -Infinity}'):
        with pytest.raises(ValueError, match="not JSON"):
            loads_strict(bad)


def test_no_module_writes_json_but_through_the_strict_writer():
    offenders = []
    for path in (ROOT / "src" / "heubr_gait").rglob("*.py"):
        text = path.read_text()
        if "allow_nan=True" in text or re.search(r"write_atomic\([^\n]*json\.dumps", text):
            offenders.append(str(path.relative_to(ROOT)))
    assert offenders == []


def test_the_report_of_a_compare_run_is_strict_json(tmp_path):
    cases = tmp_path / "c.toml"
    cases.write_text(f'["a"]\n{A_SMALL}\n["c"]\ngait = "C"\n')
    code, stderr = run("compare", ["--cases", str(cases), "--out", str(tmp_path / "out"), *FAST])
    assert code == 0, stderr
    text = (tmp_path / "out" / "report.json").read_text()
    assert not re.search(r"\b(NaN|Infinity)\b", text)
    report = loads_strict(text)
    assert [c["name"] for c in report["cases"]] == ["a", "c"]


def test_the_report_writer_writes_non_finite_values_as_null(tmp_path, monkeypatch):

    report = {"cases": [{"least_margin_m": math.nan, "peak": math.inf, "cop": np.array([np.nan, 0.1])}]}
    monkeypatch.setattr(outputs, "report_dict", lambda *a, **k: report)
    monkeypatch.setattr(outputs, "report_markdown", lambda *a, **k: "# report\n")
    outputs.write_report(tmp_path, [], 0.8)
    assert loads_strict((tmp_path / "report.json").read_text()) == {
        "cases": [{"least_margin_m": None, "peak": None, "cop": [None, 0.1]}]
    }


def test_a_limit_file_margin_or_friction_beyond_the_command_lines_bounds_is_refused(tmp_path):
    for name, text, fragments in (
        ("big_margin.toml", "min_zmp_margin_m = 1e308\n", ("min_zmp_margin_m = 1e+308", "<= 0.1 m")),
        ("neg_margin.json", '{"min_zmp_margin_m": -0.01}', ("min_zmp_margin_m = -0.01", "0 <= min_zmp_margin_m")),
        ("big_friction.toml", "friction = 1e6\n", ("friction = 1000000.0", "0 < friction <= 10")),
    ):
        path = tmp_path / name
        path.write_text(text)
        refused("envelope", tmp_path, ["--quick", "--limits", str(path)], 2, ("limit file", name, *fragments))


@pytest.mark.parametrize(
    ("value", "fragment"),
    [("0", "0 < max_D_at_Tc2_m <= 5"), ("1e308", "0 < max_D_at_Tc2_m <= 5"), ("-0.5", "out of bounds"),
     ("1" + "0" * 400, "not a finite number")],
)  # fmt: skip
def test_an_envelope_file_number_out_of_what_an_envelope_can_find_is_refused(tmp_path, value, fragment):
    cases = tmp_path / "c.toml"
    cases.write_text(f'["a"]\n{A_SMALL}')
    gaits = {g: {"max_D_at_Tc2_m": 0.4, "max_speed_mps": 0.3} for g in "ABC"}
    text = json.dumps({"gaits": gaits}).replace('"max_D_at_Tc2_m": 0.4', f'"max_D_at_Tc2_m": {value}', 1)
    path = tmp_path / "env.json"
    path.write_text(text)
    refused("compare", tmp_path, ["--cases", str(cases), "--envelope", str(path), *FAST], 2,
            ("envelope file", "gaits.A.max_D_at_Tc2_m", fragment))  # fmt: skip


def test_speeds_of_an_envelope_file_are_bounded_too(tmp_path):
    from heubr_gait.analysis.claims import EnvelopeFileError, load_envelope_gaits

    gaits = {g: {"max_D_at_Tc2_m": 0.4, "max_speed_mps": 0.3} for g in "ABC"}
    path = tmp_path / "env.json"
    path.write_text(json.dumps({"gaits": gaits}))
    assert load_envelope_gaits(path)["C"] == {"max_D_at_Tc2_m": 0.4, "max_speed_mps": 0.3}
    gaits["B"]["max_speed_mps"] = 51.0
    path.write_text(json.dumps({"gaits": gaits}))
    with pytest.raises(EnvelopeFileError, match=r"gaits.B.max_speed_mps = 51.0 is out of bounds: 0 < max_speed_mps"):
        load_envelope_gaits(path)


# ---------------------------------------------------------------- physics before work
def test_a_cycle_time_of_1e_300_names_tc_and_its_bound_without_numpy_warnings(tmp_path):
    cases = tmp_path / "c.toml"
    cases.write_text('["x"]\ngait = "C"\nTc = 1e-300\ndt = 1e-301\n')
    argv = ["--cases", str(cases), *FAST[:-2]]  # the case's own dt
    line = refused("compare", tmp_path, argv, 2, ("case x", "Tc = 1e-300", "Tc >= 0.1 s"))
    assert "nan" not in line and "lower H" not in line


@pytest.mark.parametrize(
    ("field", "value", "fragments"),
    [
        ("psi1", "-1e308", ("psi1 = -1e+308", "psi1 > -alpha")),
        ("alpha", "1e-300", ("alpha = 1e-300", "phi1 = -0.3606 (not given)", "change alpha, or give phi1 too")),
        ("varphi1", "-0.0001\npsi1 = -0.5", ("psi1 = -0.5", "psi1 > -alpha")),
    ],
)
def test_a_restriction_broken_by_a_given_field_is_blamed_on_that_field(tmp_path, field, value, fragments):
    cases = tmp_path / "c.toml"
    cases.write_text(f'["x"]\ngait = "C"\n{field} = {value}\n')
    line = refused("compare", tmp_path, ["--cases", str(cases), *FAST], 2, ("case x", *fragments))
    assert line.split("case x: ")[1].split(" = ")[0] in ("psi1", "alpha")


def test_phi1_given_with_a_default_psi1_it_breaks_is_blamed_on_phi1():
    with pytest.raises(InvalidParameter) as e:
        gait_parameters("C", {"phi1": 1.5})
    assert e.value.field == "phi1" and "phi1 < psi1 = 1.0019" in str(e.value)


def test_a_hip_height_of_1e_300_is_a_case_that_cannot_be_walked(tmp_path):
    cases = tmp_path / "c.toml"
    cases.write_text('["x"]\ngait = "C"\nH = 1e-300\n')
    refused("compare", tmp_path, ["--cases", str(cases), *FAST], 3, ("case x", "the hip is at z = 1e-300 m", "raise H"))


@pytest.mark.parametrize("H", [1e-300, 0.01, 0.05])
def test_a_hip_below_a_foot_point_raises_hip_below_foot_in_the_api(H):
    gait, params = PRESETS["C_D0.5"]
    with pytest.raises(HipBelowFoot) as e:
        plan_cycle(gait, params.replace(H=H), dt=0.02)
    assert e.value.hip_z_m <= e.value.point_z_m
    cycle = plan_cycle(gait, params, dt=0.02)  # the paper's case: the hip well above every foot point
    assert (cycle.q[:, 1] - cycle.contact_positions[..., 1].max(axis=1)).min() > 0.5


EXTREMES = [
    {"beta": 1e-300}, {"beta": 1 - 1e-16}, {"Th": 1e-300}, {"Th": 0.999999999}, {"D": 1e-300, "x_h1": 0.0, "x_h3": 0.0},
    {"D": 5.0},
    {"H": 5.0}, {"clearance": 1e-300}, {"clearance": 1.0}, {"Tc": 100.0, "dt": 0.01}, {"mu": 0.0},
    {"max_leg_extension": 1e-300}, {"heel_off_fraction": 1e-300},
    {"foot_flat_fraction": 1e-300, "event_order": "legacy"},
]  # fmt: skip


@pytest.mark.parametrize("gait", ["A", "C"])
@pytest.mark.parametrize("change", EXTREMES, ids=[str(c) for c in EXTREMES])
def test_extreme_valid_parameters_end_in_a_result_or_our_error_and_never_in_a_numpy_warning(gait, change):
    from heubr_gait.exceptions import HeubrGaitError, PhaseTooShort

    params = PRESETS["C_D0.5"][1].replace(**change)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            cycle = plan_cycle(gait, params, dt=change.get("dt", 0.002))
        except HeubrGaitError as e:
            assert "nan" not in str(e), str(e)
            if "foot_flat_fraction" in change and gait == "C":
                assert isinstance(e, PhaseTooShort) and "lengthen it" in str(e)
            return
        assert np.isfinite(cycle.q).all()
