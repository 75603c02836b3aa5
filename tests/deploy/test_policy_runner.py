"""The robot's runner: the scan stack, the environment's preprocessing, its inputs, and its identity with the env."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnx
import pytest

from warehouse_mj.deploy import DeploySpec, LaserScan, OnnxGraph, OnnxPolicy, PolicyRunner
from warehouse_mj.errors import UserError
from warehouse_mj.observation import (
    DRIVE_COLUMNS,
    LAST_COMMAND_FIELDS,
    SCAN_STACK,
    ObservationSpec,
    drive_history_fields,
)

REPO = Path(__file__).parents[2]


def readings(n: int, beams: int, seed: int) -> dict:
    """Plausible sensor readings of n robots."""
    rng = np.random.default_rng(seed)
    return {
        "ranges": rng.uniform(0.05, 14.0, size=(n, beams)).astype(np.float32),  # some beyond range, some too close
        "speed_mps": rng.uniform(0.0, 1.5, size=n),
        "yaw_rate_radps": rng.uniform(-2.0, 2.0, size=n),
        "subgoal_distance_m": rng.uniform(0.0, 1.75, size=n),
        "subgoal_heading_rad": rng.uniform(-math.pi, math.pi, size=n),
    }


def act(runner: PolicyRunner, r: dict, scan=None) -> np.ndarray:
    return runner.act(
        r["ranges"] if scan is None else scan,
        speed_mps=r["speed_mps"],
        yaw_rate_radps=r["yaw_rate_radps"],
        subgoal_distance_m=r["subgoal_distance_m"],
        subgoal_heading_rad=r["subgoal_heading_rad"],
    )


@pytest.fixture(scope="module")
def beams(robot) -> int:
    return robot.lidar_beams


def test_the_stack_fills_on_the_first_scan_then_slides(exported, robot, beams):
    runner = PolicyRunner.from_file(exported["onnx"], num_robots=3)
    scans = [readings(3, beams, seed) for seed in range(4)]
    scale = np.float32(1.0 / robot.lidar_range_max_m)
    expected = [np.clip(s["ranges"], robot.lidar_range_min_m, robot.lidar_range_max_m) * scale for s in scans]
    act(runner, scans[0])
    stack = runner.last_observation["scan"]
    assert stack.shape == (3, SCAN_STACK, beams) and stack.dtype == np.float32
    for k in range(SCAN_STACK):
        np.testing.assert_array_equal(stack[:, k], expected[0])
    act(runner, scans[1])
    np.testing.assert_array_equal(runner.last_observation["scan"][:, :2], np.stack([expected[0]] * 2, axis=1))
    np.testing.assert_array_equal(runner.last_observation["scan"][:, 2], expected[1])
    runner.reset(np.array([False, True, False]))
    act(runner, scans[2])
    stack = runner.last_observation["scan"]
    np.testing.assert_array_equal(stack[[0, 2]], np.stack([expected[0], expected[1], expected[2]], axis=1)[[0, 2]])
    np.testing.assert_array_equal(stack[1], np.stack([expected[2][1]] * SCAN_STACK))
    runner.reset()
    act(runner, scans[3])
    np.testing.assert_array_equal(runner.last_observation["scan"], np.stack([expected[3]] * SCAN_STACK, axis=1))


def test_proprio_is_odometry_over_the_limits_and_the_subgoal(exported, robot, beams):
    runner = PolicyRunner.from_file(exported["onnx"], num_robots=2)
    r = readings(2, beams, 0)
    act(runner, r)
    proprio = runner.last_observation["proprio"]
    assert proprio.dtype == np.float32
    speed_fraction = r["speed_mps"] / robot.max_linear_speed_mps
    yaw_rate_fraction = r["yaw_rate_radps"] / robot.max_angular_speed_radps
    np.testing.assert_array_equal(proprio[:, 0], speed_fraction.astype(np.float32))
    np.testing.assert_array_equal(proprio[:, 1], yaw_rate_fraction.astype(np.float32))
    np.testing.assert_array_equal(proprio[:, 2], r["subgoal_distance_m"].astype(np.float32))
    np.testing.assert_array_equal(proprio[:, 3], r["subgoal_heading_rad"].astype(np.float32))
    distance, heading = r["subgoal_distance_m"], r["subgoal_heading_rad"]
    point = np.column_stack([distance * np.cos(heading), distance * np.sin(heading)])
    runner.act(r["ranges"], speed_mps=r["speed_mps"], yaw_rate_radps=r["yaw_rate_radps"], subgoal_xy_m=point)
    np.testing.assert_allclose(runner.last_observation["proprio"], proprio, atol=1e-6)
    wrapped = {**r, "subgoal_heading_rad": r["subgoal_heading_rad"] + 2 * math.pi}
    act(runner, wrapped)
    np.testing.assert_allclose(runner.last_observation["proprio"], proprio, atol=1e-6)


def test_a_laserscan_in_the_policys_layout_is_bit_identical_to_ranges(exported, robot, beams):
    r = readings(2, beams, 1)
    r["ranges"][:, ::17] = np.nan  # no return, as a driver reports it
    r["ranges"][:, 5::23] = np.inf
    direct, scanned, turned = (PolicyRunner.from_file(exported["onnx"], num_robots=2) for _ in range(3))
    ros = LaserScan(r["ranges"], robot.lidar_angle_min_rad, robot.lidar_angle_increment_rad)
    # The same readings from a driver whose first beam points backwards (-pi .. pi).
    half = beams // 2
    rolled = LaserScan(np.roll(r["ranges"], half, axis=1), -math.pi, robot.lidar_angle_increment_rad)
    for _ in range(2):
        a, b, c = act(direct, r), act(scanned, r, ros), act(turned, r, rolled)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)
        np.testing.assert_array_equal(direct.last_observation["scan"], turned.last_observation["scan"])
    scan = direct.last_observation["scan"][:, -1]
    assert np.all(scan[:, ::17] == 1.0) and np.all(scan[:, 5::23] == 1.0)  # no return reads range_max


def test_commands_are_in_the_box_and_a_batch_is_its_robots(exported, beams):
    spec = OnnxGraph(exported["onnx"]).spec
    together = PolicyRunner.from_file(exported["onnx"], num_robots=5)
    alone = [PolicyRunner.from_file(exported["onnx"]) for _ in range(5)]
    for seed in range(3):
        r = readings(5, beams, seed)
        batch = act(together, r)
        assert batch.shape == (5, 2) and batch.dtype == np.float64
        assert np.all(batch >= spec.action_low) and np.all(batch <= spec.action_high)
        for k, runner in enumerate(alone):
            one = {key: value[k] for key, value in r.items()}  # (beams,) ranges and scalars for one robot
            np.testing.assert_array_equal(act(runner, one)[0], batch[k])


def test_bad_inputs_are_one_line_errors_and_change_nothing(exported, beams):
    runner = PolicyRunner.from_file(exported["onnx"], num_robots=2)
    r = readings(2, beams, 0)
    first = act(runner, r)
    cases = [
        ({**r, "ranges": r["ranges"][:, ::2]}, "pass a LaserScan"),
        ({**r, "ranges": r["ranges"][:1]}, "scans of 1 robots"),
        ({**r, "speed_mps": np.array([0.1, np.nan])}, "speed_mps is not finite"),
        ({**r, "yaw_rate_radps": np.zeros(3)}, "yaw_rate_radps must be"),
        ({**r, "subgoal_heading_rad": None}, "either as subgoal_distance_m"),
    ]
    for bad, match in cases:
        with pytest.raises(UserError, match=match) as info:
            act(runner, bad)
        assert "\n" not in str(info.value)
    with pytest.raises(UserError, match="either"):
        runner.act(r["ranges"], speed_mps=0.0, yaw_rate_radps=0.0)
    with pytest.raises(UserError, match="subgoal_xy_m must have shape"):
        runner.act(r["ranges"], speed_mps=0.0, yaw_rate_radps=0.0, subgoal_xy_m=np.zeros(3))
    with pytest.raises(UserError, match="reset mask"):
        runner.reset(np.ones(3, dtype=bool))
    with pytest.raises(UserError, match="num_robots"):
        PolicyRunner.from_file(exported["onnx"], num_robots=0)
    # none of the refused calls moved the stack: the same readings give the same second step
    fresh = PolicyRunner.from_file(exported["onnx"], num_robots=2)
    act(fresh, r)
    np.testing.assert_array_equal(act(runner, r), act(fresh, r))
    assert first.shape == (2, 2)


def test_an_export_for_another_lidar_is_refused(exported, tmp_path):
    model = onnx.load(str(exported["onnx"]))
    info = json.loads(model.metadata_props[0].value)
    info["deploy"]["scan"]["beams"] = 180
    model.metadata_props[0].value = json.dumps(info)
    path = tmp_path / "other_lidar.onnx"
    path.write_bytes(model.SerializeToString())
    with pytest.raises(UserError, match="the runner feeds") as err:
        PolicyRunner.from_file(path)
    assert "\n" not in str(err.value)


def test_exports_without_the_deploy_block_read_the_robots_mjcf(pre_deploy_export, robot):
    assert OnnxGraph(pre_deploy_export).spec == DeploySpec.from_robot(robot)


@pytest.mark.parametrize("which", ["exported", "exported_wide"])
def test_the_evaluation_runs_the_runner_bit_identically_to_the_environments_observation(which, request):
    """A real rollout with episode ends and forced restarts: runner path == env observation into the graph.

    For the paper's observation and for the wide one (scans 0.3 s apart, the last command), whose
    runner keeps a longer scan history and its own last command.
    """
    from warehouse_mj.env.batched import WarehouseNavBatch
    from warehouse_mj.env.config import EnvConfig

    exported = request.getfixturevalue(which)
    spec = OnnxGraph(exported["onnx"]).spec.observation

    # Short timeouts (1 s + route / 30 m/s, 1.3-2 s) so that episodes end and restart within the rollout;
    # sim2real randomization: lidar noise and dropout (no-return beams) in the scans.
    config = EnvConfig(
        layout_preset="small", density="medium", randomization="sim2real", timeout_base_s=1.0,
        timeout_speed_fraction=20.0, threads=1, observation=spec.to_dict(),
    )  # fmt: skip
    num_envs = 4
    env = WarehouseNavBatch(config, num_envs=num_envs)
    policy = OnnxPolicy(exported["onnx"], num_envs)
    graph = OnnxGraph(exported["onnx"])
    obs = env.reset()
    policy.reset(np.ones(num_envs, dtype=bool))
    restarts = 0
    no_returns = 0
    commands = []
    for step in range(50):
        state = env.state()
        actions = policy.act(obs, state)
        np.testing.assert_array_equal(policy.runner.last_observation["scan"], obs["scan"])
        np.testing.assert_array_equal(policy.runner.last_observation["proprio"], obs["proprio"])
        np.testing.assert_array_equal(actions, graph.run(obs))
        commands.append(actions)
        no_returns += int((state.ranges_m <= 0).sum())
        obs, _, terminated, truncated, _ = env.step(actions)
        done = terminated | truncated
        restarts += int(done.sum())
        policy.reset(done)
        if step in (7, 21):  # a caller's own restart, mid-episode
            forced = np.array([1, 3]) if step == 7 else np.array([0])
            env.reset_envs(forced, 1000 + step + forced)
            mask = np.zeros(num_envs, dtype=bool)
            mask[forced] = True
            policy.reset(mask)
            obs = env.observation()
            restarts += len(forced)
    env.close()
    assert restarts >= 2 * num_envs and no_returns > 0
    assert np.all(np.ptp(np.concatenate(commands), axis=0) > 0.5)  # the policy does not send one command
    assert obs["proprio"].shape[1] == spec.proprio_dim and obs["scan"].shape[1] == spec.scan_stack


def test_the_wide_observation_is_recorded_and_an_old_export_reads_the_paper_s(exported, exported_wide):
    wide = OnnxGraph(exported_wide["onnx"])
    assert wide.inputs == {"scan": (3, wide.spec.scan.beams), "proprio": (6,)}
    assert wide.meta["deploy"]["proprio_fields"][-2:] == list(LAST_COMMAND_FIELDS)
    assert wide.meta["deploy"]["scan_spacing_steps"] == 3
    old = dict(OnnxGraph(exported["onnx"]).meta["deploy"])
    del old["proprio_fields"], old["scan_spacing_steps"]  # as exports before the wide observation were written
    assert DeploySpec.from_dict(old, "old.onnx").observation == ObservationSpec()
    with pytest.raises(UserError, match=r"^old.onnx: bad deploy metadata: its proprioception is \['speed_fraction'\]"):
        DeploySpec.from_dict({**old, "proprio_fields": ["speed_fraction"]}, "old.onnx")


def test_the_wide_runner_stacks_scans_three_periods_apart_and_reads_its_last_command(exported_wide, robot, beams):
    runner = PolicyRunner.from_file(exported_wide["onnx"], num_robots=2)
    scale = np.float32(1.0 / robot.lidar_range_max_m)
    scans, sent = [], []
    for seed in range(8):
        r = readings(2, beams, seed)
        scans.append(np.clip(r["ranges"], robot.lidar_range_min_m, robot.lidar_range_max_m) * scale)
        proprio_last = None if not sent else sent[-1]
        sent.append(act(runner, r))
        observation = runner.last_observation
        expected_stack = [scans[max(0, seed - 3 * k)] for k in (2, 1, 0)]  # oldest first, the start repeated
        np.testing.assert_array_equal(observation["scan"], np.stack(expected_stack, axis=1))
        last = np.zeros((2, 2)) if proprio_last is None else proprio_last
        limits = np.array([robot.max_linear_speed_mps, robot.max_angular_speed_radps])
        np.testing.assert_allclose(observation["proprio"][:, 4:], (last / limits).astype(np.float32), rtol=1e-6)
    runner.reset(np.array([True, False]))
    act(runner, readings(2, beams, 99))
    proprio = runner.last_observation["proprio"]
    assert np.all(proprio[0, 4:] == 0.0) and np.any(proprio[1, 4:])


def test_the_drive_history_runner_feeds_back_its_earlier_odometry_and_commands(exported_drive, robot, beams):
    runner = PolicyRunner.from_file(exported_drive["onnx"], num_robots=2)
    assert runner.spec.drive_history_steps == 2 and runner.spec.observation.proprio_dim == 14
    fields = OnnxGraph(exported_drive["onnx"]).meta["deploy"]["proprio_fields"]
    assert fields[-4:] == list(drive_history_fields(1))
    assert DeploySpec.from_dict(runner.spec.to_dict(), "x") == runner.spec
    read = []
    for seed in range(5):
        act(runner, readings(2, beams, seed))
        read.append(runner.last_observation["proprio"].copy())
    np.testing.assert_array_equal(read[0][:, 6:10], read[0][:, DRIVE_COLUMNS])  # a start repeats itself
    np.testing.assert_array_equal(read[-1][:, 6:10], read[-3][:, DRIVE_COLUMNS])
    np.testing.assert_array_equal(read[-1][:, 10:14], read[-2][:, DRIVE_COLUMNS])
    runner.reset(np.array([True, False]))
    act(runner, readings(2, beams, 99))
    proprio = runner.last_observation["proprio"]
    np.testing.assert_array_equal(proprio[0, 6:10], proprio[0, DRIVE_COLUMNS])
    np.testing.assert_array_equal(proprio[1, 10:14], read[-1][1, DRIVE_COLUMNS])
    broken = {**runner.spec.to_dict(), "proprio_fields": fields[:-1]}
    with pytest.raises(UserError, match="bad deploy metadata: its proprioception is"):
        DeploySpec.from_dict(broken, "x.onnx")


def test_the_deploy_side_needs_neither_torch_nor_mujoco(exported, pre_deploy_export, tmp_path, beams, without):
    r = readings(2, beams, 5)
    scan_angles = np.radians(-180.0 + 0.5 * np.arange(720))
    ranges = np.repeat(r["ranges"], 2, axis=1)[:, (np.arange(720) + 360) % 720]  # 720 beams from -pi
    np.save(tmp_path / "ranges.npy", ranges)
    code = f"""
