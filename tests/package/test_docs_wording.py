"""What the docs say of the package agrees with the package: the robot catalogue, and which measure a number is."""

from __future__ import annotations

import re

from heubr_gait.robots import robot_names
from support.paths import ROOT


def _row(text: str, command: str) -> str:
    return next(line for line in text.splitlines() if line.startswith(f"| `{command}"))


def test_the_commands_table_lists_every_robot_make_urdf_writes():
    row = _row((ROOT / "docs" / "cli.md").read_text(), "heubr-make-urdf")
    named = re.findall(r"`([a-z0-9_]+)`", row.split("|")[2])
    assert named == list(robot_names()), named


def _least_cot(results: str) -> dict[str, int]:
    """The robots table's least CoT of C against A, in %, per robot."""
    out = {}
    for line in results.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 8 and cells[1] == "A" and cells[4].endswith("%"):
            out[cells[0]] = int(cells[4].replace("%", "").replace("+", "").strip())
    return out


def test_the_readme_says_which_cost_of_transport_each_of_its_figures_is_and_they_match_the_results_page():
    readme = " ".join((ROOT / "README.md").read_text().split())
    results = (ROOT / "docs" / "results.md").read_text()
    # the paper cases' own cost of transport (gaits.md: Talos +7.9 %, G1 +18.9 %) ...
    assert "cost of transport of those paper cases 8-19 % higher" in readme
    gaits = " ".join((ROOT / "docs" / "gaits.md").read_text().split())
    assert "(Talos +7.9 %, G1 +18.9 %: these cases' own" in gaits
    # ... and the least a search finds per speed, named as another measure, with the table's range
    least = _least_cot(results)
    low, high = sorted((least["Talos"], least["G1"]))
    assert (low, high) == (39, 59)
    assert f"The *least* cost of transport a search finds per gait over three walking speeds, another measure, is " \
           f"{low}-{high} % higher for C" in readme  # fmt: skip
    flat = " ".join(results.split())
    assert "**Two measures of the cost of transport.**" in flat
    assert f"(Talos +{least['Talos']} %, G1 +{least['G1']} % for C against A)" in flat
    assert "Talos +7.9 %, G1 +18.9 %" in flat
