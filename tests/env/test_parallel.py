"""The process-parallel batch: same episodes as the single-process batch, merged infos, clean shutdown."""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.env import WarehouseNavBatch
from warehouse_mj.env.parallel import ParallelNavBatch
from warehouse_mj.errors import UserError


def test_parallel_batch_runs_the_same_episodes(small_config):
    """Step for step the same as one batch, with three layouts split across the workers and auto-resets.

    Six environments over three layouts and two workers: each worker's block crosses a layout
    boundary, and short timeouts end episodes every few steps, so the parent's episode numbering
    is exercised many times.
    """
    config = small_config.replace(
        layout_seeds=(3, 4, 5), timeout_base_s=1.0, timeout_speed_fraction=100.0, privileged=True
    )
    single = WarehouseNavBatch(config, num_envs=6, first_auto_episode=100)
    parallel = ParallelNavBatch(config, num_envs=6, workers=4, first_auto_episode=100)
    try:
        obs_s = single.reset()
        obs_p = parallel.reset()
        np.testing.assert_array_equal(obs_s["scan"], obs_p["scan"])
        episodes_s, episodes_p = [], []
        for k in range(40):
            actions = np.column_stack([np.linspace(0.2, 1.2, 6), 0.4 * np.sin(0.2 * k + np.arange(6))])
            obs_s, reward_s, term_s, trunc_s, info_s = single.step(actions)
            obs_p, reward_p, term_p, trunc_p, info_p = parallel.step(actions)
            assert set(obs_p) == {"scan", "proprio", "privileged"}
            for group in obs_s:
                np.testing.assert_array_equal(obs_s[group], obs_p[group])
            if "final_obs" in info_s:
                for group in obs_s:
                    np.testing.assert_array_equal(info_s["final_obs"][group], info_p["final_obs"][group])
            np.testing.assert_array_equal(reward_s, reward_p)
            np.testing.assert_array_equal(term_s | trunc_s, term_p | trunc_p)
            np.testing.assert_array_equal(info_s["near_miss_penalty"], info_p["near_miss_penalty"])
            np.testing.assert_array_equal(info_s["episode_index"], info_p["episode_index"])
            assert set(info_p["reward_terms"]) == set(info_s["reward_terms"])
            episodes_s += info_s.get("episodes", [])
            episodes_p += info_p.get("episodes", [])
        assert len(episodes_s) >= 12  # several rounds of auto-reset
        assert [(e["env"], e["episode"], e["layout_seed"]) for e in episodes_p] == [
            (e["env"], e["episode"], e["layout_seed"]) for e in episodes_s
        ]
        np.testing.assert_array_equal(single.state().episode_index, parallel.state().episode_index)
    finally:
        parallel.close()


def test_parallel_episode_numbers_never_collide(small_config):
    parallel = ParallelNavBatch(
        small_config.replace(timeout_base_s=0.3, timeout_speed_fraction=100.0), num_envs=4, workers=2
    )
    try:
        parallel.reset()
        seen = []
        for _ in range(12):
            *_, info = parallel.step(np.zeros((4, 2)))
            seen += [e["episode"] for e in info.get("episodes", ())]
        assert len(seen) >= 8 and len(seen) == len(set(seen))
    finally:
        parallel.close()


def test_parallel_errors_are_raised_in_the_parent(small_config):
    with pytest.raises(UserError, match="rush"):
        ParallelNavBatch(small_config.replace(density="rush"), num_envs=2, workers=2)
    parallel = ParallelNavBatch(small_config, num_envs=2, workers=2)
    try:
        parallel.reset()
        with pytest.raises(UserError, match="shape"):
            parallel.step(np.zeros((3, 2)))
    finally:
        parallel.close()
    parallel.close()  # twice is harmless


def test_parallel_batch_answers_people_awareness_like_the_single_batch(small_config):
    config = small_config.replace(density="high")
    single = WarehouseNavBatch(config, num_envs=4, auto_reset=False)  # no renumbering after an episode ends
    parallel = ParallelNavBatch(config, num_envs=4, workers=2, auto_reset=False)
    try:
        single.reset()
        parallel.reset()
        for _ in range(20):
            single.step(np.tile([0.3, 0.0], (4, 1)))
            parallel.step(np.tile([0.3, 0.0], (4, 1)))
        for env in range(4):
            a, b = single.people_awareness(env), parallel.people_awareness(env)
            np.testing.assert_array_equal(a.attentive, b.attentive)
            np.testing.assert_array_equal(a.noticed, b.noticed)
            np.testing.assert_array_equal(a.giving_way, b.giving_way)
    finally:
        parallel.close()
