"""The observation's spec: scans spaced in time, the last command, and their checks."""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.errors import UserError
from warehouse_mj.observation import (
    DRIVE_COLUMNS,
    LAST_COMMAND_FIELDS,
    PROPRIO_FIELDS,
    ObservationSpec,
    ScanHistory,
    drive_history_fields,
)


def test_the_default_is_the_paper_s_observation():
    spec = ObservationSpec()
    assert (spec.scan_stack, spec.scan_spacing_steps, spec.last_command) == (3, 1, False)
    assert spec.proprio_fields == PROPRIO_FIELDS and spec.history_steps == 3
    wide = ObservationSpec.from_dict({"scan_spacing_steps": 3, "last_command": True}, "x")
    assert wide.proprio_fields == PROPRIO_FIELDS + LAST_COMMAND_FIELDS and wide.proprio_dim == 6
    assert wide.history_steps == 7  # the newest, then 3 and 6 periods back
    assert ObservationSpec.from_dict(wide.to_dict(), "x") == wide


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"spacing": 3}, "unknown observation option 'spacing'"),
        ({"scan_spacing_steps": 0}, "observation.scan_spacing_steps must be a positive integer"),
        ({"scan_stack": 2.5}, "observation.scan_stack must be a positive integer"),
        ({"last_command": "yes"}, "observation.last_command must be true or false"),
        ([3], "observation must be a mapping"),
    ],
)
def test_bad_observation_options_are_one_line_errors(values, message):
    with pytest.raises(UserError, match=message):
        ObservationSpec.from_dict(values, "preset.yaml")
    if isinstance(values, dict):
        with pytest.raises(UserError, match=message):
            EnvConfig(observation=values).validate("preset.yaml")


def test_the_history_stacks_every_spacing_th_scan_oldest_first():
    history = ScanHistory(2, 4, ObservationSpec(scan_spacing_steps=2))
    history.fill(np.arange(2), np.zeros((2, 4), dtype=np.float32))
    for k in range(1, 6):
        history.push(np.full((2, 4), k, dtype=np.float32))
    stack = history.stack()
    assert stack.shape == (2, 3, 4)
    assert stack[0, :, 0].tolist() == [1.0, 3.0, 5.0]  # pushes 1..5, every second one, newest last
    history.fill(np.array([1]), np.full((1, 4), 9, dtype=np.float32))
    assert history.stack()[1, :, 0].tolist() == [9.0, 9.0, 9.0]
    assert history.stack(np.array([0]))[0, :, 0].tolist() == [1.0, 3.0, 5.0]


def test_the_environment_gives_the_last_command_and_spaced_scans():
    spec = {"scan_spacing_steps": 2, "last_command": True}
    env = WarehouseNavBatch(EnvConfig(layout_preset="small", density="low", threads=1, observation=spec), num_envs=2)
    robot = env.robot
    obs = env.reset()
    assert obs["proprio"].shape == (2, 6) and np.all(obs["proprio"][:, 4:] == 0.0)
    newest = [obs["scan"][:, -1].copy()]
    commands = np.array([[0.5, 0.3], [9.0, -9.0]])  # the second beyond the box: the clipped command counts
    for _ in range(4):
        obs, *_ = env.step(commands)
        newest.append(obs["scan"][:, -1].copy())
    clipped = np.array([[0.5, 0.3], [robot.max_linear_speed_mps, -robot.max_angular_speed_radps]])
    limits = np.array([robot.max_linear_speed_mps, robot.max_angular_speed_radps])
    np.testing.assert_allclose(obs["proprio"][:, 4:], clipped / limits, rtol=1e-6)
    np.testing.assert_array_equal(obs["scan"][:, 1], newest[-3])  # two periods before the newest
    np.testing.assert_array_equal(obs["scan"][:, 0], newest[-5])
    env.reset_envs(np.array([0]), np.array([7]))
    assert np.all(env.observation()["proprio"][0, 4:] == 0.0)
    env.close()


