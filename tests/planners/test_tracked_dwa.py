"""tracked_dwa: privileged_dwa's check against lidar tracks, reading nothing a robot lacks."""

from __future__ import annotations

import numpy as np

from tests.planners.test_scan_tracks import disc_scan
from warehouse_mj.planners.dwa import DWAPolicy
from warehouse_mj.planners.tracked_dwa import TrackedDWAPolicy
from warehouse_mj.policies import load_policy, policy_display_name, reads_privileged
from warehouse_mj.robot import load_robot_spec

ROBOT = load_robot_spec()


def _obs(ranges_m: np.ndarray, speed_mps: float) -> dict[str, np.ndarray]:
    """The observation of one robot: the same scan three times, its odometry, the subgoal 1.75 m ahead."""
    scan = (ranges_m / ROBOT.lidar_range_max_m).astype(np.float32)
    proprio = np.array([[speed_mps / ROBOT.max_linear_speed_mps, 0.0, 1.75, 0.0]], dtype=np.float32)
    return {"scan": np.repeat(scan[:, None], 3, axis=1), "proprio": proprio}  # no privileged group


def test_it_is_a_robot_s_planner_by_name():
    planner = load_policy("tracked_dwa", 2, ROBOT, 0.1)
    assert isinstance(planner, TrackedDWAPolicy) and not planner.reads_privileged
    assert not reads_privileged("tracked_dwa") and policy_display_name("tracked_dwa") == "tracked_dwa"
    assert not planner.config.agv_along_track  # an AGV's track is not something a lidar knows


def test_a_walker_crossing_ahead_makes_it_brake_where_dwa_drives_on():
    """The robot drives at 1 m/s; a walker 3.2 m ahead, 2.5 m to the right, crosses at 1 m/s."""
    planner, dwa = TrackedDWAPolicy(ROBOT, 1, 0.1), DWAPolicy(ROBOT, 1, 0.1)
    speed = 1.0
    for k in range(8):
        t = 0.1 * k
        walker = complex(3.2 - speed * t, -2.5 + 1.0 * t)  # robot frame: the robot has driven speed * t
        obs = _obs(disc_scan([walker]), speed)
        command, proposal = planner.act(obs), dwa.act(obs)
    assert planner.last_conflict[0]
    assert proposal[0, 0] > 1.0 and command[0, 0] < 0.7 * proposal[0, 0]
    # the same scans of a walker standing there: nothing moves, and it commands what DWA commands
    planner, dwa = TrackedDWAPolicy(ROBOT, 1, 0.1), DWAPolicy(ROBOT, 1, 0.1)
    for k in range(8):
        obs = _obs(disc_scan([complex(3.2 - speed * 0.1 * k, -2.5)]), speed)
        np.testing.assert_array_equal(planner.act(obs), dwa.act(obs))
