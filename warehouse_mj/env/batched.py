"""The batched navigation environment: N warehouse robots stepped together, numpy in and out.

Per control step (10 Hz by default) the loop is: actions -> wheel commands; obstacles advance one
control period; the physics runs all its substeps in one ``mujoco.batch.Batch.rollout`` call on
MuJoCo's C thread pool, the mocap obstacles moving every substep through the rollout's controls;
then sensors are read as arrays, the near-miss module, route follower, rewards and terminations
run vectorized over all N environments, and the environments that finished reset themselves
(auto-reset). Environments sharing a layout share one compiled model and one ``Batch`` (a
``_World``); several layouts make several worlds. For several cores, ``env.parallel`` runs
blocks of environments in worker processes.

Fidelity is fixed: real wheel contacts, the model's 10 ms timestep, a full 360-beam scan every
control step (MuJoCo rangefinders with their own period, phase and delay: latency in physics).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import batch as mjbatch

from warehouse_mj import assets
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.env.plans import EpisodePlan, EpisodeSampler, episode_generators
from warehouse_mj.env.poses import fill_moving_poses
from warehouse_mj.env.rewards import RewardContext, compute_rewards
from warehouse_mj.errors import UserError
from warehouse_mj.geometry import wrap_angle
from warehouse_mj.layout import Layout, generate_layout, load_layout, preset
from warehouse_mj.nearmiss import NearMissConfig, NearMissEvents, NearMissMonitor
from warehouse_mj.obstacles import (
    AGVConfig,
    AGVSim,
    Debris,
    DebrisConfig,
    ObstacleCounts,
    PeopleConfig,
    PeopleSim,
    obstacle_counts,
    place_debris,
)
from warehouse_mj.planners import RouteFollower, RoutePlanner
from warehouse_mj.randomization import (
    PhysicsFields,
    RandomizationPreset,
    corrupt_scan,
    latency_steps,
    randomize_friction,
    randomize_mass,
    randomize_motor_strength,
    randomize_wheel_radius,
    set_actuation_latency,
    set_lidar_latency,
)
from warehouse_mj.rng import BatchRNG
from warehouse_mj.robot import DiffDrive, RobotSpec, load_robot_spec
from warehouse_mj.scene import PARK_Z_M, SceneOptions, build_scene

SCAN_STACK = 3  # the policy sees the last 3 scans (the paper's temporal stack)
PROPRIO_DIM = 4  # v / v_max, w / w_max, subgoal distance (m), subgoal heading (rad)
# MuJoCo's instability warnings: any increase of these counters is a fault of that environment.
_FAULT_WARNINGS = np.array(
    [
        int(w)
        for w in (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQPOS)
    ]
)
# MuJoCo computes sensors at the start of each physics step, so a control step reads what was
# measured at the start of its period's last physics step: every sensor reaches the controller at
# least this many physics steps (10 ms) old, as on a real robot's sensor pipeline. The lidar's
# randomized latency is floored at it; the ground-truth clearance sensors are read the same way.
SENSOR_PIPELINE_STEPS = 1
_ROLLOUT_SPEC = int(
    mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_MOCAP_POS | mujoco.mjtState.mjSTATE_MOCAP_QUAT
)


def _route_mujoco_warnings() -> None:
    """Silence MuJoCo's warning printer.

    Faults are detected from the warning counters and counted in the logs; the default handler
    would also write MUJOCO_LOG.TXT into the user's working folder.
    """
    mujoco.set_mju_user_warning(lambda message: None)


def yaw_of(quat_wxyz: np.ndarray) -> np.ndarray:
    """Heading (yaw) of (..., 4) MuJoCo quaternions."""
    w, x, y, z = quat_wxyz[..., 0], quat_wxyz[..., 1], quat_wxyz[..., 2], quat_wxyz[..., 3]
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def action_bounds(robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of the action (v, w): forward motion only (Table 1), the robot's turn-rate limit."""
    return (
        np.array([0.0, -robot.max_angular_speed_radps]),
        np.array([robot.max_linear_speed_mps, robot.max_angular_speed_radps]),
    )


