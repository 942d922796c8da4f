"""The runtime dependencies and the test extra: a package only the tests use is not a runtime dependency."""

from __future__ import annotations

import importlib
import re
import sys

import pytest

from heubr_gait.exceptions import MissingDependency
from support.paths import ROOT

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

SOURCE = ROOT / "src" / "heubr_gait"
SYMPY_IMPORT = r"^\s*(import sympy|from sympy)"


def _project() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]


def _names(requirements: list[str]) -> set[str]:
    return {re.split(r"[\s<>=!~;\[]", r, maxsplit=1)[0].lower() for r in requirements}


def test_sympy_is_in_the_test_extra_and_not_a_runtime_dependency():
    project = _project()
    assert "sympy" not in _names(project["dependencies"])
    assert "sympy" in _names(project["optional-dependencies"]["test"])


def test_no_package_module_imports_sympy_and_the_tests_hand_derived_reference_does():
    importing = sorted(
        str(path.relative_to(SOURCE))
        for path in SOURCE.rglob("*.py")
        if re.search(SYMPY_IMPORT, path.read_text(encoding="utf-8"), re.M)
    )
    assert importing == []
    assert re.search(SYMPY_IMPORT, (ROOT / "tests" / "support" / "lagrange9.py").read_text(encoding="utf-8"), re.M)


def test_the_hand_derived_reference_without_sympy_raises_one_line_naming_the_test_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "sympy", None)  # import sympy now raises ImportError
    monkeypatch.delitem(sys.modules, "support.lagrange9", raising=False)
    with pytest.raises(MissingDependency) as caught:
        importlib.import_module("support.lagrange9")
    message = str(caught.value)
    assert message == 'tests/support/lagrange9.py needs sympy, which is not installed; pip install -e ".[test]"'
    assert "\n" not in message


def test_the_hand_derived_reference_imports_with_sympy_installed():
    pytest.importorskip("sympy")
    module = importlib.import_module("support.lagrange9")
    assert module.N_COORDS == 11
