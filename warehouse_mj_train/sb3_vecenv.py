"""Stable-Baselines3's VecEnv over any ``NavBatch``: the DDPG baseline sees the binary PPO's environment.

SB3's off-policy algorithms drive a ``stable_baselines3.common.vec_env.VecEnv``: ``reset()`` once,
then ``step_async(actions)`` / ``step_wait()`` with auto-reset, numpy in and out. This adapter reads
the batch through its public interface only (``warehouse_mj.interface``), like the rsl-rl one
(``warehouse_mj_train.vecenv``), so a ``WarehouseNavBatch`` and a ``ParallelNavBatch`` train alike.

- Observation space: ``Dict(scan=Box(0, 1, (3, 360)), proprio=Box(-inf, inf, (4,)))``, float32,
  the environment's groups as they are (``warehouse_mj.observation``); SB3 stores them in its
  ``DictReplayBuffer`` unnormalised.
- Action space: ``Box(action_low, action_high)`` of the batch, (v m/s, w rad/s). SB3's DDPG actor
  ends with tanh and its policy rescales linearly to the box (``unscale_action``:
  ``low + (a + 1) / 2 * (high - low)``), which is exactly ``warehouse_mj_train.models.squash_actions``
  of the pre-tanh output: the PPO side's map, so both policies command the robot through the same
  squashing (tests/train/test_sb3_vecenv.py checks it). Exploration noise and SB3's warm-up
  samples are already in the box when they arrive here.
- Reward: the environment's, as it is (no scaling): with ``near_miss_reward_weight`` 0 it is the
  binary PPO's reward (progress, success, collision and time terms).
- ``dones``: terminated (goal, collision) or truncated (timeout, fault). The environment resets a
  finished episode before ``step`` returns, so, as SB3 expects, the returned observation is the
  new episode's and ``infos[i]["terminal_observation"]`` is the last one of the finished episode
  (the environment's ``info["final_obs"]`` row). ``infos[i]["TimeLimit.truncated"]`` is True for a
  timeout and for a fault, so SB3's replay buffer bootstraps them instead of treating them as
  terminal (``handle_timeout_termination``).
- A fault (a NaN or MuJoCo instability that reset the environment) is no outcome of the policy:
  its reward is 0 (the environment's) and its terminal observation is the *pre-step* observation,
  so that the transition bootstraps as if the episode had gone on where it was, the choice the
  PPO side makes (``warehouse_mj_train.vecenv``), and no non-finite physics reaches the buffer.
- Episode summaries: for every finished episode ``infos[i]`` holds ``"episode"`` (SB3's Monitor
  record: return ``r``, length ``l`` in steps, wall seconds ``t`` since the wrapper started, so
  SB3's own ``rollout/ep_rew_mean`` works), ``"is_success"`` (SB3's success buffer) and
  ``"summary"``, the environment's summary dict, which the DDPG trainer logs (success, collision,
  near-misses, what was hit).

``reset()`` starts episodes ``first_episode .. first_episode + N - 1`` in every environment (an
episode is a pure function of the config's seed and its index), so a resumed run, which passes
the number of episodes it had started, continues the episode sequence instead of replaying it.
``seconds_in_step`` accumulates the wall time spent inside ``NavBatch.step`` (the simulator's
share of training time).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from warehouse_mj.interface import NavBatch
from warehouse_mj.observation import ObservationSpec

OBS_GROUPS = ("scan", "proprio")


def observation_space(num_beams: int, observation: ObservationSpec | None = None) -> spaces.Dict:
    """The policy's observation as an SB3 space: ``scan`` (stack, beams) in [0, 1] and ``proprio``."""
    observation = observation or ObservationSpec()
    return spaces.Dict(
        {
            "scan": spaces.Box(0.0, 1.0, (observation.scan_stack, num_beams), dtype=np.float32),
            "proprio": spaces.Box(-np.inf, np.inf, (observation.proprio_dim,), dtype=np.float32),
        }
    )


def action_space(env: NavBatch) -> spaces.Box:
    """The robot's action box (v m/s, w rad/s) as an SB3 space."""
    return spaces.Box(
        np.asarray(env.action_low, dtype=np.float32), np.asarray(env.action_high, dtype=np.float32), dtype=np.float32
    )