import json, sys
import numpy as np
from warehouse_mj.deploy import LaserScan, PolicyRunner
from warehouse_mj.errors import UserError
runner = PolicyRunner.from_file({str(exported["onnx"])!r}, num_robots=2)
scan = LaserScan(np.load({str(tmp_path / "ranges.npy")!r}), {float(scan_angles[0])!r}, {math.radians(0.5)!r})
actions = runner.act(scan, speed_mps={r["speed_mps"].tolist()!r}, yaw_rate_radps={r["yaw_rate_radps"].tolist()!r},
                     subgoal_distance_m={r["subgoal_distance_m"].tolist()!r},
                     subgoal_heading_rad={r["subgoal_heading_rad"].tolist()!r})
try:
    PolicyRunner.from_file({str(pre_deploy_export)!r})
    refusal = None
except UserError as exc:
    refusal = str(exc)
loaded = sorted(m for m in ("torch", "mujoco", "warehouse_mj_train") if m in sys.modules)
try:
    import torch
    torch_works = True
except ImportError:
    torch_works = False
print(json.dumps({{"actions": actions.tolist(), "refusal": refusal, "loaded": loaded, "torch_works": torch_works}}))
"""
    env = without("torch", "mujoco", "warehouse_mj_train")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=REPO)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out["loaded"] == [] and not out["torch_works"]
    here = PolicyRunner.from_file(exported["onnx"], num_robots=2)
    np.testing.assert_array_equal(np.array(out["actions"]), act(here, r))
    assert "predates the deploy metadata" in out["refusal"] and "re-export" in out["refusal"]
    assert "\n" not in out["refusal"]
