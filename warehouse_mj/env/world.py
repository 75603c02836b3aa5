"""One layout's physics: the compiled scene, its MuJoCo batch, its obstacle simulations and planner.

A ``PhysicsWorld`` owns the environments of a batch that share a layout: one compiled model and
one ``mujoco.batch.Batch`` for them, the rollout controls that carry the wheel commands and every
mocap pose of a control period, the latency buffers sized for the randomization preset, and the
people, AGV and debris simulations. It advances a control period (``advance``), starts episodes
(``reset``: randomization draws applied, debris placed, robot and obstacles posed, the tyres
settled), and hands out one environment's model and state for rendering. What the robot senses,
rewards, terminations and episode statistics are the batch's (``env/batched.py``).
"""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np
from mujoco import batch as mjbatch

from warehouse_mj import assets
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.env.plans import EpisodePlan, EpisodeSampler
from warehouse_mj.env.poses import fill_moving_poses
from warehouse_mj.interface import COLLISION_KINDS, UNKNOWN_COLLISION_KIND, ObstacleTruth
from warehouse_mj.layout import Layout, generate_layout, load_layout, preset
from warehouse_mj.obstacles import (
    AGVConfig,
    AGVSim,
    Debris,
    DebrisConfig,
    ObstacleCounts,
    PeopleSim,
    place_debris,
)
from warehouse_mj.planners import RoutePlanner
from warehouse_mj.privileged import AGV_AHEAD_S, privileged_features
from warehouse_mj.randomization import PhysicsFields, RandomizationPreset, apply_physics_draws, latency_steps
from warehouse_mj.rng import BatchRNG
from warehouse_mj.robot import RobotSpec
from warehouse_mj.scene import PARK_Z_M, SceneOptions, body_names, build_scene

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


def route_mujoco_warnings() -> None:
    """Silence MuJoCo's warning printer.

    Faults are detected from the warning counters and counted in the logs; the default handler
    would also write MUJOCO_LOG.TXT into the user's working folder.
    """
    mujoco.set_mju_user_warning(lambda message: None)


def load_layouts(config: EnvConfig, robot: RobotSpec) -> list[Layout]:
    """The layouts the config names: one from layout_dir, or one per layout seed of the preset."""
    if config.layout_dir is not None:
        return [load_layout(config.layout_dir)]
    params = preset(config.layout_preset)
    return [generate_layout(params, seed, robot, preset=config.layout_preset) for seed in config.layout_seeds]


