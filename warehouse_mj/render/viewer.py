"""One episode of a ``NavBatch`` in dm_control's interactive viewer.

``dm_control.viewer.launch`` drives a dm_env environment whose ``physics`` is a
``dm_control.mujoco.Physics``, and draws that Physics. Our simulation steps inside the batch
(a ``mujoco.batch.Batch`` that no consumer reaches into), so the viewer gets a display copy:
a Physics built from the episode's model (``physics_model(0)``, with its debris and
randomization) into which every step copies the batch's state (``physics_state(0)``,
``mjSTATE_INTEGRATION``: time and the people's, AGVs' and debris' mocap poses included) and runs
``mj_forward``. What the window shows is the simulation itself, one picture per control period
(0.1 s); whatever the viewer does to its copy (mouse perturbations, its own ``mj_forward`` while
paused) never reaches the simulation and is overwritten at the next step.

The viewer opens paused (Space runs it). When the episode ends, the viewer keeps its last state
on screen with "EPISODE TERMINATED - hit backspace to restart"; Backspace replays the same
episode from its start. An episode is a pure function of the seed, its index and its layout, and
the policy is reset with it, so the replay is the same episode ``eval`` ran.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import dm_env
import mujoco
import numpy as np
from dm_control.mujoco import Physics, wrapper
from dm_env import specs

from warehouse_mj.interface import NavBatch, NavState, Observation
from warehouse_mj.policies import Policy
from warehouse_mj.render.frames import coarsen_floor_grid
from warehouse_mj.render.people import PeoplePainter

EpisodeEndListener = Callable[[dict[str, Any]], None]
VIEW_ELEVATION_DEG = -89.0  # from straight above: from a slant, racks taller than their aisles are wide hide the robot
# dm_control.viewer.renderer._FULL_SCENE_ZOOM_FACTOR, the opening camera's distance over stat.extent; not
# imported, because importing dm_control.viewer initialises GLFW (tests/render/test_viewer.py checks it)
VIEWER_ZOOM_FACTOR = 1.5
VIEW_HALF_HEIGHT_M = 4.5  # floor shown above and below the robot's start when the window opens


class EpisodeViewerEnv(dm_env.Environment):
    """Environment 0 of ``env`` (one environment, no auto-reset) running episode ``episode_index``.

    ``physics`` is the display copy the viewer draws; ``act`` is the viewer's policy callable (it
    runs ``policy`` on the batch's own observation and state, as the evaluation does).
    ``on_episode_end`` is called with the batch's episode summary when an episode ends.
    """

    def __init__(
        self,
        env: NavBatch,
        policy: Policy,
        episode_index: int,
        on_episode_end: EpisodeEndListener | None = None,
    ) -> None:
        if env.num_envs != 1 or env.auto_reset:
            raise ValueError("EpisodeViewerEnv needs one environment without auto-reset")
        self._env = env
        self._policy = policy
        self._episode_index = int(episode_index)
        self._on_episode_end = on_episode_end
        env.reset_envs(np.array([0]), np.array([self._episode_index]))  # the model carries the episode's debris
        model = env.physics_model(0)  # our copy: the edits below change only what is drawn
        coarsen_floor_grid(model)
        frame_start(model, env.state().xy_m[0])
        self.physics = Physics.from_model(wrapper.MjModel(model))
        self._people = PeoplePainter(self.physics.model.ptr)  # repainted by state each step (render/people.py)
        self._obs: Observation | None = None
        self._state: NavState | None = None
        self._ended = True  # nothing runs before the first reset
        self.steps = 0  # control steps of the current episode
        self.summary: dict[str, Any] | None = None  # the batch's summary of the last finished episode

    @property
    def state(self) -> NavState:
        """The batch's state record after the latest reset or step."""
        if self._state is None:
            raise RuntimeError("reset the environment first")
        return self._state

    def reset(self) -> dm_env.TimeStep:
        """Start the episode (again) from its beginning, with the policy's memory cleared."""
        self._env.reset_envs(np.array([0]), np.array([self._episode_index]))
        self._policy.reset(np.ones(1, dtype=bool))
        self._ended = False
        self.steps = 0
        self.summary = None
        return dm_env.restart(self._after_change(self._env.observation()))

    def step(self, action: np.ndarray) -> dm_env.TimeStep:
        """One control period with command ``action`` = (v, w); after the last step this starts over."""
        if self._ended:
            return self.reset()
        obs, reward, terminated, truncated, info = self._env.step(np.asarray(action, dtype=np.float64).reshape(1, 2))
        self.steps += 1
        observation = self._after_change(obs)
        if terminated[0] or truncated[0]:
            self._ended = True
            self.summary = dict(info["episodes"][0])
            if self._on_episode_end is not None:
                self._on_episode_end(self.summary)
            if terminated[0]:
                return dm_env.termination(float(reward[0]), observation)
            return dm_env.truncation(float(reward[0]), observation)
        return dm_env.transition(float(reward[0]), observation)

    def act(self, time_step: dm_env.TimeStep) -> np.ndarray:
        """The viewer's policy: the command for the current step.

        ``time_step.observation`` is environment 0's part of the batch observation kept here, so
        the policy gets the batch observation and state record it expects, as in ``eval``.
        """
        if self._obs is None or self._state is None:
            raise RuntimeError("reset the environment first")
        return np.asarray(self._policy.act(self._obs, self._state), dtype=np.float64).reshape(2)

    def observation_spec(self) -> dict[str, specs.Array]:
        """Environment 0's observation: the scan stack and the proprioceptive vector."""
        obs = self._obs if self._obs is not None else self._env.observation()
        return {name: specs.Array(value.shape[1:], value.dtype, name=name) for name, value in obs.items()}

    def action_spec(self) -> specs.BoundedArray:
        """(v, w) within the robot's limits."""
        return specs.BoundedArray(
            (2,), np.float64, self._env.action_low, self._env.action_high, name="velocity_command"
        )

    def close(self) -> None:
        """Free the display copy (the batch belongs to the caller)."""
        self.physics.free()

    def _after_change(self, obs: Observation) -> dict[str, np.ndarray]:
        """Keep the batch's observation and state, copy its physics into the display; env 0's observation."""
        self._obs = obs
        self._state = self._env.state()
        sync_physics(self.physics, self._env.physics_state(0))
        if len(self._people.geom_ids):
            self._people.paint(self._env.people_awareness(0))
        return {name: value[0] for name, value in obs.items()}


