"""Bags a replay cannot use get one-line errors; a robot's own scan layout and rates are read as on the robot."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer

from warehouse_mj.bags import messages as msg
from warehouse_mj.bags.replay import ReplayTopics, replay_bag
from warehouse_mj.errors import UserError

POLICY = Path(__file__).resolve().parents[2] / "training" / "policies" / "near_miss" / "policy.onnx"


def _bag(
    path: Path,
    scans: list[tuple[float, int, float]],
    odom_hz: float | None = 10.0,
    subgoal: bool = True,
    fov_rad: float = 2 * math.pi,
) -> Path:
    """A bag of scans (time s, beams, angle_min rad) over ``fov_rad``, odometry at ``odom_hz``, a subgoal."""
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        kinds = {"/scan": msg.LASER_SCAN, "/odom": msg.ODOMETRY, "/subgoal": msg.POINT_STAMPED}
        conns = {t: writer.add_connection(t, k, typestore=msg.TYPESTORE) for t, k in kinds.items()}

        def write(topic, time_s, value):
            writer.write(conns[topic], round(time_s * 1e9), msg.TYPESTORE.serialize_cdr(value, kinds[topic]))

        end = max(t for t, _, _ in scans) if scans else 0.0
        if odom_hz:
            for k in range(int(end * odom_hz) + 1):
                write("/odom", k / odom_hz, msg.odometry(k / odom_hz, 0.0, 0.0, 0.0, 0.5, 0.0))
        for time_s, beams, angle_min in scans:
            ranges = np.full(beams, 4.0, dtype=np.float32)
            scan = msg.laser_scan(time_s, "laser", ranges, angle_min, fov_rad / beams, 0.1, 20.0, 0.1)
            write("/scan", time_s, scan)
            if subgoal:
                write("/subgoal", time_s, msg.point_stamped(time_s, "base_link", 1.75, 0.0))
    return path


def test_a_robot_s_720_beam_scan_from_minus_pi_at_20_hz_replays_at_the_policy_s_10_hz(tmp_path):
    bag = _bag(tmp_path / "robot", [(k * 0.05, 720, -math.pi) for k in range(40)])
    result = replay_bag(bag, POLICY, tmp_path / "out")
    assert result.steps == 20 and result.compared == 0  # every second scan; no /cmd_vel recorded
    np.testing.assert_allclose(np.diff(result.time_s), 0.1, atol=1e-9)


def test_a_fixed_goal_in_the_odometry_frame_replaces_the_subgoal_topic(tmp_path):
    bag = _bag(tmp_path / "goal", [(k * 0.1, 360, 0.0) for k in range(5)], subgoal=False)
    result = replay_bag(bag, POLICY, tmp_path / "out", ReplayTopics(subgoal=None), goal_xy_m=(3.0, 0.0))
    assert result.steps == 5


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda tmp: tmp / "missing", "no ROS 2 bag at"),
        (lambda tmp: _empty_file(tmp), "is not a readable ROS 2 bag"),
        (lambda tmp: _bag(tmp / "no_odom", [(0.0, 360, 0.0)], odom_hz=None), r"no messages on /odom \(the odom\)"),
        (lambda tmp: _bag(tmp / "no_subgoal", [(0.0, 360, 0.0)], subgoal=False), "no messages on /subgoal"),
        (lambda tmp: _bag(tmp / "changing", [(0.0, 360, 0.0), (0.1, 720, 0.0)]), "beam count changed from 360 to 720"),
        (lambda tmp: _inconsistent(tmp), "has 100 ranges but its angles span 360 beams"),
        (lambda tmp: _bag(tmp / "narrow", [(0.0, 90, 0.0)], fov_rad=math.pi / 2), "field of view"),
    ],
)
def test_bad_bags_get_one_line_errors(tmp_path, make, message):
    bag = make(tmp_path)
    with pytest.raises(UserError, match=message) as caught:
        replay_bag(bag, POLICY, tmp_path / "out")
    assert "\n" not in str(caught.value)
    assert not (tmp_path / "out").exists()


def test_a_topic_the_bag_lacks_is_named_with_the_ones_it_has(tmp_path):
    bag = _bag(tmp_path / "bag", [(0.0, 360, 0.0)])
    with pytest.raises(UserError, match=r"has no topic /wheel_odom for the odom \(topics: /odom, /scan, /subgoal\)"):
        replay_bag(bag, POLICY, tmp_path / "out", ReplayTopics(odom="/wheel_odom"))


def _empty_file(tmp: Path) -> Path:
    path = tmp / "empty.mcap"
    path.write_bytes(b"")
    return path


def _inconsistent(tmp: Path) -> Path:
    """A scan message whose ranges are fewer than its angles say."""
    path = tmp / "inconsistent"
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        scan_conn = writer.add_connection("/scan", msg.LASER_SCAN, typestore=msg.TYPESTORE)
        odom_conn = writer.add_connection("/odom", msg.ODOMETRY, typestore=msg.TYPESTORE)
        sub_conn = writer.add_connection("/subgoal", msg.POINT_STAMPED, typestore=msg.TYPESTORE)
        scan = msg.laser_scan(0.0, "laser", np.ones(360, dtype=np.float32), 0.0, 2 * math.pi / 360, 0.1, 20.0, 0.1)
        scan.ranges = np.ones(100, dtype=np.float32)
        writer.write(odom_conn, 0, msg.TYPESTORE.serialize_cdr(msg.odometry(0.0, 0, 0, 0, 0, 0), msg.ODOMETRY))
        writer.write(
            sub_conn, 0, msg.TYPESTORE.serialize_cdr(msg.point_stamped(0.0, "base_link", 1, 0), msg.POINT_STAMPED)
        )
        writer.write(scan_conn, 0, msg.TYPESTORE.serialize_cdr(scan, msg.LASER_SCAN))
    return path
