"""The one interface every consumer of a batch of navigation environments uses.

Training (the rsl-rl adapter), evaluation, rendering, the benchmark and the interactive viewer
drive environments through ``NavBatch`` and read what happened through ``NavState`` alone, never
through a batch's insides. ``WarehouseNavBatch`` (one process, MuJoCo's C threads) and
``ParallelNavBatch`` (worker processes) both satisfy it, so any consumer takes either.

The contract, in short: ``reset``/``reset_envs`` start episodes (an episode is a pure function of
the config's seed, its episode index and its layout, whichever batch or slot runs it); ``step``
advances every environment one control period and returns ``(obs, reward, terminated, truncated,
info)``; ``state()`` is a read-only record of the ground truth and the monitors; the physics
model and state of one environment can be read for rendering.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    import mujoco

    from warehouse_mj.env.config import EnvConfig
    from warehouse_mj.nearmiss import NearMissConfig, NearMissState
    from warehouse_mj.observation import ObservationSpec
    from warehouse_mj.robot import RobotSpec

# {"scan": (N, 3, B) float32, "proprio": (N, 4) float32}, and with EnvConfig.privileged also
# "privileged": (N, PRIVILEGED_DIM) float32, ground truth for critics and teachers (warehouse_mj.privileged)
Observation = dict[str, np.ndarray]
StepResult = tuple[Observation, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]


@dataclass(frozen=True)
class NavState:
    """What every environment of a batch is now: ground truth, odometry and monitors (arrays of length N).

    A snapshot: the arrays are copies, read-only, and stay as they are when the batch steps on.
    Poses are in the layout's world frame (metres, radians); ``speed_mps`` and ``yaw_rate_radps``
    are wheel odometry, what the robot itself would measure; ``clearance_m`` is the ground-truth
    distance from the chassis to the nearest obstacle (MuJoCo distance sensors, which read their
    cutoff, 5 m, for anything farther), which no policy sees; ``min_person_clearance_m`` is the
    least of that distance to the people alone over the episode so far (inf in an environment
    without people); ``ranges_m`` is the lidar scan as the policy received it (noise and dropout
    included, no return read as the robot's no-return value).
    """

    xy_m: np.ndarray  # (N, 2) robot position
    yaw_rad: np.ndarray  # (N,) robot heading
    speed_mps: np.ndarray  # (N,) odometry forward speed
    yaw_rate_radps: np.ndarray  # (N,) odometry yaw rate
    ranges_m: np.ndarray  # (N, B) latest lidar ranges
    clearance_m: np.ndarray  # (N,) ground-truth clearance
    subgoal_xy_m: np.ndarray  # (N, 2) the route's lookahead subgoal
    remaining_route_m: np.ndarray  # (N,) distance left along the global route
    goal_xy_m: np.ndarray  # (N, 2) the episode's goal
    near_miss: NearMissState | None  # the lidar monitor's output of the last step (None before any step)
    in_near_miss_zone: np.ndarray  # (N,) bool: inside a ground-truth near-miss event now
    near_misses: np.ndarray  # (N,) int: near-miss events of the episode so far
    min_clearance_m: np.ndarray  # (N,) least ground-truth clearance of the episode so far
    min_person_clearance_m: np.ndarray  # (N,) least ground-truth clearance to people so far (inf: none)
    episode_time_s: np.ndarray  # (N,) time since the episode started
    episode_timeout_s: np.ndarray  # (N,) the episode is truncated when its time reaches this
    episode_index: np.ndarray  # (N,) int: the episode each environment runs

    def __post_init__(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False


# What collision attribution says the robot touched ("static": racks, walls, stations): the
# ``with`` of an episode summary's ``collision``; UNKNOWN_COLLISION_KIND where nothing says.
COLLISION_KINDS: tuple[str, ...] = ("person", "agv", "debris", "static")
UNKNOWN_COLLISION_KIND = "unknown"


@dataclass(frozen=True)
class PeopleAwareness:
    """One environment's people and the robot, in the people's mocap order: (P,) bool arrays.

    ``attentive``: drawn attentive this episode (the others are distracted and never react);
    ``noticed``: has seen the robot for their reaction time and keeps it in mind; ``giving_way``:
    stepping aside, walking round or stopping for the robot this step.
    """

    attentive: np.ndarray
    noticed: np.ndarray
    giving_way: np.ndarray


@dataclass(frozen=True)
class ObstacleTruth:
    """One environment's people, AGVs and debris now: ground truth no policy sees, arrays of length K.

    For consumers that explain what happened (why a collision came about, what was in view),
    so that none reads a batch's insides. ``ids`` are the obstacles' MuJoCo body names
    (``person_3``, ``agv_0``, ``debris_1``: the ``other_id`` of a collision), people first, then
    AGVs, then the debris placed this episode; ``kinds`` are their ``COLLISION_KINDS``. Positions
    in the world frame (m), headings (rad: a person's walking direction, an AGV's or a box's
    yaw), velocities (m/s: a person's displacement over the last control period over its length,
    an AGV's speed along its heading at the period's end, what it drives at now; debris 0).
    ``attentive`` and ``noticed`` are the people's (see ``PeopleAwareness``), False for AGVs and
    debris. The body's size and shape are the model's (``NavBatch.physics_model``, the geom named
    like the body).
    """

    ids: tuple[str, ...]
    kinds: tuple[str, ...]
    xy_m: np.ndarray  # (K, 2)
    yaw_rad: np.ndarray  # (K,)
    velocity_mps: np.ndarray  # (K, 2)
    attentive: np.ndarray  # (K,) bool
    noticed: np.ndarray  # (K,) bool

    def __post_init__(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False


@runtime_checkable
class NavBatch(Protocol):
    """N navigation environments stepped together: the interface every consumer reads.

    After ``reset`` (or ``reset_envs`` of every environment), ``step`` may be called. With auto-reset
    an environment whose episode ended starts its next episode before ``step`` returns; without it,
    the caller restarts it with ``reset_envs`` before stepping it again.
    """

    num_envs: int
    config: EnvConfig
    robot: RobotSpec
    near_miss_config: NearMissConfig
    control_period_s: float
    auto_reset: bool
    observation_spec: ObservationSpec  # what ``observation()`` holds: config.observation, checked

    @property
    def action_low(self) -> np.ndarray:
        """(2,) lower bounds of the action (v m/s, w rad/s)."""
        ...

    @property
    def action_high(self) -> np.ndarray:
        """(2,) upper bounds of the action."""
        ...

    def reset(self, episode_indices: np.ndarray | None = None) -> Observation:
        """Start an episode in every environment (by default episodes 0..N-1); the observation."""
        ...

    def reset_envs(self, ids: np.ndarray, episode_indices: np.ndarray) -> None:
        """Start episode ``episode_indices[k]`` in environment ``ids[k]``."""
        ...

    def step(self, actions: np.ndarray) -> StepResult:
        """Advance every environment one control period with (N, 2) commands [v, w]."""
        ...

    def observation(self) -> Observation:
        """The current observation of every environment (copies)."""
        ...

    def state(self) -> NavState:
        """A read-only snapshot of every environment now."""
        ...

    def route_m(self, env: int) -> np.ndarray:
        """(K, 2) polyline of environment ``env``'s global route, start to goal (metres)."""
        ...

    def physics_model(self, env: int) -> mujoco.MjModel:
        """A copy of environment ``env``'s MuJoCo model, with its episode's debris and randomization."""
        ...

    def physics_state(self, env: int) -> np.ndarray:
        """Environment ``env``'s state now, as ``mujoco.mjtState.mjSTATE_INTEGRATION``, for rendering and viewers.

        Restore it with ``mj_setState(model, data, state, mjSTATE_INTEGRATION)`` into an MjData
        of ``physics_model(env)``. INTEGRATION, not FULLPHYSICS: people, AGVs and debris are mocap
        bodies, and only this spec carries their poses (``mocap_pos``, ``mocap_quat``) besides
        time, qpos, qvel and the controls. The obstacles are posed where their simulations have
        them at the state's time.
        """
        ...

    def people_awareness(self, env: int) -> PeopleAwareness:
        """Which of environment ``env``'s people are attentive, have noticed the robot, give way now."""
        ...

    def obstacles(self, env: int) -> ObstacleTruth:
        """Environment ``env``'s people, AGVs and placed debris now: ground truth, read-only."""
        ...

    def warm_route_planners(self) -> None:
        """Compute the route planners' fields for every candidate goal now (speed only: no route changes)."""
        ...

    def close(self) -> None:
        """Release the simulation."""
        ...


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
