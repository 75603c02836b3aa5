"""One episode step by step: what the policy read and commanded, where the robot and every obstacle were.

``log_episode`` drives a policy through the current episode of a one-environment batch without
auto-reset (``warehouse_mj.render.recorder.eval_episode_env`` makes the one ``eval`` runs) and keeps,
at every control step k (episode time k x period, step 0 the state after the reset):

- the lidar ranges as the policy received them (``NavState.ranges_m``: noise, dropout and
  latency included; the robot's no-return value where nothing returned), the wheel odometry and
  the route's subgoal in the robot frame (distance and heading, what the proprioception carries);
- the ground-truth pose, the obstacles (``NavBatch.obstacles``), the clearance and the near-miss count;
- the command the policy gave on that observation (none after the last step).

Read through the ``NavBatch`` interface alone, like the renderer.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from warehouse_mj.interface import NavBatch, ObstacleTruth
from warehouse_mj.policies import Policy


@dataclass(frozen=True)
class ObstacleShape:
    """A marker's shape for one obstacle: ``cylinder`` (radius, height) or ``box`` (full x, y, z sizes), metres."""

    kind: str  # person, agv, debris
    shape: str  # cylinder or box
    size_m: tuple[float, float, float]  # cylinder: (diameter, diameter, height); box: (x, y, z)


@dataclass
class EpisodeLog:
    """Arrays over the episode's T + 1 observations (commands: T, the last observation has none)."""

    control_period_s: float
    ranges_m: list[np.ndarray] = field(default_factory=list)  # (B,) float32 each
    speed_mps: list[float] = field(default_factory=list)  # wheel odometry
    yaw_rate_radps: list[float] = field(default_factory=list)
    subgoal_distance_m: list[float] = field(default_factory=list)  # the proprioception's, robot frame
    subgoal_heading_rad: list[float] = field(default_factory=list)
    xy_m: list[tuple[float, float]] = field(default_factory=list)  # ground truth, world frame
    yaw_rad: list[float] = field(default_factory=list)
    clearance_m: list[float] = field(default_factory=list)
    near_misses: list[int] = field(default_factory=list)  # events of the episode so far
    obstacles: list[ObstacleTruth] = field(default_factory=list)
    commands: list[tuple[float, float]] = field(default_factory=list)  # (v m/s, w rad/s) per step, T of them
    route_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    goal_xy_m: tuple[float, float] = (0.0, 0.0)
    shapes: dict[str, ObstacleShape] = field(default_factory=dict)  # by obstacle id
    summary: dict | None = None  # the environment's episode summary, if the episode ended

    @property
    def steps(self) -> int:
        """Commands given (control steps taken)."""
        return len(self.commands)

    def time_s(self, k: int) -> float:
        """Episode time of observation k."""
        return k * self.control_period_s


def obstacle_shapes(model: mujoco.MjModel, truth: ObstacleTruth) -> dict[str, ObstacleShape]:
    """Each obstacle's marker shape from its geom in ``model`` (the geom is named like the body)."""
    shapes = {}
    for obstacle_id, kind in zip(truth.ids, truth.kinds, strict=True):
        geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, obstacle_id)
        size = model.geom_size[geom] if geom >= 0 else np.array([0.25, 0.25, 0.25])
        if geom >= 0 and model.geom_type[geom] in (mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE):
            diameter = 2.0 * float(size[0])
            height = 2.0 * float(size[1]) + (diameter if model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_CAPSULE else 0)
            shapes[obstacle_id] = ObstacleShape(kind, "cylinder", (diameter, diameter, height))
        else:
            shapes[obstacle_id] = ObstacleShape(kind, "box", tuple(2.0 * float(s) for s in size[:3]))
    return shapes


def _observe(log: EpisodeLog, env: NavBatch, obs: dict) -> None:
    state = env.state()
    proprio = np.asarray(obs["proprio"])[0]
    log.ranges_m.append(np.array(state.ranges_m[0], dtype=np.float32))
    log.speed_mps.append(float(state.speed_mps[0]))
    log.yaw_rate_radps.append(float(state.yaw_rate_radps[0]))
    log.subgoal_distance_m.append(float(proprio[2]))
    log.subgoal_heading_rad.append(float(proprio[3]))
    log.xy_m.append((float(state.xy_m[0, 0]), float(state.xy_m[0, 1])))
    log.yaw_rad.append(float(state.yaw_rad[0]))
    log.clearance_m.append(float(state.clearance_m[0]))
    log.near_misses.append(int(state.near_misses[0]))
    log.obstacles.append(env.obstacles(0))


def log_episode(env: NavBatch, policy: Policy, max_steps: int | None = None) -> EpisodeLog:
    """Run ``policy`` through environment 0's current episode (until it ends or ``max_steps``) and log it."""
    if env.num_envs != 1 or env.auto_reset:
        raise ValueError("log_episode needs one environment without auto-reset")
    state = env.state()
    log = EpisodeLog(
        control_period_s=env.control_period_s,
        route_m=np.array(env.route_m(0)),
        goal_xy_m=(float(state.goal_xy_m[0, 0]), float(state.goal_xy_m[0, 1])),
    )
    obs = env.observation()
    log.shapes = obstacle_shapes(env.physics_model(0), env.obstacles(0))
    policy.reset(np.ones(1, dtype=bool))
    _observe(log, env, obs)
    while max_steps is None or log.steps < max_steps:
        actions = np.asarray(policy.act(obs, env.state()), dtype=np.float64).reshape(1, 2)
        log.commands.append((float(actions[0, 0]), float(actions[0, 1])))
        obs, _, terminated, truncated, info = env.step(actions)
        _observe(log, env, obs)
        if terminated[0] or truncated[0]:
            log.summary = info["episodes"][0]
            break
    return log
