"""rsl-rl's VecEnv over any ``NavBatch``: tensors in and out, the squashing of actions in one place.

rsl-rl 5.5.1 asks of an environment a handful of attributes and two methods (``rsl_rl/env/vec_env.py``);
this adapter reads the batch through its public interface only (``warehouse_mj.interface``), so a
single-process ``WarehouseNavBatch`` and a process-parallel ``ParallelNavBatch`` train alike.

Per step it returns ``(obs, rewards, dones, extras)``:

- ``obs``: a TensorDict with the environment's groups, ``scan`` (N, 3, B) and ``proprio`` (N, 4),
  float32, and ``privileged`` (N, PRIVILEGED_DIM) when the environment computes it (the critic's
  or a teacher's, never the actor's: ``OBS_GROUPS`` are what a deployed policy reads), the same
  groups every step (rsl-rl fixes its storage from the first one).
- ``actions`` in are raw Gaussian samples in an unbounded space; ``squash_actions`` (the one
  definition, shared with the checkpoint and ONNX paths) maps them into the robot's action box.
- ``dones``: terminated (goal, collision) or truncated (timeout, fault).
- ``extras["time_outs"]``: truncation by timeout. The true final observation of every finished
  episode is in ``extras["final_observations"]`` (a full-batch TensorDict: the current observation
  where nothing ended), so the algorithm bootstraps a timeout from V(s_T), not from the pre-step
  state rsl-rl would use (``warehouse_mj_train.ppo`` does).
- ``extras["faults"]``: a NaN or MuJoCo instability reset that environment. A fault is no outcome
  of the policy: its reward is 0 (the environment's), its near-miss penalty 0 (here), and the
  algorithm gives it the reward V(s_t) of the pre-step state, a TD error of exactly 0, so that the
  step before it bootstraps as if the episode had gone on where it was and the fault adds no
  learning signal either way (``warehouse_mj_train.ppo``). It is not a time-out (``time_outs``
  excludes it).
- ``extras["near_miss_penalty"]``: P_t, the lidar monitor's penalty of the step (N,).
- ``extras["finished_success"]``: one bool per episode that ended this step (for the lambda schedule).
- ``extras["log"]``: per-episode figures (``Episode/success`` ... ``Episode/min_clearance_m``), only on
  steps where an episode ended (a key with no values would log NaN); ``extras["episodes"]`` keeps the
  environment's summaries themselves.

Episodes start de-synchronised by themselves: every episode has its own route, timeout and
obstacles, so their ends spread within the first iterations. rsl-rl's ``init_at_random_ep_len``
would write ``episode_length_buf``, which here is read-only (the episode clock lives in the
environment), and is refused loudly rather than ignored.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from warehouse_mj.interface import NavBatch
from warehouse_mj_train.models import squash_actions

OBS_GROUPS = ("scan", "proprio")  # what a deployed policy reads; the environment may add "privileged"


class NavVecEnv(VecEnv):
    """A NavBatch with auto-reset as an rsl-rl VecEnv (see the module docstring)."""

    def __init__(self, env: NavBatch, device: str = "cpu", reset: bool = True) -> None:
        """Wrap ``env`` (auto-reset on); ``reset=False`` keeps the episodes it already started."""
        if not env.auto_reset:
            raise ValueError("training needs a batch with auto-reset")
        self.env = env
        self.device = device
        self.num_envs = env.num_envs
        self.num_actions = 2
        self.cfg = dataclasses.asdict(env.config)
        self._low = torch.as_tensor(env.action_low, dtype=torch.float32, device=device)
        self._high = torch.as_tensor(env.action_high, dtype=torch.float32, device=device)
        first = env.reset() if reset else env.observation()
        self.groups = tuple(first)  # the environment's groups: OBS_GROUPS, and "privileged" if configured
        self._obs = self._to_tensordict(first)

    # ----- the VecEnv contract ----------------------------------------------------------------
    @property
    def max_episode_length(self) -> int:
        """Control steps the longest running episode may last (timeouts differ by route; rsl-rl takes an int)."""
        state = self.env.state()
        return int(np.ceil(state.episode_timeout_s.max() / self.env.control_period_s))

    @property
    def episode_length_buf(self) -> torch.Tensor:
        """(N,) control steps each running episode has taken (read from the environment's clock)."""
        state = self.env.state()
        return torch.as_tensor(np.rint(state.episode_time_s / self.env.control_period_s), device=self.device)

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        raise RuntimeError(
            "NavVecEnv refuses init_at_random_ep_len: the episode clock lives in the environment, "
            "and episodes de-synchronise by themselves (each has its own route and timeout)"
        )

    def get_observations(self) -> TensorDict:
        """The current observation groups (no reset)."""
        return self._obs

    def resync(self) -> None:
        """Read the observation again after something other than ``step`` stepped the batch (distillation)."""
        self._obs = self._to_tensordict(self.env.observation())

    def squash(self, actions: torch.Tensor) -> torch.Tensor:
        """Raw Gaussian actions (N, 2) -> commands [v m/s, w rad/s] inside the robot's action box."""
        return squash_actions(actions, self._low, self._high)

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict[str, Any]]:
        """One control period for every environment (see the module docstring for ``extras``)."""
        commands = self.squash(actions).detach().cpu().numpy().astype(np.float64)
        obs, reward, terminated, truncated, info = self.env.step(commands)
        fault = np.asarray(info["fault"], dtype=bool)
        self._obs = self._to_tensordict(obs)
        penalty = np.where(fault, 0.0, info["near_miss_penalty"])
        extras: dict[str, Any] = {
            "time_outs": torch.as_tensor(info["timeout"], device=self.device),
            "faults": torch.as_tensor(fault, device=self.device),
            "near_miss_penalty": torch.as_tensor(penalty, dtype=torch.float32, device=self.device),
        }
        final = self._obs
        episodes = info.get("episodes", [])
        if episodes:
            done_ids = torch.as_tensor(info["done_ids"], device=self.device)
            final = self._obs.clone()
            for group in self.groups:
                final[group][done_ids] = torch.as_tensor(info["final_obs"][group], device=self.device)
            extras["finished_success"] = [e["outcome"] == "success" for e in episodes]
            extras["log"] = _episode_log(episodes)
            extras["episodes"] = episodes
        extras["final_observations"] = final
        rewards = torch.as_tensor(reward, dtype=torch.float32, device=self.device)
        dones = torch.as_tensor(terminated | truncated, device=self.device)
        return self._obs, rewards, dones, extras

    def close(self) -> None:
        """Release the environment."""
        self.env.close()

    def _to_tensordict(self, obs: dict[str, np.ndarray]) -> TensorDict:
        return TensorDict(
            {g: torch.as_tensor(obs[g], dtype=torch.float32, device=self.device) for g in self.groups},
            batch_size=[self.num_envs],
            device=self.device,
        )


def _episode_log(episodes: list[dict]) -> dict[str, torch.Tensor]:
    """Per-episode figures of the episodes that ended this step, under ``Episode/<name>``."""
    outcomes = [e["outcome"] for e in episodes]

    def figures(values) -> torch.Tensor:
        return torch.as_tensor(np.asarray(values, dtype=np.float32))

    return {
        "Episode/success": figures([o == "success" for o in outcomes]),
        "Episode/collision": figures([o == "collision" for o in outcomes]),
        "Episode/timeout": figures([o == "timeout" for o in outcomes]),
        "Episode/fault": figures([o == "fault" for o in outcomes]),
        "Episode/near_misses": figures([e["near_misses"] for e in episodes]),
        "Episode/length_s": figures([e["time_s"] for e in episodes]),
        "Episode/min_clearance_m": figures([min(e["min_clearance_m"], 99.0) for e in episodes]),
    }
