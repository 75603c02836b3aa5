"""Moving obstacles tracked from the lidar alone: what a robot can know of people's and AGVs' motion.

DWA treats every return as standing still; ``privileged_dwa`` reads the true positions and
velocities of people and AGVs from the simulator, which no robot has. This tracker estimates them
from what the robot has, the scan and its wheel odometry, so that a planner (``tracked_dwa``) or a
student can act on obstacle motion without ground truth. It is the classical pipeline of a
laser-based people tracker (segment, associate, filter), kept small:

1. **Segment** each scan into clusters: consecutive returns within ``max_range_m`` (in beam
   order, the scan wrapping round) closer than ``break_m`` to each other, bridging single dropped
   beams. A cluster no wider than ``max_extent_m`` (a person, an AGV) is a candidate; longer ones
   are rack faces and walls. Its position is the centroid of its returns. Far returns are left
   out because a cluster at the edge of the range changes shape from scan to scan: with them,
   71% of the reported movers were ghosts, at a median 11.5 m.
2. **Ego-motion**: existing tracks and the last ``history_scans`` scans are carried into the new
   robot frame by the odometry (the robot drove ``v dt`` along its mean heading and turned
   ``w dt``, both the mean of the last two readings), then the tracks are predicted ahead at
   their velocity.
3. **Scan differencing**: a return nearer, by ``moved_in_m``, than anything the scan
   ``history_scans`` back saw in its beam or the two beside it is where something moved in. A
   candidate's share of such returns, smoothed over its sightings, must reach ``dynamic_min`` for
   its track to count as moving: a standing rack corner's centroid drifts as its visible face
   changes, but its returns stay on the surface the old scan saw.
4. **Associate** greedily, nearest first, within ``gate_m`` of a prediction; an unmatched
   candidate starts a track, a track unmatched for more than ``max_misses`` scans is dropped.
5. **Filter**: an alpha-beta filter on the centroid. Velocities are world velocities expressed in
   the robot frame's axes (not relative to the moving robot), so a standing rack corner stays at
   about zero while the robot drives past it.

A track is reported as moving once it was seen ``min_age`` times, its speed lies between
``moving_speed_mps`` and ``max_speed_mps`` and its returns moved in: ``(N, K)`` positions,
velocities, radii and a presence mask, in slot order. The per-environment loop is compiled with
numba, as the near-miss monitor's scan work is (``warehouse_mj.scan_tracking``); its state is a
few (N, K) arrays and the last scans.

What it cannot know: an obstacle hidden behind another, the heading of a person who is about to
turn, an AGV's track ahead. A centroid drifts when a cluster is partly occluded, which reads as
motion; scan differencing, ``min_age`` and the speed bounds keep most of that out
(``tools/tracker_quality.py``: 21% of reported movers are ghosts at nominal randomization).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from warehouse_mj.robot import RobotSpec


@dataclass(frozen=True)
class TrackerConfig:
    """Settings of the scan tracker (see the module docstring); lengths in m, speeds in m/s."""

    break_m: float = 0.3  # neighbouring returns farther apart than this start a new cluster
    max_extent_m: float = 1.3  # widest candidate: an AGV's 0.9 x 0.6 m seen corner-on, with margin
    min_points: int = 2  # fewest returns of a candidate
    gate_m: float = 0.6  # farthest a candidate may lie from a track's prediction to update it
    max_tracks: int = 16  # tracks kept per environment
    max_misses: int = 3  # scans a track may go unmatched before it is dropped
    alpha: float = 0.5  # position gain of the alpha-beta filter
    beta: float = 0.2  # velocity gain (per scan)
    min_age: int = 3  # scans a track must have been seen before it is reported
    moving_speed_mps: float = 0.4  # slower tracks are reported as standing (DWA's lidar check has them)
    max_speed_mps: float = 2.5  # faster is no person or AGV: a centroid jumping between surfaces
    max_range_m: float = 8.0  # returns farther than this are not segmented (see the module docstring)
    history_scans: int = 5  # the scan compared with: this many scans back (0.5 s at 10 Hz)
    moved_in_m: float = 0.15  # a return this much nearer than the old scan's in its beam is motion
    dynamic_min: float = 0.3  # a track's share of moved-in returns (smoothed) to be reported as moving
    radius_floor_m: float = 0.22  # a reported obstacle's radius: half its extent, at least a person's
    radius_cap_m: float = 0.6

    def __post_init__(self) -> None:
        if not (self.break_m > 0 and self.max_extent_m > 0 and self.gate_m > 0):
            raise ValueError("TrackerConfig: break_m, max_extent_m and gate_m must be positive")
        if not (0.0 < self.alpha <= 1.0 and 0.0 <= self.beta <= 1.0):
            raise ValueError("TrackerConfig: alpha must lie in (0, 1] and beta in [0, 1]")
        if min(self.max_tracks, self.min_points, self.min_age, self.history_scans) < 1 or self.max_misses < 0:
            raise ValueError(
                "TrackerConfig: max_tracks, min_points, min_age and history_scans must be >= 1, max_misses >= 0"
            )


@njit(cache=True, inline="always")
def _close(
    n: int, fx: float, fy: float, lx: float, ly: float, sx: float, sy: float, flagged: int,
    min_points: int, max_extent_m: float, count: int,
    out_x: np.ndarray, out_y: np.ndarray, out_extent: np.ndarray, out_moved: np.ndarray,
) -> int:  # fmt: skip
    """End a cluster of ``n`` returns (first and last at f and l, sums s): a candidate if small; the new count."""
    if n == 0:
        return count
    extent = math.sqrt((lx - fx) ** 2 + (ly - fy) ** 2)
    if n >= min_points and extent <= max_extent_m and count < out_x.shape[0]:
        out_x[count], out_y[count], out_extent[count] = sx / n, sy / n, extent
        out_moved[count] = flagged / n
        count += 1
    return count


@njit(cache=True)
def _segment(
    x: np.ndarray, y: np.ndarray, valid: np.ndarray, moved_in: np.ndarray,
    break_m: float, max_extent_m: float, min_points: int,
    out_x: np.ndarray, out_y: np.ndarray, out_extent: np.ndarray, out_moved: np.ndarray,
) -> int:  # fmt: skip
    """Candidates of one scan into ``out_*``; their count. Clusters wrap round the scan's ends.

    ``out_moved`` is each candidate's share of returns flagged in ``moved_in``.
    """
    beams = x.shape[0]
    start = -1
    for b in range(beams):  # begin just after a break, so that a cluster across the wrap stays whole
        if not valid[b]:
            start = b
            break
    if start < 0:  # every beam returned: begin at the largest jump
        best = -1.0
        for b in range(beams):
            a = b - 1 if b > 0 else beams - 1
            jump = (x[b] - x[a]) ** 2 + (y[b] - y[a]) ** 2
            if jump > best:
                best, start = jump, b
        start -= 1
    count = 0
    n = flagged = 0
    sx = sy = 0.0
    fx = fy = lx = ly = 0.0
    dropped = 0
    for k in range(1, beams + 1):
        b = (start + k) % beams
        if valid[b]:
            if n > 0 and (x[b] - lx) ** 2 + (y[b] - ly) ** 2 > break_m * break_m:
                count = _close(n, fx, fy, lx, ly, sx, sy, flagged, min_points, max_extent_m, count,
                               out_x, out_y, out_extent, out_moved)  # fmt: skip
                n = 0
            if n == 0:
                fx, fy, sx, sy, flagged = x[b], y[b], 0.0, 0.0, 0
            sx += x[b]
            sy += y[b]
            flagged += moved_in[b]
            lx, ly = x[b], y[b]
            n += 1
            dropped = 0
        else:
            dropped += 1
            if dropped > 1 or k == beams:  # one dropped beam is bridged, two end the cluster
                count = _close(n, fx, fy, lx, ly, sx, sy, flagged, min_points, max_extent_m, count,
                               out_x, out_y, out_extent, out_moved)  # fmt: skip
                n = 0
    return _close(n, fx, fy, lx, ly, sx, sy, flagged, min_points, max_extent_m, count,
                  out_x, out_y, out_extent, out_moved)  # fmt: skip


@njit(cache=True)
def _update(
    ranges_m: np.ndarray, valid: np.ndarray, beam_cos: np.ndarray, beam_sin: np.ndarray, lidar_x_m: float,
    moved_x_m: np.ndarray, moved_y_m: np.ndarray, turned_rad: np.ndarray, dt_s: float,
    px: np.ndarray, py: np.ndarray, vx: np.ndarray, vy: np.ndarray, extent: np.ndarray,
    age: np.ndarray, misses: np.ndarray, alive: np.ndarray, dynamic: np.ndarray,
    hist_x: np.ndarray, hist_y: np.ndarray, hist_valid: np.ndarray, hist_head: np.ndarray, hist_count: np.ndarray,
    break_m: float, max_extent_m: float, min_points: int, gate_m: float, max_misses: int,
    alpha: float, beta: float, segment_max_m: float, moved_in_m: float,
) -> None:  # fmt: skip
    """One scan for every environment: ego-motion, prediction, segmentation, association, filter."""
    envs, beams = ranges_m.shape
    tracks = px.shape[1]
    cand_x = np.empty(beams)
    cand_y = np.empty(beams)
    cand_extent = np.empty(beams)
    cand_moved = np.empty(beams)
    x = np.empty(beams)
    y = np.empty(beams)
    old_range = np.empty(beams)
    moved_in = np.zeros(beams, dtype=np.int64)
    segmented = np.empty(beams, dtype=np.bool_)
    history = hist_x.shape[1]
    spacing = 2.0 * math.pi / beams
    for e in range(envs):
        c, s = math.cos(turned_rad[e]), math.sin(turned_rad[e])
        # the stored scans into the new robot frame; the oldest one's ranges per beam
        old_range[:] = math.inf
        oldest = hist_head[e] if hist_count[e] == history else 0
        for h in range(hist_count[e]):
            for b in range(beams):
                if hist_valid[e, h, b]:
                    qx, qy = hist_x[e, h, b] - moved_x_m[e], hist_y[e, h, b] - moved_y_m[e]
                    hist_x[e, h, b], hist_y[e, h, b] = c * qx + s * qy, -s * qx + c * qy
                    if h == oldest:
                        dx = hist_x[e, h, b] - lidar_x_m
                        r = math.sqrt(dx * dx + hist_y[e, h, b] ** 2)
                        k = int(round(math.atan2(hist_y[e, h, b], dx) / spacing)) % beams  # noqa: RUF046
                        if r < old_range[k]:
                            old_range[k] = r
        for t in range(tracks):  # into the new robot frame, then ahead by one scan
            if alive[e, t]:
                qx, qy = px[e, t] - moved_x_m[e], py[e, t] - moved_y_m[e]
                wx, wy = vx[e, t], vy[e, t]
                vx[e, t], vy[e, t] = c * wx + s * wy, -s * wx + c * wy
                px[e, t] = c * qx + s * qy + vx[e, t] * dt_s
                py[e, t] = -s * qx + c * qy + vy[e, t] * dt_s
        for b in range(beams):
            x[b] = lidar_x_m + ranges_m[e, b] * beam_cos[b]
            y[b] = ranges_m[e, b] * beam_sin[b]
            segmented[b] = valid[e, b] and ranges_m[e, b] <= segment_max_m
            # nearer than the old scan saw anything in this beam or its neighbours: something moved in
            nearest_old = min(old_range[b - 1], old_range[b], old_range[(b + 1) % beams])
            moved_in[b] = 1 if hist_count[e] > 1 and nearest_old - ranges_m[e, b] > moved_in_m else 0
        count = _segment(
            x, y, segmented, moved_in, break_m, max_extent_m, min_points, cand_x, cand_y, cand_extent, cand_moved
        )
        # this scan into the history, in place of the oldest
        slot = hist_head[e]
        for b in range(beams):
            hist_x[e, slot, b], hist_y[e, slot, b], hist_valid[e, slot, b] = x[b], y[b], valid[e, b]
        hist_head[e] = (slot + 1) % history
        hist_count[e] = min(hist_count[e] + 1, history)
        matched = np.zeros(tracks, dtype=np.bool_)
        used = np.zeros(count, dtype=np.bool_)
        while True:  # greedy: the closest (candidate, track) pair within the gate, until none is left
            best, bi, bt = gate_m * gate_m, -1, -1
            for i in range(count):
                if used[i]:
                    continue
                for t in range(tracks):
                    if alive[e, t] and not matched[t]:
                        d = (cand_x[i] - px[e, t]) ** 2 + (cand_y[i] - py[e, t]) ** 2
                        if d < best:
                            best, bi, bt = d, i, t
            if bi < 0:
                break
            used[bi], matched[bt] = True, True
            rx, ry = cand_x[bi] - px[e, bt], cand_y[bi] - py[e, bt]
            if age[e, bt] == 1:  # the second sighting: the velocity from the two positions
                vx[e, bt] += rx / dt_s
                vy[e, bt] += ry / dt_s
                px[e, bt], py[e, bt] = cand_x[bi], cand_y[bi]
            else:
                px[e, bt] += alpha * rx
                py[e, bt] += alpha * ry
                vx[e, bt] += beta * rx / dt_s
                vy[e, bt] += beta * ry / dt_s
            extent[e, bt] = cand_extent[bi]
            dynamic[e, bt] = 0.6 * dynamic[e, bt] + 0.4 * cand_moved[bi]
            age[e, bt] += 1
            misses[e, bt] = 0
        for t in range(tracks):
            if alive[e, t] and not matched[t]:
                misses[e, t] += 1
                if misses[e, t] > max_misses:
                    alive[e, t] = False
        for i in range(count):  # new tracks in free slots (the oldest unmatched ones are not evicted)
            if used[i]:
                continue
            for t in range(tracks):
                if not alive[e, t]:
                    alive[e, t] = True
                    px[e, t], py[e, t] = cand_x[i], cand_y[i]
                    vx[e, t] = vy[e, t] = 0.0
                    extent[e, t] = cand_extent[i]
                    dynamic[e, t] = cand_moved[i]
                    age[e, t], misses[e, t] = 1, 0
                    break


class ScanTracker:
    """Tracks of moving obstacles for N robots from their scans and odometry (see the module docstring)."""

    def __init__(self, robot: RobotSpec, num_envs: int, control_period_s: float, config: TrackerConfig | None = None):
        self.config = cfg = config or TrackerConfig()
        self.robot = robot
        self.dt_s = float(control_period_s)
        angles = robot.beam_angles_rad()
        self._cos, self._sin = np.cos(angles), np.sin(angles)
        shape = (num_envs, cfg.max_tracks)
        self.px, self.py = np.zeros(shape), np.zeros(shape)
        self.vx, self.vy = np.zeros(shape), np.zeros(shape)
        self.extent = np.zeros(shape)
        self.age = np.zeros(shape, dtype=np.int64)
        self.misses = np.zeros(shape, dtype=np.int64)
        self.alive = np.zeros(shape, dtype=bool)
        self.dynamic = np.zeros(shape)  # smoothed share of a track's returns that moved in (scan differencing)
        history = (num_envs, cfg.history_scans, robot.lidar_beams)
        self._hist_x, self._hist_y = np.zeros(history), np.zeros(history)
        self._hist_valid = np.zeros(history, dtype=bool)
        self._hist_head = np.zeros(num_envs, dtype=np.int64)
        self._hist_count = np.zeros(num_envs, dtype=np.int64)
        self._last_speed = self._last_yaw_rate = np.zeros(num_envs)
        self.started = np.zeros(num_envs, dtype=bool)  # whether an environment's tracks have a first scan

    def reset(self, done: np.ndarray) -> None:
        """Environments whose mask is true start anew: no tracks, no motion since a last scan."""
        self.alive[done] = False
        self.started[done] = False
        self._hist_count[done] = 0
        self._hist_head[done] = 0

    def update(self, ranges_m: np.ndarray, speed_mps: np.ndarray, yaw_rate_radps: np.ndarray) -> None:
        """Take one scan (N, B) in metres (invalid: non-positive, NaN or beyond range) and the odometry."""
        cfg, robot = self.config, self.robot
        ranges = np.asarray(ranges_m, dtype=np.float64)
        valid = (ranges >= robot.lidar_range_min_m) & (ranges < robot.lidar_range_max_m * (1.0 - 1e-6))
        ranges = np.where(valid, ranges, 0.0)
        speed = np.asarray(speed_mps, dtype=np.float64)
        yaw_rate = np.asarray(yaw_rate_radps, dtype=np.float64)
        # the mean of the two readings over the period (the trapezoid rule): the robot accelerates
        # and turns within it, and the end reading alone left a quarter more ghost tracks
        moved = np.where(self.started, 0.5 * (speed + self._last_speed) * self.dt_s, 0.0)
        turned = np.where(self.started, 0.5 * (yaw_rate + self._last_yaw_rate) * self.dt_s, 0.0)
        self._last_speed, self._last_yaw_rate = speed, yaw_rate
        half = 0.5 * turned  # the robot drove along its mean heading over the period
        _update(
            ranges, valid, self._cos, self._sin, float(robot.lidar_x_m),
            moved * np.cos(half), moved * np.sin(half), turned, self.dt_s,
            self.px, self.py, self.vx, self.vy, self.extent, self.age, self.misses, self.alive, self.dynamic,
            self._hist_x, self._hist_y, self._hist_valid, self._hist_head, self._hist_count,
            cfg.break_m, cfg.max_extent_m, cfg.min_points, cfg.gate_m, cfg.max_misses, cfg.alpha, cfg.beta,
            cfg.max_range_m, cfg.moved_in_m,
        )  # fmt: skip
        self.started[:] = True

    def moving(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(N, K) complex positions (m, robot frame), complex velocities (m/s), radii (m) and presence.

        Only tracks seen ``min_age`` times, between ``moving_speed_mps`` and ``max_speed_mps``
        fast and whose returns moved in (``dynamic_min``) are present; absent slots hold zeros.
        """
        cfg = self.config
        velocity = self.vx + 1j * self.vy
        speed = np.abs(velocity)
        present = (
            self.alive
            & (self.age >= cfg.min_age)
            & (speed >= cfg.moving_speed_mps)
            & (speed <= cfg.max_speed_mps)
            & (self.dynamic >= cfg.dynamic_min)
        )
        position = np.where(present, self.px + 1j * self.py, 0.0)
        radius = np.clip(0.5 * self.extent, cfg.radius_floor_m, cfg.radius_cap_m)
        return position, np.where(present, velocity, 0.0), np.where(present, radius, 0.0), present


__all__ = ["ScanTracker", "TrackerConfig"]
