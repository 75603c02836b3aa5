"""``WarehouseNav-v0``: one environment behind the Gymnasium API, for users of other RL libraries.

It is the batched environment with N = 1 and no auto-reset, so a seed gives the same episodes,
bit for bit, as slot 0 of a batch with the same config. ``reset(seed=s)`` restarts the episode
sequence of seed s at episode 0; each further ``reset()`` takes the next episode.
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.env.gym_registration import GYM_ENV_ID

ENV_ID = GYM_ENV_ID  # registered by ``import warehouse_mj`` (env/gym_registration.py)


def _config(config: EnvConfig | dict | None, overrides: dict) -> EnvConfig:
    if config is None:
        config = EnvConfig()
    elif isinstance(config, dict):
        config = EnvConfig.from_dict(config)
    return config.replace(**overrides) if overrides else config


class WarehouseNavEnv(gymnasium.Env):
    """A single warehouse navigation episode at a time (see WarehouseNavBatch for the details)."""

    metadata: dict = {"render_modes": ["rgb_array"], "render_fps": 10}  # noqa: RUF012 (Gymnasium's convention)

    def __init__(self, config: EnvConfig | dict | None = None, render_mode: str | None = None, **overrides) -> None:
        self.config = _config(config, overrides)
        self.render_mode = render_mode
        self._batch = WarehouseNavBatch(self.config, num_envs=1, auto_reset=False)
        robot = self._batch.robot
        beams = robot.lidar_beams
        observation = self._batch.observation_spec
        self.observation_space = spaces.Dict(
            {
                "scan": spaces.Box(0.0, 1.0, shape=(observation.scan_stack, beams), dtype=np.float32),
                "proprio": spaces.Box(-np.inf, np.inf, shape=(observation.proprio_dim,), dtype=np.float32),
            }
        )
        self.action_space = spaces.Box(
            low=self._batch.action_low.astype(np.float32),
            high=self._batch.action_high.astype(np.float32),
            dtype=np.float32,
        )
        self._episode = 0
        self._started = False

    @property
    def batch(self) -> WarehouseNavBatch:
        """The underlying batched environment (N = 1)."""
        return self._batch

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start the next episode; a seed restarts the sequence at episode 0 of that seed."""
        super().reset(seed=seed)
        if seed is not None:
            self._batch.config = self.config = self.config.replace(seed=int(seed))
            self._episode = 0
        episode = self._episode
        if options and "episode" in options:
            episode = int(options["episode"])
        self._batch.reset_envs(np.array([0]), np.array([episode]))
        self._episode = episode + 1
        self._started = True
        return self._obs(), {"episode_index": episode}

    def step(self, action):
        """One control period (0.1 s by default)."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        action = np.asarray(action, dtype=np.float64).reshape(1, 2)
        _, reward, terminated, truncated, info = self._batch.step(action)
        single = _first(info)
        if terminated[0] or truncated[0]:
            self._started = False
            single["episode"] = info["episodes"][0]
        return self._obs(), float(reward[0]), bool(terminated[0]), bool(truncated[0]), single

    def _obs(self) -> dict[str, np.ndarray]:
        return {name: value[0] for name, value in self._batch.observation().items()}

    def close(self) -> None:
        """Release the simulation."""
        self._batch.close()


def _first(value):
    """Environment 0's part of a batch info value: arrays lose their batch axis, dicts recurse."""
    if isinstance(value, dict):
        return {k: _first(v) for k, v in value.items() if k not in ("final_obs", "done_ids", "episodes")}
    if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == 1:
        return value[0]
    return value