def test_the_drive_history_needs_the_last_command_and_a_sane_length():
    with pytest.raises(UserError, match="drive_history_steps needs last_command: true"):
        ObservationSpec.from_dict({"drive_history_steps": 3}, "preset.yaml")
    for bad in (-1, 2.0, True, 51):
        with pytest.raises(UserError, match=r"observation\.drive_history_steps must be an integer from 0 to 50"):
            ObservationSpec.from_dict({"last_command": True, "drive_history_steps": bad}, "preset.yaml")
    spec = ObservationSpec.from_dict({"last_command": True, "drive_history_steps": 2}, "x")
    assert spec.proprio_fields == PROPRIO_FIELDS + LAST_COMMAND_FIELDS + drive_history_fields(2)
    assert spec.proprio_fields[6:10] == (
        "speed_fraction_2_ago",
        "yaw_rate_fraction_2_ago",
        "last_speed_command_fraction_2_ago",
        "last_yaw_rate_command_fraction_2_ago",
    )
    assert spec.proprio_dim == 14 and ObservationSpec.from_dict(spec.to_dict(), "x") == spec
    assert "drive_history_steps" not in ObservationSpec().to_dict()  # the keys recorded before it


def test_the_environment_gives_the_drive_history_of_the_periods_before():
    spec = {"last_command": True, "drive_history_steps": 2}
    env = WarehouseNavBatch(EnvConfig(layout_preset="small", density="low", threads=1, observation=spec), num_envs=2)
    obs = env.reset()
    assert obs["proprio"].shape == (2, 14)
    start = obs["proprio"][:, DRIVE_COLUMNS]
    np.testing.assert_array_equal(obs["proprio"][:, 6:10], start)  # a start repeats itself
    np.testing.assert_array_equal(start[:, 2:], 0.0)  # no command yet
    seen = [obs["proprio"].copy()]
    commands = np.array([[0.6, 0.2], [1.0, -0.4]])
    for _ in range(4):
        obs, *_ = env.step(commands)
        seen.append(obs["proprio"].copy())
    now = seen[-1]
    np.testing.assert_array_equal(now[:, 6:10], seen[-3][:, DRIVE_COLUMNS])  # 2 periods ago, oldest first
    np.testing.assert_array_equal(now[:, 10:14], seen[-2][:, DRIVE_COLUMNS])  # 1 period ago
    assert np.all(now[:, 12] > 0.0)  # the command sent two periods ago shows
    env.reset_envs(np.array([0]), np.array([7]))
    fresh = env.observation()["proprio"]
    np.testing.assert_array_equal(fresh[0, 6:10], fresh[0, DRIVE_COLUMNS])
    np.testing.assert_array_equal(fresh[0, 10:14], fresh[0, DRIVE_COLUMNS])
    np.testing.assert_array_equal(fresh[1], now[1])  # the other environment is untouched
    env.close()


def test_proprio_layout_inverts_proprio_fields_and_refuses_other_lists():
    from warehouse_mj.observation import MAX_DRIVE_HISTORY_STEPS

    for last_command, steps in [(False, 0), (True, 0), (True, 1), (True, MAX_DRIVE_HISTORY_STEPS)]:
        spec = ObservationSpec(last_command=last_command, drive_history_steps=steps)
        assert ObservationSpec.proprio_layout(list(spec.proprio_fields)) == (last_command, steps)
        assert ObservationSpec.proprio_layout(spec.proprio_fields) == (last_command, steps)
    with_history = list(ObservationSpec(last_command=True, drive_history_steps=2).proprio_fields)
    for bad in (
        with_history[:-1],  # a torn history
        with_history[:4] + with_history[6:],  # a history without the last command
        with_history[:6] + with_history[10:] + with_history[6:10],  # newest first
        list(ObservationSpec(last_command=True, drive_history_steps=MAX_DRIVE_HISTORY_STEPS + 1).proprio_fields),
        [],
        "speed_fraction",
        None,
    ):
        assert ObservationSpec.proprio_layout(bad) is None
