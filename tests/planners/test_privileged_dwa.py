"""The ground-truth planner: DWA's command unless a predicted person or AGV conflicts with it."""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.planners.dwa import DWAPolicy
from warehouse_mj.planners.privileged_dwa import PrivilegedDWAConfig, PrivilegedDWAPolicy
from warehouse_mj.policies import load_policy, policy_display_name, reads_privileged
from warehouse_mj.privileged import AGV_AHEAD_S, PRIVILEGED_DIM, PRIVILEGED_FIELDS
from warehouse_mj.robot import load_robot_spec

FIELD = {name: k for k, name in enumerate(PRIVILEGED_FIELDS)}


def _obs(n: int = 1, speed_fraction: float = 2 / 3) -> dict[str, np.ndarray]:
    """Open floor (no return on any beam), driving at 1 m/s, the subgoal 1.75 m straight ahead."""
    proprio = np.tile([speed_fraction, 0.0, 1.75, 0.0], (n, 1)).astype(np.float32)
    return {
        "scan": np.ones((n, 3, 360), dtype=np.float32),
        "proprio": proprio,
        "privileged": np.zeros((n, PRIVILEGED_DIM), dtype=np.float32),
    }


def _agv(obs: dict, slot: int, x: float, y: float, vx: float, vy: float, ahead=None) -> None:
    """An AGV in the privileged group; its track ahead runs straight on unless ``ahead`` gives it."""
    row = obs["privileged"][0]
    for name, value in (("x_m", x), ("y_m", y), ("vx_mps", vx), ("vy_mps", vy), ("present", 1.0)):
        row[FIELD[f"agv{slot}_{name}"]] = value
    for t, (ax, ay) in zip(AGV_AHEAD_S, ahead or [(x + vx * t, y + vy * t) for t in AGV_AHEAD_S], strict=True):
        row[FIELD[f"agv{slot}_ahead{t:g}s_x_m"]] = ax
        row[FIELD[f"agv{slot}_ahead{t:g}s_y_m"]] = ay


def test_with_nothing_predicted_it_commands_what_dwa_commands():
    robot = load_robot_spec()
    planner = PrivilegedDWAPolicy(robot, 1, 0.1)
    dwa = DWAPolicy(robot, 1, 0.1)
    obs = _obs()
    np.testing.assert_array_equal(planner.act(obs), dwa.act(obs))
    assert not planner.last_conflict[0]


def test_an_agv_about_to_cross_ahead_makes_it_brake_where_dwa_drives_on():
    robot = load_robot_spec()
    planner = PrivilegedDWAPolicy(robot, 1, 0.1)
    obs = _obs()
    dwa_command = DWAPolicy(robot, 1, 0.1).act(obs)
    _agv(obs, 0, x=2.5, y=-3.0, vx=0.0, vy=1.2)  # reaches the robot's lane in 2.5 s, as the robot does
    command = planner.act(obs)
    assert planner.last_conflict[0]
    assert dwa_command[0, 0] > 1.0 and command[0, 0] < 0.7 * dwa_command[0, 0]
    # and an AGV driving away from the lane changes nothing
    obs = _obs()
    _agv(obs, 0, x=2.5, y=-3.0, vx=0.0, vy=-1.2)
    np.testing.assert_array_equal(PrivilegedDWAPolicy(robot, 1, 0.1).act(obs), dwa_command)


def test_an_agv_whose_track_turns_into_the_robot_s_lane_is_seen_coming():
    """Driving parallel, 3 m to the right, then round a corner across the robot's way."""
    robot = load_robot_spec()
    obs = _obs()
    dwa_command = DWAPolicy(robot, 1, 0.1).act(obs)
    _agv(obs, 0, x=2.5, y=-3.0, vx=1.2, vy=0.0, ahead=[(3.5, -2.2), (3.5, -1.0), (3.5, 0.2)])
    along_track = PrivilegedDWAPolicy(robot, 1, 0.1)
    command = along_track.act(obs)
    assert along_track.last_conflict[0] and command[0, 0] < 0.7 * dwa_command[0, 0]
    # at constant velocity the same AGV drives on parallel and nothing conflicts
    straight = PrivilegedDWAPolicy(robot, 1, 0.1, PrivilegedDWAConfig(agv_along_track=False))
    np.testing.assert_array_equal(straight.act(obs), dwa_command)
    assert not straight.last_conflict[0]


