"""Every command's ``--help`` explains its options itself and names the docs once, at its end.

A wheel has no ``docs/`` folder: an option's help that says "(docs/robots.md)" sends its reader nowhere. So
each help ends with one sentence naming the source repository's page that says more, and no other line of
it points into ``docs/``.
"""

from __future__ import annotations

import re
import runpy
import sys

import pytest

from heubr_gait.cli import compare, envelope, make_urdf, robots, simulate
from heubr_gait.cli.helptext import more_in_docs
from support.paths import ROOT

ENTRY_POINTS = {
    "heubr-compare-gaits": compare,
    "heubr-envelope": envelope,
    "heubr-simulate": simulate,
    "heubr-make-urdf": make_urdf,
}
SCRIPTS_WRITING_DOCS = ("draw_model.py", "measure_startup.py")
"""Scripts whose help names the docs file they write (docs/img/model.png, docs/performance.md): no pointer."""
POINTER = re.compile(r"More in the repository's docs/([a-z_]+\.md)\.$")


def _flat(text: str) -> str:
    return " ".join(text.split())


def _check(text: str) -> str:
    """The page the help names, after checking that its last sentence is the only mention of docs/."""
    flat = _flat(text)
    match = POINTER.search(flat)
    assert match is not None, flat[-200:]
    assert flat.count("docs/") == 1, re.findall(r".{40}docs/.{20}", flat)
    assert (ROOT / "docs" / match.group(1)).is_file(), match.group(1)
    return match.group(1)


def test_the_entry_points_are_the_four_commands_of_the_package():
    text = (ROOT / "pyproject.toml").read_text()
    scripts = text.split("[project.scripts]", 1)[1].split("\n[", 1)[0]
    assert sorted(re.findall(r"^(heubr-[a-z-]+) =", scripts, re.M)) == sorted(ENTRY_POINTS)


@pytest.mark.parametrize("name", sorted(ENTRY_POINTS))
def test_each_commands_help_points_to_the_docs_once_at_its_end(name):
    parser = ENTRY_POINTS[name].build_parser()
    assert _check(parser.format_help()) == "cli.md"
    # every option still explains itself: the folder rule in full where there is an --out DIR
    flat = _flat(parser.format_help())
    if "--out DIR" in flat:
        assert "a folder holding other files is refused" in flat and "a failed run keeps the previous outputs" in flat


def test_the_robot_comparisons_help_points_to_its_page():
    assert _check(robots.build_parser().format_help()) == "robots.md"


SCRIPTS = sorted(p for p in (ROOT / "scripts").glob("*.py") if p.name not in SCRIPTS_WRITING_DOCS)


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_each_scripts_help_points_to_the_docs_once_at_its_end(script, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", [str(script), "--help"])
    with pytest.raises(SystemExit) as stop:
        runpy.run_path(str(script), run_name="__main__")
    assert stop.value.code == 0
    _check(capsys.readouterr().out)


def test_the_pointer_is_one_sentence_naming_a_page():
    assert more_in_docs() == "More in the repository's docs/cli.md."
    assert more_in_docs("robots.md") == "More in the repository's docs/robots.md."
