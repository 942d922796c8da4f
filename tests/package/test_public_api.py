"""The public API a newcomer meets: what ``heubr_gait`` exports, its version, the feasible search's result."""

from __future__ import annotations

import dataclasses
import json
import sys

import pytest

import heubr_gait as hg
from heubr_gait.envelope import PointResult, SearchSettings
from heubr_gait.envelope.frontier import FrontierEntry
from support.paths import ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib



def test_all_is_sorted_and_every_name_in_it_resolves():
    assert hg.__all__ == sorted(hg.__all__)
    assert len(set(hg.__all__)) == len(hg.__all__)
    for name in hg.__all__:
        assert getattr(hg, name) is not None, name
    assert set(hg.__all__) <= set(dir(hg))
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        hg.not_a_name  # noqa: B018


def test_the_tutorials_names_are_the_packages_own_objects():
    from heubr_gait.analysis.comparison import check_case_result
    from heubr_gait.envelope.point import search_feasible
    from heubr_gait.reports.animation import write_animation_html
    from heubr_gait.robots import robot

    assert hg.search_feasible is search_feasible and hg.check_case_result is check_case_result
    assert hg.robot is robot and hg.write_animation_html is write_animation_html


def test_the_version_is_pyprojects_installed_or_not():
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert hg.__version__ == version
    assert hg.version.FALLBACK_VERSION == version  # what a source tree that is not installed reports


def test_a_point_results_params_is_a_gait_parameters_that_a_case_takes():
    found = hg.search_feasible("C", 0.5, 2.0)
    assert found.feasible and isinstance(found.params, hg.GaitParameters)
    assert (found.params.D, found.params.Tc, found.params.dt) == (0.5, 2.0, 1e-3)
    result = hg.run_case(hg.Case("found", "C", found.params))
    assert hg.check_case_result(result, hg.limits_from_urdf()).feasible


def test_envelope_json_keeps_the_params_as_a_dict_of_every_field_and_reads_back_equal():
    found = hg.search_feasible("A", 0.3, 2.0)
    record = json.loads(json.dumps(found.to_dict()))
    assert record["params"] == dataclasses.asdict(found.params)
    assert list(record["params"]) == [f.name for f in dataclasses.fields(hg.GaitParameters)]
    back = PointResult.from_dict("A", record)
    assert back.params == found.params and isinstance(back.params, hg.GaitParameters)
    entry = FrontierEntry("A", 2.0, 0.3, None, False, found, None, (found,))
    assert json.loads(json.dumps(entry.to_dict()))["params"] == record["params"]
    assert PointResult.from_dict("A", {**record, "params": None}).params_dict() is None


@pytest.mark.parametrize(
    ("gait", "D", "Tc"),
    [("A", 0.3, 2.0), ("A", 0.5, 2.0), ("B", 0.5, 2.0), ("C", 0.5, 2.0), ("C", 0.45, 1.6), ("B", 0.45, 1.6)],
)
def test_the_default_search_finds_the_papers_steps_feasible(gait, D, Tc):
    found = hg.search_feasible(gait, D, Tc)
    assert found.feasible, (gait, D, Tc, found.binding)
    assert found.binding is None and found.params.D == D and found.params.Tc == Tc


def test_the_envelopes_lighter_per_step_settings_miss_c_at_045_m_in_16_s_where_the_default_finds_it():
    lighter = hg.search_feasible("C", 0.45, 1.6, settings=SearchSettings())
    assert not lighter.feasible and lighter.binding == "zmp margin"
    assert hg.DEFAULT_SEARCH.population * hg.DEFAULT_SEARCH.generations > 3 * 16 * 5
    assert hg.search_feasible("C", 0.45, 1.6).feasible


def test_the_default_search_on_another_robot_scales_its_hip_heights_to_the_leg():
    limits = hg.limits_from_urdf(robot=hg.robot("g1"))
    found = hg.search_feasible("C", 0.3, 1.6, limits, robot=hg.robot("g1"))
    assert found.feasible and found.params.H < 0.7  # below HEUBR_1's range: G1's leg is 0.637 m
    result = hg.run_case(hg.Case("g1_C", "C", found.params), robot=hg.robot("g1"))
    assert hg.check_case_result(result, limits).feasible
