"""Fixtures the test modules share: an output folder holding an earlier run, and a guard against a blocked read."""

from __future__ import annotations

import signal
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import settings

from support.cli_runs import CASE, SMALL, in_process

# The same draws on every machine and every run (a property test that found a new example on one CI run and not
# the next would be a test that depends on the run); explore new draws with --hypothesis-profile=explore.
settings.register_profile("repeatable", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile("repeatable")


@pytest.fixture
def cases(tmp_path: Path) -> Path:
    """A cases file of one small gait-A case, ``A1``."""
    path = tmp_path / "cases.toml"
    path.write_text(f'["A1"]\n{CASE}')
    return path


@pytest.fixture
def previous(tmp_path: Path, cases: Path) -> Path:
    """An output folder holding a complete earlier compare run of :func:`cases`."""
    out = tmp_path / "out"
    code, err = in_process("heubr-compare-gaits", ["--out", str(out), "--cases", str(cases), *SMALL])
    assert code == 0, err
    assert (out / "report.json").is_file() and (out / "A1" / "timeseries.csv").is_file()
    return out


@pytest.fixture
def no_hang() -> Iterator[None]:
    """Fail (instead of blocking the suite) if the test takes more than 60 s: a reader that blocks on a FIFO."""

    def expire(*_: object) -> None:
        raise AssertionError("the reader blocked for 60 s")

    before = signal.signal(signal.SIGALRM, expire)
    signal.alarm(60)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, before)
