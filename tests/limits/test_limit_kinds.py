"""A limit kind added in the test folder alone, and the one check against the records of a case.

:class:`JointPower` (a peak joint power ``|tau * v| <= P`` [W]) is written here, not in the package: it is
plugged into a limit set through ``Limits.extra_kinds`` and :func:`heubr_gait.limits.check_limits` reports it.
The motions are small arrays whose peaks are worked out by hand in each test.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import heubr_gait as hg
from heubr_gait.analysis.comparison import check_case_result
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.limits import JOINT_NAMES, JointBoundKind, JointLimit, Limits, Motion, check_limits

KNEE = "left_knee_joint"
KNEE_COLUMN = JOINT_NAMES.index(KNEE)  # in tau; in q and v after the 3 base coordinates


@dataclass(frozen=True)
class JointPower(JointBoundKind):
    """Peak mechanical power of every driving joint: ``max |tau * v| <= peak_w`` [W]."""

    peak_w: float
    name = "power"
    unit = "W"

    def peak(self, motion: Motion, joint: str) -> float:
        """``max |tau * v|`` at ``joint`` [W]."""
        return float(np.max(np.abs(motion.torque(joint) * motion.velocity(joint))))

    def bound(self, limits: Limits, joint: str) -> float:
        """The same power limit at every joint [W]."""
        return self.peak_w


def hand_limits() -> Limits:
    """Limits of no robot in particular: every joint -1..1 rad, 6 rad/s, 100 N m; 1 cm margin; friction 0.8."""
    return Limits({j: JointLimit(-1.0, 1.0, 6.0, 100.0) for j in JOINT_NAMES})


def knee_motion(locked: tuple[str, ...] = ()) -> tuple[np.ndarray, ...]:
    """Four samples in which only the left knee moves: v = 0, 1, 2, 1 rad/s and tau = 10, 20, 25, 40 N m.

    Its power |tau v| is 0, 20, 50, 40 W: peak 50 W (at 2 rad/s, 25 N m). Every joint stays at 0 rad (the middle
    of its range), the ZMP 5 cm inside the support, and every sample has a valid force split.
    """
    n = 4
    q, v, tau = np.zeros((n, 11)), np.zeros((n, 11)), np.zeros((n, 8))
    v[:, 3 + KNEE_COLUMN] = [0.0, 1.0, 2.0, 1.0]
    tau[:, KNEE_COLUMN] = [10.0, 20.0, 25.0, 40.0]
    return q, v, tau, np.full(n, 0.05), np.ones(n, bool), locked


def test_a_power_limit_added_in_the_test_folder_is_reported_by_the_one_check_where_the_power_exceeds_it():
    limits = hand_limits().replace(extra_kinds=(JointPower(40.0),))
    check = check_limits(*knee_motion(), limits)
    assert check.usage[f"{KNEE} power"] == pytest.approx(50.0 / 40.0, rel=1e-12)
    assert check.usage["right_knee_joint power"] == 0.0
    assert not check.feasible
    assert check.binding == f"{KNEE} power"
    assert check.violations == ({"joint": KNEE, "quantity": "power", "value": 50.0, "limit": 40.0, "unit": "W"},)
    # the default kinds are checked as before: 2 rad/s of 6, 40 N m of 100, the ZMP 4 cm beyond the required 1 cm
    assert check.usage[f"{KNEE} velocity"] == pytest.approx(2.0 / 6.0, rel=1e-12)
    assert check.usage[f"{KNEE} effort"] == pytest.approx(0.4, rel=1e-12)
    assert check.usage["zmp margin"] == pytest.approx(1.0 + (0.01 - 0.05) / 0.01, rel=1e-12)
    assert check.usage["friction"] == 0.0
    assert check.peak_load == pytest.approx(0.4, rel=1e-12)  # the power counts in no peak load


def test_a_power_limit_above_the_peak_power_holds_and_reports_no_violation():
    check = check_limits(*knee_motion(), hand_limits().replace(extra_kinds=(JointPower(1000.0),)))
    assert check.usage[f"{KNEE} power"] == pytest.approx(50.0 / 1000.0, rel=1e-12)
    assert check.feasible and check.binding is None
    assert check.violations == ()


def test_a_power_limit_does_not_count_at_a_locked_joint_whose_torque_is_a_reaction():
    check = check_limits(*knee_motion(locked=(KNEE,)), hand_limits().replace(extra_kinds=(JointPower(40.0),)))
    assert f"{KNEE} power" not in check.usage and f"{KNEE} effort" not in check.usage
    assert check.usage[f"{KNEE} position"] == 0.0  # a locked joint still counts its position
    assert check.feasible and check.violations == ()


def test_a_limit_set_with_an_added_kind_shows_it_in_its_record_and_fingerprint_and_the_default_set_does_not():
    plain = hand_limits()
    power = plain.replace(extra_kinds=(JointPower(40.0),))
    assert "extra_kinds" not in plain.to_dict()
    assert power.to_dict()["extra_kinds"] == [{"kind": "power", "unit": "W", "peak_w": 40.0}]
    assert power.fingerprint() != plain.fingerprint()
    assert [k.name for k in power.kinds][-1] == "power"


def test_a_limit_set_refuses_an_added_kind_that_is_not_a_limit_kind_or_repeats_a_name():
    with pytest.raises(InvalidParameter, match="extra_kinds"):
        hand_limits().replace(extra_kinds=("power",))
    with pytest.raises(InvalidParameter, match="repeat"):
        hand_limits().replace(extra_kinds=(JointPower(40.0), JointPower(50.0)))


def test_the_one_check_and_the_limit_violations_of_a_case_give_the_same_records_where_the_case_leaves_a_limit():
    result = hg.run_case(hg.Case("A_D0.5", *hg.PRESETS["A_D0.5"]))
    robot = result.robot
    records = result.limit_violations()
    assert records, "HEUBR_1's A_D0.5 bends its right ankle past -1 rad"
    assert tuple(records) == check_case_result(result, robot.limits).violations
    # the ankle's record, from the cycle's own samples and HEUBR_1's assumed ankle range of +-1 rad
    ankle = result.cycle.q[:, 3 + JOINT_NAMES.index("right_ankle_joint")]
    lowest = float(ankle.min())
    assert lowest < -1.0
    assert {"joint": "right_ankle_joint", "quantity": "position", "value": lowest, "limit": -1.0, "unit": "rad"} in (
        records
    )
    check = check_case_result(result, robot.limits)
    assert check.usage["right_ankle_joint position"] == pytest.approx(float(np.max(np.abs(ankle))), rel=1e-12)
    assert robot.limits.joints == dict(robot.joint_limits)  # the robot's own set: its URDF's joint limits


def test_a_robot_owns_its_default_limit_set_which_is_what_its_urdf_gives():
    talos = hg.robot("talos")
    own = talos.limits
    read = hg.limits_from_urdf(robot=talos)
    assert own.robot == "talos" and own.to_dict() == read.to_dict() and own.fingerprint() == read.fingerprint()
    assert (own.min_zmp_margin_m, own.friction) == (0.01, 0.8)
    assert talos.limits is own  # read once
    assert hg.load_limits(robot=talos) is own  # no file: the robot's own set