class NavSb3VecEnv(VecEnv):
    """A NavBatch with auto-reset as a Stable-Baselines3 VecEnv (see the module docstring)."""

    def __init__(self, env: NavBatch, first_episode: int = 0) -> None:
        """Wrap ``env`` (auto-reset on); ``reset()`` will start episodes from ``first_episode``."""
        if not env.auto_reset:
            raise ValueError("training needs a batch with auto-reset")
        self.env = env
        self.first_episode = int(first_episode)
        self.render_mode = None  # read by VecEnv.__init__ through get_attr
        self.seconds_in_step = 0.0
        self._actions: np.ndarray | None = None
        self._obs: dict[str, np.ndarray] | None = None
        self._returns = np.zeros(env.num_envs)
        self._lengths = np.zeros(env.num_envs, dtype=np.int64)
        self._start_s = time.perf_counter()
        super().__init__(
            env.num_envs, observation_space(env.robot.lidar_beams, env.observation_spec), action_space(env)
        )

    # ----- SB3's contract ---------------------------------------------------------------------
    def reset(self) -> VecEnvObs:
        """Start episodes ``first_episode ..`` in every environment; their observations."""
        first = self.first_episode
        obs = self.env.reset(np.arange(first, first + self.num_envs))
        self._obs = self._as_float32(obs)
        self._returns[:] = 0.0
        self._lengths[:] = 0
        return {g: a.copy() for g, a in self._obs.items()}

    def step_async(self, actions: np.ndarray) -> None:
        """Keep the (N, 2) commands [v, w] for ``step_wait`` (the batch steps synchronously)."""
        self._actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)

    def step_wait(self) -> VecEnvStepReturn:
        """One control period for every environment (see the module docstring for ``infos``)."""
        if self._actions is None or self._obs is None:
            raise RuntimeError("step_wait() needs reset() and then step_async() first")
        before = time.perf_counter()
        obs, reward, terminated, truncated, info = self.env.step(self._actions)
        self.seconds_in_step += time.perf_counter() - before
        self._actions = None
        previous = self._obs
        self._obs = self._as_float32(obs)
        rewards = np.asarray(reward, dtype=np.float32)
        dones = np.asarray(terminated, dtype=bool) | np.asarray(truncated, dtype=bool)
        self._returns += rewards
        self._lengths += 1
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if "done_ids" in info:
            fault = np.asarray(info["fault"], dtype=bool)
            for k, (env_id, summary) in enumerate(zip(info["done_ids"], info["episodes"], strict=True)):
                if fault[env_id]:
                    terminal = {g: previous[g][env_id].copy() for g in OBS_GROUPS}
                else:
                    terminal = {g: np.asarray(info["final_obs"][g][k], dtype=np.float32) for g in OBS_GROUPS}
                infos[env_id] = {
                    "terminal_observation": terminal,
                    "TimeLimit.truncated": bool(truncated[env_id]),
                    "episode": {
                        "r": float(self._returns[env_id]),
                        "l": int(self._lengths[env_id]),
                        "t": round(time.perf_counter() - self._start_s, 6),
                    },
                    "is_success": summary["outcome"] == "success",
                    "summary": summary,
                }
                self._returns[env_id] = 0.0
                self._lengths[env_id] = 0
        return {g: a.copy() for g, a in self._obs.items()}, rewards, dones, infos

    def close(self) -> None:
        """Release the environment."""
        self.env.close()

    def get_attr(self, attr_name: str, indices: Iterable[int] | int | None = None) -> list[Any]:
        """An attribute of the wrapper or, failing that, of the batch, once per environment asked for.

        The batch has no per-environment objects: every environment shares its attributes.
        """
        value = getattr(self, attr_name) if attr_name in ("render_mode",) else getattr(self.env, attr_name)
        return [value] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Iterable[int] | int | None = None) -> None:
        """Refused: the environments' settings live in their config, fixed for the run."""
        raise AttributeError(f"NavSb3VecEnv cannot set {attr_name!r}: the batch's settings are its EnvConfig's")

    def env_method(
        self, method_name: str, *method_args: Any, indices: Iterable[int] | int | None = None, **method_kwargs: Any
    ) -> list[Any]:
        """Refused: a batch has no per-environment objects whose methods SB3 could call."""
        raise AttributeError(f"NavSb3VecEnv has no per-environment {method_name!r}: drive the batch through NavBatch")

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: Iterable[int] | int | None = None
    ) -> list[bool]:
        """No environment is a gymnasium env, so none is wrapped (episode records come from the batch)."""
        return [False] * len(self._indices(indices))

    # ----- helpers ----------------------------------------------------------------------------
    def _indices(self, indices: Iterable[int] | int | None) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    @staticmethod
    def _as_float32(obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {g: np.ascontiguousarray(obs[g], dtype=np.float32) for g in OBS_GROUPS}