def frame_start(model: mujoco.MjModel, start_xy_m: np.ndarray) -> None:
    """Point the viewer's opening camera straight down at the robot's start.

    The viewer opens on the whole model (its free camera looks at ``stat.center`` from
    ``VIEWER_ZOOM_FACTOR`` x ``stat.extent`` at ``vis.global_.elevation``), where a 0.7 m robot in a 30 m warehouse is
    a few pixels wide and, from MuJoCo's 45 degree slant, usually hidden behind a rack. This
    display copy's statistics are set so that the window opens above the start with 9 m of floor
    from top to bottom; the simulation's own model is untouched. The mouse moves the camera as
    usual, and ] / [ switch to the model's cameras (the whole warehouse from above, behind the robot).
    """
    half_fov_rad = np.deg2rad(model.vis.global_.fovy) / 2.0
    model.stat.center[:] = [float(start_xy_m[0]), float(start_xy_m[1]), 0.0]
    model.stat.extent = VIEW_HALF_HEIGHT_M / (VIEWER_ZOOM_FACTOR * np.tan(half_fov_rad))
    model.vis.global_.elevation = VIEW_ELEVATION_DEG


def sync_physics(physics: Physics, physics_state: np.ndarray) -> None:
    """Set ``physics`` to an ``mjSTATE_INTEGRATION`` state (``NavBatch.physics_state``) and compute what is drawn.

    INTEGRATION because it carries the mocap poses of the people, AGVs and debris (FULLPHYSICS
    would leave them parked under the floor). ``mj_forward`` rather than the kinematics alone
    (0.1 ms here): the viewer can also draw contact points and forces, which need collision
    detection.
    """
    model, data = physics.model.ptr, physics.data.ptr
    mujoco.mj_setState(model, data, physics_state, mujoco.mjtState.mjSTATE_INTEGRATION)
    mujoco.mj_forward(model, data)


def launch_viewer(viewer_env: EpisodeViewerEnv, title: str) -> None:
    """Open dm_control's viewer on ``viewer_env`` until its window is closed."""
    from dm_control import viewer

    viewer.launch(viewer_env, policy=viewer_env.act, title=title)
