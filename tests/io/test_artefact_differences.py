"""The one comparison of generated artefacts with committed ones passes a last-bit change and fails a real one."""

from __future__ import annotations

import copy
import json
import math

import pytest

from heubr_gait.io.differences import JSON_REL_TOL, json_differences, numbers_close
from heubr_gait.studies.robot_sets import robot_sets_path
from support.artefacts import assert_same_json

ROMEO = json.loads(robot_sets_path("romeo").read_text())


def _last_bit(x: float) -> float:
    """``x`` moved by 2 units in the last place: what another CPU's arithmetic gives."""
    return math.nextafter(math.nextafter(x, math.inf), math.inf)


def test_romeos_committed_file_equals_its_amd_rerun_whose_one_usage_differs_in_the_last_digit():
    # the value an AMD EPYC rerun of the search wrote (committed 0.9463899347367538): 2.3e-16 relative
    amd = copy.deepcopy(ROMEO)
    (name, usage) = amd["outcome"]["A_D0.3"]["worst"]["A"][1]
    assert (name, usage) == ("left_knee_joint effort", 0.9463899347367538)
    amd["outcome"]["A_D0.3"]["worst"]["A"][1][1] = 0.9463899347367536
    assert json_differences(ROMEO, amd) == []
    assert_same_json(ROMEO, amd, "romeo's sets against a rerun")


def test_every_number_of_a_file_moved_in_its_last_bits_still_agrees():
    def moved(value):
        if isinstance(value, dict):
            return {k: moved(v) for k, v in value.items()}
        if isinstance(value, list):
            return [moved(v) for v in value]
        if isinstance(value, float) and value != 0.0:
            return _last_bit(value)
        return value

    assert json_differences(ROMEO, moved(ROMEO)) == []


@pytest.mark.parametrize(
    ("path", "value", "where"),
    [
        (("values", "BC", "x_h1"), 0.04736314782550946 * (1 + 1e-8), "/values/BC/x_h1"),  # 0.5 nm in x_h1 [m]
        (("outcome", "BC", "within_limits"), True, "/outcome/BC/within_limits"),
        (("outcome", "A_D0.5", "binding", "A"), "right_hip_joint velocity", "/outcome/A_D0.5/binding/A"),
        (("stats", "BC", "evaluated"), 833, "/stats/BC/evaluated"),
    ],
)
def test_a_changed_parameter_outcome_binding_or_count_is_a_difference_named_by_its_path(path, value, where):
    changed = copy.deepcopy(ROMEO)
    node = changed
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    differences = json_differences(ROMEO, changed)
    assert len(differences) == 1 and differences[0].startswith(where + ":"), differences
    with pytest.raises(AssertionError, match="1 difference"):
        assert_same_json(ROMEO, changed, "romeo's sets")


def test_a_dropped_key_a_shorter_list_and_a_number_for_a_boolean_are_structural_differences():
    assert json_differences({"a": 1, "b": 2}, {"a": 1}) == ["/: keys missing ['b'], unexpected []"]
    assert json_differences([1.0, 2.0], [1.0]) == ["/: 1 items instead of 2"]
    assert json_differences({"f": True}, {"f": 1}) == ["/f: number 1 instead of True True"]
    assert json_differences({"f": None}, {"f": 0.0}) != []


def test_the_tolerance_is_relative_with_nan_equal_to_nan_and_zero_matched_only_by_denormals():
    assert JSON_REL_TOL == 1e-9
    assert numbers_close(1.0, 1.0 + 5e-10, JSON_REL_TOL) and not numbers_close(1.0, 1.0 + 2e-9, JSON_REL_TOL)
    assert numbers_close(float("nan"), float("nan"), JSON_REL_TOL) and not numbers_close(float("nan"), 0.0, 1.0)
    assert numbers_close(0.0, 1e-320, JSON_REL_TOL) and not numbers_close(0.0, 1e-12, JSON_REL_TOL)
