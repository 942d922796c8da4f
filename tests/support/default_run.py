"""One default compare-gaits run shared by the test modules that only read its outputs.

``--no-figures --no-animation --no-robustness``, the paper's cases at the default step: test_paper_claims.py and
test_energy_and_modes.py read the same run, so the session computes it once (the first module to ask pays it).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from heubr_gait.cli.compare import main as compare_main

TEXT_COLUMNS = ("phase", "mode_left", "mode_right")
"""The columns of timeseries.csv that hold words; every other column is a number."""
DEFAULT_RUN_ARGS = ("--no-figures", "--no-animation", "--no-robustness", "--quiet")
_FOLDER: list[Path] = []


def default_run_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The output folder of the shared run, made on the first call of the session. Read it, never write to it."""
    if not _FOLDER:
        out = tmp_path_factory.mktemp("default_run")
        assert compare_main(["--out", str(out), *DEFAULT_RUN_ARGS]) == 0
        _FOLDER.append(out)
    return _FOLDER[0]


def report_and_series(out: Path) -> tuple[dict, dict[str, dict[str, np.ndarray]]]:
    """A compare-gaits output folder's report.json, and each case's timeseries.csv as column -> array.

    The columns of :data:`TEXT_COLUMNS` are arrays of text, the others of floats (units as the header says).
    """
    report = json.loads((out / "report.json").read_text())
    series = {}
    for case in report["cases"]:
        with open(out / case["timeseries"], newline="") as f:
            rows = list(csv.reader(f))
        header, body = rows[0], rows[1:]
        series[case["name"]] = {
            name: np.array([r[i] for r in body]) if name in TEXT_COLUMNS else np.array([float(r[i]) for r in body])
            for i, name in enumerate(header)
        }
    return report, series
