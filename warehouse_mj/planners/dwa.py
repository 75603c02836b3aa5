"""The Dynamic Window Approach (Fox, Burgard, Thrun 1997) for N robots at once: the classical baseline.

Each control step, for every environment at once and from the robot's own sensing only (the
newest lidar scan, wheel odometry and the route's lookahead subgoal):

1. **Dynamic window.** The velocities reachable within one control period from the odometry's
   (v, w) under the robot model's limits (linear acceleration/deceleration from RobotSpec, angular
   acceleration of the wheels' limit, alpha = 2 a_max / track_width), intersected with
   [0, v_max] x [-w_max, w_max] and with what the wheels can do (|v| + |w| track / 2 <= v_max,
   the drive's own clip). ``v_samples`` speeds span the window; at each, ``w_samples`` turn rates
   span the part of the window the wheels allow (w = 0 exactly among them where the window holds
   it). Odometry is first clipped to what the robot can have done since its previous command:
   wheel encoders of slipping wheels read velocities the chassis never had.
2. **Trajectories.** Each (v, w) is a constant-velocity arc, simulated in closed form at
   ``sim_step_s`` over ``sim_time_s``.
3. **Clearance.** The scan's returns (no-return beams ignored) are rasterised into a robot-centred
   grid per environment; all grids are tiles of one image with free gaps between them, so one
   ``cv2.distanceTransform`` serves every environment, and ``cv2.remap`` reads the distance at the
   centres of the disks that cover the footprint, for every pose of every trajectory (a C gather
   over about 10^6 points per step at N = 16). Clearance = min over disks of (distance - radius).
4. **Admissibility.** A trajectory is admissible if the robot can stop before it first comes
   within its safety margin of an obstacle (Fox et al.'s v <= sqrt(2 a_dec dist), extended to the
   turn rate, with a reaction time and a deceleration derated for payload), or, with
   ``braking_admissibility=False`` (Nav2 DWB's rule), if it never comes within the margin over
   the whole horizon. The margin grows with the footprint's speed, from ``contact_margin_m`` at
   standstill to ``safety_margin_m`` at top speed, like an industrial scanner's protective field.
5. **Scoring.** Normalised terms, weighted and summed: clearance (the arc's smallest clearance
   above its margin, capped at ``clearance_cap_m``), progress (reduction of the distance to the
   subgoal at the arc's end, as a share of what the horizon can cover), heading (alignment with
   the subgoal at the end), speed, and smoothness (change of turn rate against the previous
   command, against oscillation). An arc that meets its margin ends, for progress and heading, at
   its last pose outside it. The best admissible sample is commanded.
6. **Recovery.** If nothing is admissible: brake as hard as the window allows and turn in place
   toward the subgoal if that rotation is admissible, else stop turning as well.

The defaults of DWAConfig are the best of the documented sweep in docs/dwa_tuning.md (training
layouts only), so that a DWA user could not easily do better.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import cv2
import numpy as np

from warehouse_mj.interface import NavState
from warehouse_mj.observation import PROPRIO_DIM
from warehouse_mj.robot import RobotSpec

# OpenCV's remap handles images and maps of fewer than SHRT_MAX rows and columns.
_CV_MAX_DIM = 32767
# A reading this close to 1 (range / range_max) is "no return or beyond range": not an obstacle.
_NO_RETURN = 1.0 - 1e-6
# Footprint points per remap call: large enough to amortise the call, small enough to stay in cache.
_POINTS_PER_REMAP = 1 << 17


@dataclass(frozen=True)
class DWAConfig:
    """Settings of the DWA; defaults are the tuned best on training layouts (docs/dwa_tuning.md)."""

    sim_time_s: float = 0.55  # horizon of each constant-velocity arc (Nav2 DWB's 1.7 s did worse here)
    sim_step_s: float = 0.1  # time between simulated poses: 0.15 m at top speed, < half the footprint width
    v_samples: int = 20  # linear speeds across the dynamic window
    w_samples: int = 20  # turn rates across the window at each speed
    weight_clearance: float = 1.5  # obstacle cost: smallest clearance along the arc, capped, normalised
    weight_progress: float = 1.0  # reduction of the distance to the subgoal, per what the horizon can cover
    weight_heading: float = 1.5  # alignment with the subgoal at the arc's end, 1 (facing it) to 0
    weight_speed: float = 1.0  # v / v_max: prefer going fast when everything else is equal
    weight_smoothness: float = 0.1  # 1 - |w - previous w| / (2 w_max): against oscillation
    safety_margin_m: float = 0.05  # closest an arc at top speed may bring the footprint to an obstacle
    contact_margin_m: float = 0.03  # ... and at standstill: the margin shrinks with the footprint's speed
    clearance_cap_m: float = 0.3  # clearance beyond this scores the same (at top speed; less when slower)
    braking_admissibility: bool = True  # True: can stop before the margin (Fox); False: never in it (DWB)
    reaction_time_s: float = 0.2  # before braking starts: the command's period (0.1 s) plus sensor and drive delays
    decel_fraction: float = 0.8  # of RobotSpec.max_decel_mps2 counted on when braking (payload, motor spread)
    max_speed_fraction: float = 1.0  # of RobotSpec.max_linear_speed_mps the planner may command (DWB's max_vel_x)
    route_lookahead_m: float = 1.75  # the environment's subgoal lookahead (EnvConfig.lookahead_m)
    turn_gain: float = 2.0  # recovery turn in place: w = gain x subgoal heading (clipped to the window)
    grid_resolution_m: float = 0.05  # cell of the local obstacle grid (returns are rounded to cell centres)
    disks_along: int = 5  # the footprint is covered by disks_along x disks_across disks (footprint_disks)
    disks_across: int = 3

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type == "bool":
                if not isinstance(value, bool):
                    raise ValueError(f"DWAConfig.{f.name} must be a bool, got {value!r}")
                continue
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ValueError(f"DWAConfig.{f.name} must be a finite number, got {value!r}")
            least = 2 if f.name.endswith("_samples") else 1
            if f.type == "int" and (not isinstance(value, int) or value < least):
                raise ValueError(f"DWAConfig.{f.name} must be an integer >= {least}, got {value!r}")
            if value < 0:
                raise ValueError(f"DWAConfig.{f.name} must be >= 0, got {value!r}")
        for name in ("decel_fraction", "max_speed_fraction"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ValueError(f"DWAConfig.{name} must be in (0, 1], got {getattr(self, name)!r}")
        for name in ("sim_time_s", "sim_step_s", "grid_resolution_m", "clearance_cap_m"):
            if getattr(self, name) <= 0:
                raise ValueError(f"DWAConfig.{name} must be positive, got {getattr(self, name)!r}")
        if self.clearance_cap_m <= self.safety_margin_m:
            raise ValueError("DWAConfig.clearance_cap_m must exceed safety_margin_m")
        if self.contact_margin_m > self.safety_margin_m:
            raise ValueError("DWAConfig.contact_margin_m must not exceed safety_margin_m")
        if not 1 <= self.steps <= 80:
            raise ValueError("DWAConfig: sim_time_s / sim_step_s must give 1 to 80 simulated poses")

    @property
    def steps(self) -> int:
        """Number of simulated poses per trajectory (the current pose not counted)."""
        return max(1, round(self.sim_time_s / self.sim_step_s))

    @classmethod
    def worst_case(cls, robot: RobotSpec, control_period_s: float, mass_scale: float = 1.1) -> DWAConfig:
        """The defaults configured as an integrator would for the robot's specified worst case.

        Braking counts on the deceleration the drive still has at the rated payload, the weakest
        motors and ``mass_scale`` (the top of the build's spread; ``RobotSpec.worst_case_decel_mps2``)
        instead of 80% of the unloaded robot's; the reaction time is one control period plus the
        scan's and the drive's latency budgets; and the horizon is long enough to see where a
        stop from top speed ends (reaction plus half the braking time, the admissibility rule's
        stopping point), so that no obstacle past the horizon can be one the robot cannot stop
        for. Everything else keeps the tuned defaults.
        """
        base = cls()
        decel_fraction = robot.worst_case_decel_mps2(mass_scale) / robot.max_decel_mps2
        reaction_s = control_period_s + robot.latency_budget_s
        stop_s = reaction_s + 0.5 * robot.max_linear_speed_mps / (decel_fraction * robot.max_decel_mps2)
        sim_time_s = max(base.sim_time_s, math.ceil(stop_s / base.sim_step_s - 1e-9) * base.sim_step_s)
        return cls(
            decel_fraction=min(decel_fraction, 1.0),
            reaction_time_s=round(reaction_s, 9),
            sim_time_s=round(sim_time_s, 9),
        )


def footprint_disks(half_x_m: float, half_y_m: float, along: int, across: int) -> tuple[np.ndarray, float]:
    """Centres (complex x + iy, robot frame) and radius of ``along`` x ``across`` disks covering the footprint.

    The rectangle is cut into equal cells, each covered by the disk through its corners. The
    footprint's clearance is then at least min over disks of (distance at the centre - radius):
    one distance-transform read per disk, exact for any obstacle shape (a point, a box corner)
    and covering the inside too, so no obstacle can slip between sample points or between poses.
    The price is the disks' bulge beyond the edges, at most radius - half a cell (4 cm for 5 x 3
    on a 0.70 x 0.50 m footprint), which errs toward caution.
    """
    cell_x, cell_y = 2.0 * half_x_m / along, 2.0 * half_y_m / across
    xs = -half_x_m + cell_x * (np.arange(along) + 0.5)
    ys = -half_y_m + cell_y * (np.arange(across) + 0.5)
    centres = (xs[:, None] + 1j * ys[None, :]).ravel()
    return centres, 0.5 * math.hypot(cell_x, cell_y)


def arc_poses(v_mps: np.ndarray, w_radps: np.ndarray, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions (complex x + iy, m) and heading phasors exp(i theta) of constant-(v, w) arcs.

    ``v_mps`` and ``w_radps`` broadcast together (shape A); ``times_s`` is (T,); results are
    (T, *A) complex64, time first so that reductions over time run over contiguous blocks. Closed
    form x + iy = (v / w)(sin wt + 2i sin^2(wt / 2)): no cancellation for small turns, and |w| is
    floored at 1e-6 rad/s (a straight line to a micrometre over the horizon).
    """
    v = np.asarray(v_mps, dtype=np.float32)
    w = np.asarray(w_radps, dtype=np.float32)
    w = np.where(np.abs(w) < 1e-6, np.float32(1e-6), w)
    t = np.asarray(times_s, dtype=np.float32).reshape((-1,) + (1,) * w.ndim)
    half = t * (np.float32(0.5) * w)
    sin_half = np.sin(half)
    cos_half = np.cos(half)
    radius = v / w
    pos = np.empty(half.shape, dtype=np.complex64)
    rot = np.empty(half.shape, dtype=np.complex64)
    sin_full = np.float32(2.0) * sin_half * cos_half
    versine = np.float32(2.0) * sin_half * sin_half  # 1 - cos(theta)
    pos.real = radius * sin_full
    pos.imag = radius * versine
    rot.real = np.float32(1.0) - versine
    rot.imag = sin_full
    return pos, rot


