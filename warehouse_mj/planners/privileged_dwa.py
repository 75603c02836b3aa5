"""A planner that reads the simulator's ground truth: DWA, checked against people and AGVs predicted ahead.

Not a robot's planner: it reads the ``privileged`` observation group (``warehouse_mj.privileged``:
the nearest people and AGVs with their true velocities), which no sensor gives. It is the
upper bound the method issue measures learned policies against (marked as reading ground truth
in every table), and the teacher a lidar student can imitate.

Each control step, for every environment at once:

1. DWA (``warehouse_mj.planners.dwa``, the baseline's own settings) proposes its command from the
   lidar, as it would alone.
2. Alternatives: the same arc slower (``slow_fractions``), the command turned harder either way
   (``turn_offsets_radps``, at full and half speed), braking while turning as DWA wanted, braking
   straight, and escapes for a robot standing where a person or AGV will walk or drive into it
   (it cannot reverse): forward at fixed speeds and turn rates (``escape_speeds_mps`` x
   ``escape_turns_radps``), then turn-arounds (turn in place through ``turnaround_angles_rad``,
   drive away straight). Escapes are a short move, driven for ``escape_drive_s`` and then braked
   straight, and are judged along that path, not as a command held over the horizon. The
   proposal is first, then in that order.
3. Each is rolled out for ``horizon_s`` with the robot's speed ramping to the command at its
   acceleration and deceleration limits (RobotSpec, from the MJCF), while every person of the
   privileged group moves on at its current velocity and every AGV along its track (the group's
   positions ``AGV_AHEAD_S`` ahead, joined by straight lines: round its corners, which a constant
   velocity would cut straight across; ``agv_along_track=False`` for constant velocity). A
   candidate is in conflict at the first time its footprint circle comes within ``margin_m`` of
   an obstacle's circle (radii: the robot's half diagonal, a person's ``PeopleConfig.radius_m``,
   an AGV's half diagonal from ``AGVConfig``). Alternatives must also keep out of DWA's own margin
   of the lidar's obstacles over DWA's horizon (``DWAPolicy.trajectory_clearance_m``), so that
   dodging an AGV does not scrape a rack.
4. The first candidate without a conflict is commanded; if every one conflicts, the one whose
   conflict comes latest (ties: the larger least gap over the horizon, then the earlier candidate).

Measured on the training layouts (400 independent episodes, high density, ``tools/tune_eval.py``):
judging escapes as short moves and adding turn-arounds took collisions from 14.25% to 11.75%
(success 79.25% to 80.0%, timeouts 6.5% to 8.25%; DWA 71.75 / 25.5 / 2.75). On 200 episodes, a
widening circle for a walker's diffusing heading, a check that every moving candidate leaves a
safe stop, and trusting attentive people who noticed the robot did not help, and are not here.

Where the people and AGVs come from is one method, ``predicted_obstacles``: ``tracked_dwa``
(``warehouse_mj.planners.tracked_dwa``) overrides it with the lidar tracker's estimates and keeps
everything else.

This is the planner the method issue's probe described (DWA's command checked against people and
AGVs predicted 3.5 s ahead, with slower and turning alternatives); its settings are defaults, not
tuned on the evaluation set.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, NamedTuple

import numpy as np

from warehouse_mj.errors import UserError
from warehouse_mj.interface import NavState
from warehouse_mj.obstacles import AGVConfig, PeopleConfig
from warehouse_mj.planners.dwa import DWAConfig, DWAPolicy
from warehouse_mj.privileged import AGV_AHEAD_S, AGV_SLOTS, PEOPLE_SLOTS, PRIVILEGED_FIELDS, PRIVILEGED_GROUP
from warehouse_mj.robot import RobotSpec
from warehouse_mj.validation import refuse_unknown_keys

_FIELD = {name: k for k, name in enumerate(PRIVILEGED_FIELDS)}
# the draws that set the drive's deceleration and the reaction (drive_from_draws)
_DRIVE_DRAWS = ("motor_strength_scale", "mass_scale", "payload_kg", "lidar_latency_ms", "actuation_latency_ms")


@dataclass(frozen=True)
class PrivilegedDWAConfig:
    """Settings of the ground-truth check around DWA (see the module docstring)."""

    horizon_s: float = 3.5  # how far ahead people and AGVs are predicted at their current velocity
    step_s: float = 0.1  # time between predicted poses
    margin_m: float = 0.15  # gap kept between the footprint's circle and an obstacle's
    slow_fractions: tuple[float, ...] = (0.66, 0.33)  # the proposal's arc at these shares of its speed
    turn_offsets_radps: tuple[float, ...] = (0.8, -0.8)  # harder turns, at full and half the proposal's speed
    escape_speeds_mps: tuple[float, ...] = (0.5, 1.0)  # escapes, tried after braking: these speeds ...
    escape_turns_radps: tuple[float, ...] = (0.0, 1.0, -1.0)  # ... at these turn rates
    agv_along_track: bool = True  # AGVs predicted along their tracks (else at constant velocity)
    # Escapes are judged as what they are, a short move out of the way: driven this long, then
    # braked straight, and checked against people, AGVs and the lidar's obstacles along that path
    # (0: as constant commands over the whole horizon, which forbids every escape toward a rack
    # farther than the horizon's travel).
    escape_drive_s: float = 1.0
    # Turn-around escapes (with escape_drive_s > 0): turn in place through each angle (rad,
    # positive to the left), then drive away straight (see turnaround_schedules); () for none.
    turnaround_angles_rad: tuple[float, ...] = (0.5 * math.pi, -0.5 * math.pi, math.pi)
    # Read the episode's drive from the privileged group's draws (motor strength, mass, payload,
    # latencies): the robot's paths ramp at the deceleration and acceleration that drive really
    # has, and every candidate's speed is capped so that stopping from it (a control period and
    # both latencies of reaction, then that deceleration) takes no longer a way than DWA's own
    # settings count on from top speed. A teacher for a robot whose drive varies (issue 23);
    # False: the nominal drive, as measured before.
    drive_from_draws: bool = False

    def __post_init__(self) -> None:
        if not (self.horizon_s > 0 and self.step_s > 0 and self.margin_m >= 0):
            raise ValueError("PrivilegedDWAConfig: horizon_s and step_s must be positive, margin_m >= 0")
        if self.escape_drive_s < 0:
            raise ValueError("PrivilegedDWAConfig.escape_drive_s must be >= 0")
        if not all(0.0 < f < 1.0 for f in self.slow_fractions):
            raise ValueError("PrivilegedDWAConfig.slow_fractions must lie in (0, 1)")


def planner_config(values: Any, source: str, planner: str = "privileged_dwa") -> PrivilegedDWAConfig:
    """A config from a mapping of some of its fields (YAML lists become tuples); one-line UserError.

    ``planner`` names the policy the settings are for in the errors (``tracked_dwa`` reads the
    same config).
    """
    if not isinstance(values, Mapping):
        raise UserError(f"{source}: {planner} settings must be a mapping, got {type(values).__name__}")
    refuse_unknown_keys(values, (f.name for f in fields(PrivilegedDWAConfig)), planner, source)
    converted = {key: tuple(value) if isinstance(value, list) else value for key, value in values.items()}
    try:
        return PrivilegedDWAConfig(**converted)
    except (TypeError, ValueError) as exc:
        raise UserError(f"{source}: {exc}") from None


def _slot_columns(prefix: str, slots: int, wanted: tuple[str, ...]) -> np.ndarray:
    """(slots, len(wanted)) column indices of the privileged vector."""
    return np.array([[_FIELD[f"{prefix}{k}_{name}"] for name in wanted] for k in range(slots)])


_PEOPLE = _slot_columns("person", PEOPLE_SLOTS, ("x_m", "y_m", "vx_mps", "vy_mps", "present"))
_AGVS = _slot_columns("agv", AGV_SLOTS, ("x_m", "y_m", "vx_mps", "vy_mps", "present"))
_AGVS_AHEAD = _slot_columns(
    "agv", AGV_SLOTS, tuple(f"ahead{t:g}s_{axis}_m" for t in AGV_AHEAD_S for axis in ("x", "y"))
)  # (slots, 2 * len(AGV_AHEAD_S)): x, y at each prediction time


class Obstacles(NamedTuple):
    """What the planner checks its candidates against: J obstacles of N environments over the horizon."""

    future: np.ndarray  # (T, N, J) complex positions (m, robot frame) at the planner's times_s
    present: np.ndarray  # (N, J) bool: which slots hold an obstacle
    reach_m: np.ndarray  # (J,) or (N, J): centre distance below which the robot's circle conflicts


class PrivilegedDWAPolicy:
    """DWA whose commands are checked against the ground truth's people and AGVs (reads ``privileged``)."""

    name = "privileged_dwa"
    reads_privileged = True

    def __init__(
        self,
        robot: RobotSpec,
        num_envs: int,
        control_period_s: float,
        config: PrivilegedDWAConfig | None = None,
        dwa_config: DWAConfig | None = None,
        people: PeopleConfig | None = None,
        agvs: AGVConfig | None = None,
    ) -> None:
        self.robot = robot
        self.num_envs = num_envs
        self.config = cfg = config or PrivilegedDWAConfig()
        self.dwa = DWAPolicy(robot, num_envs, control_period_s, dwa_config)
        half_x, half_y = robot.footprint_half_extents_m
        self.robot_radius_m = math.hypot(half_x, half_y)
        people, agvs = people or PeopleConfig(), agvs or AGVConfig()
        radii = [people.radius_m] * PEOPLE_SLOTS + [0.5 * math.hypot(agvs.length_m, agvs.width_m)] * AGV_SLOTS
        self.reach_m = self.robot_radius_m + np.array(radii) + cfg.margin_m  # (J,) centre distance of a conflict
        self.times_s = cfg.step_s * np.arange(1, max(1, round(cfg.horizon_s / cfg.step_s)) + 1)
        self.escape_steps = round(cfg.escape_drive_s / cfg.step_s)
        # the AGVs' way between their predicted positions (0 s, then AGV_AHEAD_S): segment and
        # fraction of each prediction time; past the last one the last segment runs on
        knots_s = np.array([0.0, *AGV_AHEAD_S])
        self._segment = np.clip(np.searchsorted(knots_s, self.times_s) - 1, 0, len(knots_s) - 2)
        self._fraction = (self.times_s - knots_s[self._segment]) / np.diff(knots_s)[self._segment]
        self.last_conflict = np.zeros(num_envs, dtype=bool)  # whether DWA's own proposal was in conflict
        # candidates: proposal, slower arcs, harder turns at two speeds, brake turning, brake straight, escapes
        self.brake_index = 1 + len(cfg.slow_fractions) + 2 * len(cfg.turn_offsets_radps) + 1
        self._turnaround_v, self._turnaround_w = self._turnaround_commands()  # (T, E), fixed by the config
        self.control_period_s = float(control_period_s)
        # the episode's drive (drive_from_draws): (N, 1) speed cap, deceleration and acceleration per step
        self._speed_cap_mps: np.ndarray | None = None
        self._decel_mps2: np.ndarray | float = robot.max_decel_mps2
        self._accel_mps2: np.ndarray | float = robot.max_accel_mps2

    def reset(self, done: np.ndarray) -> None:
        """Environments whose mask is true start anew (DWA's memory of its last command)."""
        self.dwa.reset(done)

    def executed(self, commands: np.ndarray) -> None:
        """The robot received ``commands`` (N, 2), not this planner's (a teacher whose student drives)."""
        self.dwa.executed(commands)

    # ----- the planner ---------------------------------------------------------------------
    def candidates(self, proposal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, C) v and w: the proposal first, then the slower, harder-turning and braking alternatives."""
        cfg = self.config
        v_max, w_max = self.robot.max_linear_speed_mps, self.robot.max_angular_speed_radps
        v0, w0 = proposal[:, :1], proposal[:, 1:]
        v = [v0] + [f * v0 for f in cfg.slow_fractions]
        w = [w0] + [f * w0 for f in cfg.slow_fractions]
        for fraction in (1.0, 0.5):
            for offset in cfg.turn_offsets_radps:
                v.append(fraction * v0)
                w.append(np.clip(w0 + offset, -w_max, w_max))
        v += [np.zeros_like(v0), np.zeros_like(v0)]
        w += [w0, np.zeros_like(w0)]
        for speed in cfg.escape_speeds_mps:
            for turn in cfg.escape_turns_radps:
                v.append(np.full_like(v0, speed))
                w.append(np.full_like(w0, turn))
        v_all, w_all = np.concatenate(v, axis=1), np.concatenate(w, axis=1)
        # what the wheels allow: |v| + |w| track / 2 <= v_max (the drive's own clip)
        w_all = np.clip(w_all, -w_max, w_max)
        v_all = np.minimum(v_all, np.maximum(v_max - np.abs(w_all) * 0.5 * self.robot.track_width_m, 0.0))
        if self._speed_cap_mps is not None:
            v_all = np.minimum(v_all, self._speed_cap_mps)
        return v_all, w_all

    def read_drive(self, privileged: np.ndarray) -> None:
        """Set the drive of every environment from its draws (``drive_from_draws``; see the config).

        The stop DWA counts on from top speed: its reaction time at top speed, then its braking
        deceleration. The cap v solves reaction_s v + v^2 / (2 decel) = that distance, with this
        episode's reaction (a control period plus the lidar's and the drive's latency) and
        deceleration (``RobotSpec.drive_decel_mps2`` of its motor strength, mass and payload).
        """
        robot, dwa = self.robot, self.dwa
        draw = {name: privileged[:, _FIELD[f"draw_{name}"]].astype(np.float64) for name in _DRIVE_DRAWS}
        decel = robot.drive_decel_mps2(draw["motor_strength_scale"], draw["mass_scale"], draw["payload_kg"])
        scale = decel / robot.max_decel_mps2  # the torque limit scales acceleration alike
        reaction_s = self.control_period_s + 1e-3 * (draw["lidar_latency_ms"] + draw["actuation_latency_ms"])
        v_top = dwa.v_max_mps
        budget_m = dwa.config.reaction_time_s * v_top + v_top**2 / (2.0 * dwa.brake_decel_mps2)
        # reaction_s v + v^2 / (2 decel) = budget_m, the positive root
        cap = decel * (np.sqrt(reaction_s**2 + 2.0 * budget_m / decel) - reaction_s)
        self._speed_cap_mps = np.minimum(cap, v_top)[:, None]
        self._decel_mps2 = decel[:, None]
        self._accel_mps2 = robot.max_accel_mps2 * scale[:, None]

    def robot_paths(
        self,
        v0_mps: np.ndarray,
        v_mps: np.ndarray,
        w_radps: np.ndarray,
        brake_after_steps: int | None = None,
        headings: list[np.ndarray] | None = None,
    ) -> np.ndarray:
        """(T, N, C) complex robot positions in the robot frame: speed ramping from ``v0`` to each command.

        With ``brake_after_steps`` the command holds for that many steps, then the robot brakes
        straight to a stop (an escape's path). ``v_mps`` and ``w_radps`` may also be (T, N, C) schedules: the
        command of each step. A list passed as ``headings`` receives the heading (rad) of each step.
        """
        steps = len(self.times_s)
        v_target = np.broadcast_to(v_mps, (steps, *np.shape(v_mps)[-2:]))  # read-only views
        w_target = np.broadcast_to(w_radps, (steps, *np.shape(w_radps)[-2:]))
        if brake_after_steps is not None:  # only then a copy, to write the stop into
            v_target, w_target = v_target.copy(), w_target.copy()
            v_target[brake_after_steps:] = 0.0
            w_target[brake_after_steps:] = 0.0
        dt = self.config.step_s
        accel, decel = self._accel_mps2 * dt, self._decel_mps2 * dt  # (N, 1) per episode with drive_from_draws
        speed = np.broadcast_to(v0_mps[:, None], v_target.shape[1:]).astype(float)
        heading = np.zeros(v_target.shape[1:])
        position = np.zeros(v_target.shape[1:], dtype=complex)
        out = np.empty(v_target.shape, dtype=complex)
        for k in range(steps):
            speed = speed + np.clip(v_target[k] - speed, -decel, accel)
            position = position + speed * dt * np.exp(1j * (heading + 0.5 * dt * w_target[k]))
            heading = heading + dt * w_target[k]
            out[k] = position
            if headings is not None:
                headings.append(heading)
        return out

    def turnaround_schedules(self, num_envs: int) -> tuple[np.ndarray, np.ndarray]:
        """(T, N, E) v and w of the turn-around escapes: turn in place, drive straight, brake.

        One per ``turnaround_angles_rad``: a turn at the top turn rate through that angle (the
        wheels allow it standing), then ``escape_speeds_mps``'s fastest for ``escape_drive_s``, then a
        stop. A robot that cannot reverse leaves a walker's path or an AGV's lane this way; the
        forward escapes' arcs cannot, when the threat comes from ahead. Its lidar clearance is
        checked along the whole path, against the margin of the command it starts with (turning
        in place), not the larger one of the drive that follows.
        """
        shape = (len(self.times_s), num_envs, len(self.config.turnaround_angles_rad))
        return (
            np.broadcast_to(self._turnaround_v[:, None], shape),
            np.broadcast_to(self._turnaround_w[:, None], shape),
        )  # read-only views of the schedules built once in __init__

    def _turnaround_commands(self) -> tuple[np.ndarray, np.ndarray]:
        """(T, E) v and w of each turn-around escape (see turnaround_schedules)."""
        cfg = self.config
        steps, w_max = len(self.times_s), self.robot.max_angular_speed_radps
        speed = max(cfg.escape_speeds_mps, default=0.0)
        v = np.zeros((steps, len(cfg.turnaround_angles_rad)))
        w = np.zeros_like(v)
        for e, angle in enumerate(cfg.turnaround_angles_rad):
            turn_steps = max(1, round(abs(angle) / w_max / cfg.step_s))
            w[:turn_steps, e] = math.copysign(w_max, angle)
            v[turn_steps : turn_steps + self.escape_steps, e] = speed
        # the drive's own clip does not bind: turning and driving never overlap
        return v, w

    def predicted_obstacles(self, obs: dict[str, np.ndarray]) -> Obstacles:
        """People and AGVs over the horizon, from the privileged group (the one thing a subclass changes)."""
        if PRIVILEGED_GROUP not in obs:
            raise ValueError("privileged_dwa reads the 'privileged' observation group: build the env with privileged")
        privileged = np.asarray(obs[PRIVILEGED_GROUP], dtype=np.float64)
        obstacles = np.concatenate([privileged[:, _PEOPLE], privileged[:, _AGVS]], axis=1)  # (N, J, 5)
        start = obstacles[..., 0] + 1j * obstacles[..., 1]
        velocity = obstacles[..., 2] + 1j * obstacles[..., 3]
        present = obstacles[..., 4] > 0.5
        future = start[None] + velocity[None] * self.times_s[:, None, None]  # (T, N, J)
        if self.config.agv_along_track:
            ahead = privileged[:, _AGVS_AHEAD]  # (N, A, 2 * len(AGV_AHEAD_S))
            knots = np.concatenate([start[:, PEOPLE_SLOTS:, None], ahead[..., 0::2] + 1j * ahead[..., 1::2]], axis=2)
            along = knots[..., self._segment] * (1.0 - self._fraction) + knots[..., self._segment + 1] * self._fraction
            future[:, :, PEOPLE_SLOTS:] = np.moveaxis(along, 2, 0)
        return Obstacles(future, present, self.reach_m)

    def conflicts(self, obstacles: Obstacles, paths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, C) time of the first conflict (inf: none) and the least gap (m) over the horizon."""
        distance = np.abs(paths[..., None] - obstacles.future[:, :, None, :])  # (T, N, C, J)
        reach = obstacles.reach_m if np.ndim(obstacles.reach_m) == 1 else obstacles.reach_m[None, :, None, :]
        gap = np.where(obstacles.present[None, :, None, :], distance - reach, np.inf).min(axis=3)  # (T, N, C)
        hit = gap < 0.0
        first = np.where(hit.any(axis=0), self.times_s[np.argmax(hit, axis=0)], np.inf)
        return first, gap.min(axis=0)

    def judge_path(
        self,
        obstacles: Obstacles,
        scan: np.ndarray,
        v0_mps: np.ndarray,
        v_mps: np.ndarray,
        w_radps: np.ndarray,
        brake_after_steps: int | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(N, C) first conflict time, least gap (m) and least lidar clearance (m) of commands or schedules."""
        headings: list[np.ndarray] = []
        path = self.robot_paths(v0_mps, v_mps, w_radps, brake_after_steps, headings)
        first, least_gap = self.conflicts(obstacles, path)
        clearance = self.dwa.path_clearance_m(scan, path, np.exp(1j * np.array(headings))).min(axis=0)
        return first, least_gap, clearance

    def act(self, obs: dict[str, np.ndarray], state: NavState | None = None) -> np.ndarray:
        """(N, 2) commands from the lidar, odometry, subgoal and the predicted people and AGVs."""
        obstacles = self.predicted_obstacles(obs)
        if self.config.drive_from_draws:
            self.read_drive(np.asarray(obs[PRIVILEGED_GROUP]))
        proprio = np.asarray(obs["proprio"], dtype=np.float64)
        # the odometry as DWA reads it, against the previous command (before DWA's act replaces it)
        v0, _ = self.dwa.plausible_odometry(proprio[:, 0] * self.dwa.v_max_mps, proprio[:, 1] * self.dwa.w_max_radps)
        proposal = self.dwa.act(obs, state)
        v, w = self.candidates(proposal)
        first, least_gap = self.conflicts(obstacles, self.robot_paths(v0, v, w))
        # alternatives keep out of DWA's own margin of the lidar's obstacles (the proposal passed DWA itself)
        scan = np.asarray(obs["scan"])[:, -1]
        clearance = self.dwa.trajectory_clearance_m(scan, v, w).min(axis=0)
        if self.escape_steps > 0:  # escapes: a short drive, then a stop
            escapes = slice(self.brake_index + 1, v.shape[1])
            first[:, escapes], least_gap[:, escapes], clearance[:, escapes] = self.judge_path(
                obstacles, scan, v0, v[:, escapes], w[:, escapes], self.escape_steps
            )
            if self.config.turnaround_angles_rad:
                v_turn, w_turn = self.turnaround_schedules(len(v))
                judged = self.judge_path(obstacles, scan, v0, v_turn, w_turn)
                v, w = np.concatenate([v, v_turn[0]], axis=1), np.concatenate([w, w_turn[0]], axis=1)
                first, least_gap, clearance = (
                    np.concatenate(pair, axis=1) for pair in zip((first, least_gap, clearance), judged, strict=True)
                )
        static_ok = clearance >= self.dwa.margin_m(v, w)
        static_ok[:, 0] = True
        static_ok[:, self.brake_index] = True  # braking straight is always allowed
        n = self.num_envs
        safe = np.isinf(first) & static_ok
        order = np.argmax(safe, axis=1)  # the first safe candidate
        latest = np.where(static_ok, np.where(np.isinf(first), 1e9, first) * 1e3 + np.clip(least_gap, -10, 10), -np.inf)
        fallback = np.argmax(latest, axis=1)
        pick = np.where(safe.any(axis=1), order, fallback)
        rows = np.arange(n)
        command = np.column_stack([v[rows, pick], w[rows, pick]])
        self.last_conflict = ~safe[:, 0]
        # DWA's next window and smoothness start from what was commanded, not from what it proposed
        self.dwa.prev_command[:] = command
        return command


__all__ = ["PrivilegedDWAConfig", "PrivilegedDWAPolicy", "planner_config"]
