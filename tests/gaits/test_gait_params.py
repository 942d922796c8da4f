"""Gait parameters: the restrictions of section III, the presets, the overrides."""

from __future__ import annotations

import dataclasses
import math

import pytest

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.planning.gait_params import (
    PRESETS,
    GaitParameters,
    defaults_for,
    field_names,
    gait_parameters,
    preset,
    with_overrides,
)

ALPHA = 0.4636


def test_the_paper_gait_a_cases_are_presets_with_the_paper_values() -> None:
    g, p = preset("A_D0.3")
    assert g == "A"
    assert (p.D, p.H, p.Tc, p.beta, p.mu, p.alpha, p.x_h1, p.x_h3) == (0.3, 1.0, 2.0, 0.5, 1.0, ALPHA, 0.0, 0.0)
    g, p = preset("A_D0.5")
    assert g == "A"
    assert (p.D, p.H, p.x_h1, p.x_h3) == (0.5, 0.8, -0.05, -0.05)


def test_gaits_b_and_c_share_every_parameter_and_keep_the_paper_d_and_h() -> None:
    gb, pb = preset("B_D0.5")
    gc, pc = preset("C_D0.5")
    assert (gb, gc) == ("B", "C")
    assert pb == pc
    assert (pb.D, pb.H, pb.Tc, pb.beta, pb.mu) == (0.5, 0.95, 2.0, 0.5, 1.0)


def test_presets_are_named_as_the_paper_cases() -> None:
    from heubr_gait.analysis.cases import PAPER_CASES

    assert sorted(PRESETS) == ["A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5", "C_D0.5_toe"]  # C_D0.5_toe: not a paper case
    assert PAPER_CASES == ("A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5")
    with pytest.raises(InvalidParameter, match="A_D0.3"):
        preset("A_D0.4")


def test_th_defaults_to_half_the_double_support() -> None:
    p = GaitParameters(Tc=3.0, beta=0.4)
    assert p.Td == pytest.approx(1.2)
    assert p.th == pytest.approx(0.6)
    assert GaitParameters(Tc=3.0, beta=0.4, Th=0.3).th == 0.3


@pytest.mark.parametrize(
    ("field", "value", "bound_text"),
    [
        ("D", 0.0, "> 0"),
        ("D", -0.3, "> 0"),
        ("H", 0.0, "> 0"),
        ("Tc", -1.0, "> 0"),
        ("clearance", 0.0, "> 0"),
        ("beta", 0.0, "0 < beta < 1"),
        ("beta", 1.0, "0 < beta < 1"),
        ("mu", -0.01, "0 <= mu <= 1"),
        ("mu", 1.01, "0 <= mu <= 1"),
        ("x_h1", 0.2501, "0.5*D"),
        ("x_h3", -0.26, "0.5*D"),
        ("varphi1", ALPHA - math.pi / 2, "varphi1 < 0"),
        ("varphi1", 0.0, "varphi1 < 0"),
        ("psi1", math.pi / 2 - ALPHA, "psi1 < pi/2 - alpha"),
        ("gamma", -math.pi / 2, "-pi < gamma < -pi/2"),
        ("gamma", -math.pi, "-pi < gamma < -pi/2"),
        ("Th", 1.0, "Th < Td"),
        ("Th", 0.0, "0 < Th"),
        ("dt", 0.0, "0 < dt"),
        ("dt", 2.0, "dt < Tc"),
        ("foot_flat_fraction", 0.0, "0 < foot_flat_fraction"),
        ("heel_off_fraction", 1.0, "heel_off_fraction < 1"),
        ("max_leg_extension", 1.0, "max_leg_extension < 1"),
        ("alpha", math.pi / 2, "pi/2"),
        ("D", math.nan, "finite"),
        ("H", "0.9", "real number"),
        ("beta", True, "real number"),
    ],
)
def test_a_violated_restriction_raises_naming_the_field_value_and_bound(
    field: str, value: object, bound_text: str
) -> None:
    with pytest.raises(InvalidParameter) as info:
        GaitParameters(**{field: value})  # type: ignore[arg-type]
    assert info.value.field == field
    assert info.value.value is value or info.value.value == value or value != value
    assert bound_text in info.value.bound
    assert field in str(info.value)


def test_phi1_must_be_below_psi1() -> None:
    with pytest.raises(InvalidParameter) as info:
        GaitParameters(psi1=0.5, phi1=0.5)
    assert info.value.field == "phi1"
    assert "psi1" in info.value.bound


def test_phi1_may_not_turn_the_foot_past_vertical() -> None:
    with pytest.raises(InvalidParameter) as info:
        GaitParameters(phi1=-ALPHA - 0.01)
    assert info.value.field == "phi1"


def test_parameters_are_frozen() -> None:
    p = GaitParameters()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.D = 0.4  # type: ignore[misc]


def test_overrides_change_only_the_given_fields_and_are_validated() -> None:
    p = gait_parameters("C", {"D": 0.4, "x_h1": 0.01})
    base = defaults_for("C")
    assert (p.D, p.x_h1) == (0.4, 0.01)
    assert p.H == base.H and p.gamma == base.gamma
    assert base.replace(D=0.4, x_h1=0.01) == p
    with pytest.raises(InvalidParameter) as info:
        gait_parameters("A", {"x_h1": 0.3})  # D = 0.5 -> |x_h1| <= 0.25
    assert info.value.field == "x_h1"


def test_unknown_override_field_is_rejected_with_the_valid_fields_listed() -> None:
    with pytest.raises(InvalidParameter) as info:
        with_overrides(GaitParameters(), {"step_length": 0.4})
    assert info.value.field == "step_length"
    for name in field_names():
        assert name in info.value.bound


def test_unknown_gait_is_rejected() -> None:
    with pytest.raises(InvalidParameter) as info:
        defaults_for("D")
    assert info.value.field == "gait"


def test_defaults_for_each_gait_are_the_d05_presets() -> None:
    for g in "ABC":
        assert defaults_for(g) == PRESETS[f"{g}_D0.5"][1]


def test_integers_are_accepted_and_stored_as_floats() -> None:
    p = GaitParameters(Tc=2, H=1)
    assert isinstance(p.Tc, float) and p.Tc == 2.0
