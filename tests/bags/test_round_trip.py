"""An episode's bag replayed with the policy that drove it gives back the commands it recorded."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from warehouse_mj.bags.episode_log import log_episode
from warehouse_mj.bags.messages import TYPESTORE
from warehouse_mj.bags.replay import replay_bag
from warehouse_mj.bags.writer import TOPICS, write_episode_bag
from warehouse_mj.policies import load_policy
from warehouse_mj.render.recorder import eval_episode_env
from warehouse_mj.robot import load_robot_spec

REPO = Path(__file__).resolve().parents[2]
POLICY = REPO / "training" / "policies" / "near_miss" / "policy.onnx"


@pytest.fixture(scope="module")
def episode_bag(tmp_path_factory):
    """Episode 3 of the seed-0 high-density set, driven by the shipped near-miss policy, as a bag."""
    robot = load_robot_spec()
    env = eval_episode_env(0, "high", 3)
    try:
        log = log_episode(env, load_policy(str(POLICY), 1, robot, env.control_period_s))
    finally:
        env.close()
    folder = tmp_path_factory.mktemp("bags") / "episode_3"
    return log, write_episode_bag(log, folder, robot)


def _messages(mcap: Path) -> dict[str, list]:
    from rosbags.rosbag2 import Reader

    out: dict[str, list] = {}
    with Reader(mcap) as reader:
        for conn, timestamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((timestamp, TYPESTORE.deserialize_cdr(raw, conn.msgtype)))
    return out


def test_the_bag_holds_every_topic_in_simulation_time(episode_bag):
    log, mcap = episode_bag
    messages = _messages(mcap)
    assert set(messages) == set(TOPICS)
    steps = log.steps
    assert len(messages["/scan"]) == len(messages["/odom"]) == len(messages["/obstacles"]) == steps + 1
    assert len(messages["/cmd_vel"]) == steps
    assert [t for t, _ in messages["/scan"]] == [round(k * 0.1 * 1e9) for k in range(steps + 1)]
    scan = messages["/scan"][5][1]
    assert scan.header.frame_id == "laser" and len(scan.ranges) == 360
    no_return = log.ranges_m[5] <= 0
    assert np.isinf(scan.ranges[no_return]).all() and np.isfinite(scan.ranges[~no_return]).all()
    odom = messages["/odom"][-1][1]
    assert (odom.pose.pose.position.x, odom.pose.pose.position.y) == pytest.approx(log.xy_m[-1])
    assert odom.twist.twist.linear.x == pytest.approx(log.speed_mps[-1])
    markers = messages["/obstacles"][10][1].markers
    kinds = {m.ns for m in markers[1:]}
    assert kinds == {"person", "agv", "debris"} and markers[0].action == 3  # DELETEALL, then one per obstacle
    events = [json.loads(m.data) for _, m in messages["/warehouse_mj/events"]]
    assert [e["event"] for e in events].count("near_miss") == log.summary["near_misses"]
    assert events[-1] == {
        "event": "end",
        "time_s": pytest.approx(log.time_s(steps)),
        "outcome": log.summary["outcome"],
        "near_misses": log.summary["near_misses"],
        "min_clearance_m": pytest.approx(log.summary["min_clearance_m"]),
    }


def test_replaying_the_bag_with_the_same_policy_gives_the_recorded_commands(episode_bag, tmp_path):
    log, mcap = episode_bag
    result = replay_bag(mcap, POLICY, tmp_path / "replay")
    assert result.steps == log.steps + 1 and result.compared == log.steps
    np.testing.assert_allclose(result.policy_commands[:-1], np.asarray(log.commands), atol=1e-5)
    assert max(result.max_abs_difference) <= 1e-5
    lines = (tmp_path / "replay" / "commands.csv").read_text().splitlines()
    assert lines[0].startswith("time_s,policy_v_mps") and len(lines) == log.steps + 2
    assert (tmp_path / "replay" / "commands.png").stat().st_size > 10_000
    replayed = _messages(tmp_path / "replay" / "bag")
    assert len(replayed["/cmd_vel_policy"]) == log.steps + 1 and len(replayed["/cmd_vel"]) == log.steps


def test_another_policy_on_the_same_bag_commands_otherwise(episode_bag, tmp_path):
    _, mcap = episode_bag
    result = replay_bag(mcap, REPO / "training" / "policies" / "binary" / "policy.onnx", tmp_path / "other")
    assert max(result.max_abs_difference) > 0.1
