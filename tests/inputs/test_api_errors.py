"""The Python API's own errors: every public function checks its arguments and raises the package's exceptions.

Types, shapes, finiteness, contact arrays' shape and dtype, monotonic time and the command line's bounds
are checked before any work, with a message naming the argument, the value and the bound; numpy scalar
types are accepted; the batch calls are bounded; the API refuses what the CLI refuses; a motion's limit
check is one method away.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import heubr_gait as hg
from heubr_gait.analysis.comparison import check_case_result
from heubr_gait.inputs.validation import MAX_BATCH_CANDIDATES, MAX_BATCH_SAMPLES, UNUSED_FIELDS
from heubr_gait.robots import limits_from_urdf
from support.paths import ROOT

DT = 0.02


@pytest.fixture(scope="module")
def cycle() -> hg.PlannedCycle:
    return hg.plan_cycle("A_D0.5", dt=DT)


def motion_of(cycle: hg.PlannedCycle) -> dict[str, np.ndarray]:
    names = ("t", "q", "v", "a", "contacts", "support_min_x", "support_max_x")
    return {n: np.array(getattr(cycle, n)) for n in names}


# ---------------------------------------------------------------- plan_cycle's arguments
@pytest.mark.parametrize(
    ("args", "kwargs", "fragments"),
    [
        (("C", None), {}, ("params = None", "must be a GaitParameters", "C_D0.5")),
        (("C", 0.5), {}, ("params = 0.5", "GaitParameters")),
        ((None, None), {}, ("gait = None", "preset name")),
        (("C_D0.7",), {}, ("gait = 'C_D0.7'", "'C_D0.5'")),
        (("C_D0.5", hg.PRESETS["C_D0.5"][1]), {}, ("params", "must be None with the preset 'C_D0.5'")),
        (("C_D0.5",), {"robot": 3}, ("robot = 3", "must be a heubr_gait.robots.Robot")),
        (("C_D0.5",), {"robot": "nao"}, ("robot = 'nao'", "heubr1")),
        (("C_D0.5",), {"robot": "talos"}, ("robot = 'talos'", "not a name", 'robot=hg.robot("talos")')),
        (("C_D0.5",), {"robot": hg.HEUBR1}, ("robot = RobotParameters(", "not its parameters", "not its .params")),
        (("C_D0.5",), {"dt": "0.01"}, ("dt = '0.01'", "finite real number")),
        (("C_D0.5",), {"dt": np.nan}, ("dt = nan", "finite")),
        (("C_D0.5",), {"dt": True}, ("dt = True", "real number")),
        (("C_D0.5",), {"dt": 3.0}, ("dt = 3.0", "0 < dt < Tc = 2.0 s")),
        (("B", {"gamma": -2.5}), {}, ("gamma = -2.5", "gait B does not use gamma", "remove gamma")),
        (("C", {"bogus": 1}), {}, ("bogus = 1", "unknown field")),
    ],
)
def test_plan_cycle_refuses_bad_arguments_with_the_packages_exceptions(args, kwargs, fragments):
    with pytest.raises(hg.InvalidParameter) as e:
        hg.plan_cycle(*args, **kwargs)
    for fragment in fragments:
        assert fragment in str(e.value), str(e.value)
    assert "\n" not in str(e.value)


def test_plan_cycle_takes_a_preset_name_or_entry_or_a_dict_of_fields():
    gait, params = hg.PRESETS["C_D0.5"]
    by_object = hg.plan_cycle(gait, params, dt=DT)
    for cycle in (hg.plan_cycle("C_D0.5", dt=DT), hg.plan_cycle(hg.PRESETS["C_D0.5"], dt=DT)):
        assert cycle.gait == "C" and cycle.params == params
        np.testing.assert_array_equal(cycle.q, by_object.q)
    custom = hg.plan_cycle("C", {"D": 0.4}, dt=DT)
    assert custom.params == hg.gait_parameters("C", {"D": 0.4})
    assert custom.q[-1, 0] - custom.q[0, 0] == pytest.approx(0.4 * (1 - DT / params.Tc), abs=0.02)


def test_plan_cycle_takes_a_robot_and_the_cycle_carries_it():
    from heubr_gait.analysis.cases import scaled_parameters

    talos = hg.robot("talos")
    params = scaled_parameters(talos, hg.PRESETS["C_D0.5"][1])
    cycle = hg.plan_cycle("C", params, dt=DT, robot=talos)
    assert cycle.robot is talos
    assert hg.plan_cycle("C_D0.5", dt=DT).robot is hg.robot("heubr1")
    assert cycle.q[0, 1] == pytest.approx(params.H, abs=1e-12)  # Talos's hip height, out of HEUBR_1's reach
    with pytest.raises(hg.InvalidParameter, match="must equal the robot's alpha = 0.4636 rad"):
        hg.plan_cycle("C", params, dt=DT)  # HEUBR_1's by default: its foot's alpha is not Talos's


def test_numpy_scalars_are_accepted_as_the_numbers_they_print_as():
    gait, params = hg.PRESETS["C_D0.5"]
    reference = hg.plan_cycle(gait, params, dt=0.01)
    for dt in (np.float32(0.01), np.float64(0.01), np.float16(0.01)):
        cycle = hg.plan_cycle(gait, params, dt=dt)
        assert cycle.n_samples == 200
        np.testing.assert_array_equal(cycle.q, reference.q)
    p = hg.GaitParameters(D=np.float32(0.5), H=np.int64(1), Tc=np.float64(2.0))
    assert (p.D, p.H, p.Tc) == (0.5, 1.0, 2.0) and all(type(x) is float for x in (p.D, p.H, p.Tc))
    with pytest.raises(hg.InvalidParameter, match="must be a real number"):
        hg.GaitParameters(D=np.bool_(True))


def test_the_api_refuses_what_a_case_file_refuses_with_the_same_exception_type(tmp_path):
    from heubr_gait.analysis.cases import load_cases

    for gait, fields in UNUSED_FIELDS.items():
        for name in fields:
            value = "paper" if name == "event_order" else -2.5
            with pytest.raises(hg.InvalidParameter) as api:
                hg.gait_parameters(gait, {name: value})
            path = tmp_path / f"{gait}_{name}.toml"
            path.write_text(f'["x"]\ngait = "{gait}"\n{name} = {value!r}\n'.replace("'", '"'))
            with pytest.raises(hg.InvalidParameter) as cli:
                load_cases(path)
            assert type(api.value) is type(cli.value) and api.value.field == cli.value.field == name
    for field, value in (("D", 50.0), ("H", 6.0), ("Tc", 1e9), ("clearance", 2.0), ("Tc", 0.05)):
        with pytest.raises(hg.InvalidParameter) as api:
            hg.GaitParameters(**{field: value})
        assert api.value.field == field


# ---------------------------------------------------------------- dynamics' arguments
def test_cycle_dynamics_refuses_what_is_not_a_planned_cycle(cycle):
    for bad in (None, "A_D0.5", motion_of(cycle)):
        with pytest.raises(hg.InvalidParameter, match="must be a PlannedCycle"):
            hg.cycle_dynamics(bad)
    with pytest.raises(hg.InvalidParameter, match=r"cycles\[1\] = None .*must be a PlannedCycle"):
        hg.cycle_dynamics_batch([cycle, None])
    with pytest.raises(hg.InvalidParameter, match="must be a list of PlannedCycle"):
        hg.cycle_dynamics_batch(cycle)


@pytest.mark.parametrize("friction", [1e6, 10.5, 0.0, -1.0, np.nan, "0.8", True])
def test_friction_is_bounded_as_on_the_command_line(cycle, friction):
    with pytest.raises(hg.InvalidParameter, match="friction"):
        hg.cycle_dynamics(cycle, friction=friction)
    with pytest.raises(hg.InvalidParameter, match="friction"):
        hg.cycle_dynamics_batch([cycle], friction=friction)


def test_friction_at_the_bound_and_as_a_numpy_scalar_is_accepted(cycle):
    ten = hg.cycle_dynamics(cycle, friction=np.float32(10.0))
    assert ten.friction == 10.0 and type(ten.friction) is float
    np.testing.assert_array_equal(hg.cycle_dynamics(cycle, friction=np.float64(0.8)).tau, hg.cycle_dynamics(cycle).tau)


def test_cycle_dynamics_takes_the_cycles_own_robot_and_refuses_a_name(cycle):
    reference = hg.cycle_dynamics(cycle)
    for r in (hg.robot("heubr1"), cycle.robot):
        np.testing.assert_array_equal(hg.cycle_dynamics(cycle, robot=r).tau, reference.tau)
    with pytest.raises(hg.InvalidParameter, match=r'robot = \'heubr1\'.*robot=hg.robot\("heubr1"\)'):
        hg.cycle_dynamics(cycle, robot="heubr1")
    with pytest.raises(hg.InvalidParameter, match="robot = 42"):
        hg.cycle_dynamics(cycle, robot=42)


def _bad_motions(m: dict[str, np.ndarray]) -> list[tuple[str, dict[str, object], str]]:
    n = len(m["t"])
    q_nan = m["q"].copy()
    q_nan[3, 5] = np.nan
    v_inf = m["v"].copy()
    v_inf[0, 0] = np.inf
    t_back = m["t"].copy()
    t_back[4] = t_back[2]
    return [
        ("NaN in q", {"q": q_nan}, "q[3, 5] = nan: must be finite"),
        ("inf in v", {"v": v_inf}, "v[0, 0] = inf"),
        ("q of 9 columns", {"q": m["q"][:, :9]}, f"q has shape ({n}, 9): must be a configuration array of shape ({n}, 11)"),  # noqa: E501
        ("a 1-D q", {"q": m["q"][:, 0]}, "q has shape"),
        ("q one row short", {"q": m["q"][:-1]}, f"q has shape ({n - 1}, 11)"),
        ("q of strings", {"q": m["q"].astype(str)}, "q has dtype <U"),
        ("contacts of 2 columns", {"contacts": m["contacts"][:, :2]}, f"contacts has shape ({n}, 2): must be (N, 6)"),
        ("float contacts", {"contacts": m["contacts"].astype(float)}, "contacts has dtype float64: must be bool"),
        ("int contacts", {"contacts": m["contacts"].astype(int)}, "must be bool"),
        ("swapped support", {"support_min_x": m["support_max_x"], "support_max_x": m["support_min_x"]}, "swapped"),
        ("negative t", {"t": m["t"] - 1.0}, "t[0] = -1.0 s: sample times must be >= 0"),
        ("t not increasing", {"t": t_back}, "t[4] = 0.04 s <= t[3] = 0.06 s: sample times must increase strictly"),
        ("t of another length", {"t": m["t"][:-1]}, "q has shape"),
        ("t None", {"t": None}, "t = None"),
        ("support of another shape", {"support_min_x": m["support_min_x"][:, None]}, "support_min_x has shape"),
        ("a ragged q", {"q": [[0.0] * 11, [0.0] * 3]}, "q is not an array"),
        ("a ragged contacts list", {"contacts": [[True] * 6, [True]]}, "contacts is not an array"),
    ]


@pytest.mark.parametrize("case", range(17))
def test_inverse_dynamics_refuses_wrong_arrays_with_invalid_configuration(cycle, case):
    m = motion_of(cycle)
    name, change, fragment = _bad_motions(m)[case]
    with pytest.raises(hg.InvalidConfiguration) as e:
        hg.inverse_dynamics(**{**m, **change}, locked_joints=cycle.locked_joints)
    assert fragment in str(e.value), (name, str(e.value))


def test_an_empty_motion_is_refused_up_front(cycle):
    m = {k: v[:0] for k, v in motion_of(cycle).items()}
    with pytest.raises(hg.InvalidConfiguration, match="t is empty: a motion needs at least one sample"):
        hg.inverse_dynamics(**m)
    empty = dataclasses.replace(cycle, **{k: v[:0] for k, v in motion_of(cycle).items()})
    with pytest.raises(hg.InvalidConfiguration, match="t is empty"):
        hg.cycle_dynamics(empty)
    with pytest.raises(hg.InvalidConfiguration, match="t is empty"):
        hg.cycle_dynamics_batch([cycle, empty])


def test_a_valid_motion_gives_the_same_dynamics_as_before_the_checks(cycle):
    m = motion_of(cycle)
    direct = hg.inverse_dynamics(**m, locked_joints=cycle.locked_joints, force_split="min-torque")
    listed = hg.inverse_dynamics(**{k: v.tolist() for k, v in m.items()}, locked_joints=list(cycle.locked_joints))
    np.testing.assert_array_equal(direct.tau, listed.tau)
    assert np.abs(direct.eom_residual()).max() < 1e-8


def test_locked_joints_must_be_joint_names(cycle):
    m = motion_of(cycle)
    with pytest.raises(hg.InvalidParameter, match="locked_joints"):
        hg.inverse_dynamics(**m, locked_joints="left_toe_joint")
    with pytest.raises(hg.InvalidParameter, match="locked_joints"):
        hg.inverse_dynamics(**m, locked_joints=("left_toe",))


def test_load_checks_its_arguments_types(tmp_path):
    with pytest.raises(hg.InvalidParameter, match="urdf_path = 123 .*str or os.PathLike"):
        hg.load(123)
    with pytest.raises(hg.InvalidParameter, match="fixed_base = 'yes'"):
        hg.load(fixed_base="yes")
    with pytest.raises(hg.ModelLoadError):
        hg.load(tmp_path / "missing.urdf")
    assert hg.load(hg.default_urdf_path()).model.nq == 11


# ---------------------------------------------------------------- batch bounds
def test_plan_cycles_refuses_more_candidates_than_its_bound_before_any_work():
    params = hg.PRESETS["C_D0.5"][1]
    with pytest.raises(hg.TooMuchWork) as e:
        hg.plan_cycles("C", [params] * (MAX_BATCH_CANDIDATES + 1), dt=DT)
    assert f"at most {MAX_BATCH_CANDIDATES} candidates per call" in str(e.value) and "chunks" in str(e.value)
    n = MAX_BATCH_SAMPLES // 4000 + 1  # 4000 samples each at 0.5 ms: one more than the sample bound allows
    with pytest.raises(hg.TooMuchWork) as e:
        hg.plan_cycles("C", [params] * n, dt=0.0005)
    assert f"samples of params_list = {n * 4000}" in str(e.value)
    assert f"at most {MAX_BATCH_SAMPLES} samples" in str(e.value)
    with pytest.raises(hg.InvalidParameter, match=r"params_list\[1\] = None"):
        hg.plan_cycles("C", [params, None], dt=DT)
    with pytest.raises(hg.InvalidParameter, match="must be a list of GaitParameters"):
        hg.plan_cycles("C", params, dt=DT)


def test_cycle_dynamics_batch_refuses_more_cycles_than_its_bound(cycle):
    with pytest.raises(hg.TooMuchWork, match=f"cycles = {MAX_BATCH_CANDIDATES + 1} .*at most {MAX_BATCH_CANDIDATES}"):
        hg.cycle_dynamics_batch([cycle] * (MAX_BATCH_CANDIDATES + 1))
    long = hg.plan_cycle("C_D0.5", dt=0.0005)
    n = MAX_BATCH_SAMPLES // long.n_samples + 1
    with pytest.raises(hg.TooMuchWork, match=f"samples of cycles = {n * long.n_samples}"):
        hg.cycle_dynamics_batch([long] * n)


def test_the_bounds_are_stated_in_the_batch_docstrings():
    for f in (hg.plan_cycles, hg.cycle_dynamics_batch):
        assert "MAX_BATCH_CANDIDATES" in f.__doc__ and "MAX_BATCH_SAMPLES" in f.__doc__
    # the memory the bound keeps a call under is a measurement: it is stated in the docs, not the docstrings
    assert "1 GB" in (ROOT / "docs" / "dynamics.md").read_text()


# ---------------------------------------------------------------- the limit check of a motion
def test_a_motion_past_a_joint_limit_says_so_through_its_dynamics():
    dyn = hg.cycle_dynamics(hg.plan_cycle("A_D0.5", dt=0.001))
    check = dyn.limit_check()
    limits = limits_from_urdf()
    ankle = limits.joints["right_ankle_joint"]
    q = dyn.q[:, 3 + hg.JOINT_NAMES.index("right_ankle_joint")]
    past = max(q.max() - ankle.upper_rad, ankle.lower_rad - q.min())
    assert past == pytest.approx(0.18, abs=0.01)  # the ankle leaves its range by about 0.18 rad
    assert not check.feasible and check.binding == "right_ankle_joint position"
    half = 0.5 * (ankle.upper_rad - ankle.lower_rad)
    assert check.usage["right_ankle_joint position"] == pytest.approx(1 + past / half, rel=1e-12)


def test_the_limit_check_of_a_result_equals_the_limits_modules_own():
    result = hg.run_case(hg.Case("c", *hg.PRESETS["C_D0.5"]), dt=DT)
    limits = limits_from_urdf()
    assert result.dynamics.limit_check(limits) == check_case_result(result, limits)
    assert result.dynamics.limit_check(hg.robot("heubr1")) == check_case_result(result, limits)
    with pytest.raises(hg.InvalidParameter, match="limits = 5"):
        result.dynamics.limit_check(5)
    with pytest.raises(hg.InvalidParameter, match="limits = 'heubr1'"):
        result.dynamics.limit_check("heubr1")