class ActionSpace:
    """``action_low`` / ``action_high`` from ``self.robot``, for every batch that steps (v, w)."""

    robot: RobotSpec

    @property
    def action_low(self) -> np.ndarray:
        """Lower bounds of (v, w): the robot moves forward only (Table 1: 0-1.5 m/s)."""
        return action_bounds(self.robot)[0]

    @property
    def action_high(self) -> np.ndarray:
        """Upper bounds of (v, w)."""
        return action_bounds(self.robot)[1]


def load_layouts(config: EnvConfig, robot: RobotSpec) -> list[Layout]:
    """The layouts the config names: one from layout_dir, or one per layout seed of the preset."""
    if config.layout_dir is not None:
        return [load_layout(config.layout_dir)]
    params = preset(config.layout_preset)
    return [generate_layout(params, seed, robot, preset=config.layout_preset) for seed in config.layout_seeds]


@dataclass
class EpisodeStats:
    """Per-environment accumulators of the running episode (arrays of length N)."""

    time_s: np.ndarray
    path_length_m: np.ndarray
    min_clearance_m: np.ndarray
    abs_yaw_accel_sum: np.ndarray
    steps: np.ndarray
    prev_yaw_rate: np.ndarray

    @classmethod
    def zeros(cls, n: int) -> EpisodeStats:
        """Accumulators for n environments."""
        return cls(*(np.zeros(n) for _ in range(5)), np.zeros(n))

    def reset(self, ids: np.ndarray) -> None:
        """Start new episodes in environments ``ids``."""
        for name in ("time_s", "path_length_m", "abs_yaw_accel_sum", "steps", "prev_yaw_rate"):
            getattr(self, name)[ids] = 0.0
        self.min_clearance_m[ids] = np.inf


