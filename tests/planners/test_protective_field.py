"""The protective field: a speed cap from the scan ahead that stops any policy short of what it would hit."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.errors import UserError
from warehouse_mj.planners.protective_field import ProtectiveField, ProtectiveFieldConfig
from warehouse_mj.robot import load_robot_spec


@pytest.fixture(scope="module")
def robot():
    return load_robot_spec()


class FullSpeed:
    """An inner policy that drives straight at ``v_mps`` and turns at ``w_radps``, whatever it sees."""

    name = "full_speed"

    def __init__(self, num_envs: int, v_mps: float, w_radps: float = 0.0) -> None:
        self.command = np.tile([v_mps, w_radps], (num_envs, 1))
        self.resets: list[np.ndarray] = []

    def reset(self, done: np.ndarray) -> None:
        self.resets.append(np.asarray(done).copy())

    def act(self, obs, state) -> np.ndarray:
        return self.command.copy()


def _wall_scan(robot, x_m: float | None = None, y_m: float | None = None) -> np.ndarray:
    """(B,) ranges from the lidar to a wall across the way at robot-frame x_m, or alongside at y_m."""
    angles = robot.beam_angles_rad()
    ranges = np.full(len(angles), robot.lidar_range_max_m)
    if x_m is None and y_m is None:
        return ranges
    with np.errstate(divide="ignore"):
        # the plane x = x_m seen from the lidar at lidar_x_m, or the plane y = y_m
        along = (x_m - robot.lidar_x_m) / np.cos(angles) if x_m is not None else y_m / np.sin(angles)
    hit = (along > 0) & (along < robot.lidar_range_max_m)
    ranges[hit] = along[hit]
    return ranges


def test_the_cap_is_the_speed_whose_stop_fits_the_free_distance(robot):
    config = ProtectiveFieldConfig.worst_case(robot, 0.1)
    assert config.decel_mps2 == pytest.approx(robot.worst_case_decel_mps2(1.1))
    assert config.reaction_s == pytest.approx(0.1 + robot.latency_budget_s)
    free = np.array([0.0, config.buffer_m, 0.5, 1.0, 3.0])
    caps = config.speed_cap_mps(free)
    assert caps[0] == caps[1] == 0.0 and np.all(np.diff(caps[1:]) > 0)
    for d, v in zip(free[2:], caps[2:], strict=True):
        assert config.field_length_m(v) == pytest.approx(d)
    with pytest.raises(ValueError, match="decel_mps2 must be positive"):
        ProtectiveFieldConfig(decel_mps2=0.0, reaction_s=0.1)


def test_free_distance_is_measured_from_the_footprint_s_edges_along_its_band(robot):
    field = ProtectiveField(FullSpeed(1, 1.0), robot, ProtectiveFieldConfig.worst_case(robot, 0.1))
    half_x, half_y = robot.footprint_half_extents_m
    resolution_m = 2.0 * np.sin(0.5 * robot.lidar_angle_increment_rad) * 3.0  # beam spacing at 3 m
    scans = np.stack(
        [
            _wall_scan(robot, x_m=half_x + 2.0),  # a wall 2 m ahead of the front edge
            _wall_scan(robot, x_m=-half_x - 1.5),  # 1.5 m behind the back edge
            _wall_scan(robot, y_m=half_y + 0.3),  # a rack alongside, 0.3 m off the side: not in the way
            np.full(robot.lidar_beams, robot.lidar_range_max_m),  # nothing seen
        ]
    )
    ahead, behind = field.free_distances_m(scans)
    assert ahead[0] == pytest.approx(2.0, abs=resolution_m) and np.isinf(behind[0])
    assert behind[1] == pytest.approx(1.5, abs=resolution_m) and np.isinf(ahead[1])
    assert np.isinf(ahead[2:]).all() and np.isinf(behind[2:]).all()


def test_act_caps_the_speed_toward_an_obstacle_and_leaves_the_turn_alone(robot):
    config = ProtectiveFieldConfig.worst_case(robot, 0.1)
    half_x, _ = robot.footprint_half_extents_m
    inner = FullSpeed(3, robot.max_linear_speed_mps, 0.4)
    field = ProtectiveField(inner, robot, config)
    ranges = np.stack([_wall_scan(robot, x_m=half_x + 0.6), _wall_scan(robot, x_m=half_x + 0.05), _wall_scan(robot)])
    state = SimpleNamespace(ranges_m=ranges, speed_mps=np.array([0.2, 0.5, 1.0]))
    command = field.act({}, state)
    ahead, _ = field.free_distances_m(ranges)
    assert command[0, 0] == pytest.approx(config.speed_cap_mps(ahead[:1])[0]) and command[0, 0] < inner.command[0, 0]
    assert command[1, 0] == 0.0  # inside the buffer: a stand
    assert command[2, 0] == robot.max_linear_speed_mps  # nothing ahead: the policy's own command
    np.testing.assert_array_equal(command[:, 1], 0.4)
    np.testing.assert_array_equal(field.cut_steps, [1, 1, 0])  # the first two capped, the third left alone
    np.testing.assert_array_equal(field.brake_steps, [0, 1, 0])  # at 0.2 m/s the first's cap is no brake
    backwards = ProtectiveField(FullSpeed(1, -0.5), robot, config)
    behind = SimpleNamespace(ranges_m=_wall_scan(robot, x_m=-half_x - 0.05)[None], speed_mps=np.array([-0.3]))
    assert backwards.act({}, behind)[0, 0] == 0.0
    np.testing.assert_array_equal(backwards.brake_steps, [1])  # reversing at 0.3 m/s, held at a stand
    field.act({}, state)
    field.reset(np.array([True, False, True]))
    np.testing.assert_array_equal(inner.resets[-1], [True, False, True])
    np.testing.assert_array_equal(field.cut_steps, [0, 2, 0])  # a finished episode's count starts again
    np.testing.assert_array_equal(field.brake_steps, [0, 2, 0])
    assert field.name == "field:full_speed"


def test_a_policy_argument_names_the_field_with_a_prefix(robot):
    from warehouse_mj.planners.dwa import DWAPolicy
    from warehouse_mj.policies import load_policy, policy_display_name, reads_privileged

    policy = load_policy("field:dwa", 2, robot, 0.1)
    assert isinstance(policy, ProtectiveField) and isinstance(policy.inner, DWAPolicy)
    assert policy.name == "field:dwa" and policy.config == ProtectiveFieldConfig.worst_case(robot, 0.1)
    assert policy.half_extents_m == policy.inner.half_extents_m  # the inner's attributes show through
    assert policy_display_name("field:dwa") == "dwa + field"
    assert policy_display_name("field:runs/x/policy.onnx") == "x + field"
    assert reads_privileged("field:privileged_dwa") and not reads_privileged("field:dwa")
    for bad in ("field:", "field:field:dwa"):
        with pytest.raises(UserError, match="'field:' takes one policy"):
            load_policy(bad, 1, robot, 0.1)
    with pytest.raises(UserError, match="is none of"):
        load_policy("field:nonsense", 1, robot, 0.1)


def _drive_straight(fielded: bool, steps: int = 150) -> tuple[list[dict], np.ndarray]:
    """Four robots in an empty warehouse driving straight at top speed: what ends their episodes."""
    config = EnvConfig(layout_preset="small", layout_seeds=(3,), density="none", randomization="none")
    env = WarehouseNavBatch(config, num_envs=4)
    robot = env.robot
    policy = FullSpeed(4, robot.max_linear_speed_mps)
    if fielded:
        policy = ProtectiveField(policy, robot, ProtectiveFieldConfig.worst_case(robot, env.control_period_s))
    obs = env.reset()
    episodes = []
    try:
        for _ in range(steps):
            obs, *_, info = env.step(policy.act(obs, env.state()))
            episodes.extend(info.get("episodes", ()))
        return episodes, env.state().speed_mps.copy()
    finally:
        env.close()


def test_in_the_simulator_the_field_stops_a_robot_that_would_drive_into_a_rack():
    blind, _ = _drive_straight(fielded=False)
    outcomes = [e["outcome"] for e in blind]
    assert outcomes.count("collision") >= 0.8 * len(outcomes) >= 8  # the check can fail: without the field, they crash
    fielded, speeds = _drive_straight(fielded=True)
    assert [e["outcome"] for e in fielded if e["outcome"] != "success"] == []  # no collision, no timeout yet
    np.testing.assert_allclose(speeds, 0.0, atol=0.02)  # they stand short of what is ahead