class DWAPolicy:
    """The DWA as a Policy: (N, 2) commands from observations only, vectorized over environments.

    ``act`` has no Python loop over environments or samples: the trajectories of all N x S samples
    are arrays, one distance transform serves every environment, and the only loops are over the
    simulated time points (remap and the first-violation scan take a few at a time) and over the
    row chunks OpenCV's map-size limit imposes (one chunk below a few hundred environments).
    """

    name = "dwa"

    def __init__(
        self, robot: RobotSpec, num_envs: int, control_period_s: float, config: DWAConfig | None = None
    ) -> None:
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if not control_period_s > 0:
            raise ValueError(f"control_period_s must be positive, got {control_period_s!r}")
        self.robot = robot
        self.num_envs = num_envs
        self.control_period_s = float(control_period_s)
        self.config = cfg = config or DWAConfig()
        self.v_max_mps = robot.max_linear_speed_mps
        self.w_max_radps = robot.max_angular_speed_radps
        self.half_track_m = 0.5 * robot.track_width_m
        # the wheels' rim acceleration turns the chassis at most this fast when v stays constant
        self.alpha_radps2 = 2.0 * robot.max_accel_mps2 / robot.track_width_m
        # RobotSpec's deceleration is the unloaded robot's; 10 kg of payload on its 48 kg and a 5%
        # weaker motor brake at about 80% of it, and stopping distances must hold for them too.
        self.brake_decel_mps2 = cfg.decel_fraction * robot.max_decel_mps2
        self.v_limit_mps = cfg.max_speed_fraction * self.v_max_mps
        self.times_s = cfg.sim_step_s * np.arange(1, cfg.steps + 1)
        half_x, half_y = robot.footprint_half_extents_m
        self.half_extents_m = (half_x, half_y)
        self.disk_centres_m, self.disk_radius_m = footprint_disks(half_x, half_y, cfg.disks_along, cfg.disks_across)
        res = cfg.grid_resolution_m
        # The grid must hold every obstacle that could bring any disk of any arc within the
        # clearance cap; distances beyond that are clipped to it (and tiles are spaced by it, so
        # no tile reads another's obstacles below the cap).
        self._read_cap_m = cfg.clearance_cap_m + self.disk_radius_m + 2.0 * res
        self._setup_grid()
        self.prev_command = np.zeros((num_envs, 2))
        self.has_prev = np.zeros(num_envs, dtype=bool)  # False until an environment's first command
        self.last_found = np.ones(num_envs, dtype=bool)  # whether the last command was an admissible sample

    # ----- setup ---------------------------------------------------------------------------
    def _reach_box_m(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of every disk centre of every arc the DWA can sample."""
        v = np.linspace(0.0, self.v_max_mps, 31)[:, None]
        fraction = np.linspace(-1.0, 1.0, 81)[None, :]
        w = fraction * np.minimum(self.w_max_radps, (self.v_max_mps - v) / self.half_track_m)
        times = np.concatenate([[0.0], self.times_s])
        pos, rot = arc_poses(np.broadcast_to(v, w.shape), w, times)
        points = pos[..., None] + rot[..., None] * self.disk_centres_m.astype(np.complex64)
        slack = 0.05 + self.config.grid_resolution_m  # for arcs between the sampled ones
        return (
            float(points.real.min()) - slack,
            float(points.real.max()) + slack,
            float(points.imag.min()) - slack,
            float(points.imag.max()) + slack,
        )

    def _setup_grid(self) -> None:
        """Tile geometry: one robot-centred tile per environment in one image, free gaps between."""
        res = self.config.grid_resolution_m
        x0, x1, y0, y1 = self._reach_box_m()
        pad = self._read_cap_m
        self.grid_x_min_m = x0 - pad
        self.grid_y_min_m = y0 - pad
        self.tile_cols = math.ceil((x1 + pad - self.grid_x_min_m) / res)
        self.tile_rows = math.ceil((y1 + pad - self.grid_y_min_m) / res)
        gap = math.ceil(pad / res) + 1
        n = self.num_envs
        per_row = math.ceil(math.sqrt(n))
        rows_of_tiles = math.ceil(n / per_row)
        height = gap + rows_of_tiles * (self.tile_rows + gap)
        width = gap + per_row * (self.tile_cols + gap)
        if height >= _CV_MAX_DIM or width >= _CV_MAX_DIM:
            raise ValueError(f"{n} environments need a {height} x {width} obstacle image; OpenCV allows < 32767")
        self.image = np.ones((height, width), dtype=np.uint8)
        env = np.arange(n)
        self._tile_row0 = gap + (env // per_row) * (self.tile_rows + gap)
        self._tile_col0 = gap + (env % per_row) * (self.tile_cols + gap)
        # pixel coordinates (col + i row; cell centres at integers, as remap samples) of the robot's origin
        self._origin_px = (
            (self._tile_col0 - self.grid_x_min_m / res - 0.5) + 1j * (self._tile_row0 - self.grid_y_min_m / res - 0.5)
        ).astype(np.complex64)
        self._disks_px = (self.disk_centres_m / res).astype(np.complex64)
        angles = self.robot.beam_angles_rad()
        self._beam_dir = np.exp(1j * angles)
        self._lidar_xy = complex(self.robot.lidar_x_m, 0.0)
        per_step = len(self._disks_px) * n * (self.config.v_samples * self.config.w_samples + 1)
        size = per_step * max(1, min(self.config.steps, _POINTS_PER_REMAP // per_step))
        self._points_buffer = np.empty(size, dtype=np.complex64)
        self._read_buffer = np.empty(size, dtype=np.float32)

    # ----- Policy --------------------------------------------------------------------------
    def reset(self, done: np.ndarray) -> None:
        """Environments whose mask is true start anew: no previous command to be smooth with or check odometry by."""
        done = np.asarray(done, dtype=bool)
        self.prev_command[done] = 0.0
        self.has_prev[done] = False

    def executed(self, commands: np.ndarray) -> None:
        """The robot received ``commands`` (N, 2), not this planner's: its window and smoothness start there.

        For a planner used as a teacher whose student drives (``warehouse_mj_train.distill``).
        """
        self.prev_command[:] = commands

    def act(self, obs: dict[str, np.ndarray], state: NavState | None = None) -> np.ndarray:
        """(N, 2) commands [v (m/s), w (rad/s)] from {"scan": (N, stack, B), "proprio": (N, >= 4)}; ``state`` is unused.

        DWA reads the newest scan and the first ``PROPRIO_DIM`` proprioceptive values (odometry and
        subgoal); a wider observation's further values (the last command) are its own memory here.
        """
        scan = np.asarray(obs["scan"])
        proprio = np.asarray(obs["proprio"], dtype=np.float64)
        n = self.num_envs
        beams = len(self._beam_dir)
        if scan.ndim != 3 or scan.shape[0] != n or scan.shape[2] != beams or proprio.ndim != 2:
            raise ValueError(
                f"expected scan ({n}, stack, {beams}) and proprio ({n}, >= 4), got {scan.shape}, {proprio.shape}"
            )
        if proprio.shape[0] != n or proprio.shape[1] < PROPRIO_DIM:
            raise ValueError(f"expected proprio ({n}, >= {PROPRIO_DIM}), got {proprio.shape}")
        proprio = proprio[:, :PROPRIO_DIM]
        command = self.plan(scan[:, -1], proprio)
        self.prev_command[:] = command
        self.has_prev[:] = True
        return command

    # ----- the planner ---------------------------------------------------------------------
    def plausible_odometry(self, v_mps: np.ndarray, w_radps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Odometry limited to what the robot can have done since the previous command.

        Wheel encoders read the wheels, not the chassis: a slipping or chattering wheel reads
        speeds the chassis never had (with randomization "nominal" about 3% of control steps read
        a yaw rate 1 rad/s or more off the chassis's, some beyond the robot's limits). A window
        built on such a reading would command nonsense, so the reading is clipped to the velocities
        reachable within one control period of the previous command (none before an environment's
        first command: then the reading stands), and to the robot's limits.
        """
        dt = self.control_period_s
        prev_v, prev_w = self.prev_command[:, 0], self.prev_command[:, 1]
        robot = self.robot
        v = np.clip(v_mps, prev_v - robot.max_decel_mps2 * dt, prev_v + robot.max_accel_mps2 * dt)
        w = np.clip(w_radps, prev_w - self.alpha_radps2 * dt, prev_w + self.alpha_radps2 * dt)
        v = np.where(self.has_prev, v, v_mps)
        w = np.where(self.has_prev, w, w_radps)
        return np.clip(v, 0.0, self.v_max_mps), np.clip(w, -self.w_max_radps, self.w_max_radps)

    def window(self, v0_mps: np.ndarray, w0_radps: np.ndarray) -> tuple[np.ndarray, ...]:
        """(v_lo, v_hi, w_lo, w_hi) per environment: reachable in one control period, within limits."""
        dt = self.control_period_s
        robot = self.robot
        v_lo = np.clip(v0_mps - robot.max_decel_mps2 * dt, 0.0, self.v_max_mps)
        # above the speed limit (a push, a lowered limit) the window only brakes toward it
        v_hi = np.maximum(np.clip(v0_mps + robot.max_accel_mps2 * dt, 0.0, self.v_limit_mps), v_lo)
        w_hi = np.clip(w0_radps + self.alpha_radps2 * dt, -self.w_max_radps, self.w_max_radps)
        w_lo = np.minimum(np.clip(w0_radps - self.alpha_radps2 * dt, -self.w_max_radps, self.w_max_radps), w_hi)
        return v_lo, v_hi, w_lo, w_hi

    def samples(self, v0_mps: np.ndarray, w0_radps: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(N, S) sampled v and w and a validity mask (the wheels can do it), S = v_samples x w_samples.

        At each sampled speed the turn rates span the window's part the wheels allow; where that
        part is empty (the window asks for more turn than the wheels have at that speed) the row is
        invalid. Invalid samples still get a feasible (v, w), so their arcs stay inside the grid.
        """
        cfg = self.config
        v_lo, v_hi, w_lo, w_hi = self.window(v0_mps, w0_radps)
        frac_v = np.linspace(0.0, 1.0, cfg.v_samples)
        v = v_lo[:, None] + (v_hi - v_lo)[:, None] * frac_v  # (N, nv)
        rim_w = np.maximum(self.v_max_mps - v, 0.0) / self.half_track_m  # wheel-limited |w| at that speed
        lo = np.maximum(w_lo[:, None], -rim_w)
        hi = np.minimum(w_hi[:, None], rim_w)
        valid = np.broadcast_to((lo <= hi + 1e-9)[:, :, None], (len(v), cfg.v_samples, cfg.w_samples))
        lo, hi = np.minimum(lo, rim_w), np.maximum(hi, -rim_w)
        hi = np.maximum(hi, lo)
        frac_w = np.linspace(0.0, 1.0, cfg.w_samples)
        w = lo[:, :, None] + (hi - lo)[:, :, None] * frac_w  # (N, nv, nw)
        # Straight ahead (and standing still) must be a choice: the sample nearest w = 0 becomes
        # exactly 0 where the window holds it, or the robot could only weave and creep round.
        n = len(v)
        nearest = np.argmin(np.abs(w), axis=2)
        rows, speeds = np.meshgrid(np.arange(n), np.arange(cfg.v_samples), indexing="ij")
        w[rows, speeds, nearest] = np.where((lo <= 0.0) & (hi >= 0.0), 0.0, w[rows, speeds, nearest])
        return (
            np.broadcast_to(v[:, :, None], w.shape).reshape(n, -1),
            w.reshape(n, -1),
            valid.reshape(n, -1),
        )

    def _obstacle_distances_px(self, scan: np.ndarray) -> np.ndarray:
        """Distance (pixels, clipped at the read cap) of every cell of the tiled image to the nearest return.

        Returns inside the footprint are dropped: a real obstacle there would already be a
        collision, so such a reading is the sensor's artefact and would freeze the robot.
        """
        cfg = self.config
        res = cfg.grid_resolution_m
        ranges_m = scan.astype(np.float64) * self.robot.lidar_range_max_m
        points = self._lidar_xy + ranges_m * self._beam_dir  # (N, B) robot frame
        col = np.floor((points.real - self.grid_x_min_m) / res).astype(np.int64)
        row = np.floor((points.imag - self.grid_y_min_m) / res).astype(np.int64)
        half_x, half_y = self.half_extents_m
        keep = (
            (scan < _NO_RETURN)
            & ((np.abs(points.real) > half_x) | (np.abs(points.imag) > half_y))
            & (col >= 0)
            & (col < self.tile_cols)
            & (row >= 0)
            & (row < self.tile_rows)
        )
        image = self.image
        image.fill(1)
        flat = (self._tile_row0[:, None] + row) * image.shape[1] + self._tile_col0[:, None] + col
        image.ravel()[flat[keep]] = 0
        distance = cv2.distanceTransform(image, cv2.DIST_L2, 5)
        np.minimum(distance, np.float32(self._read_cap_m / res), out=distance)
        return distance

    def _clearance_m(self, distance_px: np.ndarray, pos_m: np.ndarray, rot: np.ndarray) -> np.ndarray:
        """Footprint clearance (m) at poses (pos_m, rot) of shape (T, N, S): min over disks of distance - radius.

        Every disk centre of every pose goes through cv2.remap (bilinear between cell centres, so
        that clearance changes smoothly with the pose; outside the image reads 0, a collision), a
        few time steps at a time so that the points (F, t, N, S) stay in cache between being
        computed, read and reduced over the disks. The estimate errs by up to +-res x sqrt(2) in
        the worst case (a return rounded to its cell, the interpolation), typically a centimetre
        or two, and toward caution by the disks' bulge; the safety margin absorbs it.
        """
        res = self.config.grid_resolution_m
        steps, n, s = pos_m.shape
        if s >= _CV_MAX_DIM:
            raise ValueError("too many samples per environment for OpenCV's remap")
        centre = pos_m * np.float32(1.0 / res) + self._origin_px[None, :, None]
        f = len(self._disks_px)
        chunk = max(1, min(steps, _POINTS_PER_REMAP // (f * n * s)))
        disks = self._disks_px.reshape(-1, 1, 1, 1)
        nearest = np.empty(pos_m.shape, dtype=np.float32)
        for k0 in range(0, steps, chunk):  # the loop over time points
            k1 = min(steps, k0 + chunk)
            size = f * (k1 - k0) * n * s
            if size > len(self._points_buffer):
                self._points_buffer = np.empty(size, dtype=np.complex64)
                self._read_buffer = np.empty(size, dtype=np.float32)
            # preallocated: fresh arrays every step would cost page faults, not arithmetic
            points = self._points_buffer[:size].reshape(f, k1 - k0, n, s)
            np.multiply(disks, rot[None, k0:k1], out=points)
            points += centre[None, k0:k1]
            maps = points.view(np.float32).reshape(-1, s, 2)
            read = self._read_buffer[:size].reshape(-1, s)
            for r0 in range(0, len(maps), _CV_MAX_DIM - 1):  # one call unless N is in the thousands
                r1 = min(len(maps), r0 + _CV_MAX_DIM - 1)
                cv2.remap(
                    distance_px,
                    maps[r0:r1],
                    None,
                    cv2.INTER_LINEAR,
                    dst=read[r0:r1],
                    borderMode=cv2.BORDER_CONSTANT,
                    borderValue=0,
                )
            np.min(read.reshape(f, k1 - k0, n, s), axis=0, out=nearest[k0:k1])
        nearest *= np.float32(res)
        nearest -= np.float32(self.disk_radius_m)
        return np.maximum(nearest, np.float32(0.0), out=nearest)  # 0: an obstacle inside the footprint

    def speed_fraction(self, v_mps: np.ndarray, w_radps: np.ndarray) -> np.ndarray:
        """The fastest footprint point's speed, |v| + |w| x circumscribed radius, per top speed (0 to 1).

        A corner swings at that speed when the robot turns in place.
        """
        speed = np.abs(v_mps) + np.abs(w_radps) * self.robot.circumscribed_radius_m
        return np.minimum(speed / self.v_max_mps, 1.0)

    def margin_m(self, v_mps: np.ndarray, w_radps: np.ndarray) -> np.ndarray:
        """Safety margin of each sample: contact_margin_m at standstill, safety_margin_m at top speed.

        Linear in the footprint's speed (``speed_fraction``), like the speed-switched protective
        fields of industrial safety scanners. A fixed margin would forbid the slow manoeuvres that
        need less (turning in place at a dock, squeezing past a package), and would leave a robot
        that a person walked up to with no admissible motion at all.
        """
        cfg = self.config
        return cfg.contact_margin_m + (cfg.safety_margin_m - cfg.contact_margin_m) * self.speed_fraction(v_mps, w_radps)

    def clearance_cap_at_m(self, v_mps: np.ndarray, w_radps: np.ndarray) -> np.ndarray:
        """Clearance beyond which an arc scores full marks: clearance_cap_m at top speed, less when slower.

        Scaled like the margin (speed and separation monitoring): passing a package 5 cm away at a
        walking pace is as good as it gets, at top speed it is not. With a fixed cap, standing
        still in front of an obstacle scores the full clearance term and inching past it almost
        none, so the robot would park in front of every package in a narrow aisle.
        """
        cfg = self.config
        fraction = self.speed_fraction(v_mps, w_radps)
        return cfg.contact_margin_m + (cfg.clearance_cap_m - cfg.contact_margin_m) * fraction

    def trajectory_clearance_m(self, scan: np.ndarray, v_mps: np.ndarray, w_radps: np.ndarray) -> np.ndarray:
        """(T, N, S) estimated footprint clearances (m) along (N, S) constant-(v, w) arcs.

        From the newest normalised scans (N, B), as ``plan`` sees them; for tests and inspection.
        """
        distance_px = self._obstacle_distances_px(np.asarray(scan))
        pos, rot = arc_poses(np.asarray(v_mps, dtype=float), np.asarray(w_radps, dtype=float), self.times_s)
        return self._clearance_m(distance_px, pos, rot)

    def path_clearance_m(self, scan: np.ndarray, pos_m: np.ndarray, rot: np.ndarray) -> np.ndarray:
        """(T, N, S) footprint clearances (m) at any poses: positions and heading phasors (T, N, S), robot frame.

        From the newest normalised scans (N, B), like ``trajectory_clearance_m`` for paths that are
        not constant arcs (a planner's drive-then-brake escapes).
        """
        distance_px = self._obstacle_distances_px(np.asarray(scan))
        return self._clearance_m(distance_px, pos_m.astype(np.complex64), rot.astype(np.complex64))

    def plan(self, scan: np.ndarray, proprio: np.ndarray) -> np.ndarray:
        """(N, 2) commands from the newest normalised scans (N, B) and proprio (N, 4)."""
        cfg = self.config
        n = self.num_envs
        v0, w0 = self.plausible_odometry(proprio[:, 0] * self.v_max_mps, proprio[:, 1] * self.w_max_radps)
        goal_dist_m = np.maximum(proprio[:, 2], 0.0)
        goal_heading = proprio[:, 3]
        v_lo, _, w_lo, w_hi = self.window(v0, w0)
        v, w, valid = self.samples(v0, w0)
        # One extra sample per environment: the recovery, turning in place toward the subgoal (what
        # the wheels allow while still braking from v_lo).
        rim_w = (self.v_max_mps - v_lo) / self.half_track_m
        w_turn = np.clip(np.clip(cfg.turn_gain * goal_heading, w_lo, w_hi), -rim_w, rim_w)
        v = np.concatenate([v, np.zeros((n, 1))], axis=1)
        w = np.concatenate([w, w_turn[:, None]], axis=1)
        s = v.shape[1] - 1

        distance_px = self._obstacle_distances_px(scan)
        pos, rot = arc_poses(v, w, self.times_s)  # (T, N, S + 1)
        clearance = self._clearance_m(distance_px, pos, rot)
        margin = self.margin_m(v, w)

        # Leading poses outside the margin (the first violation's index; T if none): a loop over
        # the few time points, each step over all environments and samples.
        outside = np.ones((n, s + 1), dtype=bool)
        safe_steps = np.zeros((n, s + 1), dtype=np.int64)
        for k in range(cfg.steps):
            outside &= clearance[k] >= margin
            safe_steps += outside
        hit = safe_steps < cfg.steps
        if cfg.braking_admissibility:
            # Braking v and w proportionally keeps the arc and covers half of what constant speed
            # would in the braking time: the robot stops where the arc is at t_r + max(v/a, |w|/alpha)/2,
            # which must come no later than the last pose outside the margin.
            brake_s = np.maximum(v / self.brake_decel_mps2, np.abs(w) / (cfg.decel_fraction * self.alpha_radps2))
            admissible = (
                cfg.reaction_time_s + 0.5 * brake_s <= np.where(hit, safe_steps * cfg.sim_step_s, np.inf) + 1e-9
            )
        else:
            admissible = ~hit
        admissible[:, :s] &= valid
        recovery_ok = ~hit[:, s]  # the turn in place keeps out of its margin over the whole horizon

        # Progress and heading at the last pose outside the margin (the arc "ends" there).
        last = safe_steps - 1
        rows = np.arange(n)[:, None]
        cols = np.arange(s + 1)[None, :]
        idx = np.maximum(last, 0)
        end_pos = np.where(last >= 0, pos[idx, rows, cols], 0.0)
        end_rot = np.where(last >= 0, rot[idx, rows, cols], 1.0)
        target_dist = self._target_distance_m(goal_dist_m)
        target = (target_dist * np.exp(1j * goal_heading))[:, None]
        to_target = target - end_pos
        # progress as a share of what one horizon can cover: all the way to a near goal counts as
        # much as a full-speed arc toward a far one
        reach_m = np.minimum(target_dist, self.v_max_mps * cfg.sim_time_s)
        progress = (target_dist[:, None] - np.abs(to_target)) / np.maximum(reach_m, 0.05)[:, None]
        heading = 1.0 - np.abs(np.angle(to_target * np.conj(end_rot))) / np.pi
        lowest = clearance.min(axis=0)
        span = np.maximum(self.clearance_cap_at_m(v, w) - margin, 1e-6)
        clear_score = np.clip((lowest - margin) / span, 0.0, 1.0)
        speed = v / self.v_max_mps
        smooth = 1.0 - np.abs(w - self.prev_command[:, 1:2]) / (2.0 * self.w_max_radps)
        score = (
            cfg.weight_clearance * clear_score
            + cfg.weight_progress * progress
            + cfg.weight_heading * heading
            + cfg.weight_speed * speed
            + cfg.weight_smoothness * smooth
        )
        score = np.where(admissible, score, -np.inf)[:, :s]
        best = np.argmax(score, axis=1)
        env = np.arange(n)
        found = np.isfinite(score[env, best])

        command = np.empty((n, 2))
        command[:, 0] = np.where(found, v[env, best], v_lo)
        fallback_w = np.where(recovery_ok, w_turn, np.clip(np.clip(0.0, w_lo, w_hi), -rim_w, rim_w))
        command[:, 1] = np.where(found, w[env, best], fallback_w)
        self.last_found = found
        return command

    def _target_distance_m(self, goal_dist_m: np.ndarray) -> np.ndarray:
        """How far along the subgoal's bearing progress is measured.

        A subgoal at the full lookahead means the route goes on beyond it: a fast arc passes it
        within the horizon, and scoring the distance to the point itself would reward slowing down
        to stop on it. There the target moves out along the same bearing to the horizon's reach
        (blended in over the last 0.5 m below the lookahead, so that it does not jump); a nearer
        subgoal (a bend, or the goal itself) is taken as it is.
        """
        reach_m = self.v_max_mps * self.config.sim_time_s + 0.5
        blend = np.clip((goal_dist_m - (self.config.route_lookahead_m - 0.5)) / 0.5, 0.0, 1.0)
        return goal_dist_m + blend * np.maximum(reach_m - goal_dist_m, 0.0)
