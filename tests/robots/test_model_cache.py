"""The model is loaded once per process: the cache is keyed on the URDF file, another file is another model."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

import heubr_gait as hg
from heubr_gait.dynamics import inverse as dynamics
from heubr_gait.planning.gait_params import PRESETS
from heubr_gait.robots import model


def test_the_shared_model_is_loaded_once_per_file():
    assert model.shared() is model.shared()
    assert model.shared(hg.default_urdf_path()) is model.shared()
    assert model.shared() is not hg.load()  # load still gives a private wrapper


def test_a_different_urdf_path_gives_a_different_model(tmp_path):
    copy = tmp_path / "heubr1_copy.urdf"
    text = hg.default_urdf_path().read_text()
    # the same robot with a heavier trunk: a different file must not be served the default model
    copy.write_text(text.replace('<mass value="6', '<mass value="7', 1))
    other = model.shared(copy)
    assert other is not model.shared()
    assert other is model.shared(copy)
    assert other.model.inertias[1].mass != model.shared().model.inertias[1].mass


def test_a_rewritten_file_is_loaded_again(tmp_path):
    path = tmp_path / "robot.urdf"
    shutil.copy(hg.default_urdf_path(), path)
    first = model.shared(path)
    text = path.read_text().replace('<mass value="6', '<mass value="8', 1)
    path.write_text(text)
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10_000_000))
    second = model.shared(path)
    assert second is not first
    assert second.model.inertias[1].mass != first.model.inertias[1].mass


def test_a_missing_file_still_raises_model_load_error(tmp_path):
    with pytest.raises(hg.ModelLoadError):
        model.shared(tmp_path / "none.urdf")


def test_cycle_dynamics_without_a_robot_equals_the_call_with_a_loaded_robot():
    gait, params = PRESETS["C_D0.5"]
    cycle = hg.plan_cycle(gait, params, dt=0.01)
    without = hg.cycle_dynamics(cycle)
    loaded = hg.cycle_dynamics(cycle, robot=hg.robot())
    np.testing.assert_array_equal(without.tau, loaded.tau)
    np.testing.assert_array_equal(without.zmp_x, loaded.zmp_x)


def test_a_users_own_urdf_gives_its_own_dynamics(tmp_path):
    path = tmp_path / "heavier.urdf"
    path.write_text(hg.default_urdf_path().read_text().replace('<mass value="6', '<mass value="7', 1))
    gait, params = PRESETS["A_D0.5"]
    cycle = hg.plan_cycle(gait, params, dt=0.01)
    default = hg.cycle_dynamics(cycle)
    heavier = hg.cycle_dynamics(hg.plan_cycle(gait, params, dt=0.01, robot=hg.robot().with_urdf(path)))
    assert not np.allclose(default.tau, heavier.tau)
    again = hg.cycle_dynamics(hg.plan_cycle(gait, params, dt=0.01, robot=hg.robot().with_urdf(path)))
    np.testing.assert_allclose(heavier.tau, again.tau, rtol=0, atol=1e-9)


def test_the_per_model_constants_follow_a_model_changed_in_place():
    robot = hg.load()
    before = dynamics._model_constants(robot.model)
    assert dynamics._model_constants(robot.model) is before
    inertia = robot.model.inertias[1]
    inertia.mass = inertia.mass + 1.0
    robot.model.inertias[1] = inertia
    after = dynamics._model_constants(robot.model)
    assert after is not before and after.weight_n > before.weight_n
