"""Near-miss detection and quantification from a 2D lidar (paper section 3.1), vectorized over robots.

A near-miss is judged by clearance, the distance from the robot's rectangular footprint to the
obstacle surface (not centre distance), against a Minimum Safe Distance (MSD) that grows with the
robot's speed and with the obstacle's own closing speed, and against a time-to-collision (TTC)
limit. Inside that envelope the penalty is ``alpha * exp(-beta * clearance)``.

The obstacle's closing speed comes from the scans alone, by differencing the most imminent cluster
of points between consecutive scans after taking out the robot's own motion. So an obstacle that
walks toward the robot gets a larger MSD (a penalty at a clearance where a rack gets none), and the
module runs the same on simulated scans and on logs recorded on a real robot (``analyze_log``).

Two consumers:

- ``NearMissMonitor``: the lidar-side estimate, every control step, for the reward.
- ``NearMissEvents``: the near-miss event counter for metrics, from ground-truth clearance.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from warehouse_mj import validation
from warehouse_mj.errors import UserError, one_line
from warehouse_mj.presets import NEAR_MISS, load_preset
from warehouse_mj.robot import RobotSpec
from warehouse_mj.scan_tracking import FAR_M, footprint_clearance, track_nearest, valid_ranges

PRESET_NAMES: tuple[str, ...] = NEAR_MISS.names()

# A cluster is grown at most this many beams either side of the nearest beam: enough for a person
# or a pallet at arm's length, and it bounds the work per step.
CLUSTER_HALF_WIDTH_BEAMS = 30
# Points within this much clearance of the nearest one form the obstacle's "closest patch", whose
# mean is the point tracked between scans (a single nearest beam would slide along flat surfaces).
PATCH_BAND_M = 0.2
# The previous scan is searched this far beyond the cluster's beams: a point seen from a robot
# that moved v dt shifts in angle by up to asin(v dt / range), 30 degrees at 1.5 m/s, 0.1 s, 0.3 m.
PARALLAX_MARGIN_RAD = math.radians(30.0)
# Slack added to the matching gate for position noise and the patch changing shape between scans.
GATE_SLACK_M = 0.2
# Weights fade to 0 over the outer quarter of the gate disc: a hard edge would cut the two scans'
# samples of one surface at different places and turn the difference into a velocity.
GATE_TAPER = 0.25
# Closing speeds below this are 0: rounding makes a static scene read as about 1e-8 m/s,
# which would turn into times to collision of years instead of "not closing".
CLOSING_DEADBAND_MPS = 1.0e-3

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]


def _setting(help_text: str, *, positive: bool = False, default: float | None = None) -> Any:
    """A NearMissConfig field: help text, and whether zero is refused as well as negatives."""
    metadata = {"help": help_text, "positive": positive}
    if default is None:
        return field(metadata=metadata)
    return field(default=default, metadata=metadata)


def _checked_value(name: str, value: object, positive: bool, source: str) -> float:
    """``value`` as a float, or a one-line UserError naming the key and the source."""
    return validation.positive(value, name, source) if positive else validation.non_negative(value, name, source)


@dataclass(frozen=True)
class NearMissConfig:
    """The operator's near-miss settings. Distances are clearances in metres, times in seconds.

    The robot's deceleration is not here on purpose: it is a property of the robot
    (``RobotSpec.max_decel_mps2``, read from its MJCF), not an operator's choice.
    """

    alpha: float = _setting("penalty at zero clearance (reward units)")
    beta_per_m: float = _setting("decay rate of the penalty with clearance, 1/m")
    reaction_time_s: float = _setting("t_r: lidar period + control and actuation latency")
    buffer_m: float = _setting("d_buffer: supplements (ISO 13855 C, ISO/TS 15066 C + Z_d + Z_r)")
    ttc_limit_s: float = _setting("penalty also active while the time to collision is below this")
    event_clearance_m: float = _setting("near-miss event: clearance below this", positive=True, default=0.3)
    event_hysteresis_m: float = _setting("an event zone is left above event_clearance_m + this", default=0.05)
    cluster_gap_m: float = _setting(
        "range jump between adjacent beams that separates clusters", positive=True, default=0.3
    )
    max_obstacle_speed_mps: float = _setting("fastest obstacle the scan matching follows", default=2.5)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = _checked_value(f.name, getattr(self, f.name), f.metadata["positive"], "NearMissConfig")
            object.__setattr__(self, f.name, value)

    @classmethod
    def from_dict(cls, values: Mapping[str, object], source: str = "config") -> NearMissConfig:
        """Build from a plain mapping (a parsed YAML file); ``source`` names it in error messages.

        Unknown keys are refused rather than ignored: a misspelt ``bufer_m`` would otherwise
        leave the default in force without a word.
        """
        if not isinstance(values, Mapping):
            raise UserError(f"{source}: expected a mapping of near-miss settings, got {type(values).__name__}")
        fields_by_name = {f.name: f for f in dataclasses.fields(cls)}
        unknown = sorted(str(key) for key in values if key not in fields_by_name)
        if unknown:
            raise UserError(
                f"{source}: unknown key {one_line(unknown[0], 80)!r} (known keys: {', '.join(fields_by_name)})"
            )
        missing = [
            name for name, f in fields_by_name.items() if f.default is dataclasses.MISSING and name not in values
        ]
        if missing:
            raise UserError(f"{source}: missing key{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
        checked = {
            str(key): _checked_value(str(key), value, fields_by_name[str(key)].metadata["positive"], source)
            for key, value in values.items()
        }
        return cls(**checked)

    @classmethod
    def load(cls, name_or_path: str | Path) -> NearMissConfig:
        """Load a preset by name (see PRESET_NAMES) or a user's YAML file by path.

        Resolution follows ``warehouse_mj.presets``: a preset name wins over a file of the same
        name in the working folder; give ``./default`` (or any path with a folder or a .yaml
        suffix) to mean the file.
        """
        preset = load_preset(NEAR_MISS, name_or_path)
        return cls.from_dict(preset.values, source=preset.source)


# ----- formulas ---------------------------------------------------------------------------------


def minimum_safe_distance_m(
    speed_mps: npt.ArrayLike,
    obstacle_closing_speed_mps: npt.ArrayLike,
    decel_mps2: float,
    cfg: NearMissConfig,
) -> FloatArray:
    """Clearance the robot needs to stop short of the obstacle: the near-miss envelope.

    ``MSD = v t_r + v^2 / (2 a_dec) + v_o (t_r + v / a_dec) + d_buffer``, term by term:

    - ``v t_r``: the robot's travel during its reaction time (ISO/TS 15066 speed and separation
      monitoring, ``S_r = v_r T_r``).
    - ``v^2 / (2 a_dec)``: the braking distance (ISO 3691-4 stopping distance ``S_A``).
    - ``v_o (t_r + v / a_dec)``: the obstacle's travel while the robot reacts and stops
      (ISO/TS 15066 ``S_h = v_h (T_r + T_s)`` with stopping time ``T_s = v / a_dec``; ISO 13855's
      ``K T`` is the same idea for a walking person).
    - ``d_buffer``: the supplements (ISO 13855 ``C``, ISO/TS 15066 ``C + Z_d + Z_r``, the safety
      scanner's tolerance zones).

    Reversing speeds count as 0 (the forward envelope is what the formula sizes) and so do
    obstacles moving away: they never shrink the envelope below that of a rack.
    """
    if not decel_mps2 > 0.0:
        raise ValueError(f"decel_mps2 must be positive, got {decel_mps2!r}")
    v = np.maximum(np.asarray(speed_mps, dtype=float), 0.0)
    v_o = np.maximum(np.asarray(obstacle_closing_speed_mps, dtype=float), 0.0)
    t_r = cfg.reaction_time_s
    return v * t_r + v * v / (2.0 * decel_mps2) + v_o * (t_r + v / decel_mps2) + cfg.buffer_m


def time_to_collision_s(clearance_m: npt.ArrayLike, closing_speed_mps: npt.ArrayLike) -> FloatArray:
    """``clearance / closing_speed`` while the clearance shrinks; +inf when it holds or grows."""
    clearance = np.asarray(clearance_m, dtype=float)
    closing = np.asarray(closing_speed_mps, dtype=float)
    shape = np.broadcast_shapes(clearance.shape, closing.shape)
    out = np.full(shape, np.inf)
    np.divide(clearance, closing, out=out, where=closing > 0.0)
    return out


def near_miss_penalty(
    clearance_m: npt.ArrayLike, msd_m: npt.ArrayLike, ttc_s: npt.ArrayLike, cfg: NearMissConfig
) -> FloatArray:
    """``alpha exp(-beta d)`` inside the envelope (``d < MSD`` or ``TTC < ttc_limit_s``), else 0.

    The exponential steepens as the clearance goes to zero (paper eq. P(d)), so states just before a
    contact get the strongest signal. The clearance is clamped at 0, so the penalty never exceeds
    alpha; no obstacle in view (infinite clearance) gives 0.
    """
    d = np.asarray(clearance_m, dtype=float)
    inside_msd = d < np.asarray(msd_m, dtype=float)
    ttc_short = np.asarray(ttc_s, dtype=float) < cfg.ttc_limit_s
    active = (inside_msd | ttc_short) & np.isfinite(d)
    with np.errstate(invalid="ignore"):
        value = cfg.alpha * np.exp(-cfg.beta_per_m * np.maximum(d, 0.0))
    return np.where(active, value, 0.0)


# ----- geometry ---------------------------------------------------------------------------------


def scan_points(
    ranges_m: npt.ArrayLike,
    beam_angles_rad: npt.ArrayLike,
    lidar_xy_m: npt.ArrayLike,
    range_min_m: float,
    range_max_m: float,
) -> tuple[FloatArray, BoolArray]:
    """Turn (N, B) ranges into (N, B, 2) points in the robot frame and an (N, B) valid mask.

    Invalid beams (non-finite, <= 0, below range_min or above range_max) are not obstacles (ROS
    LaserScan convention); their points are NaN so that nobody uses them by accident.
    """
    ranges = np.asarray(ranges_m, dtype=float)
    angles = np.asarray(beam_angles_rad, dtype=float)
    lidar_xy = np.asarray(lidar_xy_m, dtype=float)
    with np.errstate(invalid="ignore"):  # NaN ranges are invalid beams, not a numerical fault
        valid = valid_ranges(ranges, range_min_m, range_max_m)
    r = np.where(valid, ranges, np.nan)
    points = np.stack([lidar_xy[0] + r * np.cos(angles), lidar_xy[1] + r * np.sin(angles)], axis=-1)
    return points, valid


def footprint_clearance_m(points_xy: npt.ArrayLike, half_extents_m: npt.ArrayLike) -> FloatArray:
    """Distance from the footprint rectangle (centred at the origin, robot axes) to (..., 2) points.

    0 for points inside. Surface to surface, as CrowdNav measures it: the clearance a safety
    engineer means by "distance".
    """
    points = np.asarray(points_xy, dtype=float)
    half = np.asarray(half_extents_m, dtype=float)
    return footprint_clearance(points[..., 0], points[..., 1], float(half[0]), float(half[1]))


# ----- lidar-side monitor -----------------------------------------------------------------------


@dataclass
class NearMissState:
    """What the monitor saw this step, one entry per robot (arrays of length N).

    Velocities are in the current robot frame; obstacle_velocity_mps is the obstacle's own motion
    over the ground (the robot's motion taken out), shape (N, 2).
    """

    clearance_m: FloatArray
    nearest_beam: IntArray
    closing_speed_mps: FloatArray
    obstacle_velocity_mps: FloatArray
    obstacle_closing_speed_mps: FloatArray
    ttc_s: FloatArray
    msd_m: FloatArray
    penalty: FloatArray
    in_danger: BoolArray


class NearMissMonitor:
    """Near-miss penalty from lidar scans for N robots, with obstacle speeds from scan differencing.

    Call ``update`` once per new scan with ``dt_s`` the time between scans. If the control loop
    runs faster than the lidar, call it only when a fresh scan arrives: a held (repeated) scan reads
    as every obstacle standing still for a step and then jumping.

    How the obstacle's velocity is estimated, per robot (all robots at once, no Python loops):

    1. The most imminent point ``p*`` is the valid beam of least footprint clearance.
    2. Its cluster is the run of adjacent beams around it (wrapping 359 -> 0 on a full-circle
       scanner) whose ranges differ by less than ``cluster_gap_m``, capped at
       ``CLUSTER_HALF_WIDTH_BEAMS`` either side. The tracked point is a weighted mean of the
       cluster's closest patch. Weights: (a) fall linearly from 1 at the least clearance to 0 at
       ``PATCH_BAND_M`` above it; (b) fade to 0 at the gate radius
       ``R = (max_obstacle_speed_mps + |v|) dt + GATE_SLACK_M`` around ``p*``; (c) are scaled by
       the length of surface each beam stands for (see ``scan_tracking._surface_spacing``). Soft edges keep the
       mean continuous as beams enter or leave the patch, which matters once it is differentiated.
    3. The previous scan's points are moved into the current robot frame by the ego-motion
       integrated from (speed, yaw rate, dt): rotation ``w dt``, translation ``v dt`` along the
       mid-step heading. Static surfaces then land where they are seen now.
    4. The same obstacle one scan ago: previous points in the same cone of beam directions around
       ``p*`` as the cluster and in the gate disc, with the same weights (clearance measured from
       the current footprint). A second pass moves the disc by the displacement the first pass
       found, so that the disc cuts the moving obstacle at the same place in both scans (one
       pass reads a 2.5 m/s obstacle about 4% slow). A static surface is cut identically in
       both scans, so walls longer than the cone or the disc come out still.
    5. velocity = (tracked - matched) / dt, in the current robot frame. The obstacle's closing
       speed is its component toward the robot, ``v_o = max(0, -velocity . u)``, with ``u`` the
       unit vector from the nearest footprint point toward the tracked point. The closest point of
       a wall the robot drives along slides along the wall, which moves the patch sideways, not
       along ``u``, so walls and racks come out with ``v_o`` about 0.

    The closing speed for TTC adds the robot's own velocity at that footprint point ``q`` along
    ``u``, ``(v - w q_y, w q_x)``, when it closes, so a corner swinging toward a rack while the
    robot turns in place counts too. No previous scan, or nothing in the gate, gives an obstacle
    velocity of 0.

    Limits: one-scan differences carry the beams' sampling noise, a fraction of the beam spacing
    (range x angle increment: about 1.5 cm at 1 m, 5 cm at 3 m), so v_o on a small obstacle at 3 m
    can be off by 10-20% on a single step (a few % close up, where it matters). Only the nearest
    cluster is tracked: a fast obstacle behind a nearer rack is not seen as the threat. The
    obstacle speed is followed up to ``max_obstacle_speed_mps``.

    The per-scan work is one compiled loop per robot (``scan_tracking.track_nearest``, numba): as
    numpy over (robots, beams) it was 150 small array operations per step, most of it call overhead.
    """

    def __init__(self, cfg: NearMissConfig, robot: RobotSpec, num_envs: int, dt_s: float) -> None:
        if int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive whole number, got {num_envs!r}")
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise UserError(f"near-miss monitor: dt_s must be positive and finite, got {dt_s!r}")
        self.cfg = cfg
        self.robot = robot
        self.num_envs = int(num_envs)
        self.dt_s = float(dt_s)
        self.num_beams = int(robot.lidar_beams)
        angles = robot.beam_angles_rad()
        self._cos = np.ascontiguousarray(np.cos(angles), dtype=np.float64)
        self._sin = np.ascontiguousarray(np.sin(angles), dtype=np.float64)
        increment = abs(robot.lidar_angle_increment_rad)
        # Beam B-1 neighbours beam 0 only when the scan closes the circle.
        self._wraps = bool(self.num_beams * increment >= 2.0 * math.pi - 0.5 * increment)
        half_width = min(CLUSTER_HALF_WIDTH_BEAMS, (self.num_beams - 1) // 2)
        self._half_width = half_width
        self._prev_half_width = min(half_width + math.ceil(PARALLAX_MARGIN_RAD / increment), (self.num_beams - 1) // 2)
        half_x, half_y = (float(h) for h in robot.footprint_half_extents_m)
        # The cone the cluster window spans, half a beam wider for the previous scan's points.
        cone_cos = math.cos(min(math.pi, (half_width + 0.5) * increment))
        self._geometry = np.array(
            [
                robot.lidar_x_m,
                half_x,
                half_y,
                robot.lidar_range_min_m,
                robot.lidar_range_max_m,
                robot.lidar_angle_increment_rad,
                cone_cos,
            ],
            dtype=np.float64,
        )
        self._settings = np.array(
            [
                self.dt_s,
                cfg.max_obstacle_speed_mps,
                cfg.cluster_gap_m,
                PATCH_BAND_M,
                GATE_SLACK_M,
                GATE_TAPER,
                CLOSING_DEADBAND_MPS,
            ],
            dtype=np.float64,
        )
        shape = (self.num_envs, self.num_beams)
        # this scan's points and the previous scan's, swapped after each update
        self._prev_x, self._prev_y = np.full(shape, FAR_M), np.full(shape, FAR_M)
        self._cur_x, self._cur_y = np.empty(shape), np.empty(shape)
        self._has_prev = np.zeros(self.num_envs, dtype=bool)

    def reset(self, ids: npt.ArrayLike | None = None) -> None:
        """Forget the previous scans of these robots (all when ``ids`` is None).

        After a reset the robot is elsewhere, and differencing across it would invent a fast obstacle.
        """
        index = slice(None) if ids is None else np.asarray(ids)
        self._has_prev[index] = False

    def _vector(self, values: npt.ArrayLike, name: str) -> FloatArray:
        array = np.ascontiguousarray(values, dtype=np.float64)
        if array.shape != (self.num_envs,):
            raise ValueError(f"{name} must have shape ({self.num_envs},), got {array.shape}")
        return array

    def update(self, ranges_m: npt.ArrayLike, speed_mps: npt.ArrayLike, yaw_rate_radps: npt.ArrayLike) -> NearMissState:
        """Process one scan per robot: (N, B) ranges, (N,) forward speed and (N,) yaw rate.

        The speed and yaw rate are taken as the robot's motion since the previous scan.
        """
        ranges = np.asarray(ranges_m)
        if ranges.shape != (self.num_envs, self.num_beams):
            raise ValueError(f"ranges_m must have shape ({self.num_envs}, {self.num_beams}), got {ranges.shape}")
        if ranges.dtype not in (np.float32, np.float64) or not ranges.flags.c_contiguous:
            ranges = np.ascontiguousarray(ranges, dtype=np.float64)
        v = self._vector(speed_mps, "speed_mps")
        w = self._vector(yaw_rate_radps, "yaw_rate_radps")
        n = self.num_envs
        clearance = np.empty(n)
        nearest = np.empty(n, dtype=np.int64)
        velocity = np.empty((2, n))
        obstacle_closing = np.empty(n)
        closing = np.empty(n)
        track_nearest(
            ranges,
            v,
            w,
            self._has_prev,
            self._prev_x,
            self._prev_y,
            self._cur_x,
            self._cur_y,
            self._cos,
            self._sin,
            self._geometry,
            self._settings,
            self._wraps,
            self._half_width,
            self._prev_half_width,
            clearance,
            nearest,
            velocity[0],
            velocity[1],
            obstacle_closing,
            closing,
        )
        self._prev_x, self._cur_x = self._cur_x, self._prev_x
        self._prev_y, self._cur_y = self._cur_y, self._prev_y
        self._has_prev[:] = True

        cfg = self.cfg
        ttc = time_to_collision_s(clearance, closing)
        msd = minimum_safe_distance_m(v, obstacle_closing, self.robot.max_decel_mps2, cfg)
        penalty = near_miss_penalty(clearance, msd, ttc, cfg)
        seen = nearest >= 0
        in_danger = seen & ((clearance < msd) | (ttc < cfg.ttc_limit_s))
        return NearMissState(
            clearance_m=clearance,
            nearest_beam=nearest,
            closing_speed_mps=closing,
            obstacle_velocity_mps=velocity.T,
            obstacle_closing_speed_mps=obstacle_closing,
            ttc_s=ttc,
            msd_m=msd,
            penalty=penalty,
            in_danger=in_danger,
        )


# ----- event counter (metrics) ------------------------------------------------------------------


class NearMissEvents:
    """Counts near-miss events from ground-truth clearance: once per visit to the near-miss zone.

    A visit starts when the clearance falls below ``event_clearance_m`` and ends only when it rises
    above ``event_clearance_m + event_hysteresis_m``, so a robot hovering at the threshold counts
    once, not on every crossing. A visit is an event when it ends without a collision during it, or
    when the episode is closed (``finish``) while it is still on without one. A visit with a
    collision is a collision, not a near-miss.

    A visit already on when the episode starts (``reset`` with the spawn clearance) is the spawn
    pose, not something the robot did: it is counted in ``spawn_visits``, never as an event; a new
    visit after the robot has left the zone is. Each event is attributed to what was nearest at
    the visit's least clearance (``kinds``: the clearance sensors' kind indices, in the order of
    ``interface.COLLISION_KINDS``), counted in ``counts_by_kind``.
    """

    def __init__(self, num_envs: int, cfg: NearMissConfig, kinds: int = 1) -> None:
        self.num_envs = int(num_envs)
        self.cfg = cfg
        self.counts = np.zeros(self.num_envs, dtype=np.int64)
        self.counts_by_kind = np.zeros((self.num_envs, int(kinds)), dtype=np.int64)
        self.spawn_visits = np.zeros(self.num_envs, dtype=np.int64)
        self.in_zone = np.zeros(self.num_envs, dtype=bool)
        self._collided_in_visit = np.zeros(self.num_envs, dtype=bool)
        self._spawn_visit = np.zeros(self.num_envs, dtype=bool)
        self._visit_min_m = np.full(self.num_envs, np.inf)
        self._visit_kind = np.zeros(self.num_envs, dtype=np.int64)
        self._rows = np.arange(self.num_envs)

    def reset(self, ids: npt.ArrayLike | None = None, clearance_m: npt.ArrayLike | None = None) -> None:
        """Start new episodes for these envs (all when None): zero counts.

        ``clearance_m`` (one per env of ``ids``) is the clearance at the spawn pose: below the
        event threshold, a spawn visit is on, which ends without an event.
        """
        index = slice(None) if ids is None else np.asarray(ids)
        self.counts[index] = 0
        self.counts_by_kind[index] = 0
        self.spawn_visits[index] = 0
        self._collided_in_visit[index] = False
        self._visit_min_m[index] = np.inf
        spawn = False if clearance_m is None else np.asarray(clearance_m, dtype=float) < self.cfg.event_clearance_m
        self.in_zone[index] = spawn
        self._spawn_visit[index] = spawn
        self.spawn_visits[index] = spawn

    def update(
        self, clearance_m: npt.ArrayLike, collided: npt.ArrayLike, nearest_kind: npt.ArrayLike | None = None
    ) -> IntArray:
        """Advance one step; return (N,) events completed this step (0 or 1 each).

        ``nearest_kind`` (N,) is the kind index of what the clearance was measured to (0 when None).
        """
        clearance = np.asarray(clearance_m, dtype=float)
        hit = np.asarray(collided, dtype=bool)
        if clearance.shape != (self.num_envs,) or hit.shape != (self.num_envs,):
            raise ValueError(f"clearance_m and collided must have shape ({self.num_envs},)")
        entering = ~self.in_zone & (clearance < self.cfg.event_clearance_m)
        self._collided_in_visit[entering] = False
        self._visit_min_m[entering] = np.inf
        self.in_zone |= entering
        self._collided_in_visit |= self.in_zone & hit
        deeper = self.in_zone & (clearance < self._visit_min_m)
        self._visit_min_m[deeper] = clearance[deeper]
        if nearest_kind is not None:
            self._visit_kind[deeper] = np.asarray(nearest_kind)[deeper]
        leaving = self.in_zone & (clearance > self.cfg.event_clearance_m + self.cfg.event_hysteresis_m)
        return self._close(leaving)

    def _close(self, ending: BoolArray) -> IntArray:
        """End the visits of ``ending``: count the events among them, clear their visit state."""
        events = ending & ~self._collided_in_visit & ~self._spawn_visit
        self.counts += events
        self.counts_by_kind[self._rows[events], self._visit_kind[events]] += 1
        self.in_zone &= ~ending
        self._collided_in_visit &= ~ending
        self._spawn_visit &= ~ending
        return events.astype(np.int64)

    def finish(self, ids: npt.ArrayLike | None = None) -> IntArray:
        """Close the episodes of these envs (all when None).

        A visit still on without a collision (and not the spawn's) is an event. Returns (N,)
        events completed now (0 outside ``ids``), aligned like update's. Counts stay until
        ``reset``; a second finish adds nothing.
        """
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[slice(None) if ids is None else np.asarray(ids)] = True
        return self._close(mask & self.in_zone)


# ----- offline analysis -------------------------------------------------------------------------


def analyze_log(
    ranges_m: npt.ArrayLike,
    speed_mps: npt.ArrayLike,
    yaw_rate_radps: npt.ArrayLike,
    dt_s: float,
    robot: RobotSpec,
    cfg: NearMissConfig,
) -> dict[str, np.ndarray]:
    """Run the monitor over a recorded log (one robot), e.g. from a real robot's bag.

    Inputs: (T, B) ranges with B the robot's beam count, (T,) forward speed and yaw rate (odometry),
    and the scan period dt_s. Returns per-step (T,) arrays: clearance_m, closing_speed_mps,
    obstacle_closing_speed_mps, ttc_s, msd_m, penalty, and in_danger (bool). A log of the wrong
    shape is the user's input, so it is refused with a UserError.
    """
    ranges = np.asarray(ranges_m, dtype=float)
    speed = np.asarray(speed_mps, dtype=float)
    yaw_rate = np.asarray(yaw_rate_radps, dtype=float)
    if ranges.ndim != 2 or ranges.shape[1] != robot.lidar_beams:
        raise UserError(f"log ranges must have shape (T, {robot.lidar_beams}), got {ranges.shape}")
    steps = ranges.shape[0]
    for name, array in (("speed_mps", speed), ("yaw_rate_radps", yaw_rate)):
        if array.shape != (steps,):
            raise UserError(f"log {name} must have shape ({steps},) to match the ranges, got {array.shape}")
        if not np.all(np.isfinite(array)):
            raise UserError(f"log {name} holds non-finite values")
    monitor = NearMissMonitor(cfg, robot, num_envs=1, dt_s=dt_s)
    keys = ("clearance_m", "closing_speed_mps", "obstacle_closing_speed_mps", "ttc_s", "msd_m", "penalty")
    out: dict[str, np.ndarray] = {key: np.empty(steps) for key in keys}
    out["in_danger"] = np.zeros(steps, dtype=bool)
    for t in range(steps):
        state = monitor.update(ranges[t : t + 1], speed[t : t + 1], yaw_rate[t : t + 1])
        for key in (*keys, "in_danger"):
            out[key][t] = getattr(state, key)[0]
    return out
