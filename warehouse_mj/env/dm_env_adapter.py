"""The navigation environment behind DeepMind's ``dm_env`` interface (Acme and the like).

Follows dm_env's conventions: ``reset()`` returns a FIRST TimeStep, ``step()`` MID or LAST ones;
the discount is 0 when the episode terminates (goal or collision) and 1 when it is cut by the
timeout; a ``step()`` after LAST starts the next episode. Same seed, same episodes as the
Gymnasium env and slot 0 of a batch.
"""

from __future__ import annotations

import dm_env
import numpy as np
from dm_env import specs

from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.env.config import EnvConfig


class WarehouseNavDmEnv(dm_env.Environment):
    """One warehouse navigation environment as a dm_env.Environment."""

    def __init__(self, config: EnvConfig | None = None) -> None:
        self._batch = WarehouseNavBatch(config or EnvConfig(), num_envs=1, auto_reset=False)
        self._episode = 0
        self._needs_reset = True

    def reset(self) -> dm_env.TimeStep:
        """Start the next episode."""
        self._batch.reset_envs(np.array([0]), np.array([self._episode]))
        self._episode += 1
        self._needs_reset = False
        return dm_env.restart(self._obs())

    def step(self, action) -> dm_env.TimeStep:
        """One control period; after a LAST step this starts a new episode instead."""
        if self._needs_reset:
            return self.reset()
        _, reward, terminated, truncated, _ = self._batch.step(np.asarray(action, dtype=np.float64).reshape(1, 2))
        obs = self._obs()
        if terminated[0]:
            self._needs_reset = True
            return dm_env.termination(float(reward[0]), obs)
        if truncated[0]:
            self._needs_reset = True
            return dm_env.truncation(float(reward[0]), obs)
        return dm_env.transition(float(reward[0]), obs)

    def observation_spec(self) -> dict[str, specs.Array]:
        """Scans in [0, 1] and the proprioceptive vector."""
        beams = self._batch.robot.lidar_beams
        observation = self._batch.observation_spec
        return {
            "scan": specs.BoundedArray((observation.scan_stack, beams), np.float32, 0.0, 1.0, name="scan"),
            "proprio": specs.Array((observation.proprio_dim,), np.float32, name="proprio"),
        }

    def action_spec(self) -> specs.BoundedArray:
        """(v, w) within the robot's limits."""
        return specs.BoundedArray(
            (2,),
            np.float32,
            self._batch.action_low.astype(np.float32),
            self._batch.action_high.astype(np.float32),
            name="velocity_command",
        )

    def _obs(self) -> dict[str, np.ndarray]:
        return {name: value[0] for name, value in self._batch.observation().items()}

    def close(self) -> None:
        """Release the simulation."""
        self._batch.close()
