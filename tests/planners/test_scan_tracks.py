"""The lidar tracker: moving people and AGVs from scans and odometry, standing structure never."""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.planners.scan_tracks import ScanTracker, TrackerConfig
from warehouse_mj.robot import load_robot_spec

ROBOT = load_robot_spec()
DT_S = 0.1


def disc_scan(centres: list[complex], radius_m: float = 0.22, wall_x_m: float | None = None) -> np.ndarray:
    """(1, B) ranges (m) of discs and, optionally, a wall across the robot's way at ``wall_x_m``."""
    angles = ROBOT.beam_angles_rad()
    direction = np.exp(1j * angles)
    lidar = complex(ROBOT.lidar_x_m, 0.0)
    ranges = np.full(angles.shape, ROBOT.lidar_range_max_m)  # no return
    for centre in centres:
        rel = centre - lidar
        along = (np.conj(direction) * rel).real
        miss_sq = abs(rel) ** 2 - along**2
        hit = (miss_sq <= radius_m**2) & (along > 0)
        ranges = np.where(hit, np.minimum(ranges, along - np.sqrt(np.maximum(radius_m**2 - miss_sq, 0.0))), ranges)
    if wall_x_m is not None:
        cos = direction.real
        to_wall = np.where(cos > 1e-6, (wall_x_m - lidar.real) / np.maximum(cos, 1e-6), np.inf)
        ranges = np.minimum(ranges, np.where(to_wall < ROBOT.lidar_range_max_m, to_wall, ranges))
    return ranges[None]


def test_a_walker_crossing_ahead_of_a_standing_robot_is_tracked_at_its_velocity():
    tracker = ScanTracker(ROBOT, 1, DT_S)
    seen = []
    for k in range(12):
        tracker.update(disc_scan([complex(4.0, -2.0 + 1.0 * DT_S * k)]), np.zeros(1), np.zeros(1))
        position, velocity, radius, present = tracker.moving()
        seen.append(bool(present[0].any()))
    assert not seen[0] and seen[-1]  # reported once seen often enough, not from the first scan
    (slot,) = np.flatnonzero(present[0])
    assert abs(velocity[0, slot] - 1.0j) < 0.15  # 1 m/s to the left
    # the centroid of the returns lies on the visible face, nearer than the centre
    assert abs(position[0, slot] - complex(4.0 - 0.15, -2.0 + 1.1)) < 0.15
    assert radius[0, slot] >= TrackerConfig().radius_floor_m
    # its returns lie where the scan half a second ago saw nothing: scan differencing calls it moving
    assert tracker.dynamic[0, slot] >= TrackerConfig().dynamic_min


def test_standing_obstacles_never_read_as_moving_while_the_robot_drives_and_turns():
    tracker = ScanTracker(ROBOT, 1, DT_S)
    pose, heading = 0j, 0.0
    speed, yaw_rate = 1.0, 0.3
    for _ in range(30):
        to_robot = np.exp(-1j * heading)
        box, post = (complex(6.0, 1.0) - pose) * to_robot, (complex(5.0, -1.5) - pose) * to_robot
        tracker.update(disc_scan([box, post]), np.full(1, speed), np.full(1, yaw_rate))
        assert not tracker.moving()[3].any()
        pose += speed * DT_S * np.exp(1j * (heading + 0.5 * yaw_rate * DT_S))
        heading += yaw_rate * DT_S
    assert tracker.alive[0].sum() >= 2  # both tracked, as standing
    # their returns lie where the older scan saw them (a centroid may drift; the surface does not)
    assert np.all(tracker.dynamic[0, tracker.alive[0]] < 0.05)


def test_a_wall_is_no_candidate_and_a_reset_forgets_every_track():
    tracker = ScanTracker(ROBOT, 2, DT_S)
    scans = np.concatenate([disc_scan([], wall_x_m=3.0), disc_scan([complex(3.0, 0.0)])])
    for _ in range(4):
        tracker.update(scans, np.zeros(2), np.zeros(2))
    assert not tracker.alive[0].any() and tracker.alive[1].sum() == 1
    tracker.reset(np.array([False, True]))
    assert not tracker.alive.any()


def test_invalid_settings_are_refused():
    with pytest.raises(ValueError, match="alpha"):
        TrackerConfig(alpha=0.0)
    with pytest.raises(ValueError, match="max_tracks"):
        TrackerConfig(max_tracks=0)
