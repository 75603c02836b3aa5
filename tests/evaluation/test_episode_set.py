"""The evaluation set's episodes are independent: no two share start, goal and traffic by construction (issue 20)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.env.plans import EpisodeSampler, episode_generators
from warehouse_mj.evaluation import runner
from warehouse_mj.evaluation.episode_set import LAYOUTS_PER_SET, episode_config, episode_set
from warehouse_mj.evaluation.runner import EvalSpec
from warehouse_mj.layout import generate_layout, preset
from warehouse_mj.planners import RoutePlanner

SET_SIZE = 1000


@pytest.fixture(scope="module")
def start_goal_pairs(robot) -> list[tuple[str, str]]:
    """(start, goal) names of every episode of the seed-0 high-density set, planned as the environment plans them."""
    config = EnvConfig()
    episodes = episode_set(0, "high", SET_SIZE)
    samplers = {}
    for seed in sorted({e.layout_seed for e in episodes}):
        layout = generate_layout(preset(config.layout_preset), seed, robot, preset=config.layout_preset)
        planner = RoutePlanner(layout.grid, robot.inscribed_radius_m, cache_size=len(layout.candidates) + 1)
        samplers[seed] = EpisodeSampler(
            layout,
            planner,
            config.min_route_m,
            config.timeout_base_s,
            config.timeout_speed_fraction,
            robot.max_linear_speed_mps,
        )
    pairs = []
    for e in episodes:
        plan = samplers[e.layout_seed].sample(e.episode_index, episode_generators(0, e.episode_index))
        pairs.append((plan.start.name, plan.goal.name))
    return pairs


def test_every_episode_of_a_set_has_its_own_random_streams():
    episodes = episode_set(0, "high", SET_SIZE)
    assert len({e.episode_index for e in episodes}) == SET_SIZE
    assert [e.layout_seed for e in episodes[:20]] == [e.layout_seed for e in episodes[LAYOUTS_PER_SET:30]]


def test_start_goal_pairs_repeat_no_more_often_than_chance(start_goal_pairs):
    """Consecutive episodes (once one scenario on ten near-identical layouts) coincide only by chance.

    Chance: two independent episodes share a pair with probability sum_p p^2 over the set's own
    pair frequencies; the old numbering (episode k as index k // L) made most couples coincide.
    """
    names, counts = np.unique(np.array(start_goal_pairs), axis=0, return_counts=True)
    p_same = float(np.sum((counts / SET_SIZE) ** 2))
    couples = SET_SIZE - 1
    coinciding = sum(start_goal_pairs[k] == start_goal_pairs[k + 1] for k in range(couples))
    expected = couples * p_same
    assert coinciding <= expected + 4.0 * math.sqrt(expected) + 3, (coinciding, expected)
    # and no pair dominates the set: the most frequent is a small multiple of the mean frequency
    assert counts.max() <= 10 * SET_SIZE / len(names), (counts.max(), len(names))


def test_first_people_positions_differ_between_episodes_of_one_old_group():
    """Episodes 0-3 (layouts 0-3) once shared their people's streams: people stood within 2 m of their twins."""
    firsts = []
    for episode in episode_set(0, "high", 4):
        config = episode_config(EnvConfig(threads=1), episode, 0)
        env = WarehouseNavBatch(config, num_envs=1, auto_reset=False)
        try:
            env.reset_envs(np.array([0]), np.array([episode.episode_index]))
            truth = env.obstacles(0)
            firsts.append(truth.xy_m[[k for k, kind in enumerate(truth.kinds) if kind == "person"]])
        finally:
            env.close()
    for a in range(len(firsts)):
        for b in range(a + 1, len(firsts)):
            apart = np.linalg.norm(firsts[a] - firsts[b], axis=1)
            assert np.median(apart) > 3.0, (a, b, apart)


def test_resume_refuses_a_folder_recorded_under_the_old_numbering(monkeypatch):
    spec = EvalSpec(policy="dwa", episodes=2, densities=("low",), randomization="nominal", seed=0)
    now = runner.run_fingerprint(spec)
    monkeypatch.setattr(runner, "EPISODE_SET_VERSION", 1)
    assert runner.run_fingerprint(spec) != now
