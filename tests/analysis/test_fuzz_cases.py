"""Fuzz: random case tables (names, fields, types, values) through compare_gaits.

Every run either succeeds with a report that matches its inputs (names, gaits,
every field given, the step of the data, peaks equal to the CSV maxima), or
exits 2 or 3 with one line on stderr and no report; nothing is written outside --out.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from heubr_gait.cli.compare import main
from heubr_gait.planning.gait_params import field_names
from heubr_gait.robots.params import JOINT_NAMES

pytestmark = pytest.mark.slow  # its one test runs the command on many random case files

CLI_DT = 0.02
GOOD_RANGES = {
    "D": (0.2, 0.6),
    "H": (0.85, 1.0),
    "Tc": (1.2, 2.5),
    "beta": (0.3, 0.7),
    "mu": (0.9, 1.0),
    "x_h1": (-0.05, 0.05),
    "x_h3": (-0.05, 0.15),
    "clearance": (0.02, 0.06),
    "dt": (0.01, 0.04),
}


def toml_string(text: str) -> str:
    return json.dumps(text)  # a TOML basic string (a lone surrogate makes the file invalid TOML: exit 2)


def toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(value)


safe_names = st.from_regex(r"[A-Za-z0-9_][A-Za-z0-9_.\-]{0,12}", fullmatch=True)
names = st.one_of(
    safe_names,
    safe_names,
    safe_names,
    st.text(max_size=12),
    st.sampled_from(["../up", "/abs", "a/b", ".hidden", "report.json", "x" * 70, "", ".."]),
)
hostile_values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**30), 10**30),
    st.booleans(),
    st.text(max_size=5),
    st.lists(st.floats(-1, 1), max_size=2),
)


@st.composite
def good_field(draw) -> tuple[str, object]:
    name = draw(st.sampled_from(list(GOOD_RANGES)))
    lo, hi = GOOD_RANGES[name]
    return name, draw(st.floats(lo, hi))


@st.composite
def any_field(draw) -> tuple[str, object]:
    name = draw(st.one_of(st.sampled_from(field_names()), st.text(max_size=6)))
    return name, draw(hostile_values)


@st.composite
def case_table(draw) -> tuple[str, object, dict[str, object]]:
    """Mostly clean cases (a safe name, a gait, fields in range), else anything at all."""
    if draw(st.integers(0, 2)) > 0:
        name, gait = draw(safe_names), draw(st.sampled_from(["A", "B", "C"]))
        fields = dict(draw(st.lists(good_field(), max_size=3)))
    else:
        name = draw(names)
        gait = draw(st.one_of(st.sampled_from(["A", "B", "C", "Z", "a", ""]), st.integers(0, 3)))
        fields = dict(draw(st.lists(st.one_of(good_field(), any_field()), max_size=3)))
    extra = draw(st.sampled_from(["none", "none", "reach", "reach", "ground", "far"]))
    if gait == "A" and extra in ("none", "reach"):  # A's defaults cannot reach; give it a stance that can
        fields.update({"D": 0.3, "H": 1.0, "x_h1": 0.0, "x_h3": 0.0})
    elif gait == "B" and extra == "ground":  # the rear heel dips below the ground: exit 3
        fields.update({"phi1": -0.4, "clearance": 0.001, "D": 0.3, "H": 0.85})
    elif extra == "far":  # the leg cannot reach: exit 3
        fields.update({"D": 0.5, "H": 1.2})
    fields.pop("gait", None)
    return name, gait, fields


def toml_file(cases: list[tuple[str, object, dict[str, object]]]) -> str:
    out = []
    for name, gait, fields in cases:
        out.append(f"[{toml_string(name)}]")
        out.append(f"gait = {toml_value(gait)}")
        out.extend(f"{toml_string(k)} = {toml_value(v)}" for k, v in fields.items())
        out.append("")
    return "\n".join(out)


def check_success(out: Path, cases: list[tuple[str, object, dict[str, object]]]) -> None:
    report = json.loads((out / "report.json").read_text())
    assert [c["name"] for c in report["cases"]] == [name for name, _, _ in cases]
    for record, (_, gait, fields) in zip(report["cases"], cases, strict=True):
        assert record["gait"] == gait
        for key, value in fields.items():
            assert record["params"][key] == float(value)  # type: ignore[arg-type]
        dt = float(fields.get("dt", CLI_DT))  # type: ignore[arg-type]
        assert record["params"]["dt"] == dt
        data = np.genfromtxt(out / record["name"] / "timeseries.csv", delimiter=",", names=True, dtype=None)
        assert record["samples"] == len(data) == math.ceil(record["params"]["Tc"] / dt - 1e-9)
        assert np.allclose(np.diff(data["t"]), dt, atol=1e-9)
        for j in JOINT_NAMES:
            assert record["peak_abs"]["torque"][j] == np.abs(data[f"tau_{j}"]).max()
            assert record["peak_abs"]["angle"][j] == np.abs(data[f"q_{j}"]).max()


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(case_table(), min_size=1, max_size=3, unique_by=lambda case: case[0]))
def test_random_case_files_run_and_match_their_inputs_or_exit_2_or_3_with_one_line(cases) -> None:
    with tempfile.TemporaryDirectory() as root:
        base = Path(root)
        path = base / "cases.toml"
        path.write_text(toml_file(cases), encoding="utf-8", errors="surrogatepass")
        out = base / "out"
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            code = main(["--out", str(out), "--cases", str(path), "--quiet", "--no-figures", "--no-animation",
                         "--dt", str(CLI_DT)])  # fmt: skip
        event(f"exit {code}")
        assert {p.name for p in base.iterdir()} <= {"cases.toml", "out"}
        if code == 0:
            check_success(out, cases)
        else:
            assert code in (2, 3), err.getvalue()
            lines = err.getvalue().strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("heubr-compare-gaits: error: "), err.getvalue()
            assert not (out / "report.json").exists()
        assert [p.name for p in out.rglob("*") if p.name.startswith(".")] in ([], [".heubr_gait-compare-gaits.json"])