class PhysicsWorld:
    """One layout's environments: compiled scene, MuJoCo batch, obstacle simulations, planner.

    ``env_ids`` are the batch rows this world serves (contiguous); methods take local indices
    0..n-1 into them.
    """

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
        self.people_cfg = config.people_config()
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
        self.clearance_cutoff_m = options.clearance_cutoff_m  # distance sensors read at most this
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
        self.people_clearance = self._contiguous(idx.people_clearance_adr)  # empty without people
        self.wheel_vel = self._contiguous(idx.wheel_vel_adr)
        self.people_slice = self._contiguous(idx.people_mocap)
        self.agv_slice = self._contiguous(idx.agv_mocap)
        self.fractions = np.arange(self.substeps) / self.substeps
        # rollout controls: static debris slots keep whatever pose a reset wrote
        self.controls = _RolloutControls(n, self.substeps, self.model)
        self.record = {"sensordata": np.empty((n, self.substeps, self.model.nsensordata))}
        self.people = PeopleSim(
            layout,
            n,
            counts.people,
            self.people_cfg,
            control_period_s,
            attentive_fraction=config.people_attentive_fraction(),
            robot_radius_m=robot.circumscribed_radius_m,
        )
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
        # Collision attribution: the robot's ground-truth motion at the start of the period, and
        # how long it has been stopped (below standing_speed_mps, sampled every control step).
        self.control_period_s = control_period_s
        self.standing_speed_mps = config.standing_speed_mps
        self.robot_xy = np.zeros((n, 2))
        self.robot_velocity_xy = np.zeros((n, 2))
        self.standing_s = np.full(n, np.inf)
        # The bodies the clearance and contact sensors measure to, in the sensors' order: the
        # structure, then people, AGVs and debris; their kinds (COLLISION_KINDS indices) and slots.
        self.body_names = body_names(counts.people, agvs, counts.debris)
        self.body_kinds = np.array(
            [COLLISION_KINDS.index("static")]
            + [COLLISION_KINDS.index("person")] * counts.people
            + [COLLISION_KINDS.index("agv")] * agvs
            + [COLLISION_KINDS.index("debris")] * counts.debris
        )
        self.body_slots = np.concatenate([[0], np.arange(counts.people), np.arange(agvs), np.arange(counts.debris)])
        self.debris_placed = np.zeros(n, dtype=np.int64)  # debris slots in use this episode, per environment
        self.home_key = self.model.key(assets.HOME_KEYFRAME).id
        self.mocap_pos[:, :, 2] = PARK_Z_M
        self._scratch: mujoco.MjData | None = None  # for full_state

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
        root, root_v = self.index.root_qpos, self.index.root_qvel
        self.robot_xy[:] = self.qpos[:, root : root + 2]
        self.robot_velocity_xy[:] = self.qvel[:, root_v : root_v + 2]  # a free joint's linear velocity: world frame
        speed = np.hypot(self.robot_velocity_xy[:, 0], self.robot_velocity_xy[:, 1])
        self.standing_s = np.where(speed < self.standing_speed_mps, self.standing_s + self.control_period_s, 0.0)
        self.people.step(self.people_rng, self.robot_xy, self.robot_velocity_xy)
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

    def attribute_contacts(self, local: np.ndarray) -> list[dict]:
        """What the robot of each environment in ``local`` touched in the period just advanced.

        From the per-body contact sensors, recorded every physics step: the body touched first
        (at the same physics step, the one closing fastest), its kind (``interface.COLLISION_KINDS``)
        and ``other_id`` (its body name: ``person_3``, ``agv_0``, ``debris_1``, ``structure``), the
        robot's speed and the other's at the start of the period (m/s), the closing speed along
        the contact normal (m/s, > 0 approaching), whether the robot was standing (below
        ``standing_speed_mps`` at the start of the period, whether it had just braked there or
        stood for long) and for how long (``robot_stopped_s``, 0 when moving; None when it had not
        moved since the episode started), and for a person whether they were attentive and had noticed the
        robot. An environment whose bumper fired without a body sensor (which the scene does not
        allow) gets kind UNKNOWN_COLLISION_KIND.
        """
        idx = self.index
        out = []
        for row in np.asarray(local, dtype=np.intp):
            touch = self.record["sensordata"][row][:, idx.touch_adr]  # (substeps, bodies): contacts found
            robot_v = self.robot_velocity_xy[row]
            hits = np.argwhere(touch > 0.0)
            stopped_s = float(self.standing_s[row])
            info: dict = {
                "with": UNKNOWN_COLLISION_KIND,
                "other_id": None,
                "robot_speed_mps": float(np.hypot(*robot_v)),
                "other_speed_mps": 0.0,
                "closing_speed_mps": 0.0,
                "robot_standing": stopped_s > 0.0,
                "robot_stopped_s": stopped_s if math.isfinite(stopped_s) else None,
                "other_attentive": None,
                "other_noticed": None,
            }
            if len(hits):
                first = hits[hits[:, 0] == hits[0, 0]]
                best = None
                for substep, body in first:
                    adr = idx.touch_adr[body]
                    normal = self.record["sensordata"][row, substep, adr + 1 : adr + 3]
                    other_v = self._body_velocity(row, int(body))
                    closing = float(np.dot(robot_v - other_v, normal))
                    if best is None or closing > best[0]:
                        best = (closing, int(body), other_v)
                closing, body, other_v = best
                kind = COLLISION_KINDS[self.body_kinds[body]]
                info.update(
                    {
                        "with": kind,
                        "other_id": self.body_names[body],
                        "other_speed_mps": float(np.hypot(*other_v)),
                        "closing_speed_mps": closing,
                    }
                )
                if kind == "person":
                    person = int(self.body_slots[body])
                    info["other_attentive"] = bool(self.people.attentive[row, person])
                    info["other_noticed"] = bool(self.people.noticed[row, person])
            out.append(info)
        return out

    def _body_velocity(self, row: int, body: int) -> np.ndarray:
        """(2,) velocity (m/s) over the last period of the touchable body ``body`` (0: the structure)."""
        kind = COLLISION_KINDS[self.body_kinds[body]]
        slot = int(self.body_slots[body])
        if kind == "person":
            return self.people.velocity_xy[row, slot].copy()
        if kind == "agv":
            return self.agvs.velocity_xy[row, slot].copy()
        return np.zeros(2)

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
        values = {k: np.array([d[k] for d in draws]) for k in draws[0]}
        whole_periods = apply_physics_draws(
            self.fields, local, values, self.substeps * self.timestep_s, self.timestep_s, SENSOR_PIPELINE_STEPS
        )
        keepout = np.array([[[p.start.x_m, p.start.y_m], [p.goal.x_m, p.goal.y_m]] for p in plans])
        debris, debris_poses = self._place_debris(local, plans, keepout, robot, keepout_m)
        self.batch.set_const(local)
        self.batch.reset(local, keyframe=np.full(n, self.home_key), stage=mujoco.mjtStage.mjSTAGE_NONE)
        idx = self.index
        if debris_poses is not None:
            # after the keyframe reset, which parks every mocap body at the keyframe's pose again
            self.mocap_pos[local[:, None], idx.debris_mocap] = debris_poses[0]
            self.mocap_quat[local[:, None], idx.debris_mocap] = debris_poses[1]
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
        self._write_moving_poses(self.mocap_pos, self.mocap_quat, local, local)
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
        self.standing_s[local] = np.inf

    def _write_moving_poses(
        self, mocap_pos: np.ndarray, mocap_quat: np.ndarray, rows: np.ndarray, local: np.ndarray
    ) -> None:
        """Pose the people and AGVs of environments ``local`` in rows ``rows`` of (rows, nmocap, 3|4) arrays.

        Their simulations' current positions on the floor (body centres at half their height) and
        the AGVs' headings: what a reset writes into the batch and a state read into its copy.
        """
        mocap_pos[rows, self.people_slice, :2] = self.people.xy[local]
        mocap_pos[rows, self.people_slice, 2] = self.people_z
        mocap_pos[rows, self.agv_slice, :2] = self.agvs.xy[local]
        mocap_pos[rows, self.agv_slice, 2] = self.agv_z
        half_yaw_rad = 0.5 * self.agvs.yaw_rad[local]
        mocap_quat[rows, self.agv_slice, 0] = np.cos(half_yaw_rad)
        mocap_quat[rows, self.agv_slice, 1:3] = 0.0
        mocap_quat[rows, self.agv_slice, 3] = np.sin(half_yaw_rad)

    # ----- ground truth of one environment's obstacles, for consumers that explain outcomes ------
    def obstacles(self, local: int) -> ObstacleTruth:
        """Environment ``local``'s people, AGVs and placed debris now (copies; see ``ObstacleTruth``).

        Positions, headings and velocities are the obstacle simulations' at the end of the last
        control period (what the mocap bodies reach there; ``ObstacleTruth`` says what each
        velocity is); debris slots left parked this episode are left out.
        """
        people, agvs = self.people, self.agvs
        placed = int(self.debris_placed[local])
        debris = self.index.debris_mocap[:placed]
        debris_quat = self.mocap_quat[local, debris]
        counts = (people.num_people, agvs.num_agvs, placed)
        ids = tuple(body_names(*counts)[1:])
        kinds = ("person",) * counts[0] + ("agv",) * counts[1] + ("debris",) * counts[2]
        attentive = np.zeros(len(ids), dtype=bool)
        noticed = np.zeros(len(ids), dtype=bool)
        attentive[: counts[0]] = people.attentive[local]
        noticed[: counts[0]] = people.noticed[local]
        return ObstacleTruth(
            ids=ids,
            kinds=kinds,
            xy_m=np.concatenate([people.xy[local], agvs.xy[local], self.mocap_pos[local, debris, :2]]),
            yaw_rad=np.concatenate(
                [people.heading_rad[local], agvs.yaw_rad[local], 2.0 * np.arctan2(debris_quat[:, 3], debris_quat[:, 0])]
            ),
            velocity_mps=np.concatenate([people.velocity_xy[local], agvs.velocity_xy[local], np.zeros((placed, 2))]),
            attentive=attentive,
            noticed=noticed,
        )

    def privileged(self, robot_yaw_rad: np.ndarray, draws: np.ndarray, clearance_m: np.ndarray) -> np.ndarray:
        """(n, PRIVILEGED_DIM) ground truth of every environment of this world now (``warehouse_mj.privileged``).

        The robot's position and true velocity are the physics' (``qpos``, ``qvel`` of the free
        joint), the obstacles' their simulations' at the period's end (as ``obstacles``); the
        yaw, the episode's draws (n, len(DRAW_TERMS)) and the clearance come from the batch.
        """
        idx, people, agvs = self.index, self.people, self.agvs
        root, root_v = idx.root_qpos, idx.root_qvel
        debris = idx.debris_mocap
        return privileged_features(
            robot_xy=self.qpos[:, root : root + 2],
            robot_yaw_rad=robot_yaw_rad,
            robot_velocity_xy=self.qvel[:, root_v : root_v + 2],
            robot_yaw_rate_radps=self.qvel[:, root_v + 5],
            people_xy=people.xy,
            people_velocity_xy=people.velocity_xy,
            people_attentive=people.attentive,
            people_noticed=people.noticed,
            agv_xy=agvs.xy,
            agv_velocity_xy=agvs.velocity_xy,
            agv_yaw_rad=agvs.yaw_rad,
            agv_ahead_xy=agvs.track_ahead_xy(np.asarray(AGV_AHEAD_S)),
            debris_xy=self.mocap_pos[:, debris, :2],
            debris_present=np.arange(len(debris))[None, :] < self.debris_placed[:, None],
            draws=draws,
            clearance_m=clearance_m,
        )

    # ----- one environment's physics, for rendering and viewers ----------------------------------
    def model_copy(self, local: int) -> mujoco.MjModel:
        """A copy of environment ``local``'s model: the nominal scene with its episode's debris and draws."""
        return self.batch.get_model(local)

    def full_state(self, local: int) -> np.ndarray:
        """Environment ``local``'s ``mjSTATE_INTEGRATION`` state vector, the moving obstacles posed now.

        ``mjSTATE_INTEGRATION`` rather than ``mjSTATE_FULLPHYSICS``: people, AGVs and debris are
        mocap bodies, and FULLPHYSICS (time, qpos, qvel, act, ...) carries no mocap pose, so a
        frame rebuilt from it leaves every obstacle parked under the floor.

        The batch's own mocap rows are one physics substep behind the rest of the state: the
        rollout sets substep k's poses before stepping it, and the last substep's poses are at
        fraction (substeps - 1) / substeps of the period (``env.poses``), while qpos and time are
        at the period's end. The people's and AGVs' poses at that time are their simulations'
        current ones (``people.xy``, ``agvs.xy``, ``agvs.yaw_rad``; the next period's substep 0),
        so they are written over the copy here, for this one read, and ``advance`` does no extra
        work. Debris never moves: the batch's rows hold its placed poses.
        """
        if self._scratch is None:
            self._scratch = mujoco.MjData(self.model)
        data = self._scratch
        self.batch.get_data(local, data)
        self._write_moving_poses(data.mocap_pos[None], data.mocap_quat[None], np.array([0]), np.array([local]))
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, data, state, spec)
        return state

    # ----- the benchmark's reference --------------------------------------------------------------
    def time_reference_rollout(self, control_steps: int) -> float:
        """Seconds for every environment to roll out ``control_steps`` periods in one C call, no Python inside.

        The same scene from the same state, the lidar computed by its periodic rangefinders and
        the bumper by its sensor, but no obstacle motion, monitors or resets: what the physics
        alone costs. The state is restored afterwards, so the environments continue as before.
        """
        saved = self.batch.state.copy()
        nstep = control_steps * self.substeps
        out = {"qpos": np.empty((self.n, nstep, self.model.nq))}
        start = time.perf_counter()
        self.batch.rollout(nstep, record=("qpos",), out=out)
        elapsed = time.perf_counter() - start
        self.batch.state[:] = saved
        return elapsed

    def _place_debris(
        self, local: np.ndarray, plans: list[EpisodePlan], keepout: np.ndarray, robot: RobotSpec, keepout_m: float
    ) -> tuple[list[Debris] | None, tuple[np.ndarray, np.ndarray] | None]:
        """Place each episode's debris: slot sizes written, and the slots' poses to write after the reset.

        Returns the debris of each environment and their slots' (len(local), D, 3) positions and
        (len(local), D, 4) quaternions, unused slots parked. The sizes go into the model now
        (before ``set_const``); the poses must be written after ``Batch.reset`` to the keyframe,
        which puts every mocap body back at its parked place (until 2026-12 they were written
        before it, so no episode ever had debris on the floor).
        """
        idx = self.index
        slots = len(idx.debris_geoms)
        if slots == 0:
            return None, None
        placed_all = []
        poses = np.zeros((len(local), slots, 3)), np.zeros((len(local), slots, 4))
        for k, (row, plan, points) in enumerate(zip(local, plans, keepout, strict=True)):
            debris = place_debris(
                self.layout, plan.generators["debris"], slots, points, keepout_m, robot, self.debris_cfg, verify=False
            )
            placed_all.append(debris)
            placed = len(debris.center_xy)
            self.debris_placed[row] = placed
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
            quat = np.zeros((slots, 4))
            quat[:, 0] = 1.0
            quat[:placed, 0] = np.cos(0.5 * debris.yaw_rad)
            quat[:placed, 3] = np.sin(0.5 * debris.yaw_rad)
            poses[0][k], poses[1][k] = pos, quat
        return placed_all, poses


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
