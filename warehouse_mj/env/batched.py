"""The batched navigation environment: N warehouse robots stepped together, numpy in and out.

Per control step (10 Hz by default) the loop is: actions -> wheel commands; each layout's
``PhysicsWorld`` (``env/world.py``) advances its obstacles one control period and runs all the
physics substeps in one ``mujoco.batch.Batch.rollout`` call on MuJoCo's C thread pool; then
sensors are read as arrays, and the near-miss module, route follower, rewards and terminations
run vectorized over all N environments, and the environments that finished reset themselves
(auto-reset). This module is the batch: observation, termination, statistics, summaries and
auto-reset numbering; the physics is the worlds'. Consumers use it through the ``NavBatch``
interface (``interface.py``); for several cores, ``env.parallel`` runs blocks of
environments in worker processes behind the same interface.

Fidelity is fixed: real wheel contacts, the model's 10 ms timestep, a full 360-beam scan every
control step (MuJoCo rangefinders with their own period, phase and delay: latency in physics).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import mujoco
import numpy as np

from warehouse_mj.env.config import EnvConfig
from warehouse_mj.env.plans import EpisodePlan, episode_generators
from warehouse_mj.env.rewards import RewardContext, compute_rewards
from warehouse_mj.env.world import PhysicsWorld, load_layouts, route_mujoco_warnings
from warehouse_mj.errors import UserError
from warehouse_mj.geometry import wrap_angle, yaw_of
from warehouse_mj.interface import (
    COLLISION_KINDS,
    ActionSpace,
    NavState,
    Observation,
    ObstacleTruth,
    PeopleAwareness,
    StepResult,
)
from warehouse_mj.nearmiss import NearMissConfig, NearMissEvents, NearMissMonitor, NearMissState
from warehouse_mj.observation import DriveHistory, ScanHistory, normalize_scan, write_proprio
from warehouse_mj.obstacles import obstacle_counts
from warehouse_mj.planners import RouteFollower
from warehouse_mj.privileged import DRAW_TERMS, PRIVILEGED_DIM, PRIVILEGED_GROUP
from warehouse_mj.randomization import RandomizationPreset, corrupt_scan
from warehouse_mj.rng import BatchRNG
from warehouse_mj.robot import DiffDrive, load_robot_spec


@dataclass
class EpisodeStats:
    """Per-environment accumulators of the running episode (arrays of length N).

    ``min_person_clearance_m`` stays inf in an environment without people (its summary says None).
    """

    time_s: np.ndarray
    path_length_m: np.ndarray
    min_clearance_m: np.ndarray
    min_person_clearance_m: np.ndarray
    abs_yaw_accel_sum: np.ndarray
    steps: np.ndarray
    prev_yaw_rate: np.ndarray

    @classmethod
    def zeros(cls, n: int) -> EpisodeStats:
        """Accumulators for n environments."""
        return cls(**{f.name: np.zeros(n) for f in fields(cls)})

    def reset(self, ids: np.ndarray) -> None:
        """Start new episodes in environments ``ids``."""
        for name in ("time_s", "path_length_m", "abs_yaw_accel_sum", "steps", "prev_yaw_rate"):
            getattr(self, name)[ids] = 0.0
        self.min_clearance_m[ids] = np.inf
        self.min_person_clearance_m[ids] = np.inf


class WarehouseNavBatch(ActionSpace):
    """N navigation environments stepped together with auto-reset; numpy arrays in and out.

    Observations: a dict with ``scan`` (N, 3, B) float32, the last three lidar scans oldest first,
    ranges / range_max in [0, 1] (no return reads 1), and ``proprio`` (N, 4) float32: odometry
    speed / top speed, yaw rate / top yaw rate, distance (m) and heading (rad) to the route's
    lookahead subgoal. Actions: (N, 2) target linear velocity in [0, 1.5] m/s and angular velocity
    in [-2, 2] rad/s (the robot model's limits), converted to wheel speeds.

    ``step`` returns (obs, reward, terminated, truncated, info); with ``auto_reset`` (the default)
    an environment whose episode ended is reset before ``step`` returns, its last observation in
    info["final_obs"]; without it, the caller resets it (``reset_envs``) before stepping it again.
    Auto-reset numbers the new episodes ``first_auto_episode``, ``first_auto_episode`` + 1, ...
    (default N, N+1, ...) in the order of the environments that finished.

    A batch may be one block of a larger one (``env_offset``, ``batch_envs``: a worker of
    ``ParallelNavBatch`` holds environments ``env_offset`` .. ``env_offset + num_envs - 1`` of
    ``batch_envs``): the layouts are then spread over the whole batch, so that each environment
    drives the layout it would drive in one process and episode k is the same episode wherever it
    runs.
    """

    def __init__(
        self,
        config: EnvConfig | None = None,
        num_envs: int = 1,
        auto_reset: bool = True,
        first_auto_episode: int | None = None,
        env_offset: int = 0,
        batch_envs: int | None = None,
    ) -> None:
        config = config or EnvConfig()
        config.validate()
        if not isinstance(num_envs, int) or num_envs < 1:
            raise UserError(f"num_envs must be a positive integer, got {num_envs!r}")
        batch_envs = num_envs if batch_envs is None else batch_envs
        if not 0 <= env_offset <= batch_envs - num_envs:
            last = env_offset + num_envs - 1
            raise ValueError(f"environments {env_offset}..{last} are not in a batch of {batch_envs}")
        route_mujoco_warnings()
        self.config = config
        self.num_envs = num_envs
        self.auto_reset = auto_reset
        self.robot = load_robot_spec()
        self.drive = DiffDrive(self.robot)
        self.control_period_s = 1.0 / config.control_hz
        self.randomization = RandomizationPreset.load(config.randomization)
        self.near_miss_config = NearMissConfig.load(config.near_miss)
        layouts = load_layouts(config, self.robot)
        self.layouts = layouts
        # Contiguous blocks of environments per layout (of the whole batch, see the class
        # docstring), so that each world's rows are a slice.
        world_of_env = (env_offset + np.arange(num_envs)) * len(layouts) // batch_envs
        self.worlds: list[PhysicsWorld] = []
        for w, layout in enumerate(layouts):
            ids = np.flatnonzero(world_of_env == w)
            if len(ids) == 0:
                continue
            counts = obstacle_counts(layout, config.density, config.people, config.agvs, config.debris)
            self.worlds.append(
                PhysicsWorld(layout, self.robot, ids, config, counts, self.randomization, self.control_period_s)
            )
        self.world_of_env = np.empty(num_envs, dtype=np.int64)
        self.local_of_env = np.empty(num_envs, dtype=np.int64)
        for w, world in enumerate(self.worlds):
            self.world_of_env[world.env_ids] = w
            self.local_of_env[world.env_ids] = np.arange(world.n)
        substeps = {w.substeps for w in self.worlds}
        self.substeps = substeps.pop()
        beams = self.robot.lidar_beams
        n = num_envs
        self.observation_spec = config.observation_spec()
        self.scan_history = ScanHistory(n, beams, self.observation_spec)
        self.ranges_m = np.zeros((n, beams), dtype=np.float32)  # float32: mm steps at 12 m, half the traffic
        self.proprio = np.zeros((n, self.observation_spec.proprio_dim), dtype=np.float32)
        self.last_command = np.zeros((n, 2))  # [v m/s, w rad/s] sent last period, after the action box's clip
        steps = self.observation_spec.drive_history_steps
        self.drive_history = DriveHistory(n, steps) if steps else None  # earlier periods' odometry and commands
        self.monitor = NearMissMonitor(self.near_miss_config, self.robot, n, self.control_period_s)
        self.events = NearMissEvents(n, self.near_miss_config, kinds=len(COLLISION_KINDS))
        self.follower = RouteFollower(n, config.lookahead_m)
        self.noise_rng = BatchRNG(n) if self.randomization.maximum("lidar_noise_std_m") > 0 else None
        self.dropout_rng = BatchRNG(n) if self.randomization.maximum("lidar_dropout_fraction") > 0 else None
        self.noise_std = np.zeros(n)
        self.dropout = np.zeros(n)
        self.stats = EpisodeStats.zeros(n)
        self.remaining_m = np.zeros(n)
        self.goal_xy = np.zeros((n, 2))
        self.timeout_s = np.zeros(n)
        self.episode_index = np.full(n, -1, dtype=np.int64)
        self.plans: list[EpisodePlan | None] = [None] * n
        self.collisions: list[dict | None] = [None] * n  # what the robot hit, while its episode lasts
        self.attentive_fraction = config.people_attentive_fraction()
        self.draws: list[dict[str, float]] = [{} for _ in range(n)]
        self.xy = np.zeros((n, 2))
        self.yaw = np.zeros(n)
        self.speed = np.zeros(n)
        self.yaw_rate = np.zeros(n)
        self.clearance_m = np.full(n, np.inf)
        self.nearest_kind = np.zeros(n, dtype=np.int64)  # COLLISION_KINDS index of what clearance_m is to
        # Ground truth to the nearest person (inf without people), written in place every step.
        self.person_clearance_m = np.full(n, np.inf)
        self.has_people = np.zeros(n, dtype=bool)
        for world in self.worlds:
            self.has_people[world.rows] = world.counts.people > 0
        self.subgoal_xy = np.zeros((n, 2))
        # the privileged group (config.privileged): ground truth for critics and teachers
        self.privileged = np.zeros((n, PRIVILEGED_DIM), dtype=np.float32) if config.privileged else None
        self.draw_values = np.zeros((n, len(DRAW_TERMS)))  # the episode's draws of DRAW_TERMS
        self._first_auto_episode = num_envs if first_auto_episode is None else int(first_auto_episode)
        self._next_episode = self._first_auto_episode
        self._near: NearMissState | None = None  # the monitor's output of the last step
        self.fault_count = 0

    # ----- reset -------------------------------------------------------------------------------
    def reset(self, episode_indices: np.ndarray | None = None) -> Observation:
        """Start a new episode in every environment (by default episodes 0..N-1, auto-reset numbering anew)."""
        ids = np.arange(self.num_envs)
        if episode_indices is None:
            episode_indices = ids
            self._next_episode = self._first_auto_episode
        self.reset_envs(ids, np.asarray(episode_indices, dtype=np.int64))
        return self.observation()

    def reset_envs(self, ids: np.ndarray, episode_indices: np.ndarray) -> None:
        """Start episode episode_indices[k] in environment ids[k]."""
        ids = np.asarray(ids, dtype=np.int64)
        seed = self.config.seed
        for w, world in enumerate(self.worlds):
            mine = ids[self.world_of_env[ids] == w]
            if len(mine) == 0:
                continue
            episodes = episode_indices[self.world_of_env[ids] == w]
            plans = [world.sampler.sample(int(e), episode_generators(seed, int(e))) for e in episodes]
            draws = [self.randomization.sample(p.generators["randomization"]) for p in plans]
            world.reset(self.local_of_env[mine], plans, draws, self.robot, self.config.spawn_keepout_m, seed)
            for env, plan, draw in zip(mine, plans, draws, strict=True):
                self.plans[env] = plan
                self.draws[env] = draw
                self.follower.set_route(int(env), plan.route)
                self.goal_xy[env] = (plan.goal.x_m, plan.goal.y_m)
                self.timeout_s[env] = plan.timeout_s
                self.episode_index[env] = plan.index
                self.draw_values[env] = [draw[t] for t in DRAW_TERMS]
                self.noise_std[env] = draw["lidar_noise_std_m"]
                self.dropout[env] = draw["lidar_dropout_fraction"]
            keys = [p.step_key(seed, "lidar_noise") for p in plans]
            if self.noise_rng is not None:
                self.noise_rng.seed(mine, keys)
            if self.dropout_rng is not None:
                self.dropout_rng.seed(mine, [p.step_key(seed, "lidar_dropout") for p in plans])
        for env in ids:
            self.collisions[env] = None
        self.monitor.reset(ids)
        self.stats.reset(ids)
        self._read_sensors(ids)
        self.events.reset(ids, self.clearance_m[ids])  # a spawn pose in the event zone is no event
        self.scan_history.fill(ids, self._normalized_scan(self.ranges_m[ids]))
        self.last_command[ids] = 0.0
        if self.drive_history is not None:  # a start's history: the robot at rest, no command yet
            robot = self.robot
            self.drive_history.start(
                ids, self.speed[ids] / robot.max_linear_speed_mps, self.yaw_rate[ids] / robot.max_angular_speed_radps
            )
        _, self.remaining_m[ids] = self._follow(ids)
        self._write_privileged(np.unique(self.world_of_env[ids]))

    # ----- sensors -----------------------------------------------------------------------------
    def _read_sensors(self, ids: np.ndarray | None = None) -> None:
        """Copy pose, odometry, lidar and ground-truth clearance of ``ids`` (all by default) out of the batches."""
        for w, world in enumerate(self.worlds):
            if ids is None:
                glob, local = world.rows, slice(None)
            else:
                sel = self.world_of_env[ids] == w
                glob = ids[sel]
                local = self.local_of_env[glob]
                if len(glob) == 0:
                    continue
            idx = world.index
            data = world.sensordata[local]
            qpos = world.qpos[local]
            self.ranges_m[glob] = data[:, world.lidar]
            self.xy[glob] = qpos[:, idx.root_qpos : idx.root_qpos + 2]
            self.yaw[glob] = yaw_of(qpos[:, idx.root_qpos + 3 : idx.root_qpos + 7])
            self.speed[glob], self.yaw_rate[glob] = self.drive.body_velocity(data[:, world.wheel_vel])
            clearance = data[:, world.clearance]
            nearest = clearance.argmin(axis=1)
            self.clearance_m[glob] = np.take_along_axis(clearance, nearest[:, None], axis=1)[:, 0]
            self.nearest_kind[glob] = world.body_kinds[nearest]
            if world.counts.people:
                self._read_person_clearance(world, data, glob, ids is None)
        no_return = self.robot.lidar_no_return_m
        if ids is None:
            corrupt_scan(self.ranges_m, self.noise_std, self.dropout, self.noise_rng, self.dropout_rng, no_return)
        else:
            self.ranges_m[ids] = corrupt_scan(
                self.ranges_m[ids],
                self.noise_std[ids],
                self.dropout[ids],
                self.noise_rng,
                self.dropout_rng,
                no_return,
                ids=ids,
            )

    def _read_person_clearance(self, world: PhysicsWorld, data: np.ndarray, glob, in_place: bool) -> None:
        """The ground-truth distance from the chassis to the nearest person of ``world``'s rows ``glob``.

        From the people's distance sensors alone (``SceneIndex.people_clearance_adr``). They read
        at most their cutoff, so a reading at the cutoff means "at least the cutoff": clipped to
        it, so that no reading claims to know more. In the per-step call (``in_place``: ``glob``
        is the world's row slice) the minimum and the clip write straight into the batch's
        array, allocating nothing.
        """
        cutoff = world.clearance_cutoff_m
        people = data[:, world.people_clearance]
        if in_place:
            rows = self.person_clearance_m[glob]
            np.min(people, axis=1, out=rows)
            np.minimum(rows, cutoff, out=rows)
        else:
            self.person_clearance_m[glob] = np.minimum(people.min(axis=1), cutoff)

    def _normalized_scan(self, ranges_m: np.ndarray) -> np.ndarray:
        """The policy's view of ranges (``observation.normalize_scan`` with the robot's lidar limits)."""
        return normalize_scan(ranges_m, self.robot.lidar_range_min_m, self.robot.lidar_range_max_m)

    def _follow(self, ids: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Subgoal and remaining route distance; the follower runs for all envs, results for ``ids``."""
        subgoal, remaining = self.follower.update(self.xy)
        rel = subgoal - self.xy
        distance = np.hypot(rel[:, 0], rel[:, 1])
        heading = wrap_angle(np.arctan2(rel[:, 1], rel[:, 0]) - self.yaw)
        robot = self.robot
        write_proprio(
            self.proprio,
            self.speed,
            self.yaw_rate,
            distance,
            heading,
            robot.max_linear_speed_mps,
            robot.max_angular_speed_radps,
            self.last_command,
            None if self.drive_history is None else self.drive_history.flat(),
        )
        self.subgoal_xy[:] = subgoal
        if ids is None:
            return subgoal, remaining
        return subgoal[ids], remaining[ids]

    def _write_privileged(self, worlds: np.ndarray | None = None) -> None:
        """Recompute the privileged group of the given worlds' environments (all by default), if configured.

        A reset changes only the worlds that hold a reset environment; the others keep what the
        step wrote.
        """
        if self.privileged is None:
            return
        for w in range(len(self.worlds)) if worlds is None else worlds:
            world = self.worlds[w]
            rows = world.rows
            self.privileged[rows] = world.privileged(self.yaw[rows], self.draw_values[rows], self.clearance_m[rows])

    def observation(self) -> Observation:
        """The current observation of every environment (copies); ``privileged`` too when configured."""
        obs = {"scan": self.scan_history.stack(), "proprio": self.proprio.copy()}
        if self.privileged is not None:
            obs[PRIVILEGED_GROUP] = self.privileged.copy()
        return obs

    # ----- step --------------------------------------------------------------------------------
    def step(self, actions: np.ndarray) -> StepResult:
        """Advance every environment one control period; auto-reset those that finished."""
        actions = np.array(actions, dtype=np.float64)  # a copy: NaN commands become 0 below
        if actions.shape != (self.num_envs, 2):
            raise UserError(f"actions must have shape ({self.num_envs}, 2), got {actions.shape}")
        np.copyto(actions, 0.0, where=np.isnan(actions))
        v_cmd = np.clip(actions[:, 0], 0.0, self.robot.max_linear_speed_mps)
        w_cmd = np.clip(actions[:, 1], -self.robot.max_angular_speed_radps, self.robot.max_angular_speed_radps)
        wheels = self.drive.wheel_speeds(v_cmd, w_cmd)
        self.last_command[:, 0], self.last_command[:, 1] = v_cmd, w_cmd
        collided = np.zeros(self.num_envs, dtype=bool)
        faulted = np.zeros(self.num_envs, dtype=bool)
        for world in self.worlds:
            c, f = world.advance(wheels[world.env_ids])
            collided[world.env_ids] = c
            faulted[world.env_ids] = f
            hit = np.flatnonzero(c)
            if len(hit):
                for env, contact in zip(world.env_ids[hit], world.attribute_contacts(hit), strict=True):
                    self.collisions[env] = contact
        prev_xy = self.xy.copy()
        self._read_sensors()
        scan = self._normalized_scan(self.ranges_m)
        self.scan_history.push(scan)
        self._write_privileged()
        near = self._near = self.monitor.update(self.ranges_m, self.speed, self.yaw_rate)
        prev_remaining = self.remaining_m.copy()
        if self.drive_history is not None:
            self.drive_history.push(self.proprio)  # last period's, before _follow writes this period's
        _, self.remaining_m = self._follow()
        dt = self.control_period_s
        stats = self.stats
        stats.time_s += dt
        stats.steps += 1
        moved = self.xy - prev_xy
        stats.path_length_m += np.hypot(moved[:, 0], moved[:, 1])
        stats.min_clearance_m = np.minimum(stats.min_clearance_m, self.clearance_m)
        np.minimum(stats.min_person_clearance_m, self.person_clearance_m, out=stats.min_person_clearance_m)
        stats.abs_yaw_accel_sum += np.abs(self.yaw_rate - stats.prev_yaw_rate) / dt
        stats.prev_yaw_rate[:] = self.yaw_rate
        to_goal = self.goal_xy - self.xy
        goal_distance = np.hypot(to_goal[:, 0], to_goal[:, 1])
        success = (goal_distance < self.config.goal_tolerance_m) & ~collided & ~faulted
        timeout = (stats.time_s >= self.timeout_s - 1e-9) & ~collided & ~success & ~faulted
        new_events = self.events.update(self.clearance_m, collided, self.nearest_kind)
        ctx = RewardContext(progress_m=prev_remaining - self.remaining_m, success=success, collision=collided)
        reward, terms = compute_rewards(ctx, self.config.reward_weights)
        penalty = near.penalty
        if self.config.near_miss_reward_weight > 0.0:
            reward = reward - self.config.near_miss_reward_weight * penalty
        reward = np.where(faulted, 0.0, reward)
        terminated = collided | success
        truncated = timeout | faulted
        info = {
            "reward_terms": terms,
            "near_miss_penalty": penalty,
            "near_miss": vars(near),  # clearance_m, ttc_s, msd_m, closing speeds, ... from the lidar
            "near_miss_events": new_events,
            "clearance_m": self.clearance_m.copy(),
            "collision": collided,
            "success": success,
            "timeout": timeout,
            "fault": faulted,
            "pose": np.column_stack([self.xy, self.yaw]),
            "odometry": np.column_stack([self.speed, self.yaw_rate]),
            "episode_index": self.episode_index.copy(),
            "time_s": stats.time_s.copy(),
        }
        done = np.flatnonzero(terminated | truncated)
        if len(done):
            info["final_obs"] = {"scan": self.scan_history.stack(done), "proprio": self.proprio[done].copy()}
            if self.privileged is not None:
                info["final_obs"][PRIVILEGED_GROUP] = self.privileged[done].copy()
            info["done_ids"] = done
            info["episodes"] = self._finish(done, collided, success, timeout, faulted)
            self.fault_count += int(faulted.sum())
            if self.auto_reset:
                new = self._next_episode + np.arange(len(done))
                self._next_episode += len(done)
                self.reset_envs(done, new)
        info["faults_total"] = self.fault_count
        return self.observation(), reward, terminated, truncated, info

    def _finish(self, done, collided, success, timeout, faulted) -> list[dict]:
        """Close the episodes of ``done``: near-miss events pending, and one summary dict each."""
        self.events.finish(done)
        out = []
        for env in done:
            outcome = (
                "collision" if collided[env] else "success" if success[env] else "fault" if faulted[env] else "timeout"
            )
            steps = max(self.stats.steps[env], 1.0)
            plan = self.plans[env]
            out.append(
                {
                    "env": int(env),
                    "episode": int(self.episode_index[env]),
                    "layout_seed": int(self.worlds[self.world_of_env[env]].layout.seed),
                    "outcome": outcome,
                    "time_s": float(self.stats.time_s[env]),
                    "near_misses": int(self.events.counts[env]),
                    "near_misses_by_kind": dict(
                        zip(COLLISION_KINDS, self.events.counts_by_kind[env].tolist(), strict=True)
                    ),
                    "spawn_visits": int(self.events.spawn_visits[env]),
                    "min_clearance_m": float(self.stats.min_clearance_m[env]),
                    # to people alone, at most the sensors' cutoff (5 m: "at least 5 m"); None without people
                    "min_person_clearance_m": (
                        float(self.stats.min_person_clearance_m[env]) if self.has_people[env] else None
                    ),
                    "path_length_m": float(self.stats.path_length_m[env]),
                    "route_length_m": float(plan.route.length_m),
                    "mean_abs_yaw_accel_radps2": float(self.stats.abs_yaw_accel_sum[env] / steps),
                    "start": plan.start.name,
                    "goal": plan.goal.name,
                    "randomization": dict(self.draws[env]),
                    "people_behaviour": self.config.people_behaviour,
                    "attentive_fraction": self.attentive_fraction,
                    "collision": self.collisions[env] if collided[env] else None,
                }
            )
        return out

    # ----- the read side of the NavBatch interface ----------------------------------------------
    def state(self) -> NavState:
        """A read-only snapshot of every environment now (see ``NavState``)."""
        near = self._near
        return NavState(
            xy_m=self.xy.copy(),
            yaw_rad=self.yaw.copy(),
            speed_mps=self.speed.copy(),
            yaw_rate_radps=self.yaw_rate.copy(),
            ranges_m=self.ranges_m.copy(),
            clearance_m=self.clearance_m.copy(),
            subgoal_xy_m=self.subgoal_xy.copy(),
            remaining_route_m=self.remaining_m.copy(),
            goal_xy_m=self.goal_xy.copy(),
            near_miss=None if near is None else NearMissState(**{k: v.copy() for k, v in vars(near).items()}),
            in_near_miss_zone=self.events.in_zone.copy(),
            near_misses=self.events.counts.copy(),
            min_clearance_m=self.stats.min_clearance_m.copy(),
            min_person_clearance_m=self.stats.min_person_clearance_m.copy(),
            episode_time_s=self.stats.time_s.copy(),
            episode_timeout_s=self.timeout_s.copy(),
            episode_index=self.episode_index.copy(),
        )

    def _plan(self, env: int) -> EpisodePlan:
        plan = self.plans[env]
        if plan is None:
            raise RuntimeError(f"environment {env} has no episode yet: reset it first")
        return plan

    def route_m(self, env: int) -> np.ndarray:
        """(K, 2) polyline of environment ``env``'s global route, start to goal (metres)."""
        return np.array(self._plan(env).route.points_m, dtype=np.float64)

    def physics_model(self, env: int) -> mujoco.MjModel:
        """A copy of environment ``env``'s model, with its episode's debris sizes and randomization."""
        self._plan(env)
        return self.worlds[self.world_of_env[env]].model_copy(int(self.local_of_env[env]))

    def physics_state(self, env: int) -> np.ndarray:
        """Environment ``env``'s ``mujoco.mjtState.mjSTATE_INTEGRATION`` state, mocap obstacles included.

        Before its first reset an environment's obstacles have no poses to give: refused, as in
        ``physics_model``.
        """
        self._plan(env)
        return self.worlds[self.world_of_env[env]].full_state(int(self.local_of_env[env]))

    def obstacles(self, env: int) -> ObstacleTruth:
        """Environment ``env``'s people, AGVs and placed debris now (see ``interface.ObstacleTruth``)."""
        self._plan(env)
        return self.worlds[self.world_of_env[env]].obstacles(int(self.local_of_env[env]))

    def people_awareness(self, env: int) -> PeopleAwareness:
        """Which of environment ``env``'s people are attentive, have noticed the robot and give way now."""
        self._plan(env)
        people = self.worlds[self.world_of_env[env]].people
        local = int(self.local_of_env[env])
        return PeopleAwareness(
            attentive=people.attentive[local].copy(),
            noticed=people.noticed[local].copy(),
            giving_way=people.giving_way[local].copy(),
        )

    def warm_route_planners(self) -> None:
        """Compute every layout's route-planning field for each candidate goal now, not in the first resets.

        Resets plan routes on a per-goal Dijkstra field that the planner caches; a fresh batch
        computes each field at the first reset that needs it (about 14 ms each, 31 goals per
        medium layout), which a training run's first hundreds of resets pay inside its rollouts.
        Warming them changes no route: the same fields, computed earlier.
        """
        for world in self.worlds:
            world.planner.warm([(c.x_m, c.y_m) for c in world.layout.candidates])

    def scene_summary(self) -> dict:
        """Obstacle counts and model sizes of the first layout's scene (what a benchmark reports)."""
        world = self.worlds[0]
        return {
            "people": world.counts.people,
            "agvs": int(sum(world.counts.agvs_per_track)),
            "debris": world.counts.debris,
            "geoms": int(world.model.ngeom),
            "substeps": world.substeps,
            "timestep_s": world.timestep_s,
            "beams": self.robot.lidar_beams,
        }

    def time_physics_reference(self, control_steps: int) -> float:
        """Seconds for the same physics with no Python in the loop (the benchmark's reference).

        Every world rolls its environments out ``control_steps`` control periods in one
        ``Batch.rollout`` call from their current state, which is restored afterwards.
        """
        return sum(world.time_reference_rollout(control_steps) for world in self.worlds)

    def close(self) -> None:
        """Release the MuJoCo batches."""
        self.worlds.clear()