class _World:
    """One layout's environments: compiled scene, MuJoCo batch, obstacle simulations, planner."""

    def __init__(
        self,
        layout: Layout,
        robot: RobotSpec,
        env_ids: np.ndarray,
        config: EnvConfig,
        counts: ObstacleCounts,
        randomization: RandomizationPreset,
        control_period_s: float,
    ) -> None:
        self.layout = layout
        self.env_ids = env_ids
        n = len(env_ids)
        self.n = n
        self.counts = counts
        self.people_cfg = PeopleConfig()
        self.agv_cfg = AGVConfig()
        self.debris_cfg = DebrisConfig()
        timestep = load_robot_timestep()
        self.substeps = max(1, round(control_period_s / timestep))
        self.timestep_s = timestep
        max_lidar_steps = int(latency_steps(randomization.maximum("lidar_latency_ms"), timestep))
        max_act_steps = int(latency_steps(randomization.maximum("actuation_latency_ms"), timestep))
        agvs = int(sum(counts.agvs_per_track))
        options = SceneOptions(
            people=counts.people,
            agvs=agvs,
            debris=counts.debris,
            person_radius_m=self.people_cfg.radius_m,
            person_height_m=self.people_cfg.height_m,
            agv_size_m=(self.agv_cfg.length_m, self.agv_cfg.width_m, self.agv_cfg.height_m),
            debris_max_half_size_m=tuple(0.5 * np.array(self.debris_cfg.max_size_m)),
            control_period_s=control_period_s,
            lidar_history=1 + max_lidar_steps // self.substeps,
            actuator_history=max_act_steps + 1 if max_act_steps else 0,
        )
        self.model, self.index = build_scene(layout, robot, options)
        # Not persistent: threads share MjData, and a step that follows a write to the state (the
        # mocap obstacles move every substep) costs no recomputation of the previous stages.
        self.batch = mjbatch.Batch(self.model, nsim=n, nthread=config.threads)
        b = self.batch
        self.qpos = b.bind("qpos")
        self.qvel = b.bind("qvel")
        self.ctrl = b.bind("ctrl")
        self.mocap_pos = b.bind("mocap_pos")
        self.mocap_quat = b.bind("mocap_quat")
        self.sensordata = b.bind("sensordata")
        self.time = b.bind("time")
        idx = self.index
        self.fields = PhysicsFields(
            nominal=self.model,
            geom_friction=b.expand("geom_friction"),
            geom_size=b.expand("geom_size"),
            geom_rbound=b.expand("geom_rbound"),
            geom_aabb=b.expand("geom_aabb"),
            body_mass=b.expand("body_mass"),
            body_inertia=b.expand("body_inertia"),
            actuator_forcerange=b.expand("actuator_forcerange"),
            actuator_delay=b.expand("actuator_delay"),
            sensor_interval=b.expand("sensor_interval"),
            sensor_delay=b.expand("sensor_delay"),
            floor_geom=idx.floor_geom,
            chassis_body=idx.base_body,
            wheel_geoms=idx.wheel_geoms,
            wheel_actuators=idx.wheel_actuators,
            lidar_sensors=idx.lidar_sensors,
        )
        self.rows = slice(int(env_ids[0]), int(env_ids[-1]) + 1)  # this world's rows in the batch arrays
        assert np.array_equal(env_ids, np.arange(self.rows.start, self.rows.stop)), "world rows not contiguous"
        self.lidar = self._contiguous(idx.lidar_adr)
        self.clearance = self._contiguous(idx.clearance_adr)
        self.wheel_vel = self._contiguous(idx.wheel_vel_adr)
        self.people_slice = self._contiguous(idx.people_mocap)
        self.agv_slice = self._contiguous(idx.agv_mocap)
        self.fractions = np.arange(self.substeps) / self.substeps
        # rollout controls: static debris slots keep whatever pose a reset wrote
        self.controls = _RolloutControls(n, self.substeps, self.model)
        self.record = {"sensordata": np.empty((n, self.substeps, self.model.nsensordata))}
        self.people = PeopleSim(layout, n, counts.people, self.people_cfg, control_period_s)
        self.agvs = AGVSim(layout, n, counts.agvs_per_track, self.agv_cfg, control_period_s)
        self.people_rng = BatchRNG(n)
        self.agv_rng = BatchRNG(n)
        self.people_z = 0.5 * self.people_cfg.height_m
        self.agv_z = 0.5 * self.agv_cfg.height_m
        self.planner = RoutePlanner(layout.grid, robot.inscribed_radius_m, cache_size=len(layout.candidates) + 1)
        self.sampler = EpisodeSampler(
            layout,
            self.planner,
            config.min_route_m,
            config.timeout_base_s,
            config.timeout_speed_fraction,
            robot.max_linear_speed_mps,
        )
        self.warning_counts = np.zeros((n, len(_FAULT_WARNINGS)), dtype=np.int64)
        self.home_key = self.model.key(assets.HOME_KEYFRAME).id
        self.mocap_pos[:, :, 2] = PARK_Z_M

    @staticmethod
    def _contiguous(ids: np.ndarray) -> slice:
        if len(ids) == 0:
            return slice(0, 0)
        assert np.array_equal(ids, np.arange(ids[0], ids[0] + len(ids))), "obstacle mocap ids not contiguous"
        return slice(int(ids[0]), int(ids[0]) + len(ids))

    # ----- per step --------------------------------------------------------------------------
    def advance(self, wheel_radps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One control period for every environment of this world: returns (collided, faulted).

        The whole period is one ``Batch.rollout`` call, no Python between substeps: its controls
        carry the wheel commands and every mocap pose for each substep (the obstacles interpolated
        by ``env.poses.fill_moving_poses``), and the bumper is recorded after each substep. Sensors are
        computed at the start of each physics step, so what the control step reads was measured
        at the start of the period's last substep (see SENSOR_PIPELINE_STEPS).
        """
        self.people.step(self.people_rng)
        self.agvs.step(self.agv_rng)
        controls = self.controls
        controls.buffer[:, :, self.index.wheel_actuators] = wheel_radps[:, None, :]
        if self.people.num_people or self.agvs.num_agvs:
            fill_moving_poses(
                self.people.previous_xy,
                self.people.xy,
                self.agvs.previous_xy,
                self.agvs.xy,
                self.agvs.previous_yaw_rad,
                self.agvs.yaw_rad,
                self.fractions,
                self.people_slice.start,
                self.agv_slice.start,
                controls.pos,
                controls.quat,
            )
        faulted = np.zeros(self.n, dtype=bool)
        try:
            self.batch.rollout(
                self.substeps,
                control=controls.buffer,
                control_spec=_ROLLOUT_SPEC,
                record=("sensordata",),
                out=self.record,
            )
        except mjbatch.SimulationError as error:
            faulted[error.ids] = True
        collided = self.record["sensordata"][:, :, self.index.bumper_adr].max(axis=1) > 0.0
        warnings = self.batch.warning[:, _FAULT_WARNINGS, 1]
        faulted |= np.any(warnings > self.warning_counts, axis=1)
        faulted |= ~np.all(np.isfinite(self.qpos), axis=1)
        self.warning_counts[:] = warnings
        return collided & ~faulted, faulted

    # ----- reset -----------------------------------------------------------------------------
    def reset(
        self,
        local: np.ndarray,
        plans: list[EpisodePlan],
        draws: list[dict[str, float]],
        robot: RobotSpec,
        keepout_m: float,
        seed: int,
    ) -> None:
        """Start the planned episodes in local environments ``local`` (physics, obstacles, sensors)."""
        n = len(local)
        fields = self.fields
        values = {k: np.array([d[k] for d in draws]) for k in draws[0]}
        randomize_friction(fields, local, values["floor_friction_scale"])
        randomize_mass(fields, local, values["mass_scale"], values["payload_kg"])
        randomize_motor_strength(fields, local, values["motor_strength_scale"])
        randomize_wheel_radius(
            fields, local, np.stack([values["wheel_radius_error_left"], values["wheel_radius_error_right"]], axis=1)
        )
        lidar_steps = np.maximum(latency_steps(values["lidar_latency_ms"], self.timestep_s), SENSOR_PIPELINE_STEPS)
        whole_periods = set_lidar_latency(fields, local, lidar_steps, self.substeps * self.timestep_s, self.timestep_s)
        set_actuation_latency(
            fields, local, latency_steps(values["actuation_latency_ms"], self.timestep_s), self.timestep_s
        )
        keepout = np.array([[[p.start.x_m, p.start.y_m], [p.goal.x_m, p.goal.y_m]] for p in plans])
        debris = self._place_debris(local, plans, keepout, robot, keepout_m)
        self.batch.set_const(local)
        self.batch.reset(local, keyframe=np.full(n, self.home_key), stage=mujoco.mjtStage.mjSTAGE_NONE)
        idx = self.index
        for row, plan in zip(local, plans, strict=True):
            start = plan.start
            self.qpos[row, idx.root_qpos : idx.root_qpos + 7] = [
                start.x_m,
                start.y_m,
                robot.wheel_radius_m,
                math.cos(0.5 * start.yaw_rad),
                0.0,
                0.0,
                math.sin(0.5 * start.yaw_rad),
            ]
        self.people.reset(local, [p.generators["people"] for p in plans], keepout, keepout_m, debris=debris)
        self.agvs.reset(local, [p.generators["agvs"] for p in plans], keepout[:, :1], keepout_m)
        self.people_rng.seed(local, [p.step_key(seed, "people") for p in plans])
        self.agv_rng.seed(local, [p.step_key(seed, "agvs") for p in plans])
        self.mocap_pos[local, self.people_slice, :2] = self.people.xy[local]
        self.mocap_pos[local, self.people_slice, 2] = self.people_z
        self.mocap_pos[local, self.agv_slice, :2] = self.agvs.xy[local]
        self.mocap_pos[local, self.agv_slice, 2] = self.agv_z
        self.mocap_quat[local, self.agv_slice, 0] = np.cos(0.5 * self.agvs.yaw_rad[local])
        self.mocap_quat[local, self.agv_slice, 1:3] = 0.0
        self.mocap_quat[local, self.agv_slice, 3] = np.sin(0.5 * self.agvs.yaw_rad[local])
        # the rollout controls hold every mocap pose: refresh them (debris, heights, parked slots)
        self.controls.pos[local] = self.mocap_pos[local][:, None]
        self.controls.quat[local] = self.mocap_quat[local][:, None]
        self.batch.forward(local)
        # Settle the tyres and fill the sensors' history: one control period plus the whole
        # periods of lidar delay, the robot at rest and the obstacles still.
        for whole in np.unique(whole_periods):
            group = local[whole_periods == whole]
            self.batch.step(group, nstep=int(whole + 1) * self.substeps)
        self.warning_counts[local] = self.batch.warning[local][:, _FAULT_WARNINGS, 1]

    def _place_debris(
        self, local: np.ndarray, plans: list[EpisodePlan], keepout: np.ndarray, robot: RobotSpec, keepout_m: float
    ) -> list[Debris] | None:
        """Place each episode's debris and move the debris slots there; unused slots stay parked."""
        idx = self.index
        slots = len(idx.debris_geoms)
        if slots == 0:
            return None
        placed_all = []
        for row, plan, points in zip(local, plans, keepout, strict=True):
            debris = place_debris(
                self.layout, plan.generators["debris"], slots, points, keepout_m, robot, self.debris_cfg, verify=False
            )
            placed_all.append(debris)
            placed = len(debris.center_xy)
            half = np.zeros((slots, 3))
            half[:placed] = debris.half_size_m
            half[placed:] = 0.05
            self.fields.geom_size[row, idx.debris_geoms] = half
            self.fields.geom_rbound[row, idx.debris_geoms] = np.linalg.norm(half, axis=1)
            self.fields.geom_aabb[row, idx.debris_geoms, :3] = 0.0
            self.fields.geom_aabb[row, idx.debris_geoms, 3:] = half
            pos = np.zeros((slots, 3))
            pos[:placed, :2] = debris.center_xy
            pos[:placed, 2] = debris.half_size_m[:, 2]
            pos[placed:] = [-10.0, -10.0, PARK_Z_M]
            self.mocap_pos[row, idx.debris_mocap] = pos
            quat = np.zeros((slots, 4))
            quat[:, 0] = 1.0
            quat[:placed, 0] = np.cos(0.5 * debris.yaw_rad)
            quat[:placed, 3] = np.sin(0.5 * debris.yaw_rad)
            self.mocap_quat[row, idx.debris_mocap] = quat
        return placed_all


class _RolloutControls:
    """One period's rollout controls, [ctrl | mocap_pos | mocap_quat] per substep, with pose views."""

    def __init__(self, n: int, substeps: int, model: mujoco.MjModel) -> None:
        nu, nmocap = model.nu, model.nmocap
        self.buffer = np.zeros((n, substeps, nu + 7 * nmocap))
        self.pos = self.buffer[:, :, nu : nu + 3 * nmocap].reshape(n, substeps, nmocap, 3)
        self.quat = self.buffer[:, :, nu + 3 * nmocap :].reshape(n, substeps, nmocap, 4)
        assert nmocap == 0 or (np.shares_memory(self.pos, self.buffer) and np.shares_memory(self.quat, self.buffer))


def load_robot_timestep() -> float:
    """The physics timestep of the robot's MJCF (the scene inherits it)."""
    return float(mujoco.MjModel.from_xml_path(str(assets.DIFFBOT_XML)).opt.timestep)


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
    """

    def __init__(self, config: EnvConfig | None = None, num_envs: int = 1, auto_reset: bool = True) -> None:
        config = config or EnvConfig()
        config.validate()
        if not isinstance(num_envs, int) or num_envs < 1:
            raise UserError(f"num_envs must be a positive integer, got {num_envs!r}")
        _route_mujoco_warnings()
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
        # Contiguous blocks of environments per layout, so that each world's rows are a slice.
        world_of_env = np.arange(num_envs) * len(layouts) // num_envs
        self.worlds: list[_World] = []
        for w, layout in enumerate(layouts):
            ids = np.flatnonzero(world_of_env == w)
            if len(ids) == 0:
                continue
            counts = obstacle_counts(layout, config.density, config.people, config.agvs, config.debris)
            self.worlds.append(
                _World(layout, self.robot, ids, config, counts, self.randomization, self.control_period_s)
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
        self.scan_stack = np.zeros((n, SCAN_STACK, beams), dtype=np.float32)
        self.ranges_m = np.zeros((n, beams), dtype=np.float32)  # float32: mm steps at 12 m, half the traffic
        self.proprio = np.zeros((n, PROPRIO_DIM), dtype=np.float32)
        self.monitor = NearMissMonitor(self.near_miss_config, self.robot, n, self.control_period_s)
        self.events = NearMissEvents(n, self.near_miss_config)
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
        self.draws: list[dict[str, float]] = [{} for _ in range(n)]
        self.xy = np.zeros((n, 2))
        self.yaw = np.zeros(n)
        self.speed = np.zeros(n)
        self.yaw_rate = np.zeros(n)
        self.clearance_m = np.full(n, np.inf)
        # Auto-reset numbers episodes next_episode, next_episode + stride, ...: a process-parallel
        # batch gives each worker its own offset and the worker count as stride (env/parallel.py).
        self.next_episode = 0
        self.episode_stride = 1
        self.fault_count = 0

    # ----- reset -------------------------------------------------------------------------------
    def reset(self, episode_indices: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Start a new episode in every environment (by default episodes 0..N-1, then N, N+1, ...)."""
        ids = np.arange(self.num_envs)
        if episode_indices is None:
            episode_indices = ids
            self.next_episode = self.num_envs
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
                self.noise_std[env] = draw["lidar_noise_std_m"]
                self.dropout[env] = draw["lidar_dropout_fraction"]
            keys = [p.step_key(seed, "lidar_noise") for p in plans]
            if self.noise_rng is not None:
                self.noise_rng.seed(mine, keys)
            if self.dropout_rng is not None:
                self.dropout_rng.seed(mine, [p.step_key(seed, "lidar_dropout") for p in plans])
        self.monitor.reset(ids)
        self.events.reset(ids)
        self.stats.reset(ids)
        self._read_sensors(ids)
        self.scan_stack[ids] = self._normalized_scan(ids)[:, None, :]
        _, self.remaining_m[ids] = self._follow(ids)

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
            self.clearance_m[glob] = data[:, world.clearance].min(axis=1)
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

    def _normalized_scan(self, ids: np.ndarray | None = None) -> np.ndarray:
        """Ranges / range_max in [0, 1]: no return or beyond range reads 1, too close reads range_min."""
        robot = self.robot
        ranges = self.ranges_m if ids is None else self.ranges_m[ids]
        scan = np.clip(ranges, robot.lidar_range_min_m, robot.lidar_range_max_m)
        np.copyto(scan, np.float32(robot.lidar_range_max_m), where=ranges <= 0.0)
        scan *= np.float32(1.0 / robot.lidar_range_max_m)
        return scan

    def _follow(self, ids: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Subgoal and remaining route distance; the follower runs for all envs, results for ``ids``."""
        subgoal, remaining = self.follower.update(self.xy)
        rel = subgoal - self.xy
        distance = np.hypot(rel[:, 0], rel[:, 1])
        heading = wrap_angle(np.arctan2(rel[:, 1], rel[:, 0]) - self.yaw)
        robot = self.robot
        self.proprio[:, 0] = self.speed / robot.max_linear_speed_mps
        self.proprio[:, 1] = self.yaw_rate / robot.max_angular_speed_radps
        self.proprio[:, 2] = distance
        self.proprio[:, 3] = heading
        if ids is None:
            return subgoal, remaining
        return subgoal[ids], remaining[ids]

    def observation(self) -> dict[str, np.ndarray]:
        """The current observation of every environment (copies)."""
        return {"scan": self.scan_stack.copy(), "proprio": self.proprio.copy()}

    # ----- step --------------------------------------------------------------------------------
    def step(self, actions: np.ndarray):
        """Advance every environment one control period; auto-reset those that finished."""
        actions = np.array(actions, dtype=np.float64)  # a copy: NaN commands become 0 below
        if actions.shape != (self.num_envs, 2):
            raise UserError(f"actions must have shape ({self.num_envs}, 2), got {actions.shape}")
        np.copyto(actions, 0.0, where=np.isnan(actions))
        v_cmd = np.clip(actions[:, 0], 0.0, self.robot.max_linear_speed_mps)
        w_cmd = np.clip(actions[:, 1], -self.robot.max_angular_speed_radps, self.robot.max_angular_speed_radps)
        wheels = self.drive.wheel_speeds(v_cmd, w_cmd)
        collided = np.zeros(self.num_envs, dtype=bool)
        faulted = np.zeros(self.num_envs, dtype=bool)
        for world in self.worlds:
            c, f = world.advance(wheels[world.env_ids])
            collided[world.env_ids] = c
            faulted[world.env_ids] = f
        prev_xy = self.xy.copy()
        self._read_sensors()
        scan = self._normalized_scan()
        self.scan_stack[:, :-1] = self.scan_stack[:, 1:]
        self.scan_stack[:, -1] = scan
        near = self.monitor.update(self.ranges_m, self.speed, self.yaw_rate)
        prev_remaining = self.remaining_m.copy()
        _, self.remaining_m = self._follow()
        dt = self.control_period_s
        stats = self.stats
        stats.time_s += dt
        stats.steps += 1
        moved = self.xy - prev_xy
        stats.path_length_m += np.hypot(moved[:, 0], moved[:, 1])
        stats.min_clearance_m = np.minimum(stats.min_clearance_m, self.clearance_m)
        stats.abs_yaw_accel_sum += np.abs(self.yaw_rate - stats.prev_yaw_rate) / dt
        stats.prev_yaw_rate[:] = self.yaw_rate
        to_goal = self.goal_xy - self.xy
        goal_distance = np.hypot(to_goal[:, 0], to_goal[:, 1])
        success = (goal_distance < self.config.goal_tolerance_m) & ~collided & ~faulted
        timeout = (stats.time_s >= self.timeout_s - 1e-9) & ~collided & ~success & ~faulted
        new_events = self.events.update(self.clearance_m, collided)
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
            info["final_obs"] = {"scan": self.scan_stack[done].copy(), "proprio": self.proprio[done].copy()}
            info["done_ids"] = done
            info["episodes"] = self._finish(done, collided, success, timeout, faulted)
            self.fault_count += int(faulted.sum())
            if self.auto_reset:
                stride = self.episode_stride
                new = self.next_episode + stride * np.arange(len(done))
                self.next_episode += stride * len(done)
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
                    "min_clearance_m": float(self.stats.min_clearance_m[env]),
                    "path_length_m": float(self.stats.path_length_m[env]),
                    "route_length_m": float(plan.route.length_m),
                    "mean_abs_yaw_accel_radps2": float(self.stats.abs_yaw_accel_sum[env] / steps),
                    "start": plan.start.name,
                    "goal": plan.goal.name,
                    "randomization": dict(self.draws[env]),
                }
            )
        return out

    def close(self) -> None:
        """Release the MuJoCo batches."""
        self.worlds.clear()
