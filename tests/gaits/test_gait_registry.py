"""Every registered gait's data agrees with what the package does with it: presets, fields, toe, box, style."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from heubr_gait.analysis.cases import PAPER_CASES
from heubr_gait.envelope.space import FREE_PARAMETERS, SearchSettings, SearchSpace
from heubr_gait.exceptions import HeubrGaitError, InvalidParameter
from heubr_gait.gaits import (
    PRESETS,
    UNUSED_FIELDS,
    check_gait,
    defaults_for,
    gait,
    gait_letters,
    gaits,
    in_words,
    toe_locked_letters,
)
from heubr_gait.gaits.parameters import GaitParameters, field_names
from heubr_gait.planning.contacts import event_times, foot_modes
from heubr_gait.planning.cycle import plan_cycle
from heubr_gait.robots.params import JOINT_NAMES

LETTERS = gait_letters()
ANOTHER_VALUE: dict[str, object] = {
    "varphi1": -0.5,
    "psi1": 0.8,
    "phi1": 0.2,
    "gamma": -2.0,
    "foot_flat_fraction": 0.9,
    "heel_off_fraction": 0.3,
    "event_order": "legacy",
}
"""A valid value other than every preset's for each field that some gait leaves unused."""
TOE = [3 + JOINT_NAMES.index(j) for j in ("left_toe_joint", "right_toe_joint")]


def test_the_package_registers_the_papers_three_gaits_in_order():
    assert LETTERS == ("A", "B", "C") and tuple(g.letter for g in gaits()) == LETTERS
    assert list(PRESETS) == ["A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5", "C_D0.5_toe"]
    assert PAPER_CASES == ("A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5")
    assert dict(UNUSED_FIELDS) == {g.letter: g.unused_fields for g in gaits()}
    assert [g.locked_joints for g in gaits()] == [("left_toe_joint", "right_toe_joint")] * 2 + [()]
    assert toe_locked_letters() == ("A", "B") and in_words(toe_locked_letters()) == "A and B"
    assert in_words(LETTERS) == "A, B and C" and in_words(("C",)) == "C"


def test_an_unknown_gait_letter_is_refused_in_one_line_naming_the_known_ones():
    for bad in ("E", "a", "", None, ["A"]):
        with pytest.raises(InvalidParameter) as e:
            gait(bad)
        assert "must be one of ['A', 'B', 'C']" in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(InvalidParameter, match="must be one of"):
        check_gait("D")


@pytest.mark.parametrize("letter", LETTERS)
def test_a_gaits_presets_are_its_own_and_plan(letter):
    g = gait(letter)
    assert g.default_preset in g.presets and set(g.paper_presets) <= set(g.presets)
    assert defaults_for(letter) is g.presets[g.default_preset]
    for name, params in g.presets.items():
        assert PRESETS[name] == (letter, params) and isinstance(params, GaitParameters)
        cycle = plan_cycle(name)
        assert cycle.gait == letter and cycle.locked_joints == g.locked_joints
        assert cycle.t[-1] == pytest.approx(params.Tc - params.dt, abs=1e-12)


@pytest.mark.parametrize("letter", LETTERS)
def test_a_gaits_unused_fields_change_nothing_in_its_plan_and_the_others_change_it(letter):
    g = gait(letter)
    base = g.defaults
    reference = plan_cycle(letter, base)
    assert set(g.unused_fields) <= set(ANOTHER_VALUE)
    assert set(g.used_fields) == set(field_names()) - set(g.unused_fields)
    for name, value in ANOTHER_VALUE.items():
        if name in g.unused_fields:
            other = plan_cycle(letter, base.replace(**{name: value}))
            np.testing.assert_array_equal(other.q, reference.q, err_msg=name)
            np.testing.assert_array_equal(other.contacts, reference.contacts, err_msg=name)
            continue
        try:
            other = plan_cycle(letter, base.replace(**{name: value}))
        except HeubrGaitError:  # the gait restricts it (C: foot_flat_fraction 1 in the paper's order) or cannot
            continue  # walk with it: either way the field matters
        moved = not np.array_equal(other.q, reference.q) or not np.array_equal(other.contacts, reference.contacts)
        # event_order alone may leave a plan as it is (B: it only allows heel off after foot flat)
        assert moved or name == "event_order", f"gait {letter} uses {name} but its plan ignores it"


@pytest.mark.parametrize("letter", LETTERS)
def test_a_gaits_toe_is_still_where_it_is_locked_and_moves_where_it_is_driven(letter):
    g = gait(letter)
    cycle = plan_cycle(letter, g.presets[list(g.presets)[-1]])  # C: C_D0.5_toe, whose toe acts
    toe_speed = float(np.abs(cycle.v[:, TOE]).max())
    if g.toe_locked:
        assert toe_speed == 0.0 and float(np.abs(cycle.q[:, TOE]).max()) == 0.0
    else:
        assert toe_speed > 0.5  # [rad/s]


@pytest.mark.parametrize("letter", LETTERS)
def test_a_gaits_events_and_modes_follow_its_mode_sequences(letter):
    g = gait(letter)
    p = g.defaults
    events = event_times(letter, p)
    assert list(events)[0] == "heel_strike" and list(events)[-2:] == ["toe_off", "end"]
    assert ("foot_flat" in events) == g.heel_strike and ("heel_off" in events) == g.rear_rolls
    assert ("ball_to_tip" in events) == g.ball_to_tip
    assert all(0.0 <= t <= p.Td for name, t in events.items() if name != "end")
    assert (events["toe_off"], events["end"]) == (p.Td, p.Tc)
    modes = foot_modes(letter, p)
    assert tuple(m.mode for m in modes["left"]) == g.front_modes
    assert tuple(m.mode for m in modes["right"]) == (*g.rear_modes, "swing")
    assert modes["right"][-1].start_s == p.Td and modes["left"][-1].end_s == p.Tc


@pytest.mark.parametrize("letter", LETTERS)
def test_a_gaits_search_box_varies_only_fields_it_uses_and_keeps_its_fixed_values(letter):
    g = gait(letter)
    box = g.search
    assert FREE_PARAMETERS[letter] == box.free and set(box.free) <= set(g.used_fields)
    assert not set(box.fixed) & set(box.free)
    space = SearchSpace(letter, 0.5, 2.0, SearchSettings())
    for u in (np.zeros(space.dim), np.full(space.dim, 0.5), np.ones(space.dim)):
        params = space.params(u)
        assert all(getattr(params, k) == v for k, v in box.fixed.items())
        assert params.is_paper_order or not box.paper_order


def test_the_gaits_plot_styles_tell_them_apart():
    styles = [g.style for g in gaits()]
    assert len({s.colour for s in styles}) == len({s.marker for s in styles}) == len(styles)
    assert [s.offset for s in styles] == [-0.008, 0.0, 0.008]  # [m] along D in the given-points figure


def test_a_gait_object_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        gait("C").toe_locked = True  # type: ignore[misc]
    with pytest.raises(TypeError):
        gait("C").presets["X"] = defaults_for("C")  # type: ignore[index]
