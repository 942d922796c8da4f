"""The tests' one comparison of a generated artefact with a committed one: structure and numbers, never text.

A last-bit difference (another CPU, another numpy) passes; a difference of physical meaning fails with the
paths of the first differing values. Built on :mod:`heubr_gait.io.differences`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from heubr_gait.io.differences import (
    JSON_REL_TOL,
    URDF_REL_TOL,
    differences_message,
    json_differences,
    urdf_differences,
)


def assert_same_urdf(expected_text: str, actual_text: str, what: str, fix: str = "", rel: float = URDF_REL_TOL) -> None:
    """Fail unless the two URDF texts are the same XML tree with every number within ``rel`` relative."""
    differences = urdf_differences(expected_text, actual_text, rel)
    assert not differences, differences_message(what, differences, rel) + (f"\n  fix: {fix}" if fix else "")


def assert_same_json(expected: Any, actual: Any, what: str, fix: str = "", rel: float = JSON_REL_TOL) -> None:
    """Fail unless the two JSON values (or the texts/paths of JSON files) agree in structure, numbers within ``rel``."""
    expected, actual = (_loaded(v) for v in (expected, actual))
    differences = json_differences(expected, actual, rel)
    assert not differences, differences_message(what, differences, rel) + (f"\n  fix: {fix}" if fix else "")


def _loaded(value: Any) -> Any:
    if isinstance(value, Path):
        return json.loads(value.read_text())
    if isinstance(value, str):
        return json.loads(value)
    return value
