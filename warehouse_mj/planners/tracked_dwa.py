"""DWA checked against people and AGVs tracked from the lidar: ``privileged_dwa`` without ground truth.

``privileged_dwa`` shows what predicting people and AGVs is worth when their true positions and
velocities are known. This planner is the same check (candidates, rollouts, escapes, the choice:
``warehouse_mj.planners.privileged_dwa``) against what a robot can estimate itself: the moving
obstacles of ``warehouse_mj.planners.scan_tracks.ScanTracker``, from the latest scan and the wheel
odometry, each predicted ahead at its estimated velocity (an AGV's track is not known, so it is
predicted straight on). It reads what DWA reads, nothing of the ``privileged`` group, so it is a
robot's planner, and a teacher whose student could in principle see everything it acts on.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from warehouse_mj.planners.dwa import DWAConfig
from warehouse_mj.planners.privileged_dwa import Obstacles, PrivilegedDWAConfig, PrivilegedDWAPolicy
from warehouse_mj.planners.scan_tracks import ScanTracker, TrackerConfig
from warehouse_mj.robot import RobotSpec


class TrackedDWAPolicy(PrivilegedDWAPolicy):
    """``privileged_dwa``'s check against lidar tracks instead of the ground truth (see the module docstring)."""

    name = "tracked_dwa"
    reads_privileged = False

    def __init__(
        self,
        robot: RobotSpec,
        num_envs: int,
        control_period_s: float,
        config: PrivilegedDWAConfig | None = None,
        dwa_config: DWAConfig | None = None,
        tracker: TrackerConfig | None = None,
    ) -> None:
        # AGVs are never predicted along a track they cannot be known to follow
        config = config or PrivilegedDWAConfig()
        if config.drive_from_draws:
            raise ValueError("tracked_dwa reads no ground truth: drive_from_draws is privileged_dwa's alone")
        if config.agv_along_track:
            config = replace(config, agv_along_track=False)
        super().__init__(robot, num_envs, control_period_s, config, dwa_config)
        self.tracker = ScanTracker(robot, num_envs, control_period_s, tracker)

    def reset(self, done: np.ndarray) -> None:
        """Environments whose mask is true start anew (DWA's memory and the tracks)."""
        super().reset(done)
        self.tracker.reset(np.asarray(done, dtype=bool))

    def predicted_obstacles(self, obs: dict[str, np.ndarray]) -> Obstacles:
        """The tracker's moving obstacles after the latest scan, each at its velocity over the horizon."""
        proprio = np.asarray(obs["proprio"], dtype=np.float64)
        ranges_m = np.asarray(obs["scan"])[:, -1].astype(np.float64) * self.robot.lidar_range_max_m
        self.tracker.update(ranges_m, proprio[:, 0] * self.dwa.v_max_mps, proprio[:, 1] * self.dwa.w_max_radps)
        position, velocity, radius_m, present = self.tracker.moving()
        future = position[None] + velocity[None] * self.times_s[:, None, None]  # (T, N, K)
        reach_m = self.robot_radius_m + radius_m + self.config.margin_m
        return Obstacles(future, present, reach_m)


__all__ = ["TrackedDWAPolicy"]
