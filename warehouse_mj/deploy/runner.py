"""Run an exported policy on a robot: sensor readings in, a (v, w) command out, once per control period.

The observation a policy sees is rebuilt here from what a robot measures, with the environment's
own preprocessing (``warehouse_mj.observation``): the lidar scan clipped, no return read as
range_max, scaled to [0, 1], the last ``stack`` scans oldest first (``scan_spacing_steps`` periods
apart, as the export's deploy block says); odometry speed and yaw rate over the robot's limits; the
route's subgoal as distance and heading in the robot frame; and, for a policy that reads it, the
last command this runner returned (the deploy block's ``proprio_fields``). The
evaluation runs ONNX policies through this same class (``OnnxPolicy``), so what is evaluated is
what runs on the robot. A robot loop::

    from warehouse_mj.deploy import LaserScan, PolicyRunner

    runner = PolicyRunner.from_file("nav_policy.onnx")
    runner.reset()  # at the start of every navigation goal
    while not arrived:
        scan = LaserScan(msg.ranges, msg.angle_min, msg.angle_increment, msg.range_min, msg.range_max)
        v, w = runner.act(scan, speed_mps=odom_v, yaw_rate_radps=odom_w,
                          subgoal_xy_m=subgoal_in_robot_frame)[0]
        send_velocity_command(v, w)
        sleep_until_next_period()  # the policy's control period (10 Hz in the environment)

Numpy and onnxruntime only: neither torch nor MuJoCo is imported.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from warehouse_mj.deploy.graph import OnnxGraph
from warehouse_mj.deploy.laserscan import LaserScan, ScanResampler
from warehouse_mj.deploy.spec import DeploySpec
from warehouse_mj.errors import UserError
from warehouse_mj.observation import DriveHistory, ScanHistory, normalize_scan, write_proprio


class PolicyRunner:
    """Keeps the scan stack of ``num_robots`` robots and maps their readings to commands with one graph.

    ``reset(done)`` starts robots anew: on their next ``act`` the whole stack is filled with that
    call's scan, exactly as the environment fills it at an episode's start. Inputs are per robot
    ((N,) arrays, or scalars for one robot); the output is always (N, 2) float64 [v m/s, w rad/s]
    inside the action box of the export (a NaN from the graph becomes 0, as the simulator reads it).
    """

    def __init__(self, graph: OnnxGraph, num_robots: int = 1) -> None:
        if not isinstance(num_robots, int) or num_robots < 1:
            raise UserError(f"num_robots must be a positive integer, got {num_robots!r}")
        spec = graph.spec
        scan = spec.scan
        observation = spec.observation
        expected = {"scan": (scan.stack, scan.beams), "proprio": (observation.proprio_dim,)}
        if graph.inputs != expected:
            raise UserError(
                f"{graph.path}: the runner feeds {expected}, the graph reads {graph.inputs} "
                "(an export for another robot or observation)"
            )
        self.graph = graph
        self.spec: DeploySpec = spec
        self.num_robots = num_robots
        self._resampler = ScanResampler(scan)
        self._history = ScanHistory(num_robots, scan.beams, observation)  # the scans the stack is taken from
        self._last_command = np.zeros((num_robots, 2))  # what act returned last (zeros after a reset)
        steps = observation.drive_history_steps
        self._drive = DriveHistory(num_robots, steps) if steps else None  # earlier periods' odometry and commands
        self._last_proprio: np.ndarray | None = None  # what the policy read last period
        self._fresh = np.ones(num_robots, dtype=bool)  # the next scan fills the whole stack
        self._low = np.asarray(spec.action_low, dtype=np.float64)
        self._high = np.asarray(spec.action_high, dtype=np.float64)
        self.last_observation: dict[str, np.ndarray] | None = None  # what the graph read on the last act

    @classmethod
    def from_file(cls, path: str | Path, num_robots: int = 1, threads: int = 1) -> PolicyRunner:
        """A runner for the ONNX export at ``path`` (``warehouse_mj_train.export.export_onnx``)."""
        return cls(OnnxGraph(path, threads), num_robots)

    def reset(self, done: np.ndarray | None = None) -> None:
        """Start the robots whose mask in ``done`` (N,) is true anew (all of them by default)."""
        if done is None:
            self._fresh[:] = True
            return
        mask = np.asarray(done, dtype=bool)
        if mask.shape != (self.num_robots,):
            raise UserError(f"reset mask must have shape ({self.num_robots},), got {mask.shape}")
        self._fresh |= mask

    def act(
        self,
        scan: LaserScan | np.ndarray,
        *,
        speed_mps: np.ndarray | float,
        yaw_rate_radps: np.ndarray | float,
        subgoal_distance_m: np.ndarray | float | None = None,
        subgoal_heading_rad: np.ndarray | float | None = None,
        subgoal_xy_m: np.ndarray | None = None,
    ) -> np.ndarray:
        """(N, 2) commands for this control period's readings.

        ``scan``: a ``LaserScan`` (resampled onto the policy's beams, see ``deploy.laserscan``) or
        ranges (N, beams) in metres already in the policy's beam order (``spec.scan``), read as the
        simulator's lidar (NaN or <= 0: no return; others clipped to the lidar's range).
        ``speed_mps``, ``yaw_rate_radps``: wheel odometry. The subgoal, in the robot frame: either
        its distance (m) and heading (rad, counter-clockwise from +x) as the environment gives them,
        or ``subgoal_xy_m`` (N, 2), the point itself (a goal closer than the route's lookahead is
        its own subgoal).
        """
        ranges = self._ranges(scan)
        normalized = normalize_scan(ranges, self.spec.scan.range_min_m, self.spec.scan.range_max_m)
        distance, heading = self._subgoal(subgoal_distance_m, subgoal_heading_rad, subgoal_xy_m)
        speed = self._per_robot(speed_mps, "speed_mps")
        yaw_rate = self._per_robot(yaw_rate_radps, "yaw_rate_radps")
        self._history.push(normalized)
        fresh = self._fresh
        if self._drive is not None and self._last_proprio is not None:
            self._drive.push(self._last_proprio)
        if fresh.any():
            ids = np.flatnonzero(fresh)
            self._history.fill(ids, normalized[fresh])
            self._last_command[fresh] = 0.0
            if self._drive is not None:  # the environment's start: the robot's odometry, no command yet
                spec = self.spec
                self._drive.start(
                    ids, speed[fresh] / spec.max_linear_speed_mps, yaw_rate[fresh] / spec.max_angular_speed_radps
                )
            fresh[:] = False
        proprio = np.empty((self.num_robots, self.spec.observation.proprio_dim), dtype=np.float32)
        write_proprio(
            proprio,
            speed,
            yaw_rate,
            distance,
            heading,
            self.spec.max_linear_speed_mps,
            self.spec.max_angular_speed_radps,
            self._last_command,
            None if self._drive is None else self._drive.flat(),
        )
        self._last_proprio = proprio
        obs = {"scan": self._history.stack(), "proprio": proprio}
        self.last_observation = obs
        actions = self.graph.run(obs)
        np.copyto(actions, 0.0, where=np.isnan(actions))
        actions = np.clip(actions, self._low, self._high)
        self._last_command[:] = actions  # the command this runner sends is the next period's last command
        return actions

    # ----- inputs ------------------------------------------------------------------------------
    def _ranges(self, scan: LaserScan | np.ndarray) -> np.ndarray:
        """(N, beams) float32 ranges in the policy's beam order."""
        beams = self.spec.scan.beams
        if isinstance(scan, LaserScan):
            ranges = self._resampler(scan)
        else:
            ranges = np.asarray(scan, dtype=np.float32)
            if ranges.ndim == 1 and self.num_robots == 1:
                ranges = ranges[None, :]
            if ranges.ndim != 2 or ranges.shape[1] != beams:
                raise UserError(
                    f"ranges in the policy's beam order need shape ({self.num_robots}, {beams}), got {ranges.shape}; "
                    "pass a LaserScan with its angles to resample another layout"
                )
            nan = np.isnan(ranges)
            if nan.any():
                ranges = np.where(nan, np.float32(self.spec.scan.no_return_m), ranges)
        if ranges.shape[0] != self.num_robots:
            raise UserError(f"got scans of {ranges.shape[0]} robots, the runner drives {self.num_robots}")
        return ranges

    def _per_robot(self, value: np.ndarray | float, name: str) -> np.ndarray:
        """(N,) float64 finite values of one input."""
        array = np.asarray(value, dtype=np.float64)
        if array.ndim == 0:
            array = np.full(self.num_robots, float(array))
        if array.shape != (self.num_robots,):
            raise UserError(f"{name} must be a number or ({self.num_robots},) values, got shape {array.shape}")
        if not np.all(np.isfinite(array)):
            raise UserError(f"{name} is not finite: {array[~np.isfinite(array)][:3].tolist()}")
        return array

    def _subgoal(
        self,
        distance_m: np.ndarray | float | None,
        heading_rad: np.ndarray | float | None,
        xy_m: np.ndarray | None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(N,) subgoal distance and heading, heading in (-pi, pi]."""
        polar = distance_m is not None and heading_rad is not None
        partial = (distance_m is None) != (heading_rad is None)
        if partial or polar == (xy_m is not None):
            raise UserError("give the subgoal either as subgoal_distance_m and subgoal_heading_rad or as subgoal_xy_m")
        if xy_m is not None:
            xy = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2) if np.size(xy_m) == 2 * self.num_robots else None
            if xy is None:
                raise UserError(f"subgoal_xy_m must have shape ({self.num_robots}, 2), got {np.shape(xy_m)}")
            x = self._per_robot(xy[:, 0], "subgoal_xy_m")
            y = self._per_robot(xy[:, 1], "subgoal_xy_m")
            return np.hypot(x, y), np.arctan2(y, x)
        distance = self._per_robot(distance_m, "subgoal_distance_m")  # type: ignore[arg-type]
        heading = self._per_robot(heading_rad, "subgoal_heading_rad")  # type: ignore[arg-type]
        outside = np.abs(heading) > math.pi
        if outside.any():  # values already in range stay bit for bit what the caller gave
            heading = np.where(outside, np.arctan2(np.sin(heading), np.cos(heading)), heading)
        return distance, heading
