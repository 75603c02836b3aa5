"""Reward terms as small named functions, each logged on its own (as in MuJoCo Playground).

Each term returns an unweighted (N,) array; ``compute_rewards`` scales them by the config's
weights. The near-miss penalty P_t is not a term here: the environment returns it separately
(info["near_miss_penalty"]) so that PPO can put it in the advantage instead of the reward.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass
class RewardContext:
    """What the terms read, for the N environments of one step."""

    progress_m: np.ndarray  # route distance to the goal gained this step
    success: np.ndarray  # bool
    collision: np.ndarray  # bool


def reward_progress(ctx: RewardContext) -> np.ndarray:
    """Metres of route distance to the goal gained (negative when moving away)."""
    return ctx.progress_m


def reward_success(ctx: RewardContext) -> np.ndarray:
    """1 on the step the goal is reached."""
    return ctx.success.astype(np.float64)


def reward_collision(ctx: RewardContext) -> np.ndarray:
    """1 on a collision (weighted negative): the binary penalty of classical DRL navigation."""
    return ctx.collision.astype(np.float64)


def reward_time(ctx: RewardContext) -> np.ndarray:
    """1 every step (weighted negative): a cost of time."""
    return np.ones_like(ctx.progress_m)


REWARD_TERMS: dict[str, Callable[[RewardContext], np.ndarray]] = {
    "progress": reward_progress,
    "success": reward_success,
    "collision": reward_collision,
    "time": reward_time,
}


def compute_rewards(ctx: RewardContext, weights: dict[str, float]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Total reward and the weighted value of each term."""
    terms = {name: weights.get(name, 0.0) * fn(ctx) for name, fn in REWARD_TERMS.items()}
    total = np.zeros_like(ctx.progress_m)
    for value in terms.values():
        total += value
    return total, terms
