"""One default compare-gaits run shared by the test modules that only read its outputs.

``--no-figures --no-animation --no-robustness``, the paper's cases at the default step: test_paper_claims.py and
test_energy_and_modes.py read the same run, so the session computes it once (the first module to ask pays it).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from heubr_gait.cli.compare import main as compare_main

DEFAULT_RUN_ARGS = ("--no-figures", "--no-animation", "--no-robustness", "--quiet")
_FOLDER: list[Path] = []


def default_run_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The output folder of the shared run, made on the first call of the session. Read it, never write to it."""
    if not _FOLDER:
        out = tmp_path_factory.mktemp("default_run")
        assert compare_main(["--out", str(out), *DEFAULT_RUN_ARGS]) == 0
        _FOLDER.append(out)
    return _FOLDER[0]