def _person(obs: dict, slot: int, x: float, y: float, vx: float, vy: float) -> None:
    """A person in the privileged group (robot frame, m and m/s)."""
    row = obs["privileged"][0]
    for name, value in (("x_m", x), ("y_m", y), ("vx_mps", vx), ("vy_mps", vy), ("present", 1.0)):
        row[FIELD[f"person{slot}_{name}"]] = value


def test_a_standing_robot_turns_away_from_a_walker_coming_head_on_instead_of_waiting_to_be_hit():
    robot = load_robot_spec()
    obs = _obs(speed_fraction=0.0)
    _person(obs, 0, x=2.5, y=0.0, vx=-1.2, vy=0.0)  # a distracted walker, 2 s from contact
    planner = PrivilegedDWAPolicy(robot, 1, 0.1)
    command = planner.act(obs)
    assert planner.last_conflict[0]
    # the first turn-around escape: turning in place at the top rate, to drive away once turned
    np.testing.assert_allclose(command[0], [0.0, robot.max_angular_speed_radps])
    # without escapes judged as short moves (the old planner) every forward escape meets the
    # walker, and the robot stands in their path
    old = PrivilegedDWAConfig(escape_drive_s=0.0, turnaround_angles_rad=())
    np.testing.assert_allclose(PrivilegedDWAPolicy(robot, 1, 0.1, old).act(obs)[0], [0.0, 0.0])


def test_turn_around_escapes_turn_through_their_angle_then_drive_then_stop():
    robot = load_robot_spec()
    config = PrivilegedDWAConfig(turnaround_angles_rad=(np.pi / 2, -np.pi), escape_drive_s=1.0)
    planner = PrivilegedDWAPolicy(robot, 2, 0.1, config)
    v, w = planner.turnaround_schedules(2)
    assert v.shape == w.shape == (len(planner.times_s), 2, 2)
    np.testing.assert_allclose(
        w.sum(axis=0)[0] * config.step_s, [np.pi / 2, -np.pi], atol=robot.max_angular_speed_radps * 0.05
    )
    assert np.all((v == 0) | (w == 0))  # turning and driving never overlap
    np.testing.assert_allclose(v.sum(axis=0)[0] * config.step_s, max(config.escape_speeds_mps) * 1.0)
    headings: list[np.ndarray] = []
    path = planner.robot_paths(np.zeros(2), v, w, headings=headings)
    np.testing.assert_allclose(headings[-1][0], [np.pi / 2, -np.pi], atol=0.1)
    assert abs(path[-1, 0, 0] - path[-2, 0, 0]) < 1e-9  # stopped at the end
    assert path[-1, 0, 0].imag > 0.5 and path[-1, 0, 1].real < -0.5  # away to the left, and back


def test_a_schedule_that_holds_one_command_drives_the_constant_command_s_path():
    robot = load_robot_spec()
    planner = PrivilegedDWAPolicy(robot, 3, 0.1)
    v = np.array([[1.0, 0.5], [0.2, 0.0], [1.4, 0.3]])
    w = np.array([[0.0, 1.0], [-0.5, 2.0], [0.1, -0.3]])
    v0 = np.array([0.0, 0.5, 1.2])
    steps = len(planner.times_s)
    constant = planner.robot_paths(v0, v, w)
    np.testing.assert_allclose(
        planner.robot_paths(v0, np.repeat(v[None], steps, 0), np.repeat(w[None], steps, 0)), constant
    )
    braked = planner.robot_paths(v0, v, w, brake_after_steps=10)
    np.testing.assert_allclose(braked[:10], constant[:10])
    np.testing.assert_allclose(braked[-1], braked[-2])  # stopped within the horizon
    assert np.all(np.abs(braked[-1]) <= np.abs(constant[-1]) + 1e-9)


def test_it_refuses_an_observation_without_the_privileged_group():
    planner = PrivilegedDWAPolicy(load_robot_spec(), 1, 0.1)
    obs = _obs()
    del obs["privileged"]
    with pytest.raises(ValueError, match="privileged"):
        planner.act(obs)


def test_it_is_loaded_by_name_and_marked_as_reading_ground_truth():
    assert reads_privileged("privileged_dwa") and not reads_privileged("dwa")
    assert policy_display_name("privileged_dwa") == "privileged_dwa (ground truth)"
    assert isinstance(load_policy("privileged_dwa", 2, load_robot_spec(), 0.1), PrivilegedDWAPolicy)


def test_eval_runs_it_in_environments_that_compute_the_group(tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "eval"
    args = ["eval", "--policy", "privileged_dwa", "--episodes", "2", "--density", "low", "--layout", "small"]
    result = subprocess.run(
        [sys.executable, "-m", "warehouse_mj.cli", *args, "--workers", "1", "--no-progress", "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert len(records) == 2 and all(r["outcome"] in ("success", "collision", "timeout") for r in records)
    assert "privileged_dwa (ground truth)" in (out / "table.md").read_text()


def test_settings_from_a_preset_become_a_config_and_bad_ones_one_line_errors():
    from warehouse_mj.errors import UserError
    from warehouse_mj.planners.privileged_dwa import planner_config

    config = planner_config({"escape_drive_s": 0.0, "turnaround_angles_rad": [1.0, -1.0]}, "preset.yaml")
    assert config == PrivilegedDWAConfig(escape_drive_s=0.0, turnaround_angles_rad=(1.0, -1.0))
    assert planner_config({}, "preset.yaml") == PrivilegedDWAConfig()
    for bad, message in (({"horizon": 1}, "unknown privileged_dwa setting 'horizon'"), ({"margin_m": -1}, "margin_m")):
        with pytest.raises(UserError, match=message) as caught:
            planner_config(bad, "preset.yaml")
        assert "\n" not in str(caught.value) and str(caught.value).startswith("preset.yaml: ")


def _draws(obs: dict, **values: float) -> None:
    """The episode's randomization draws in the privileged group (nominal unless given)."""
    nominal = {"motor_strength_scale": 1.0, "mass_scale": 1.0, "payload_kg": 0.0}
    for name, value in {**nominal, **values}.items():
        obs["privileged"][:, FIELD[f"draw_{name}"]] = value


def test_reading_the_drive_slows_a_weak_loaded_robot_to_a_nominal_robot_s_stop():
    robot = load_robot_spec()
    reader = PrivilegedDWAPolicy(robot, 2, 0.1, PrivilegedDWAConfig(drive_from_draws=True))
    obs = _obs(2, speed_fraction=1.0)  # at top speed on open floor
    _draws(obs)
    _draws({"privileged": obs["privileged"][1:]}, motor_strength_scale=0.7, mass_scale=1.2, payload_kg=70.0)
    obs["privileged"][1, FIELD["draw_lidar_latency_ms"]] = 120.0
    obs["privileged"][1, FIELD["draw_actuation_latency_ms"]] = 120.0
    command = reader.act(obs)
    nominal = PrivilegedDWAPolicy(robot, 2, 0.1).act(obs)
    assert command[0, 0] == nominal[0, 0]  # a nominal drive: no cap
    cap = float(reader._speed_cap_mps[1, 0])
    decel = robot.drive_decel_mps2(0.7, 1.2, 70.0)
    dwa = reader.dwa
    budget_m = dwa.config.reaction_time_s * dwa.v_max_mps + dwa.v_max_mps**2 / (2.0 * dwa.brake_decel_mps2)
    assert 0.34 * cap + cap**2 / (2.0 * decel) == pytest.approx(budget_m)  # its stop is the nominal one
    assert command[1, 0] <= cap < 0.7 * robot.max_linear_speed_mps
    assert float(reader._decel_mps2[1, 0]) == pytest.approx(decel)


def test_the_tracked_planner_refuses_to_read_the_drive():
    from warehouse_mj.planners.tracked_dwa import TrackedDWAPolicy

    with pytest.raises(ValueError, match="tracked_dwa reads no ground truth"):
        TrackedDWAPolicy(load_robot_spec(), 1, 0.1, PrivilegedDWAConfig(drive_from_draws=True))
